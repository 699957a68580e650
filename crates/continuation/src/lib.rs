//! # prv-continuation
//!
//! Numerical continuation generic over the system traits of `prv-model`: pseudo-arclength
//! continuation of equilibria, detection and location of folds, Hopf and branch points, Hopf
//! normal forms, codimension-two curves, periodic orbits by collocation with Floquet
//! multipliers, delayed and hybrid orbits. It knows nothing about valves.
//!
//! Delay systems: [`delay_roots`] (characteristic roots of linearised DDEs and DDAEs) and
//! [`delay_hopf`] (Hopf points in a parameter, first Lyapunov coefficients).

pub mod delay_hopf;
pub mod delay_roots;

pub use delay_hopf::{
    first_lyapunov, hopf_points, track_root, DdaeDerivatives, DdeDerivatives, DelayDerivatives,
    HopfOptions, HopfPoint, LyapunovCoefficient,
};

pub use delay_roots::{
    characteristic_roots, DelayError, LinearDelaySystem, NeutralChain, Root, RootOptions, Spectrum,
};
