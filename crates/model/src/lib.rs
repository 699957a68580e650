//! # prv-model
//!
//! The contract the prv engines are generic over, the pressure relief valve models of the paper
//! (Kadar & Stepan, *Nonlinear dynamics and safety aspects of pressure relief valves*), their
//! closed-form linear stability, and the conversion between physical and dimensionless valves.
//!
//! * System traits: [`VectorField`] (ODEs), [`DelayVectorField`] (DDEs with constant delays),
//!   [`DelayAlgebraicSystem`] (DDAEs with a renewal part), and [`Hybrid`] with its
//!   mode-aware companions (modes, events with a direction, reset maps). Every derivative has a
//!   finite-difference default ([`finite_difference`]); models override with analytic forms.
//! * Models: [`VesselValve`] (Eqs 11–13, 22–24), [`VesselValvePipe`] (Eqs 34–37),
//!   [`VesselValvePipeStiff`] (Eqs 40–43).
//! * Closed forms: [`closed_form`] (Eqs 15–20, 39, 56 and the derived pipe characteristic
//!   function).
//! * Physical valves: [`PhysicalValve`] (Eqs 1, 2, 9, 10, 14, 38), loaded from TOML.

pub mod closed_form;
pub mod delay;
pub mod error;
pub mod finite_difference;
pub mod hybrid;
pub mod linear;
pub mod physical;
pub mod system;
pub mod valve;

pub use delay::{DelayAlgebraicSystem, DelayVectorField, Delays};
pub use error::ModelError;
pub use hybrid::{Crossing, EventSpec, Hybrid, HybridDelayAlgebraic, HybridDelayVectorField, HybridVectorField};
pub use physical::{Dimensionless, PhysicalValve, PipeGeometry, ReferenceScales, SetPoint};
pub use system::{Parameterised, VectorField};
pub use valve::{SeatContact, VesselValve, VesselValvePipe, VesselValvePipeStiff};
