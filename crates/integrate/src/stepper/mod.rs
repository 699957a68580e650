//! The stepper behind every public solver: one error-controlled step at a time, with its
//! continuous extension, the history of delayed problems, breaking points, events, resets and
//! the accumulation rule.
//!
//! * [`Stepper::step`] takes one accepted step (retrying rejected attempts), builds its dense
//!   output, locates the first event in it and applies the event's action; the
//!   [`Observer`] sees the step and the event.
//! * [`Stepper::into_trajectory`] gives the [`Trajectory`] of the steps taken.
//! * The parts: `control` (PI step-size control), `history` (delayed arguments and
//!   breaking points), `events` (event location, resets, Zeno), `observer` (what a caller
//!   sees), `problem` (what the stepper needs of a problem).
//!
//! A caller can step by hand, e.g. to stop on a condition of its own or to interleave solves:
//!
//! ```
//! use prv_integrate::{solve_hybrid, Control, EventOptions, Ivp, Method, SolverOptions};
//! use prv_integrate::{StepView, Stepper};
//! use prv_model::valve::point::ValveValues;
//! use prv_model::{ValvePoint, VesselValve};
//!
//! // the paper's emergency opening (Section 4.1), stepped by hand up to the first impact
//! let valve = VesselValve::default();
//! let point = ValvePoint::new(ValveValues { zeta: 0.39, delta: 3.0, beta: 3.0, q: 5.0 }).unwrap();
//! let p = VesselValve::parameters(&point);
//! let x0 = VesselValve::emergency_opening(3.0);
//! let opts = SolverOptions::with(Method::Dopri5, 1e-8, 1e-10);
//! let ev = EventOptions::default();
//! let ivp = Ivp::new(&valve, &p, &x0, (0.0, 20.0));
//! let mut stepper = Stepper::hybrid(&ivp, &opts, &ev).unwrap();
//! let mut lowest = f64::INFINITY;
//! let mut watch = |s: &StepView<'_>| {
//!     let mut mid = [0.0; 3];
//!     s.eval(0.5 * (s.t0 + s.t1), &mut mid); // the step's dense output
//!     lowest = lowest.min(mid[0]);
//!     Control::Continue
//! };
//! while stepper.events().is_empty() {
//!     assert!(stepper.step(&mut watch).unwrap().is_none());
//! }
//! assert_eq!(stepper.events()[0].name, "impact");
//! assert!(stepper.t() < 20.0);
//! // stepping on to the end gives exactly what the solver gives
//! while stepper.step(&mut watch).unwrap().is_none() {}
//! assert!(lowest >= -1e-9);
//! let solved = solve_hybrid(&ivp, &opts, &ev, &mut prv_integrate::NoObserver).unwrap();
//! assert_eq!(stepper.into_trajectory().x_final, solved.x_final);
//! ```

mod algebraic;
mod control;
mod events;
mod history;
mod observer;
mod problem;

pub use observer::{Control, NoObserver, Observer, StepView};
pub use problem::Problem;

pub(crate) use history::InitialHistory;

use crate::aux_interpolant::AUX_VALUES;
use crate::dense::{eval_step, DenseStore, Stats, StepData, Termination, Trajectory};
use crate::error::IntegrateError;
use crate::events::{EventOptions, EventRecord};
use crate::methods::Stages;
use crate::options::{SolverOptions, Storage};
use control::StepControl;
use events::ZenoTracker;
use history::{BreakingPoints, DelayHistory};

/// How a stepper starts, besides its problem; `'a` is the lifetime of the initial history.
pub(crate) struct StartSpec<'s, 'a> {
    /// Time span `(t0, t_end)`.
    pub span: (f64, f64),
    /// Initial state (differential components, then optional auxiliary guesses).
    pub x0: &'s [f64],
    /// Initial mode.
    pub mode0: usize,
    /// Constant delays (empty for an ODE).
    pub delays: Vec<f64>,
    /// Initial history for delayed problems.
    pub history: Option<InitialHistory<'a>>,
    /// Solver options.
    pub opts: &'s SolverOptions,
    /// Event options.
    pub ev: &'s EventOptions,
}

/// Work vectors of one step, allocated once.
struct Scratch {
    /// The step's data `[y_0, G_1, …, G_m]`: its start and the correction vectors of its
    /// continuous extension.
    seg: Vec<f64>,
    /// The auxiliary interpolant of the step: the components at its nodes, then the end-slope
    /// coefficients.
    aux_nodes: Vec<f64>,
    /// Time derivatives of the delayed states (the auxiliary end slopes).
    xd_slope: Vec<f64>,
    /// Time derivative of the auxiliary components at the step start.
    z_slope_start: Vec<f64>,
    /// Time derivative of the auxiliary components at the step end.
    z_slope_end: Vec<f64>,
    /// Delayed states for stage evaluations.
    xd: Vec<f64>,
    /// Delayed states for event functions.
    xd_e: Vec<f64>,
    /// Full state at the step end.
    w_new: Vec<f64>,
    /// Full state at an event.
    w_ev: Vec<f64>,
    /// Full state at an auxiliary node.
    wj: Vec<f64>,
    /// Full state inside the step (event functions).
    wv: Vec<f64>,
}

/// An accepted step before its dense output, events and bookkeeping.
#[derive(Debug, Clone, Copy)]
struct Accepted {
    /// Step size.
    h: f64,
    /// Step end.
    t_next: f64,
    /// Whether the step ends exactly on a breaking point or the end time.
    lands: bool,
    /// Size proposed for the next step.
    h_new: f64,
}

/// One solve, advanced a step at a time by [`Stepper::step`]. Built by the solvers of this
/// crate, or for manual stepping by [`Stepper::ode`] and [`Stepper::hybrid`].
pub struct Stepper<'a, P> {
    problem: P,
    opts: SolverOptions,
    ev: EventOptions,
    history: DelayHistory<'a>,
    breaks: BreakingPoints,
    control: StepControl,
    stages: Stages,
    zeno: ZenoTracker,
    n: usize,
    na: usize,
    m: usize,
    t_end: f64,
    h_max: f64,
    tau_max: f64,
    dense_required: bool,
    keep_store: bool,
    keep_steps: bool,
    t: f64,
    x: Vec<f64>,
    w: Vec<f64>,
    mode: usize,
    h: f64,
    attempts: usize,
    fresh_needed: bool,
    /// Whether `scratch.z_slope_start` holds the previous step's end slope (no breaking point
    /// or event in between).
    slope_carried: bool,
    scratch: Scratch,
    stats: Stats,
    events: Vec<EventRecord>,
    times: Vec<f64>,
    states: Vec<f64>,
    termination: Option<Termination>,
}

/// The right-hand side as the method sees it during a step from `tn`: the delayed arguments
/// are filled from the history at each stage time.
#[inline(always)]
fn stage_rhs<'s, P: Problem>(
    problem: &'s P,
    history: &'s DelayHistory<'s>,
    xd: &'s mut [f64],
    mode: usize,
    tn: f64,
) -> impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), IntegrateError> + 's {
    // inlined into the stage kernels: the call and the bounds checks of a small system's
    // right-hand side otherwise cost as much as the right-hand side itself
    #[inline(always)]
    move |ts, y, dy| {
        if history.is_delayed() {
            history.fill(ts, tn, xd);
        }
        problem.rhs(mode, ts, y, xd, dy)
    }
}

fn check_start(spec: &StartSpec<'_, '_>, n: usize) -> Result<(), IntegrateError> {
    spec.opts.validate()?;
    let (t0, t1) = spec.span;
    if !(t0.is_finite() && t1.is_finite() && t1 > t0) {
        return Err(IntegrateError::InvalidInput {
            name: "t_end",
            value: t1,
            requirement: "time span must be finite with t_end > t_start",
        });
    }
    if spec.x0.len() < n {
        return Err(IntegrateError::InvalidInput {
            name: "x0",
            value: spec.x0.len() as f64,
            requirement: "initial state must have the system dimension",
        });
    }
    if let Some(i) = spec.x0.iter().position(|v| !v.is_finite()) {
        return Err(IntegrateError::NonFinite {
            t: t0,
            h: 0.0,
            component: i,
        });
    }
    if spec.delays.iter().any(|t| !(t.is_finite() && *t > 0.0)) {
        return Err(IntegrateError::InvalidInput {
            name: "delay",
            value: spec.delays.iter().copied().fold(f64::NAN, f64::min),
            requirement: "delays must be finite and > 0",
        });
    }
    Ok(())
}

impl<'a, P: Problem> Stepper<'a, P> {
    /// Validates the start, computes the full initial state (auxiliary components by the
    /// algebraic solve), `f` at the start and the initial step size.
    pub(crate) fn new(problem: P, spec: StartSpec<'_, 'a>) -> Result<Self, IntegrateError> {
        let n = problem.dim();
        check_start(&spec, n)?;
        let opts = spec.opts.clone();
        let na = problem.aux_dim();
        let d = n + na;
        let (t0, t_end) = spec.span;
        let method = opts.method;
        let m = method.dense_terms();
        let n_delays = spec.delays.len();
        let history = DelayHistory {
            guesses: vec![std::cell::Cell::new(0); n_delays],
            aux_only: na > 0 && !problem.reads_delayed_differential(),
            delays: spec.delays,
            d,
            t_start: t0,
            initial: spec.history,
            store: DenseStore::new(method, n, na),
        };
        let has_events = (0..problem.n_modes()).any(|md| !problem.events(md).is_empty());
        let breaks = BreakingPoints::new(
            t0,
            t_end,
            &history.delays,
            (
                method.order() + 1,
                opts.reset_break_levels.unwrap_or(method.order() + 1),
            ),
            problem.neutral(),
        );
        let mut stepper = Stepper {
            dense_required: has_events
                || history.is_delayed()
                || na > 0
                || opts.storage == Storage::Dense,
            keep_store: opts.storage == Storage::Dense || history.is_delayed(),
            keep_steps: opts.storage != Storage::None,
            h_max: opts.h_max.min(history.tau_min()),
            tau_max: history.tau_max(),
            control: StepControl::new(&opts),
            stages: Stages::new(method, n),
            zeno: ZenoTracker::default(),
            n,
            na,
            m,
            t_end,
            t: t0,
            x: spec.x0[..n].to_vec(),
            w: vec![0.0; d],
            mode: spec.mode0,
            h: 0.0,
            attempts: 0,
            fresh_needed: false,
            slope_carried: false,
            scratch: Scratch {
                seg: vec![0.0; (m + 1) * n],
                aux_nodes: vec![0.0; AUX_VALUES * na],
                xd_slope: vec![0.0; d * n_delays],
                z_slope_start: vec![0.0; na],
                z_slope_end: vec![0.0; na],
                xd: vec![0.0; d * n_delays],
                xd_e: vec![0.0; d * n_delays],
                w_new: vec![0.0; d],
                w_ev: vec![0.0; d],
                wj: vec![0.0; d],
                wv: vec![0.0; d],
            },
            stats: Stats::default(),
            events: Vec::new(),
            times: Vec::new(),
            states: Vec::new(),
            termination: None,
            problem,
            ev: spec.ev.clone(),
            history,
            breaks,
            opts,
        };
        stepper.start(spec.x0)?;
        Ok(stepper)
    }

    fn start(&mut self, x0: &[f64]) -> Result<(), IntegrateError> {
        let (n, na, t) = (self.n, self.na, self.t);
        self.w[..n].copy_from_slice(&self.x);
        for i in 0..na {
            self.w[n + i] = x0.get(n + i).copied().unwrap_or(0.0);
        }
        self.history.fill(t, t, &mut self.scratch.xd);
        self.problem
            .aux(self.mode, t, &mut self.w, &self.scratch.xd)?;
        if self.keep_steps {
            self.times.push(t);
            self.states.extend_from_slice(&self.w);
        }
        let mut f = stage_rhs(
            &self.problem,
            &self.history,
            &mut self.scratch.xd,
            self.mode,
            t,
        );
        self.stages.init(&mut f, t, &self.x)?;
        self.h = match self.opts.h0 {
            Some(h0) => h0.min(self.h_max),
            None => self.stages.initial_step(
                &mut f,
                t,
                &self.x,
                self.h_max.min(self.t_end - t),
                self.opts.rtol,
                self.opts.atol,
            )?,
        };
        Ok(())
    }

    /// Takes one accepted step (retrying rejected attempts with smaller sizes), builds its
    /// continuous extension, locates the first event in it and applies the event's action;
    /// `obs` sees the step and the events. Returns `None` while the solve goes on and the
    /// reason once it has ended (then further calls do nothing).
    ///
    /// # Errors
    /// As the solvers: step-size underflow, non-finite states, too many steps or events, a
    /// Zeno sequence without an accumulation rule, a failed algebraic solve.
    pub fn step<O: Observer>(
        &mut self,
        obs: &mut O,
    ) -> Result<Option<Termination>, IntegrateError> {
        if self.termination.is_some() {
            return Ok(self.termination);
        }
        let accepted = self.attempt_until_accepted()?;
        let need_dense = self.dense_required || obs.wants_dense();
        self.extend_step(&accepted, need_dense)?;
        let crossing = self.first_crossing(&accepted)?;
        self.zeno.just_fired = None;
        let ctl = self.record_step(obs, &accepted, crossing, need_dense);
        let stop = match crossing {
            None => {
                self.advance(&accepted)?;
                None
            }
            Some(c) => self.apply_event(obs, c, accepted.h)?,
        };
        self.termination = match stop {
            Some(reason) => Some(reason),
            None if ctl == Control::Stop => Some(Termination::ObserverStop),
            None if !(self.t < self.t_end) => Some(Termination::Completed),
            None => None,
        };
        Ok(self.termination)
    }

    /// Attempts steps from the current state until one passes the error test; every attempt
    /// counts towards [`SolverOptions::max_steps`].
    fn attempt_until_accepted(&mut self) -> Result<Accepted, IntegrateError> {
        let t = self.t;
        loop {
            if self.attempts >= self.opts.max_steps {
                return Err(IntegrateError::MaxStepsReached {
                    t,
                    max_steps: self.opts.max_steps,
                });
            }
            self.attempts += 1;
            let target = self.breaks.target(t);
            let mut hh = self.h.min(self.h_max);
            let mut lands = false;
            if t + 1.01 * hh >= target {
                hh = target - t;
                lands = true;
            }
            let h_floor = self.opts.h_min.max(16.0 * f64::EPSILON * t.abs().max(1.0));
            if !(hh > h_floor) && !lands {
                return Err(IntegrateError::StepSizeTooSmall { t, h: hh });
            }
            let mut f = stage_rhs(
                &self.problem,
                &self.history,
                &mut self.scratch.xd,
                self.mode,
                t,
            );
            if self.fresh_needed {
                self.stages.init(&mut f, t, &self.x)?;
                self.fresh_needed = false;
            }
            let err = self
                .stages
                .step(&mut f, t, &self.x, hh, self.opts.rtol, self.opts.atol)?;
            if self.control.accepts(err) {
                self.stats.accepted += 1;
                let h_new = self.control.accepted(err, hh, self.h);
                return Ok(Accepted {
                    h: hh,
                    t_next: if lands { target } else { t + hh },
                    lands,
                    h_new,
                });
            }
            self.stats.rejected += 1;
            self.h = self.control.rejected(err, hh);
            if !(self.h > h_floor) {
                if !err.is_finite() {
                    let ynew = &self.stages.ynew;
                    let component = ynew.iter().position(|v| !v.is_finite()).unwrap_or(0);
                    return Err(IntegrateError::NonFinite {
                        t,
                        h: hh,
                        component,
                    });
                }
                return Err(IntegrateError::StepSizeTooSmall { t, h: self.h });
            }
        }
    }

    /// The accepted step's continuous extension (when needed), its full end state and the
    /// auxiliary interpolant (module `algebraic`).
    fn extend_step(&mut self, a: &Accepted, need_dense: bool) -> Result<(), IntegrateError> {
        let (n, t, hh) = (self.n, self.t, a.h);
        let s = &mut self.scratch;
        if need_dense {
            let mut f = stage_rhs(&self.problem, &self.history, &mut s.xd, self.mode, t);
            self.stages.dense(&mut f, t, &self.x, hh, &mut s.seg[n..])?;
            s.seg[..n].copy_from_slice(&self.x);
        }
        s.w_new[..n].copy_from_slice(&self.stages.ynew);
        if self.na > 0 {
            self.extend_aux(a)?;
        }
        Ok(())
    }

    /// Stores the step (truncated at an event), shows it to the observer and takes the next
    /// step size.
    fn record_step<O: Observer>(
        &mut self,
        obs: &mut O,
        a: &Accepted,
        crossing: Option<events::Crossing>,
        need_dense: bool,
    ) -> Control {
        let (n, na, m, t, hh) = (self.n, self.na, self.m, self.t, a.h);
        let s = &mut self.scratch;
        let t_end_seg = crossing.map(|c| c.t).unwrap_or(a.t_next);
        if let Some(c) = crossing {
            // state at the event from the dense output
            eval_step(&s.seg, &s.aux_nodes, n, m, na, (c.t - t) / hh, &mut s.w_ev);
        }
        if self.keep_store {
            self.history.store.push(StepData {
                t0: t,
                h: hh,
                t_end: t_end_seg,
                mode: self.mode,
                y0: &self.x,
                terms: &s.seg[n..],
                aux: &s.aux_nodes,
            });
            if self.opts.storage != Storage::Dense {
                self.history
                    .store
                    .prune_before(t_end_seg - 1.01 * self.tau_max);
            }
        }
        let end_state: &[f64] = if crossing.is_some() {
            &s.w_ev
        } else {
            &s.w_new
        };
        if self.keep_steps {
            self.times.push(t_end_seg);
            self.states.extend_from_slice(end_state);
        }
        let ctl = obs.on_step(&StepView {
            t0: t,
            t1: t_end_seg,
            mode: self.mode,
            x0: &self.x,
            x1: end_state,
            n,
            m,
            h: hh,
            data: if need_dense { &s.seg } else { &[] },
        });
        self.h = a.h_new;
        ctl
    }

    /// Moves to the end of a step without an event; at a breaking point the stages restart
    /// (and the algebraic components take their right limit).
    fn advance(&mut self, a: &Accepted) -> Result<(), IntegrateError> {
        self.t = a.t_next;
        self.x.copy_from_slice(&self.stages.ynew);
        self.w.copy_from_slice(&self.scratch.w_new);
        if a.lands && self.t < self.t_end {
            self.fresh_needed = true;
            if self.na > 0 {
                let t = self.t;
                self.history.fill(t, t, &mut self.scratch.xd);
                self.problem
                    .aux(self.mode, t, &mut self.w, &self.scratch.xd)?;
            }
        } else {
            self.stages.accept_fsal();
            self.carry_aux_slope();
        }
        Ok(())
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Current full state (differential components, then auxiliary ones).
    pub fn state(&self) -> &[f64] {
        &self.w
    }

    /// Current mode.
    pub fn mode(&self) -> usize {
        self.mode
    }

    /// Why the solve ended (`None` while it goes on).
    pub fn termination(&self) -> Option<Termination> {
        self.termination
    }

    /// The events so far.
    pub fn events(&self) -> &[EventRecord] {
        &self.events
    }

    /// The result of the steps taken. A solve not run to its end is reported as stopped by
    /// the caller ([`Termination::ObserverStop`]).
    pub fn into_trajectory(self) -> Trajectory {
        let mut stats = self.stats;
        stats.rhs_evals = self.stages.evals;
        stats.jacobians = self.stages.jacobians;
        Trajectory {
            method: self.opts.method,
            t_start: self.history.t_start,
            t_final: self.t,
            x_final: self.w,
            mode_final: self.mode,
            events: self.events,
            stats,
            termination: self.termination.unwrap_or(Termination::ObserverStop),
            times: self.times,
            states: self.states,
            dense: if self.opts.storage == Storage::Dense {
                Some(self.history.store)
            } else {
                None
            },
        }
    }

    /// Steps to the end and returns the trajectory (what every solver does).
    pub(crate) fn run<O: Observer>(mut self, obs: &mut O) -> Result<Trajectory, IntegrateError> {
        while self.step(obs)?.is_none() {}
        Ok(self.into_trajectory())
    }
}
