//! Steady states of the vessel–valve model with impacts (Eqs 11–13, 22–24) by long simulation,
//! and their classification.
//!
//! # The transient rule
//!
//! A run of length [`SteadyOptions::t_run`] (the paper's ΔT = 1000) is split: the first
//! [`SteadyOptions::discard_fraction`] (default one half) is the transient and is discarded; the
//! rest is the *analysis window*. In the window the observer records, without storing the
//! trajectory,
//!
//! * the **Poincaré returns**: the states at the local maxima of the lift in free flight (the
//!   section `y2 = 0`, `y2` falling), located on the dense output to 1e-12 in time;
//! * the local minima of the lift: free-flight minima (`y2 = 0`, rising) and every impact
//!   (`y1 = 0`) or seating (accumulation point of an impact sequence);
//! * the impacts (time and velocity) and the largest distance from the closed-form
//!   equilibrium (Eq 15).
//!
//! # The classification rule
//!
//! Let `x*` be the equilibrium, `P_k` the returns in the window and
//! `tol = period_atol + period_rtol · max_k |P_k − x*|`.
//!
//! 1. **At rest**: no impact and the state stays within [`SteadyOptions::rest_tol`] of `x*` in the
//!    whole window → [`SteadyClass::Equilibrium`] (settled).
//! 2. **Periodic**: the smallest `p ≤ max_period` with `|P_k − P_{k−p}| ≤ tol` for the last `2p`
//!    returns *and* no drift over the window (the first return of the same phase in the window
//!    also matches the last one within `tol`) → [`SteadyClass::Chatter`] when an impact (or a
//!    seating) happens in the last period, else [`SteadyClass::Oscillation`]; `p` is the number
//!    of returns per period.
//! 3. **Decaying**: the distances `r_k = |P_k − x*|` are monotone, `ln r_k` is linear in time
//!    (least-squares residual below [`SteadyOptions::trend_residual`]) with slope σ < 0, and the
//!    increments `|r_{k+1} − r_k|` decay at the same rate (within 20 %), so `r_k → 0` and not to
//!    the radius of a cycle; no impact in the window → a slowly decaying transient towards the
//!    equilibrium: [`SteadyClass::Equilibrium`], not settled, with the decay rate σ (near a Hopf
//!    point, the real part of the critical eigenvalues). Its lift is reported as `y1*`, the limit
//!    of the decay.
//! 4. **Drifting**: the same fit with σ > 0, or a periodic pattern that still drifts → the
//!    transient is not over: the run is extended by `t_run` (the whole new run is the window) up
//!    to [`SteadyOptions::max_extensions`] times; if it still drifts the result is classified by
//!    the impacts (chatter / oscillation) and marked not settled.
//! 5. Otherwise (no period of at most `max_period` returns) → [`SteadyClass::Irregular`].
//!
//! # Early end of a run (maps)
//!
//! With [`SteadyOptions::confirm_window`] = `Some(w)` (the emergency-opening maps,
//! [`SteadyOptions::emergency_map`]) the run stops as soon as rule 2 holds on the analysis window
//! *so far* and that window is at least `w` long: the period is then confirmed over at least `w`
//! time units of returns (`|P_k − P_{k−p}| ≤ tol` on the last `2p` returns and no drift between
//! the window's first and last return of the same phase). The class is the one rule 2 gives on the
//! whole window unless a drift slow enough to pass the test over `w` (less than `tol` per `w`)
//! would fail it over the whole window. Such a drift changes the class if rule 3 then finds an
//! impact-free oscillation decaying onto the equilibrium (excluded below), or if a motion with
//! impacts leaves its periodic pattern after `w` (a long transient near an unstable orbit, which
//! the whole window would call irregular or see settle elsewhere). The latter is the kind of
//! point where the class also depends on the integration tolerance: on a 50 × 50 map the early
//! end at rtol 1e-8 and full runs at rtol 1e-11 disagree on 2 of 2500 points, full runs at
//! rtol 1e-9 and 1e-11 on 1 (all chatter ↔ irregular; BENCHMARKS.md; at the maps' rtol 3e-8
//! on none). Hence:
//!
//! * a motion with impacts (chatter) ends the run as soon as its period is confirmed, unless
//!   for a divisor `d` of its `p` returns per period the returns still match at lag `d` to
//!   within 100 times the tolerance (a slow convergence onto a period of `d` returns, with a
//!   multiplier near −1, matches at lag `2d` long before it does at lag `d`: the run goes on,
//!   and rule 2 on a later or the whole window gives the shorter period);
//! * an impact-free oscillation ends it only when the equilibrium is linearly unstable (Eq 19:
//!   the motion cannot be a slow decay onto it), with the same divisor test; at a stable
//!   equilibrium it runs to the end;
//! * returns that repeat because the valve is at rest (rule 1 so far) end it only at a linearly
//!   stable equilibrium with the state within `rest_tol / 100` of it, so that a transient growth
//!   of the linear flow by up to 100 stays within `rest_tol` (rule 1 on the whole window).
//!
//! Rules 3–5 are unchanged (a run that never confirms a period runs to its end). The agreement
//! of the early classes with full runs at rtol 1e-11 is tested on a grid across all classes.
//!
//! The pipe DDAE ([`steady_state_pipe`]) has the early ends of motions with impacts only (in
//! the window and, with `confirm_from`, before it); without the pipe's linear stability in the
//! run, rest and impact-free oscillations run to the end of the window. (An early end of rest
//! would pay little on the report's pipe map: its stable equilibria attract slowly, the
//! rightmost characteristic root at Re λ ≥ −0.04, so most runs come within `rest_tol / 100`
//! late or never, and a run takes at least one step per delay; ending at the first state
//! within `rest_tol / 100` would save about 1 % of the map's steps. BENCHMARKS.md, "The pipe
//! map's steps cheaper, bit for bit".) On its map the
//! classes are not those of the converged integration at the map's tolerance: full windows at
//! rtol 3e-8 give the class of full windows at rtol 3e-11 at 187 of the 315 points of the
//! report's pipe map that are not at rest, most others being chatter there that the looser
//! integration does not repeat to `period_rtol` over the whole window. A period confirmed over
//! `w` = 100 is the converged class at many of them: the early ends give it at 253 points at
//! rtol 3e-8 and at 278 at rtol 1e-8. An impact puts a kink into the pipe flow that the
//! renewal equation (Eq 37) repeats at `t_e + kτ` for every k, decaying slowly; the
//! integrator hits only k ≤ 9 as step ends by default, and a step across a later echo is
//! rejected or loses accuracy there. With the echoes hit for k ≤ 100
//! ([`SteadyOptions::reset_break_levels`], [`PIPE_MAP_RESET_BREAK_LEVELS`]) the map's runs
//! ([`SteadyOptions::pipe_emergency_map`]) give the class of the rtol 3e-11 windows at 307 of
//! the 315 points, in 0.81× the accepted steps and 0.41× the rejected attempts of the 9
//! levels there, and
//! call chatter 2 points the rtol 3e-11 window calls irregular (BENCHMARKS.md, "The pipe
//! map's breaking points of impacts").
//!
//! Two more early ends (both on in [`SteadyOptions::emergency_map`]):
//!
//! * **Confirmed before the window** ([`SteadyOptions::confirm_from`] = `Some(t₀)`): from `t₀`
//!   until the analysis window begins, a second, *sliding* window keeps the records of the last
//!   `w` time units; a motion with impacts whose period rule 2 confirms on it (the same test on
//!   `w` time units of returns, the same tolerance from the returns of the sliding window) ends
//!   the run, and the class, period and extrema are those of the sliding window. A periodic
//!   chatter that is an attractor repeats its returns from then on, so the analysis window
//!   would confirm the same period; the caveat of the early end above (a long transient near
//!   an unstable orbit) is the same. Impact-free motions and rest are never decided there.
//!   The pipe DDAE has it too (see above).
//! * **Certified rest** ([`SteadyOptions::rest_certificate`]): at a linearly stable equilibrium
//!   the quadratic Lyapunov function of the linearisation with a bound on the remainder of
//!   Eq 13 (`steady::rest_certificate`) proves, once the state is inside one of its level sets
//!   in free flight, that the state stays within `rest_tol / 2` of `x*` for all later time, with
//!   no impact. Rule 1 then holds on the whole window (on the part of the window already run it
//!   is checked as before), so the run ends with the class rule 1 gives on the whole window: a
//!   proof, not a heuristic. Such a run can end before the analysis window begins (its window
//!   is then 0 long).
//!
//! With [`SteadyOptions::hand_on_end_state`] an early end hands on, as
//! [`SteadyState::final_state`], the state the whole run would have ended in (a periodic
//! motion integrated over the remaining phase `(t_end − t_c) mod P` only, rest carried by the
//! linear flow of Eq 17; `steady::hand_on`), for sweeps that start each point from the end of
//! the one before. It is off by default and in every preset: on the report's paper sweeps it
//! keeps the full runs' ranges at ΔT = 1000 but not at ΔT = 300 (BENCHMARKS.md, "The paper
//! sweeps with early ends that hand on the whole run's end state").
//!
//! [`SteadyState::ended`] tells which end a run took. The classes with these early ends agree
//! point by point with full runs of the same integration (the tests `map_early_ends`; on the
//! 50 × 50 map, BENCHMARKS.md).
//!
//! A slowly decaying transient (near a Hopf point the decay rate tends to zero) is therefore
//! never mistaken for an attractor: its returns drift, and it is recognised by the geometric
//! decay of rule 3 (tested against the closed-form eigenvalues).

mod hand_on;
mod rest_certificate;
mod run_observer;

use crate::error::AnalysisError;
use prv_integrate::{
    solve_hybrid, solve_hybrid_ddae, Control, DdaeDims, DelayIvp, EventKind, EventOptions,
    EventRecord, Ivp, Method, Observer, SolverOptions, StepView, Storage,
};
use prv_model::closed_form::pipe::pipe_equilibrium;
use prv_model::closed_form::vessel_valve::{equilibrium, linear_stability};
use prv_model::valve::point::PipeValues;
use prv_model::{Hybrid, PipePoint, ValvePoint, VesselValve, VesselValvePipe};
use rest_certificate::RestCertificate;
use run_observer::RunObserver;
use serde::{Deserialize, Serialize};

/// The depth of an impact's breaking points on the pipe map
/// ([`SteadyOptions::pipe_emergency_map`]): the echoes `t_e + kτ` of an impact's kink in the
/// pipe flow for k ≤ 100 (26 time units at the report's τ) are step ends.
pub const PIPE_MAP_RESET_BREAK_LEVELS: usize = 100;

/// The class of a steady state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Hash)]
#[serde(rename_all = "snake_case")]
pub enum SteadyClass {
    /// The open-valve equilibrium (reached, or approached by a decaying transient).
    Equilibrium,
    /// A periodic oscillation without impacts.
    Oscillation,
    /// A periodic motion with impacts on the seat (chatter).
    Chatter,
    /// No period found within the run (e.g. chaotic chatter after a period-doubling cascade).
    Irregular,
}

impl SteadyClass {
    /// The name used in JSON and CSV.
    pub fn name(self) -> &'static str {
        match self {
            SteadyClass::Equilibrium => "equilibrium",
            SteadyClass::Oscillation => "oscillation",
            SteadyClass::Chatter => "chatter",
            SteadyClass::Irregular => "irregular",
        }
    }
}

/// Options of a steady-state run. Defaults are the paper's Section 4.3 choices where it gives
/// them (ΔT = 1000).
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyOptions {
    /// Length of a run (default 1000, the paper's ΔT).
    pub t_run: f64,
    /// Fraction of the first run discarded as transient (default 0.5).
    pub discard_fraction: f64,
    /// Extensions by `t_run` while the returns still drift (default 3).
    pub max_extensions: usize,
    /// Integration method (default Dopri5, the ode45 pair).
    pub method: Method,
    /// Relative tolerance (default 1e-9).
    pub rtol: f64,
    /// Absolute tolerance (default 1e-11).
    pub atol: f64,
    /// Distance from the equilibrium below which the valve is at rest (default 1e-6).
    pub rest_tol: f64,
    /// Relative part of the return-matching tolerance (default 1e-5).
    pub period_rtol: f64,
    /// Absolute part of the return-matching tolerance (default 1e-7).
    pub period_atol: f64,
    /// Largest number of returns per period searched (default 32).
    pub max_period: usize,
    /// Largest RMS residual of the ln r_k fit for a geometric trend (default 0.05).
    pub trend_residual: f64,
    /// Extrema kept for an irregular motion (default 400 of each kind).
    pub max_extrema: usize,
    /// Largest number of integrator steps per run (default 10⁷); exceeding it is a recorded
    /// failure of the point, not a panic.
    pub max_steps: usize,
    /// Coefficient of restitution e of the seat (Eq 23; default 0.9, the paper's) used by the
    /// sweeps and maps that build the model.
    pub restitution: f64,
    /// Early end of a run: stop once rule 2 (periodic) holds on an analysis window at least this
    /// long (see the module documentation). Default `None`: every run covers its whole window.
    pub confirm_window: Option<f64>,
    /// With `confirm_window`: a motion with impacts may also be confirmed before the analysis
    /// window, on a sliding window of that length starting at this time or later (see the
    /// module documentation). Default `None`: only in the analysis window.
    pub confirm_from: Option<f64>,
    /// End a run of the vessel–valve model as soon as the Lyapunov certificate of
    /// `steady::rest_certificate` proves that rule 1 (at rest) holds on the whole window
    /// (default `false`).
    pub rest_certificate: bool,
    /// After an early end, hand on (as [`SteadyState::final_state`]) the state the whole run
    /// would have ended in: a periodic motion integrated over the remaining phase
    /// `(t_end − t_c) mod P` only, a run at rest carried to `t_end` by the linear flow of
    /// Eq 17 (`steady::hand_on`). The class and extrema are unchanged; a sweep, which starts
    /// each point from the end state of the one before, then starts it from (nearly) where
    /// the whole runs would. Default `false`: the state at the early end (as the maps use).
    pub hand_on_end_state: bool,
    /// Depth of the breaking points an impact causes in a delayed run (the pipe DDAE,
    /// [`SolverOptions::reset_break_levels`]): the echoes `t_e + kτ`, `k ≤` this, of the kink
    /// an impact puts into the pipe flow are hit as step ends. Default `None`: the
    /// integrator's (order + 1 of the method). Not used by the vessel–valve model.
    pub reset_break_levels: Option<usize>,
    /// The PI exponent β of the step-size controller of the vessel–valve runs
    /// ([`SolverOptions::pi_beta`]). Default `None`: the method's (0.04 for Dopri5, 0 for
    /// DOP853, as in Hairer's codes). Not used by the pipe DDAE.
    pub pi_beta: Option<f64>,
}

impl Default for SteadyOptions {
    fn default() -> Self {
        SteadyOptions {
            t_run: 1000.0,
            discard_fraction: 0.5,
            max_extensions: 3,
            method: Method::Dopri5,
            rtol: 1e-9,
            atol: 1e-11,
            rest_tol: 1e-6,
            period_rtol: 1e-5,
            period_atol: 1e-7,
            max_period: 32,
            trend_residual: 0.05,
            max_extrema: 400,
            max_steps: 10_000_000,
            restitution: 0.9,
            confirm_window: None,
            confirm_from: None,
            rest_certificate: false,
            hand_on_end_state: false,
            reset_break_levels: None,
            pi_beta: None,
        }
    }
}

impl SteadyOptions {
    /// The options of the emergency-opening maps: the classification rule of the defaults, with
    /// DOP853 at rtol 3e-8, atol 1e-11 (the returns are matched to `period_rtol` = 1e-5, 2.5
    /// orders above the local error; the atol keeps the integration noise of a valve at rest far
    /// below `rest_tol`; on the 50 × 50 map rtol 3e-8 gives the class of the rtol 1e-11 runs at
    /// every point, rtol 1e-8 differs at 2 points), the early end of a run once a period is
    /// confirmed over 100 time units of returns (a fifth of the window), on the analysis window
    /// or, for a motion with impacts, on a sliding window from t = 100 on, and the certificate
    /// of rest. The classes agree with
    /// full Dopri5 runs at rtol 1e-11 on a test grid across all classes, and with full runs of
    /// the same integration on the whole 50 × 50 map (BENCHMARKS.md).
    pub fn emergency_map() -> Self {
        SteadyOptions {
            method: Method::Dop853,
            rtol: 3e-8,
            atol: 1e-11,
            confirm_window: Some(100.0),
            confirm_from: Some(100.0),
            rest_certificate: true,
            ..SteadyOptions::default()
        }
    }

    /// The options of the pipe emergency-opening map (the DDAE of Eqs 34–37 with impacts):
    /// [`SteadyOptions::emergency_map`] at rtol 1e-8. Of its early ends only the confirmed
    /// motions with impacts apply to the pipe (rest and impact-free oscillations run to the end
    /// of the window; the certificate of rest is the vessel–valve model's), and an impact's
    /// breaking points [`PIPE_MAP_RESET_BREAK_LEVELS`] = 100 delays deep. Measured against
    /// full-window runs at rtol 3e-11 at the 315 points of the report's 25 × 25 pipe map that
    /// are not at rest: these options give the reference class at 307 (with the integrator's
    /// 9 levels 278; full windows at rtol 3e-8: 187) in 0.69× the steps of the full windows
    /// at rtol 3e-8 (BENCHMARKS.md, "The pipe map's early ends" and "The pipe map's breaking
    /// points of impacts").
    pub fn pipe_emergency_map() -> Self {
        SteadyOptions {
            rtol: 1e-8,
            reset_break_levels: Some(PIPE_MAP_RESET_BREAK_LEVELS),
            ..SteadyOptions::emergency_map()
        }
    }

    /// The vessel–valve model with this seat.
    pub fn model(&self) -> Result<VesselValve, AnalysisError> {
        Ok(VesselValve::new(prv_model::SeatContact::new(
            self.restitution,
        )?)?)
    }

    fn validate(&self) -> Result<(), AnalysisError> {
        let bad = |name: &str, value: f64, req: &str| {
            Err(AnalysisError::InvalidOption {
                name: name.to_string(),
                value,
                requirement: req.to_string(),
            })
        };
        if !(self.t_run.is_finite() && self.t_run > 0.0) {
            return bad("t_run", self.t_run, "must be finite and > 0");
        }
        if !(self.discard_fraction >= 0.0 && self.discard_fraction < 1.0) {
            return bad(
                "discard_fraction",
                self.discard_fraction,
                "must lie in [0, 1)",
            );
        }
        if self.max_period == 0 {
            return bad("max_period", 0.0, "must be >= 1");
        }
        if let Some(w) = self.confirm_window {
            if !(w.is_finite() && w > 0.0) {
                return bad("confirm_window", w, "must be finite and > 0");
            }
        }
        if let Some(t) = self.confirm_from {
            if !(t.is_finite() && t >= 0.0) {
                return bad("confirm_from", t, "must be finite and >= 0");
            }
        }
        if let Some(b) = self.pi_beta {
            if !(0.0..=0.2).contains(&b) {
                return bad("pi_beta", b, "must lie in [0, 0.2]");
            }
        }
        for (n, v) in [
            ("rest_tol", self.rest_tol),
            ("period_rtol", self.period_rtol),
            ("period_atol", self.period_atol),
            ("trend_residual", self.trend_residual),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(n, v, "must be finite and > 0");
            }
        }
        Ok(())
    }
}

/// Work done by the integrator for one steady state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct RunStats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Events (impacts, seatings, re-openings).
    pub events: u64,
    /// Runs (1 + extensions).
    pub runs: u32,
}

/// The trend of the returns in the window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Trend {
    /// Returns repeat or the valve is at rest.
    Steady,
    /// Geometric decay towards the equilibrium with rate σ < 0 (per unit dimensionless time).
    Decaying {
        /// Fitted rate σ of `r_k ∝ exp(σ t_k)`.
        rate: f64,
    },
    /// Still drifting after all extensions (σ of the fit when geometric, else NaN-free 0).
    Drifting {
        /// Fitted rate σ (0 when the drift is not geometric).
        rate: f64,
    },
    /// No period and no trend.
    None,
}

/// How the last run of a steady state ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunEnd {
    /// At the end of the run: the whole window was simulated.
    #[default]
    Complete,
    /// Rule 2 confirmed on the analysis window ([`SteadyOptions::confirm_window`]).
    ConfirmedInWindow,
    /// Rule 2 confirmed on the sliding window before the analysis window
    /// ([`SteadyOptions::confirm_from`]).
    ConfirmedBeforeWindow,
    /// Rule 1 proven by the certificate of rest ([`SteadyOptions::rest_certificate`]).
    RestCertified,
}

/// A steady state found by simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SteadyState {
    /// Its class.
    pub class: SteadyClass,
    /// Whether the classification rule found a settled state (rules 1, 2) rather than a trend.
    pub settled: bool,
    /// The trend of the returns.
    pub trend: Trend,
    /// Smallest lift in the steady part (for an equilibrium: the final lift).
    pub y1_min: f64,
    /// Largest lift in the steady part.
    pub y1_max: f64,
    /// Local maxima of the lift over one period (all in the window, up to `max_extrema`, if
    /// irregular; the final lift for an equilibrium).
    pub maxima: Vec<f64>,
    /// Local minima of the lift over one period (impacts count as minima 0).
    pub minima: Vec<f64>,
    /// Impacts per period (periodic) or in the analysis window (otherwise).
    pub impacts: u64,
    /// Impacts in the analysis window.
    pub impacts_in_window: u64,
    /// Seatings (accumulation points of impact sequences) in the analysis window.
    pub seatings_in_window: u64,
    /// Period in dimensionless time (periodic states).
    pub period: Option<f64>,
    /// Poincaré returns per period (periodic states).
    pub returns_per_period: Option<usize>,
    /// Poincaré returns in the analysis window.
    pub returns_in_window: usize,
    /// Length of the analysis window.
    pub window: f64,
    /// Final state (y1, y2, y3).
    pub final_state: [f64; 3],
    /// Distance of the final state from the closed-form equilibrium (Eq 15).
    pub final_distance: f64,
    /// Final mode (0 free, 1 seated).
    pub final_mode: usize,
    /// Integrator work.
    pub stats: RunStats,
    /// How the last run ended (absent in records written before it existed: complete).
    #[serde(default)]
    pub ended: RunEnd,
}

#[derive(Debug, Clone, Copy)]
struct Ret {
    t: f64,
    x: [f64; 3],
}

/// The streaming observer of a run: returns, extrema, impacts in the window.
struct WindowObserver<'a> {
    t_window: f64,
    x_eq: [f64; 3],
    opts: &'a SteadyOptions,
    /// Linear stability of the equilibrium (closed form, Eq 19; `None` when unknown).
    stable_equilibrium: Option<bool>,
    returns: Vec<Ret>,
    /// Largest distance of a return from the equilibrium.
    return_size: f64,
    minima: Vec<(f64, f64)>,
    impacts: Vec<f64>,
    seatings: Vec<f64>,
    max_dist: f64,
    first_dist: Option<(f64, f64)>,
    last_dist: (f64, f64),
    y1_lo: f64,
    y1_hi: f64,
    seen: bool,
    /// A confirmation window before the analysis window (`SteadyOptions::confirm_from`): it
    /// slides, keeping the last `confirm_window` time units, and confirms impacting motions only.
    sliding: bool,
    /// Where the records began (the sliding window's earliest start).
    start: f64,
}

impl<'a> WindowObserver<'a> {
    fn new(
        t_window: f64,
        x_eq: [f64; 3],
        stable_equilibrium: Option<bool>,
        opts: &'a SteadyOptions,
    ) -> Self {
        WindowObserver {
            t_window,
            x_eq,
            opts,
            stable_equilibrium,
            returns: Vec::new(),
            return_size: 0.0,
            minima: Vec::new(),
            impacts: Vec::new(),
            seatings: Vec::new(),
            max_dist: 0.0,
            first_dist: None,
            last_dist: (0.0, 0.0),
            y1_lo: f64::INFINITY,
            y1_hi: f64::NEG_INFINITY,
            seen: false,
            sliding: false,
            start: t_window,
        }
    }

    /// Keeps the records from `t_from` on (the sliding window): returns, minima, impacts and
    /// seatings, their largest return distance and lift range.
    fn trim(&mut self, t_from: f64) {
        if t_from <= self.t_window {
            return;
        }
        self.t_window = t_from;
        self.returns.retain(|r| r.t >= t_from);
        self.minima.retain(|m| m.0 >= t_from);
        self.impacts.retain(|t| *t >= t_from);
        self.seatings.retain(|t| *t >= t_from);
        self.return_size = self
            .returns
            .iter()
            .map(|r| norm3(&r.x, &self.x_eq))
            .fold(0.0, f64::max);
        let lifts = self.returns.iter().map(|r| r.x[0]);
        let lifts = lifts.chain(self.minima.iter().map(|m| m.1));
        let (lo, hi) = lifts.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
            (lo.min(y), hi.max(y))
        });
        (self.y1_lo, self.y1_hi) = (lo, hi);
    }

    fn dist(&self, x: &[f64]) -> f64 {
        let d: f64 = (0..3).map(|i| (x[i] - self.x_eq[i]).powi(2)).sum();
        d.sqrt()
    }

    fn note(&mut self, t: f64, x: &[f64]) {
        self.seen = true;
        let d = self.dist(x);
        self.max_dist = self.max_dist.max(d);
        if self.first_dist.is_none() {
            self.first_dist = Some((t, d));
        }
        self.last_dist = (t, d);
        self.y1_lo = self.y1_lo.min(x[0]);
        self.y1_hi = self.y1_hi.max(x[0]);
    }

    fn push_return(&mut self, r: Ret) {
        self.return_size = self.return_size.max(norm3(&r.x, &self.x_eq));
        self.returns.push(r);
    }

    /// The early end of the module documentation: rule 2 holds on a window at least
    /// `confirm_window` long with a period that is not a multiple of a shorter one still being
    /// approached ([`WindowObserver::distinct_period`]), and the motion impacts; or it is
    /// impact-free and the equilibrium linearly unstable (not on a sliding window); or it is at
    /// rest (rule 1 so far) at a linearly stable equilibrium with the state within
    /// `rest_tol / 100` of it (not on a sliding window).
    fn confirmed(&self, t: f64) -> bool {
        let long_enough = self.opts.confirm_window.is_some_and(|w| {
            if self.sliding {
                t - w >= self.start
            } else {
                t - self.t_window >= w
            }
        });
        if !long_enough {
            return false;
        }
        let PeriodTest::Periodic(p) = period_test(self) else {
            return false;
        };
        if !(self.impacts.is_empty() && self.seatings.is_empty()) {
            return self.distinct_period(p);
        }
        if self.sliding {
            return false;
        }
        if self.max_dist <= self.opts.rest_tol {
            self.stable_equilibrium == Some(true) && self.last_dist.1 <= 0.01 * self.opts.rest_tol
        } else {
            self.stable_equilibrium == Some(false) && self.distinct_period(p)
        }
    }
}

impl WindowObserver<'_> {
    /// Whether a period of `p` returns is clearly not a multiple of a shorter one still being
    /// approached: for every proper divisor `d` of `p` the last `2p` returns differ at lag `d`
    /// by more than 100 times the matching tolerance somewhere (an orbit converging slowly onto
    /// a period `d`, with a multiplier near −1, matches at lag `2d` long before it does at lag
    /// `d`; the sliding window then leaves the decision to the analysis window).
    fn distinct_period(&self, p: usize) -> bool {
        let o = self.opts;
        let tol = o.period_atol + o.period_rtol * self.return_size;
        let n = self.returns.len();
        (1..p).filter(|d| p % d == 0).all(|d| {
            (n - 2 * p..n).any(|k| norm3(&self.returns[k].x, &self.returns[k - d].x) > 100.0 * tol)
        })
    }
}

/// Root of `y2` on `[a, b]` (sign change) on the step's continuous extension (Illinois).
pub(crate) fn locate_y2(
    step: &StepView<'_>,
    mut a: f64,
    mut fa: f64,
    mut b: f64,
    mut fb: f64,
) -> f64 {
    let mut buf = [0.0; 3];
    let mut side = 0i32;
    for _ in 0..100 {
        if (b - a).abs() <= 1e-12 * (1.0 + a.abs()) {
            break;
        }
        let c = if fa != fb {
            (a * fb - b * fa) / (fb - fa)
        } else {
            0.5 * (a + b)
        };
        let c = if c > a && c < b { c } else { 0.5 * (a + b) };
        step.eval(c, &mut buf);
        let fc = buf[1];
        if fc == 0.0 {
            return c;
        }
        if (fc > 0.0) == (fa > 0.0) {
            a = c;
            fa = fc;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            b = c;
            fb = fc;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
    }
    if fa != fb {
        let c = (a * fb - b * fa) / (fb - fa);
        if c >= a && c <= b {
            return c;
        }
    }
    0.5 * (a + b)
}

const SAMPLES: usize = 4;

impl WindowObserver<'_> {
    /// Whether the samples of a free-flight step provably leave the records as noting its end
    /// alone does: on the step's enclosure ([`StepView::enclosure`], which holds for every
    /// evaluated sample) `y2` keeps a strict sign (so no sample pair brackets a return or a
    /// minimum), the lift stays within the range `[y1_lo, y1_hi]` seen so far and the distance
    /// from the equilibrium within `max_dist` (the rounded distance is monotone in each
    /// `|x_i − x*_i|`, so the enclosure's farthest corner bounds every sample's). The first
    /// step of the records is always sampled (it sets `first_dist`); the last note of the step
    /// is at its end in both cases, so `last_dist` is the same.
    fn samples_change_nothing(&self, step: &StepView<'_>) -> bool {
        if !self.seen {
            return false;
        }
        // the three enclosures in one pass (`StepView::enclosures`, the same bounds)
        let mut boxes = [(0.0, 0.0); 3];
        step.enclosures(&mut boxes);
        let [(y_lo, y_hi), (v_lo, v_hi), _] = boxes;
        if !(v_lo > 0.0 || v_hi < 0.0) {
            return false;
        }
        if !(y_lo >= self.y1_lo && y_hi <= self.y1_hi) {
            return false;
        }
        let corner: [f64; 3] = std::array::from_fn(|i| {
            let ((lo, hi), x) = (boxes[i], self.x_eq[i]);
            if (lo - x).abs() >= (hi - x).abs() {
                lo
            } else {
                hi
            }
        });
        self.dist(&corner) <= self.max_dist
    }

    /// Samples a free-flight step on `[t0, t1]` at `SAMPLES` equal intervals: every sample is
    /// noted, and a sign change of `y2` between two samples is located on the continuous
    /// extension as a return (`y2` falling; the early end is tested there) or a minimum.
    fn sample(&mut self, step: &StepView<'_>, t0: f64, t1: f64) -> Control {
        let mut buf = [0.0; 3];
        step.eval(t0, &mut buf);
        let mut prev_t = t0;
        let mut prev_v = buf[1];
        self.note(t0, &buf);
        for k in 1..=SAMPLES {
            let t = t0 + (t1 - t0) * k as f64 / SAMPLES as f64;
            if k == SAMPLES {
                buf.copy_from_slice(&step.x1[..3]);
            } else {
                step.eval(t, &mut buf);
            }
            let v = buf[1];
            self.note(t, &buf);
            if (prev_v > 0.0 && v <= 0.0) || (prev_v < 0.0 && v >= 0.0) {
                let tr = locate_y2(step, prev_t, prev_v, t, v);
                let mut xr = [0.0; 3];
                step.eval(tr, &mut xr);
                self.note(tr, &xr);
                if prev_v > 0.0 {
                    self.push_return(Ret { t: tr, x: xr });
                    if let (true, Some(w)) = (self.sliding, self.opts.confirm_window) {
                        self.trim(tr - w);
                    }
                    if self.confirmed(tr) {
                        return Control::Stop;
                    }
                } else {
                    self.minima.push((tr, xr[0]));
                }
            }
            prev_t = t;
            prev_v = v;
        }
        Control::Continue
    }

    /// The records of a step: a seated step or one that ends at the window's start is noted
    /// at its end, a free-flight one sampled ([`WindowObserver::sample`]), or with
    /// `may_skip` noted at its end alone where that provably records the same
    /// ([`WindowObserver::samples_change_nothing`]).
    fn record_step(&mut self, step: &StepView<'_>, may_skip: bool) -> Control {
        if step.t1 < self.t_window {
            return Control::Continue;
        }
        if step.mode == prv_model::valve::SEATED {
            self.note(step.t1, step.x1);
            return Control::Continue;
        }
        let (t0, t1) = (step.t0.max(self.t_window), step.t1);
        if !(t1 > t0) {
            self.note(step.t1, step.x1);
            return Control::Continue;
        }
        if may_skip && self.samples_change_nothing(step) {
            self.note(t1, &step.x1[..3]);
            return Control::Continue;
        }
        self.sample(step, t0, t1)
    }
}

impl Observer for WindowObserver<'_> {
    fn on_step(&mut self, step: &StepView<'_>) -> Control {
        self.record_step(step, true)
    }

    fn on_event(&mut self, e: &EventRecord) -> Control {
        if e.t < self.t_window {
            return Control::Continue;
        }
        match e.kind {
            EventKind::Crossing if e.name == "impact" => {
                self.impacts.push(e.t);
                self.minima.push((e.t, 0.0));
                self.note(e.t, &e.x_after);
            }
            EventKind::Accumulation => {
                self.seatings.push(e.t);
                self.minima.push((e.t, 0.0));
                self.note(e.t, &e.x_after);
            }
            _ => {}
        }
        Control::Continue
    }
}

fn norm3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn slope(ts: &[f64], ys: &[f64]) -> Option<(f64, f64)> {
    let n = ts.len();
    if n < 3 {
        return None;
    }
    let tm = ts.iter().sum::<f64>() / n as f64;
    let ym = ys.iter().sum::<f64>() / n as f64;
    let sxx: f64 = ts.iter().map(|t| (t - tm).powi(2)).sum();
    if !(sxx > 0.0) {
        return None;
    }
    let sxy: f64 = ts.iter().zip(ys).map(|(t, y)| (t - tm) * (y - ym)).sum();
    let k = sxy / sxx;
    let rms = (ts
        .iter()
        .zip(ys)
        .map(|(t, y)| (y - ym - k * (t - tm)).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt();
    Some((k, rms))
}

/// A geometric trend of the distances `r_k` from the equilibrium: `r_k ∝ exp(σ t_k)`.
///
/// Returns `(σ, towards_zero)` when `r_k` is monotone and `ln r_k` is linear in `t_k` (RMS
/// residual ≤ `max_rms`). `towards_zero` holds when the increments `|r_{k+1} − r_k|` shrink at
/// the same rate (slopes within 20 %), i.e. `r_k → 0` rather than to the radius of a cycle
/// (which the increments approach much faster than the distances).
fn geometric_trend(ts: &[f64], rs: &[f64], max_rms: f64) -> Option<(f64, bool)> {
    if ts.len() < 5 || rs.iter().any(|r| !(*r > 0.0)) {
        return None;
    }
    let dec = rs.windows(2).all(|w| w[1] < w[0]);
    let inc = rs.windows(2).all(|w| w[1] > w[0]);
    if !(dec || inc) {
        return None;
    }
    let ls: Vec<f64> = rs.iter().map(|r| r.ln()).collect();
    let (sr, rms) = slope(ts, &ls)?;
    if rms > max_rms {
        return None;
    }
    let dl: Vec<f64> = rs.windows(2).map(|w| (w[1] - w[0]).abs().ln()).collect();
    let td: Vec<f64> = ts.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let towards_zero = match slope(&td, &dl) {
        Some((sd, _)) => (sr - sd).abs() <= 0.2 * sd.abs() && sr < 0.0,
        None => false,
    };
    Some((sr, towards_zero))
}

/// What the window shows.
enum Verdict {
    Rest,
    Periodic { p: usize },
    Decaying { rate: f64 },
    Drifting { rate: f64 },
    Irregular,
}

/// Rule 2 on the returns of the window.
enum PeriodTest {
    /// Periodic with `p` returns per period, no drift over the window.
    Periodic(usize),
    /// The last `2p` returns repeat with lag `p`, but the window's first return of the same phase
    /// does not match: still drifting.
    Drifting,
    /// No period of at most `max_period` returns.
    None,
}

fn period_test(obs: &WindowObserver) -> PeriodTest {
    let o = obs.opts;
    let n = obs.returns.len();
    let tol = o.period_atol + o.period_rtol * obs.return_size;
    for p in 1..=o.max_period {
        if n < 3 * p {
            break;
        }
        let ok = (n - 2 * p..n).all(|k| norm3(&obs.returns[k].x, &obs.returns[k - p].x) <= tol);
        if ok {
            let first = (n - 1) % p;
            if norm3(&obs.returns[n - 1].x, &obs.returns[first].x) <= tol {
                return PeriodTest::Periodic(p);
            }
            return PeriodTest::Drifting;
        }
    }
    PeriodTest::None
}

fn judge(obs: &WindowObserver) -> Verdict {
    let o = obs.opts;
    if obs.impacts.is_empty() && obs.seatings.is_empty() && obs.max_dist <= o.rest_tol {
        return Verdict::Rest;
    }
    let n = obs.returns.len();
    let x_eq = obs.x_eq;
    let drifting_period = match period_test(obs) {
        PeriodTest::Periodic(p) => return Verdict::Periodic { p },
        PeriodTest::Drifting => true,
        PeriodTest::None => false,
    };
    let ts: Vec<f64> = obs.returns.iter().map(|r| r.t).collect();
    let rs: Vec<f64> = obs.returns.iter().map(|r| norm3(&r.x, &x_eq)).collect();
    if let Some((rate, towards_zero)) = geometric_trend(&ts, &rs, o.trend_residual) {
        if towards_zero && obs.impacts.is_empty() && obs.seatings.is_empty() {
            return Verdict::Decaying { rate };
        }
        return Verdict::Drifting { rate };
    }
    if n < 3 && obs.impacts.is_empty() && obs.seatings.is_empty() {
        // no oscillation: a monotone (overdamped) approach to the equilibrium, or a drift
        if let Some((t0, d0)) = obs.first_dist {
            let (t1, d1) = obs.last_dist;
            if d1 < d0 && d1 > 0.0 && t1 > t0 {
                return Verdict::Decaying {
                    rate: (d1 / d0).ln() / (t1 - t0),
                };
            }
        }
        return Verdict::Drifting { rate: 0.0 };
    }
    if drifting_period {
        return Verdict::Drifting { rate: 0.0 };
    }
    Verdict::Irregular
}

/// Simulates the vessel–valve model with impacts from `x0` at `p = [ζ, δ, β, q]` and classifies
/// the steady state by the rule of the module documentation.
pub fn steady_state(
    model: &VesselValve,
    p: &[f64; 4],
    x0: [f64; 3],
    opts: &SteadyOptions,
) -> Result<SteadyState, AnalysisError> {
    opts.validate()?;
    let point = ValvePoint::from_vector(*p)?;
    let (beta, q) = (point.beta(), point.q());
    if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
        return Err(AnalysisError::InvalidOption {
            name: format!("x0[{i}]"),
            value: x0[i],
            requirement: "initial state must be finite".into(),
        });
    }
    let eq = equilibrium(&point)?;
    let x_eq = [eq.y1, eq.y2, eq.y3];
    let stable = Some(linear_stability(&point)?.stable);
    let certificate = opts
        .rest_certificate
        .then(|| RestCertificate::new(&point, opts.rest_tol))
        .flatten();
    let so = SolverOptions {
        storage: Storage::None,
        max_steps: opts.max_steps,
        pi_beta: opts.pi_beta,
        ..SolverOptions::with(opts.method, opts.rtol, opts.atol)
    };
    let ev = EventOptions::default();
    let mut stats = RunStats::default();
    let mut x = x0;
    let mut mode = model.initial_mode(&x, &[], p);
    let mut t_start = 0.0;
    let mut t_window = opts.discard_fraction * opts.t_run;
    let mut extensions = 0usize;
    loop {
        let window = WindowObserver::new(t_window, x_eq, stable, opts);
        let mut obs = RunObserver::new(window, extensions == 0, certificate);
        let t_end = t_start + opts.t_run;
        let tr = solve_hybrid(
            &Ivp::new(model, p, &x, (t_start, t_end)).with_mode(Some(mode)),
            &so,
            &ev,
            &mut obs,
        )
        .map_err(|e| AnalysisError::Integrate { q, beta, source: e })?;
        stats.steps += tr.stats.accepted;
        stats.rejected += tr.stats.rejected;
        stats.rhs_evals += tr.stats.rhs_evals;
        stats.events += tr.stats.events;
        stats.runs += 1;
        x = [tr.x_final[0], tr.x_final[1], tr.x_final[2]];
        mode = tr.mode_final;
        let (ended, obs) = obs.decided();
        let verdict = judge(&obs);
        // an early end (rule 2 confirmed, or rest certified) shortens the window
        let window = (tr.t_final - obs.t_window).max(0.0);
        let drifting = matches!(verdict, Verdict::Drifting { .. });
        if drifting && extensions < opts.max_extensions {
            extensions += 1;
            t_start = t_end;
            t_window = t_end;
            continue;
        }
        if opts.hand_on_end_state && ended != RunEnd::Complete {
            let run = FinishedRun {
                model,
                p,
                point: &point,
                so: &so,
            };
            (x, mode) =
                run.whole_run_end(&obs, &verdict, (x, mode, tr.t_final), t_end, &mut stats)?;
        }
        let s = summarise(obs, verdict, window, x, mode, stats, opts);
        return Ok(SteadyState { ended, ..s });
    }
}

/// A run that ended early, with what carrying it on to its end needs.
struct FinishedRun<'a> {
    model: &'a VesselValve,
    p: &'a [f64; 4],
    point: &'a ValvePoint,
    so: &'a SolverOptions,
}

impl FinishedRun<'_> {
    /// The state and mode the whole run would have ended in at `t_end`, from the early end's
    /// `(x, mode, t_c)` (`steady::hand_on`): the remaining phase of a periodic verdict, the
    /// linear flow at rest; the extra integrator work is added to `stats`.
    fn whole_run_end(
        &self,
        obs: &WindowObserver,
        verdict: &Verdict,
        (x, mode, t_c): ([f64; 3], usize, f64),
        t_end: f64,
        stats: &mut RunStats,
    ) -> Result<([f64; 3], usize), AnalysisError> {
        let (beta, q) = (self.point.beta(), self.point.q());
        match verdict {
            Verdict::Periodic { p } => {
                let n = obs.returns.len();
                let period = obs.returns[n - 1].t - obs.returns[n - 1 - p].t;
                let dt = hand_on::remaining_phase(t_c, t_end, period);
                let (x1, mode1, st) =
                    hand_on::periodic_end_state(self.model, self.p, (x, mode, t_c), dt, self.so)
                        .map_err(|e| AnalysisError::Integrate { q, beta, source: e })?;
                stats.steps += st.accepted;
                stats.rejected += st.rejected;
                stats.rhs_evals += st.rhs_evals;
                stats.events += st.events;
                Ok((x1, mode1))
            }
            Verdict::Rest => Ok((hand_on::rest_end_state(self.point, x, t_end - t_c)?, mode)),
            _ => Ok((x, mode)),
        }
    }
}

fn summarise(
    obs: WindowObserver,
    verdict: Verdict,
    window: f64,
    x: [f64; 3],
    mode: usize,
    stats: RunStats,
    opts: &SteadyOptions,
) -> SteadyState {
    let impacts_in_window = obs.impacts.len() as u64;
    let seatings_in_window = obs.seatings.len() as u64;
    let (lo, hi) = if obs.seen {
        (obs.y1_lo, obs.y1_hi)
    } else {
        (x[0], x[0])
    };
    let all_max = |k: usize| -> Vec<f64> {
        let n = obs.returns.len();
        obs.returns[n.saturating_sub(k)..]
            .iter()
            .map(|r| r.x[0])
            .collect()
    };
    let all_min = |k: usize| -> Vec<f64> {
        let n = obs.minima.len();
        obs.minima[n.saturating_sub(k)..]
            .iter()
            .map(|m| m.1)
            .collect()
    };
    let base = SteadyState {
        class: SteadyClass::Irregular,
        settled: false,
        trend: Trend::None,
        y1_min: lo,
        y1_max: hi,
        maxima: Vec::new(),
        minima: Vec::new(),
        impacts: impacts_in_window,
        impacts_in_window,
        seatings_in_window,
        period: None,
        returns_per_period: None,
        returns_in_window: obs.returns.len(),
        window,
        final_state: x,
        final_distance: norm3(&x, &obs.x_eq),
        final_mode: mode,
        stats,
        ended: RunEnd::Complete,
    };
    let impacting = impacts_in_window + seatings_in_window > 0;
    match verdict {
        Verdict::Rest => SteadyState {
            class: SteadyClass::Equilibrium,
            settled: true,
            trend: Trend::Steady,
            y1_min: x[0],
            y1_max: x[0],
            maxima: vec![x[0]],
            minima: vec![x[0]],
            impacts: 0,
            ..base
        },
        Verdict::Decaying { rate } => SteadyState {
            class: SteadyClass::Equilibrium,
            settled: false,
            trend: Trend::Decaying { rate },
            y1_min: obs.x_eq[0],
            y1_max: obs.x_eq[0],
            maxima: vec![obs.x_eq[0]],
            minima: vec![obs.x_eq[0]],
            impacts: 0,
            ..base
        },
        Verdict::Periodic { p } => {
            let n = obs.returns.len();
            let t_a = obs.returns[n - 1 - p].t;
            let t_b = obs.returns[n - 1].t;
            let in_period = |t: f64| t > t_a && t <= t_b;
            let imp = obs.impacts.iter().filter(|t| in_period(**t)).count() as u64;
            let seat = obs.seatings.iter().filter(|t| in_period(**t)).count() as u64;
            let maxima: Vec<f64> = obs.returns[n - p..].iter().map(|r| r.x[0]).collect();
            let minima: Vec<f64> = obs
                .minima
                .iter()
                .filter(|m| in_period(m.0))
                .map(|m| m.1)
                .collect();
            let y1_max = maxima.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let y1_min = minima.iter().copied().fold(f64::INFINITY, f64::min);
            SteadyState {
                class: if imp + seat > 0 {
                    SteadyClass::Chatter
                } else {
                    SteadyClass::Oscillation
                },
                settled: true,
                trend: Trend::Steady,
                y1_min: if y1_min.is_finite() { y1_min } else { lo },
                y1_max,
                maxima,
                minima,
                impacts: imp,
                period: Some(t_b - t_a),
                returns_per_period: Some(p),
                ..base
            }
        }
        Verdict::Drifting { rate } => SteadyState {
            class: if impacting {
                SteadyClass::Chatter
            } else {
                SteadyClass::Oscillation
            },
            settled: false,
            trend: Trend::Drifting { rate },
            maxima: all_max(opts.max_extrema),
            minima: all_min(opts.max_extrema),
            ..base
        },
        Verdict::Irregular => SteadyState {
            maxima: all_max(opts.max_extrema),
            minima: all_min(opts.max_extrema),
            ..base
        },
    }
}

/// The emergency opening of the vessel–valve–pipe system (Section 5): for T ≤ 0 the valve is
/// closed at the set pressure with the pipe at rest, `(y1, y2, y3, f) = (0, 0, δ, 0)`.
pub fn pipe_emergency_history(delta: f64) -> impl Fn(f64, &mut [f64]) + Sync {
    move |_t, out: &mut [f64]| out[..4].copy_from_slice(&[0.0, 0.0, delta, 0.0])
}

/// The pipe point of a parameter vector `[ζ, δ, β, q, τ, φ]` of [`VesselValvePipe`], validated
/// (τ > 0 as the delayed model needs).
fn pipe_point(p: &[f64; 6]) -> Result<PipePoint, AnalysisError> {
    let [zeta, delta, beta, q, tau, phi] = *p;
    let pipe = PipeValues {
        tau,
        phi,
        stiffness: None,
    };
    let point = PipePoint::new(ValvePoint::from_vector([zeta, delta, beta, q])?, pipe)?;
    VesselValvePipe::parameters(&point)?;
    Ok(point)
}

/// [`steady_state`] for the vessel–valve–pipe DDAE (Eqs 34–37 with impacts) at
/// `p = [ζ, δ, β, q, τ, φ]` from a history on T ≤ 0. The classification rule is the same, on
/// the returns of `(y1, y2, y3)` about the pipe equilibrium (`y*` of Eq 15, `f* = φq/2`). A
/// delayed run is not extended (its continuation would need the stored history): a transient
/// still drifting at `t_run` is reported as not settled. Of the early ends only those of
/// motions with impacts apply (module documentation, "Early end of a run";
/// [`SteadyOptions::pipe_emergency_map`]).
pub fn steady_state_pipe(
    model: &VesselValvePipe,
    p: &[f64; 6],
    history: &(dyn Fn(f64, &mut [f64]) + Sync),
    opts: &SteadyOptions,
) -> Result<SteadyState, AnalysisError> {
    opts.validate()?;
    let point = pipe_point(p)?;
    let (beta, q) = (point.valve().beta(), point.valve().q());
    let eq = pipe_equilibrium(&point)?;
    let x_eq = [eq.valve.y1, eq.valve.y2, eq.valve.y3];
    let so = SolverOptions {
        storage: Storage::None,
        max_steps: opts.max_steps,
        reset_break_levels: opts.reset_break_levels,
        ..SolverOptions::with(opts.method, opts.rtol, opts.atol)
    };
    let t_window = opts.discard_fraction * opts.t_run;
    // the early ends of the options for motions with impacts only: without the pipe's
    // stability here, rest and impact-free oscillations run to the end of the window
    let mut obs = RunObserver::new(WindowObserver::new(t_window, x_eq, None, opts), true, None);
    let tr = solve_hybrid_ddae(
        &DelayIvp::new(model, p, history, (0.0, opts.t_run)),
        DdaeDims {
            differential: 3,
            algebraic: 1,
        },
        &so,
        &EventOptions::default(),
        &mut obs,
    )
    .map_err(|e| AnalysisError::Integrate { q, beta, source: e })?;
    let stats = RunStats {
        steps: tr.stats.accepted,
        rejected: tr.stats.rejected,
        rhs_evals: tr.stats.rhs_evals,
        events: tr.stats.events,
        runs: 1,
    };
    let x = [tr.x_final[0], tr.x_final[1], tr.x_final[2]];
    let (ended, obs) = obs.decided();
    let verdict = judge(&obs);
    let window = (tr.t_final - obs.t_window).max(0.0);
    let s = summarise(obs, verdict, window, x, tr.mode_final, stats, opts);
    Ok(SteadyState { ended, ..s })
}

/// One seat impact of a run (the crossing y1 = 0 of Eq 22 found by the event location): its
/// time and the disc's velocity y2⁻ just before the reset (< 0: the disc moves onto the seat).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SeatImpact {
    /// Time of the impact (dimensionless).
    pub t: f64,
    /// Impact velocity y2⁻ (dimensionless), before the restitution law y2⁺ = −e·y2⁻.
    pub velocity: f64,
}

/// Samples a simulation of the vessel–valve model with impacts at `n` equally spaced times on
/// `[0, t_end]`: rows `(t, y1, y2, y3, mode)` from the dense output, with the seat impacts.
pub fn time_series(
    model: &VesselValve,
    p: &[f64; 4],
    x0: [f64; 3],
    t_end: f64,
    n: usize,
    opts: &SteadyOptions,
) -> Result<(Vec<[f64; 5]>, Vec<SeatImpact>), AnalysisError> {
    opts.validate()?;
    let point = ValvePoint::from_vector(*p)?;
    let (beta, q) = (point.beta(), point.q());
    check_series(t_end, n)?;
    let tr = solve_hybrid(
        &Ivp::new(model, p, &x0, (0.0, t_end)),
        &dense_options(opts),
        &EventOptions::default(),
        &mut prv_integrate::NoObserver,
    )
    .map_err(|e| AnalysisError::Integrate { q, beta, source: e })?;
    sample(&tr, t_end, n, q, beta)
}

/// [`time_series`] for the vessel–valve–pipe DDAE from a history (rows `(t, y1, y2, y3,
/// mode)`).
pub fn time_series_pipe(
    model: &VesselValvePipe,
    p: &[f64; 6],
    history: &(dyn Fn(f64, &mut [f64]) + Sync),
    t_end: f64,
    n: usize,
    opts: &SteadyOptions,
) -> Result<(Vec<[f64; 5]>, Vec<SeatImpact>), AnalysisError> {
    opts.validate()?;
    let point = pipe_point(p)?;
    let (beta, q) = (point.valve().beta(), point.valve().q());
    check_series(t_end, n)?;
    let tr = solve_hybrid_ddae(
        &DelayIvp::new(model, p, history, (0.0, t_end)),
        DdaeDims {
            differential: 3,
            algebraic: 1,
        },
        &dense_options(opts),
        &EventOptions::default(),
        &mut prv_integrate::NoObserver,
    )
    .map_err(|e| AnalysisError::Integrate { q, beta, source: e })?;
    sample(&tr, t_end, n, q, beta)
}

fn check_series(t_end: f64, n: usize) -> Result<(), AnalysisError> {
    if !(t_end.is_finite() && t_end > 0.0) || n < 2 {
        return Err(AnalysisError::InvalidOption {
            name: "t_end".into(),
            value: t_end,
            requirement: "must be finite and > 0, with at least 2 samples".into(),
        });
    }
    Ok(())
}

fn dense_options(opts: &SteadyOptions) -> SolverOptions {
    SolverOptions {
        storage: Storage::Dense,
        max_steps: opts.max_steps,
        ..SolverOptions::with(opts.method, opts.rtol, opts.atol)
    }
}

fn sample(
    tr: &prv_integrate::Trajectory,
    t_end: f64,
    n: usize,
    q: f64,
    beta: f64,
) -> Result<(Vec<[f64; 5]>, Vec<SeatImpact>), AnalysisError> {
    let dense = tr
        .dense
        .as_ref()
        .ok_or_else(|| AnalysisError::InvalidOption {
            name: "storage".into(),
            value: 0.0,
            requirement: "dense output was not kept".into(),
        })?;
    let mut rows = Vec::with_capacity(n);
    let mut buf = vec![0.0; dense.dim().max(3)];
    for k in 0..n {
        let t = (t_end * k as f64 / (n - 1) as f64).clamp(dense.t_first(), dense.t_last());
        dense
            .eval(t, &mut buf)
            .map_err(|e| AnalysisError::Integrate { q, beta, source: e })?;
        rows.push([t, buf[0], buf[1], buf[2], dense.mode_at(t) as f64]);
    }
    let impacts = tr
        .events
        .iter()
        .filter(|e| e.name == "impact" && e.kind == EventKind::Crossing)
        .map(|e| SeatImpact {
            t: e.t,
            velocity: e.x_before[1],
        })
        .collect();
    Ok((rows, impacts))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The controller's PI exponent reaches the vessel–valve runs: on the emergency opening at
    /// q = 8, β = 5.3 (irregular chatter) DOP853's default β = 0 rejects more than a fifth of
    /// its attempts, β = 0.08 under a tenth, with more accepted steps (BENCHMARKS.md, "The
    /// ODE emergency map on wide kernels"); a β outside [0, 0.2] is refused.
    #[test]
    fn the_pi_exponent_reaches_the_controller() {
        let m = VesselValve::default();
        let p = [0.39, 3.0, 5.3, 8.0];
        let x0 = VesselValve::emergency_opening(3.0);
        let run = |pi_beta| {
            let o = SteadyOptions {
                t_run: 100.0,
                pi_beta,
                ..SteadyOptions::emergency_map()
            };
            steady_state(&m, &p, x0, &o).unwrap().stats
        };
        let (plain, smooth) = (run(None), run(Some(0.08)));
        eprintln!("beta 0: {plain:?}; beta 0.08: {smooth:?}");
        assert!(5 * plain.rejected > plain.steps, "{plain:?}");
        assert!(10 * smooth.rejected < smooth.steps, "{smooth:?}");
        assert!(smooth.steps > plain.steps);
        for bad in [-0.01, 0.3, f64::NAN] {
            let o = SteadyOptions {
                pi_beta: Some(bad),
                ..SteadyOptions::emergency_map()
            };
            assert!(steady_state(&m, &p, x0, &o).is_err(), "{bad}");
        }
    }

    /// The records of two window observers, compared bit for bit.
    fn records(o: &WindowObserver) -> String {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let returns: Vec<_> = o.returns.iter().map(|r| (r.t, r.x)).collect();
        format!(
            "{:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?}",
            returns,
            o.minima,
            bits(&o.impacts),
            bits(&o.seatings),
            bits(&[o.max_dist, o.return_size, o.y1_lo, o.y1_hi, o.t_window]),
            o.first_dist.map(|(t, d)| (t.to_bits(), d.to_bits())),
            (o.last_dist.0.to_bits(), o.last_dist.1.to_bits()),
            o.seen,
            o.returns.len(),
        )
    }

    /// One window observer that may skip the samples and one that samples every step, fed
    /// the same steps and events in order.
    struct BothWays<'a> {
        skip: WindowObserver<'a>,
        full: WindowObserver<'a>,
        steps: usize,
        skipped: usize,
    }

    impl Observer for BothWays<'_> {
        fn on_step(&mut self, s: &StepView<'_>) -> Control {
            if s.t1 > self.full.t_window && s.mode != prv_model::valve::SEATED {
                self.steps += 1;
                self.skipped += usize::from(self.skip.samples_change_nothing(s));
            }
            let a = self.skip.record_step(s, true);
            assert_eq!(a, self.full.record_step(s, false), "at t = {}", s.t1);
            Control::Continue
        }

        fn on_event(&mut self, e: &EventRecord) -> Control {
            self.skip.on_event(e);
            self.full.on_event(e)
        }
    }

    /// Noting a step's end alone where the enclosure proves the samples change nothing
    /// (`samples_change_nothing`) leaves every record of the window as sampling every step
    /// does: returns, minima, impacts, the distance and lift ranges, bit for bit, on the
    /// analysis window and on a sliding one, for chatter with impacts and seatings, irregular
    /// chatter and an impact-free oscillation, with DOP853 and Dopri5; and most steps skip.
    #[test]
    fn skipping_the_samples_where_they_change_nothing_keeps_every_record() {
        let model = VesselValve::default();
        let cases = [
            (3.0, 5.0),
            (6.0, 5.5),
            (6.0, 6.5),
            (12.0, 4.0),
            (0.4078, 5.0),
        ];
        for (beta, q) in cases {
            for method in [Method::Dop853, Method::Dopri5] {
                let opts = SteadyOptions {
                    confirm_window: Some(100.0),
                    method,
                    ..SteadyOptions::default()
                };
                let point = ValvePoint::from_vector([0.39, 3.0, beta, q]).unwrap();
                let eq = equilibrium(&point).unwrap();
                let x_eq = [eq.y1, eq.y2, eq.y3];
                let p = VesselValve::parameters(&point);
                let x0 = VesselValve::emergency_opening(3.0);
                for sliding in [false, true] {
                    let mut both = BothWays {
                        skip: WindowObserver::new(100.0, x_eq, Some(false), &opts),
                        full: WindowObserver::new(100.0, x_eq, Some(false), &opts),
                        steps: 0,
                        skipped: 0,
                    };
                    both.skip.sliding = sliding;
                    both.full.sliding = sliding;
                    let so = SolverOptions::with(method, opts.rtol, opts.atol);
                    let ivp = Ivp::new(&model, &p, &x0, (0.0, 400.0));
                    solve_hybrid(&ivp, &so, &EventOptions::default(), &mut both).unwrap();
                    let BothWays {
                        skip,
                        full,
                        steps,
                        skipped,
                    } = both;
                    let case = format!("β = {beta}, q = {q}, {method:?}, sliding {sliding}");
                    assert_eq!(records(&skip), records(&full), "{case}");
                    assert!(full.returns.len() > 10, "{case}");
                    assert!(2 * skipped > steps, "{case}: {skipped} of {steps}");
                }
            }
        }
    }

    /// A window observer filled with constructed returns `(t_k, P_k)` and impacts.
    fn constructed<'a>(
        returns: &[(f64, [f64; 3])],
        impacts: &[f64],
        opts: &'a SteadyOptions,
    ) -> WindowObserver<'a> {
        let mut o = WindowObserver::new(0.0, [0.0; 3], Some(true), opts);
        for &(t, x) in returns {
            o.push_return(Ret { t, x });
            o.note(t, &x);
        }
        for &t in impacts {
            o.impacts.push(t);
            o.minima.push((t, 0.0));
        }
        o
    }

    #[test]
    fn classifier_on_constructed_cases() {
        let o = SteadyOptions::default();
        // a damped oscillator: returns decay like exp(σ t) towards the equilibrium
        let sigma = -2e-3;
        let damped: Vec<_> = (0..80)
            .map(|k| {
                let t = 500.0 + 6.0 * k as f64;
                (t, [0.3 * (sigma * t).exp(), 0.0, 0.0])
            })
            .collect();
        match judge(&constructed(&damped, &[], &o)) {
            Verdict::Decaying { rate } => assert!((rate - sigma).abs() < 1e-12 * sigma.abs()),
            _ => panic!("damped oscillator not recognised"),
        }
        // a limit cycle: identical returns
        let cycle: Vec<_> = (0..80)
            .map(|k| (500.0 + 6.0 * k as f64, [1.2, 0.0, 3.5]))
            .collect();
        assert!(matches!(
            judge(&constructed(&cycle, &[], &o)),
            Verdict::Periodic { p: 1 }
        ));
        // a period-3 orbit with one impact per period: chatter with 3 returns per period
        let p3: Vec<_> = (0..90)
            .map(|k| {
                (
                    500.0 + 2.0 * k as f64,
                    [[0.5, 0.0, 3.1], [0.8, 0.0, 3.2], [1.9, 0.0, 3.3]][k % 3],
                )
            })
            .collect();
        let imp: Vec<f64> = (0..30).map(|k| 501.0 + 6.0 * k as f64).collect();
        let w = constructed(&p3, &imp, &o);
        assert!(matches!(judge(&w), Verdict::Periodic { p: 3 }));
        let s = summarise(
            w,
            Verdict::Periodic { p: 3 },
            500.0,
            [0.0; 3],
            0,
            RunStats::default(),
            &o,
        );
        assert_eq!(s.class, SteadyClass::Chatter);
        assert_eq!(s.impacts, 1);
        assert_eq!(s.returns_per_period, Some(3));
        assert!((s.period.unwrap() - 6.0).abs() < 1e-12);
        assert_eq!(s.y1_max, 1.9);
        // convergence onto a cycle of radius 1 (not onto the equilibrium): a drift, not a decay
        let onto: Vec<_> = (0..80)
            .map(|k| {
                let t = 500.0 + 6.0 * k as f64;
                (t, [1.0 + 0.01 * (-1e-3 * t).exp(), 0.0, 0.0])
            })
            .collect();
        assert!(matches!(
            judge(&constructed(&onto, &[], &o)),
            Verdict::Drifting { .. }
        ));
        // no period: a deterministic scramble of the returns
        let mut v = 0.37_f64;
        let irregular: Vec<_> = (0..80)
            .map(|k| {
                v = 3.9 * v * (1.0 - v);
                (500.0 + 6.0 * k as f64, [v, 0.0, 3.0])
            })
            .collect();
        assert!(matches!(
            judge(&constructed(&irregular, &imp, &o)),
            Verdict::Irregular
        ));
        // the early end of a map run: only on a confirmed period over a long enough window
        let m = SteadyOptions::emergency_map();
        let chatter = constructed(&p3, &imp, &m);
        assert!(!constructed(&p3, &imp, &o).confirmed(1000.0));
        assert!(!chatter.confirmed(99.0));
        assert!(chatter.confirmed(100.0));
        // an impact-free cycle: only if it cannot be a slow decay onto a stable equilibrium
        let mut smooth = constructed(&cycle, &[], &m);
        assert!(!smooth.confirmed(1000.0));
        smooth.stable_equilibrium = Some(false);
        assert!(smooth.confirmed(1000.0));
        smooth.stable_equilibrium = None;
        assert!(!smooth.confirmed(1000.0));
        assert!(!constructed(&onto, &[], &m).confirmed(1000.0));
        assert!(!constructed(&damped, &[], &m).confirmed(1000.0));
        assert!(!constructed(&irregular, &imp, &m).confirmed(1000.0));
        // at rest: an early end only close enough to a stable equilibrium
        let still: Vec<_> = (0..40)
            .map(|k| (6.0 * k as f64, [2e-9, 0.0, 0.0]))
            .collect();
        let mut w = constructed(&still, &[], &m);
        assert!(w.confirmed(200.0));
        w.stable_equilibrium = None;
        assert!(!w.confirmed(200.0));
        // at rest
        let rest = constructed(&[(600.0, [1e-9, 0.0, 0.0])], &[], &o);
        assert!(matches!(judge(&rest), Verdict::Rest));
    }
}
