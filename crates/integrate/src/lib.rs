//! # prv-integrate
//!
//! Time integration generic over the system traits of `prv-model`: explicit adaptive
//! Runge–Kutta pairs with dense output, event location with reset maps (impacts, the seated
//! mode) and an accumulation rule for Zeno sequences, and a delay solver for DDEs by the method
//! of steps. It knows nothing about valves.
//!
//! * Methods ([`Method`]): Dormand–Prince 5(4) with FSAL and dense output, and DOP853
//!   (Hairer–Nørsett–Wanner I, Sec. II.4–II.6 and II.10), PI step-size control.
//! * Problems: [`Ivp`] (system, parameters, initial state, initial mode, span) and
//!   [`DelayIvp`] (an initial history instead of the state).
//! * Solvers: [`solve_ode`], [`solve_ode_observed`], [`solve_ode_with_events`],
//!   [`solve_hybrid`] (the paper's ode45-with-impacts simulations, Section 4.1, Eqs 11–13 and
//!   22–24), [`solve_dde`] / [`solve_hybrid_dde`] (Eqs 40–43 with constant delays),
//!   [`solve_ddae`] / [`solve_hybrid_ddae`] (the renewal form, Eqs 34–37).
//! * Stepping by hand: [`Stepper`] ([`Stepper::ode`], [`Stepper::hybrid`], [`Stepper::step`]);
//!   every solver above runs one to the end.
//! * Results: [`Trajectory`] (dense evaluation, events, [`Stats`]); streaming through an
//!   [`Observer`] with [`Storage::None`].
//! * Events: [`events`] (dip test, Illinois location, [`ZenoRule`]).
//! * Stiff: [`Method::Rosenbrock23`] (linearly implicit, L-stable) for every solver above.
//! * Fixed step with the variational equation: [`FixedRk4`] (state and fundamental matrix).
//!
//! ```
//! use prv_integrate::{solve_hybrid, EventOptions, Ivp, Method, NoObserver, SolverOptions};
//! use prv_model::{ValvePoint, VesselValve};
//!
//! // the paper's emergency opening (Section 4.1): chatter with impacts (Eqs 22–24)
//! let valve = VesselValve::default();
//! let p = VesselValve::parameters(&ValvePoint::from_vector([0.39, 3.0, 3.0, 5.0]).unwrap());
//! let opts = SolverOptions::with(Method::Dopri5, 1e-8, 1e-10);
//! let x0 = VesselValve::emergency_opening(3.0);
//! let ivp = Ivp::new(&valve, &p, &x0, (0.0, 20.0));
//! let tr = solve_hybrid(&ivp, &opts, &EventOptions::default(), &mut NoObserver).unwrap();
//! assert!(tr.events.iter().any(|e| e.name == "impact"));
//! let y = tr.at(10.0).unwrap(); // dense output at any time
//! assert!(y[0] >= -1e-9);
//! println!("{:?}", tr.stats);  // evaluations, accepted/rejected steps, events
//! ```

// `!(a > b)` is deliberate throughout: it is true for NaN, which must be rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Numerical kernels index several arrays with one loop variable.
#![allow(clippy::needless_range_loop)]

mod aux_interpolant;
pub mod ddae;
pub mod dde;
pub mod dense;
pub mod error;
pub mod events;
pub mod ivp;
pub mod methods;
pub mod ode;
pub mod options;
pub mod stepper;
#[cfg(test)]
mod test_support;

pub use ddae::{solve_ddae, solve_hybrid_ddae};
pub use dde::{solve_dde, solve_hybrid_dde};
pub use dense::{DenseStore, Stats, Termination, Trajectory};
pub use error::IntegrateError;
pub use events::{EventAction, EventKind, EventOptions, EventRecord, ZenoRule};
pub use ivp::{DdaeDims, DelayIvp, History, Ivp};
pub use methods::rk4::{FixedRk4, Rk4End, Rk4Field};
pub use methods::Method;
pub use ode::{solve_hybrid, solve_ode, solve_ode_observed, solve_ode_with_events, UserEvent};
pub use options::{SolverOptions, Storage};
pub use stepper::{Control, NoObserver, Observer, Problem, StepView, Stepper};

#[cfg(test)]
mod send_sync {
    fn assert_send_sync<T: Send + Sync>() {}
    #[test]
    fn public_types_are_send_and_sync() {
        assert_send_sync::<super::Trajectory>();
        assert_send_sync::<super::SolverOptions>();
        assert_send_sync::<super::EventOptions>();
        assert_send_sync::<super::IntegrateError>();
        assert_send_sync::<super::DenseStore>();
    }
}
