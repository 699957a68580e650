//! # prv-continuation
//!
//! Numerical continuation generic over the system traits of `prv-model`: pseudo-arclength
//! continuation of equilibria, detection and location of folds, Hopf and branch points, Hopf
//! normal forms, codimension-two curves, periodic orbits by collocation with Floquet
//! multipliers, delayed and hybrid orbits. It knows nothing about valves.
//!
//! This crate is filled by the continuation issues; it holds no algorithm yet.
