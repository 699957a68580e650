//! The engine contract: the system traits every prv engine is generic over, independent of the
//! valves.
//!
//! * [`vector_field`] — ODEs `x' = f(x, p)` ([`VectorField`]) and named parameters
//!   ([`Parameterised`]);
//! * [`delay`] — DDEs with constant delays ([`DelayVectorField`]) and semi-explicit DDAEs with a
//!   renewal part ([`DelayAlgebraicSystem`]);
//! * [`hybrid`] — modes, events with a direction and reset maps ([`Hybrid`]) with the mode-aware
//!   companions of the three smooth kinds;
//! * [`finite_difference`] — the finite-difference defaults of every derivative;
//! * [`linear`] — a tiny dense solver for the algebraic parts of models.

pub mod delay;
pub mod finite_difference;
pub mod hybrid;
pub mod linear;
pub mod vector_field;

pub use delay::{AlgebraicSlopeInput, DelayAlgebraicSystem, DelayVectorField, Delays};
pub use hybrid::{
    Crossing, EventSpec, Hybrid, HybridDelayAlgebraic, HybridDelayVectorField, HybridVectorField,
};
pub use vector_field::{Parameterised, VectorField};
