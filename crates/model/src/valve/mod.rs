//! The valve models of the paper, each implementing the system traits.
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

mod flow;
mod pipe;
mod seat;
mod vessel_valve;

pub use flow::{pipe_valve_flow, signed_sqrt, signed_sqrt_d1, signed_sqrt_d2, signed_sqrt_d3};
pub use pipe::{VesselValvePipe, VesselValvePipeStiff};
pub use seat::SeatContact;
pub use vessel_valve::VesselValve;

/// Mode index of free flight.
pub const FREE: usize = 0;
/// Mode index of the valve resting on its seat.
pub const SEATED: usize = 1;
/// Mode names, indexed by [`FREE`] and [`SEATED`].
pub const MODE_NAMES: [&str; 2] = ["free", "seated"];
