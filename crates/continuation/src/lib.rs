//! # prv-continuation
//!
//! Numerical continuation generic over the system traits of `prv-model`: pseudo-arclength
//! continuation of equilibria, detection and location of folds, Hopf and branch points, Hopf
//! normal forms, codimension-two curves, periodic orbits by collocation with Floquet
//! multipliers, delayed and hybrid orbits. It knows nothing about valves.
//!
//! Delay systems: [`delay_roots`] (characteristic roots of linearised DDEs and DDAEs).

pub mod delay_roots;

pub use delay_roots::{
    characteristic_roots, DelayError, LinearDelaySystem, NeutralChain, Root, RootOptions, Spectrum,
};
