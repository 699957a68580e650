//! The pressure relief valves of the paper: their models (each implementing the system traits of
//! [`crate::system`]), their typed parameter points, their closed forms and the conversion from
//! physical units.
//!
//! * [`point`] — [`ValvePoint`] (ζ, δ, β, q) and [`PipePoint`] (a valve point with τ, φ and an
//!   optional artificial stiffness), validated on construction, and the parameter names
//!   [`ValveParameter`], [`PipeParameter`] that a scan of one parameter takes;
//! * [`closed_form`] — Eqs 15–20, 39, 56 and the derived pipe characteristic function;
//! * [`physical`] — [`PhysicalValve`] (Eqs 1, 2, 9, 10, 14, 38), loaded from TOML.
//!
//! The models:
//!
//! * [`VesselValve`] — the vessel–valve ODE (Eqs 11–13) with seat impacts (Eqs 22–24) and the
//!   seated (closed-valve) mode.
//! * [`VesselValvePipe`] — the vessel–valve–pipe DDAE (Eqs 34–37).
//! * [`VesselValvePipeStiff`] — its artificial-stiffness DDE (Eqs 40–43).
//!
//! All share the hybrid structure: mode [`FREE`] (the disc in flight) with the event `impact`
//! (y1 falling through 0), and mode [`SEATED`] (y1 = y2 = 0, no valve flow) with the event
//! `reopen` (the net pressure force on the closed disc rising through the spring
//! precompression). See [`SeatContact`] for the impact law and the sticking rule.

pub mod closed_form;
mod flow;
pub mod physical;
mod pipe;
pub mod point;
mod seat;
mod vessel_valve;

pub use flow::{pipe_valve_flow, signed_sqrt, signed_sqrt_d1, signed_sqrt_d2, signed_sqrt_d3};
pub use physical::{Dimensionless, PhysicalValve, PipeGeometry, ReferenceScales, SetPoint};
pub use pipe::{VesselValvePipe, VesselValvePipeStiff};
pub use point::{PipeParameter, PipePoint, ValveParameter, ValvePoint};
pub use seat::SeatContact;
pub use vessel_valve::VesselValve;

/// Mode index of free flight.
pub const FREE: usize = 0;
/// Mode index of the valve resting on its seat.
pub const SEATED: usize = 1;
/// Mode names, indexed by [`FREE`] and [`SEATED`].
pub const MODE_NAMES: [&str; 2] = ["free", "seated"];
