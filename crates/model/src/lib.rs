//! # prv-model
//!
//! The contract the prv engines are generic over, the pressure relief valve models of the paper
//! (Kadar & Stepan, *Nonlinear dynamics and safety aspects of pressure relief valves*), their
//! closed-form linear stability, and the conversion between physical and dimensionless valves.
//!
//! The engine contract ([`system`]) is apart from the valves ([`valve`]): the engines depend on
//! the contract only.
//!
//! * System traits ([`system`]): [`VectorField`] (ODEs), [`DelayVectorField`] (DDEs with constant delays),
//!   [`DelayAlgebraicSystem`] (DDAEs with a renewal part), and [`Hybrid`] with its
//!   mode-aware companions (modes, events with a direction, reset maps). Every derivative has a
//!   finite-difference default ([`finite_difference`]); models override with analytic forms.
//! * Parameter points ([`valve::point`]): [`ValvePoint`] (ζ, δ, β, q) and [`PipePoint`], validated
//!   on construction; every closed form and analysis entry point takes one.
//! * Models ([`valve`]): [`VesselValve`] (Eqs 11–13, 22–24), [`VesselValvePipe`] (Eqs 34–37),
//!   [`VesselValvePipeStiff`] (Eqs 40–43).
//! * Closed forms: [`closed_form`] (Eqs 15–20, 39, 56 and the derived pipe characteristic
//!   function).
//! * Physical valves: [`PhysicalValve`] (Eqs 1, 2, 9, 10, 14, 38), loaded from TOML.

pub mod error;
pub mod system;
pub mod valve;

pub use error::ModelError;
pub use system::{delay, finite_difference, hybrid, linear};
pub use system::{
    AlgebraicSlopeInput, Crossing, DelayAlgebraicSystem, DelayVectorField, Delays, EventSpec,
    Hybrid, HybridDelayAlgebraic, HybridDelayVectorField, HybridVectorField, Parameterised,
    VectorField,
};
pub use valve::{closed_form, physical};
pub use valve::{
    Dimensionless, PhysicalValve, PipeGeometry, PipeParameter, PipePoint, ReferenceScales,
    SeatContact, SetPoint, ValveParameter, ValvePoint, VesselValve, VesselValvePipe,
    VesselValvePipeStiff,
};
