//! The one integration loop behind every public solver: adaptive stepping, dense output,
//! history lookups for delays, breaking points, events, resets and the accumulation rule.

use crate::dense::{eval_terms, lagrange5, DenseStore, Stats, Termination, Trajectory, AUX_NODES};
use crate::erk::{Erk, Method};
use crate::error::IntegrateError;
use crate::events::{detect, locate, EventAction, EventKind, EventOptions, EventRecord};
use crate::options::{SolverOptions, Storage};
use prv_model::EventSpec;

/// Whether the caller wants the solve to go on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Go on.
    Continue,
    /// Stop after this step or event.
    Stop,
}

/// One accepted step as seen by an [`Observer`]: its interval, mode, end state and its
/// continuous extension.
#[derive(Debug)]
pub struct StepView<'a> {
    /// Step start.
    pub t0: f64,
    /// Step end (an event time if the step was truncated by an event).
    pub t1: f64,
    /// Mode during the step.
    pub mode: usize,
    /// State at `t0` (differential components).
    pub x0: &'a [f64],
    /// State at `t1` (differential components, then auxiliary ones).
    pub x1: &'a [f64],
    n: usize,
    m: usize,
    h: f64,
    data: &'a [f64],
}

impl StepView<'_> {
    /// Evaluates the continuous extension of the differential components at `t ∈ [t0, t1]`.
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        if self.data.is_empty() {
            // no dense output computed: linear fallback between the ends
            let th = if self.t1 > self.t0 {
                (t - self.t0) / (self.t1 - self.t0)
            } else {
                0.0
            };
            for i in 0..self.n {
                out[i] = self.x0[i] + th * (self.x1[i] - self.x0[i]);
            }
        } else {
            eval_terms(self.data, self.n, self.m, (t - self.t0) / self.h, out);
        }
    }

    /// Whether [`StepView::eval`] uses the continuous extension (always, unless the observer
    /// declined it with [`Observer::wants_dense`] on a solve that needs none).
    pub fn has_dense(&self) -> bool {
        !self.data.is_empty()
    }
}

/// Receives every accepted step and every event of a solve, so long runs can be processed
/// without storing them ([`Storage::None`]).
pub trait Observer {
    /// Whether steps need the continuous extension (costs three evaluations per step for DOP853
    /// when nothing else needs it). Default: `true`.
    fn wants_dense(&self) -> bool {
        true
    }
    /// Called after each accepted step.
    fn on_step(&mut self, step: &StepView<'_>) -> Control {
        let _ = step;
        Control::Continue
    }
    /// Called after each event.
    fn on_event(&mut self, event: &EventRecord) -> Control {
        let _ = event;
        Control::Continue
    }
}

/// The observer that does nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl Observer for NoObserver {
    fn wants_dense(&self) -> bool {
        false
    }
}

impl<F: FnMut(&StepView<'_>) -> Control> Observer for F {
    fn on_step(&mut self, step: &StepView<'_>) -> Control {
        self(step)
    }
}

/// The internal contract of a problem: what the loop needs to know.
pub(crate) trait Problem {
    /// Dimension n of the Runge–Kutta state.
    fn dim(&self) -> usize;
    /// Number of auxiliary (algebraic) components stored with the history.
    fn aux_dim(&self) -> usize {
        0
    }
    /// Right-hand side; `xd` holds the delayed full states (n + aux each).
    fn rhs(
        &self,
        mode: usize,
        t: f64,
        x: &[f64],
        xd: &[f64],
        dx: &mut [f64],
    ) -> Result<(), IntegrateError>;
    /// Auxiliary components at `(t, x)`: writes `w[n..]`, with `w[..n] = x` on entry.
    fn aux(&self, mode: usize, t: f64, w: &mut [f64], xd: &[f64]) -> Result<(), IntegrateError> {
        let _ = (mode, t, w, xd);
        Ok(())
    }
    /// Whether jumps of the history recur at every multiple of the delays (neutral/renewal
    /// equations), so breaking points from `t0` are propagated to the end time.
    fn neutral(&self) -> bool {
        false
    }
    /// Number of modes (1 for a smooth system).
    fn n_modes(&self) -> usize {
        1
    }
    /// Events of `mode`.
    fn events(&self, mode: usize) -> &[EventSpec] {
        let _ = mode;
        &[]
    }
    /// Value of event `k` of `mode` at the full state `w`.
    fn event_value(&self, mode: usize, k: usize, t: f64, w: &[f64], xd: &[f64]) -> f64 {
        let _ = (mode, k, t, w, xd);
        1.0
    }
    /// Action when no override is given.
    fn default_action(&self, mode: usize, k: usize) -> EventAction {
        let _ = (mode, k);
        EventAction::Reset
    }
    /// Reset map; returns the new mode.
    fn reset(&self, mode: usize, k: usize, t: f64, w: &mut [f64], xd: &[f64]) -> usize {
        let _ = (k, t, w, xd);
        mode
    }
    /// Accumulation rule.
    fn accumulation(
        &self,
        mode: usize,
        k: usize,
        t: f64,
        w: &mut [f64],
        xd: &[f64],
    ) -> Option<usize> {
        let _ = (mode, k, t, w, xd);
        None
    }
}

/// Initial history for delayed problems.
pub(crate) type History<'a> = &'a dyn Fn(f64, &mut [f64]);

/// Evaluates a step's continuous extension and auxiliary interpolant at `theta`.
#[inline]
fn eval_seg(
    seg: &[f64],
    aux_nodes: &[f64],
    n: usize,
    m: usize,
    na: usize,
    theta: f64,
    out: &mut [f64],
) {
    eval_terms(seg, n, m, theta, &mut out[..n]);
    for i in 0..na {
        out[n + i] = lagrange5(aux_nodes, na, i, theta);
    }
}

struct Lookup<'a> {
    delays: &'a [f64],
    d: usize,
    t_start: f64,
    history: Option<History<'a>>,
    store: &'a DenseStore,
}

impl Lookup<'_> {
    /// Fills the delayed states at stage time `ts` of a step starting at `tn`.
    #[inline]
    fn fill(&self, ts: f64, tn: f64, xd: &mut [f64]) {
        for (j, tau) in self.delays.iter().enumerate() {
            let td = ts - tau;
            let out = &mut xd[j * self.d..(j + 1) * self.d];
            let right = ts <= tn;
            if td < self.t_start || (!right && td <= self.t_start) || self.store.is_empty() {
                if let Some(hf) = self.history {
                    hf(td, out);
                }
            } else {
                self.store.eval_side(td, right, out);
            }
        }
    }
}

fn breaking_points(t: f64, delays: &[f64], levels: usize, t_end: f64, out: &mut Vec<f64>) {
    let mut frontier = vec![t];
    for _ in 0..levels {
        let mut next = Vec::new();
        for s in &frontier {
            for tau in delays {
                let v = s + tau;
                if v <= t_end
                    && !next
                        .iter()
                        .any(|w: &f64| (w - v).abs() <= 1e-13 * v.abs().max(1.0))
                {
                    next.push(v);
                }
            }
        }
        out.extend_from_slice(&next);
        frontier = next;
    }
    out.sort_by(|a, b| a.total_cmp(b));
    out.dedup_by(|a, b| (*a - *b).abs() <= 1e-13 * a.abs().max(1.0));
}

/// Everything the loop needs besides the problem.
pub(crate) struct RunSpec<'a> {
    pub t0: f64,
    pub t1: f64,
    pub x0: &'a [f64],
    pub mode0: usize,
    pub delays: &'a [f64],
    pub history: Option<History<'a>>,
    pub opts: &'a SolverOptions,
    pub ev: &'a EventOptions,
}

#[allow(clippy::too_many_lines)]
pub(crate) fn drive<P: Problem, O: Observer>(
    prob: &P,
    spec: RunSpec<'_>,
    obs: &mut O,
) -> Result<Trajectory, IntegrateError> {
    let opts = spec.opts;
    let ev = spec.ev;
    opts.validate()?;
    let (t0, t1) = (spec.t0, spec.t1);
    if !(t0.is_finite() && t1.is_finite() && t1 > t0) {
        return Err(IntegrateError::InvalidInput {
            name: "t_end",
            value: t1,
            requirement: "time span must be finite with t_end > t_start",
        });
    }
    let n = prob.dim();
    let na = prob.aux_dim();
    let d = n + na;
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
    let delays = spec.delays;
    if delays.iter().any(|t| !(t.is_finite() && *t > 0.0)) {
        return Err(IntegrateError::InvalidInput {
            name: "delay",
            value: delays.iter().copied().fold(f64::NAN, f64::min),
            requirement: "delays must be finite and > 0",
        });
    }
    let tau_min = delays.iter().copied().fold(f64::INFINITY, f64::min);
    let tau_max = delays.iter().copied().fold(0.0, f64::max);
    let method: Method = opts.method;
    let m = method.dense_terms();
    let (beta_def, fac_min, fac_max) = method.controller();
    let beta = opts.pi_beta.unwrap_or(beta_def);
    let alpha = method.alpha(beta);
    let h_max = opts.h_max.min(tau_min);
    let has_events = (0..prob.n_modes()).any(|md| !prob.events(md).is_empty());
    let need_dense = has_events
        || !delays.is_empty()
        || na > 0
        || opts.storage == Storage::Dense
        || obs.wants_dense();
    let keep_store = opts.storage == Storage::Dense || !delays.is_empty();
    let keep_steps = opts.storage != Storage::None;

    let mut stats = Stats::default();
    let mut erk = Erk::new(method, n);
    let mut store = DenseStore::new(method, n, na);
    let mut terms = vec![0.0; m * n];
    let mut aux_nodes = vec![0.0; AUX_NODES * na];
    let mut xd = vec![0.0; d * delays.len()];
    let mut mode = spec.mode0;
    let mut t = t0;
    let mut x = spec.x0[..n].to_vec();
    let mut w = vec![0.0; d];
    let mut w_new = vec![0.0; d];
    let mut w_ev = vec![0.0; d];
    let mut events: Vec<EventRecord> = Vec::new();
    let mut seg = vec![0.0; (m + 1) * n];
    let mut wj = vec![0.0; d];
    let mut wv = vec![0.0; d];
    let mut xd_e = vec![0.0; d * delays.len()];
    let mut times = Vec::new();
    let mut states = Vec::new();
    let mut bps: Vec<f64> = Vec::new();
    let levels = method.order() + 1;
    if !delays.is_empty() {
        let lv = if prob.neutral() {
            ((t1 - t0) / tau_min).ceil() as usize + 1
        } else {
            levels
        };
        breaking_points(t0, delays, lv, t1, &mut bps);
    }
    let mut bp_idx = 0usize;
    let mut termination = Termination::Completed;
    // Zeno bookkeeping: (mode, event) and recent firing times
    let mut zeno_key: Option<(usize, usize)> = None;
    let mut zeno_times: Vec<f64> = Vec::new();
    let mut just_fired: Option<usize> = None;

    // full state at t0 (aux from the algebraic solve)
    macro_rules! lookup {
        () => {
            Lookup {
                delays,
                d,
                t_start: t0,
                history: spec.history,
                store: &store,
            }
        };
    }
    w[..n].copy_from_slice(&x);
    for i in 0..na {
        w[n + i] = spec.x0.get(n + i).copied().unwrap_or(0.0);
    }
    {
        let lk = lookup!();
        lk.fill(t, t, &mut xd);
        prob.aux(mode, t, &mut w, &xd)?;
    }
    if keep_steps {
        times.push(t);
        states.extend_from_slice(&w);
    }

    let rhs_at = |store: &DenseStore,
                  mode: usize,
                  tn: f64,
                  ts: f64,
                  y: &[f64],
                  dy: &mut [f64],
                  xd: &mut [f64]|
     -> Result<(), IntegrateError> {
        if !delays.is_empty() {
            let lk = Lookup {
                delays,
                d,
                t_start: t0,
                history: spec.history,
                store,
            };
            lk.fill(ts, tn, xd);
        }
        prob.rhs(mode, ts, y, xd, dy)
    };

    {
        let mut f =
            |ts: f64, y: &[f64], dy: &mut [f64]| rhs_at(&store, mode, t, ts, y, dy, &mut xd);
        erk.init(&mut f, t, &x)?;
    }
    let mut h = match opts.h0 {
        Some(h0) => h0.min(h_max),
        None => {
            let mut f =
                |ts: f64, y: &[f64], dy: &mut [f64]| rhs_at(&store, mode, t, ts, y, dy, &mut xd);
            erk.initial_step(&mut f, t, &x, h_max.min(t1 - t0), opts.rtol, opts.atol)?
        }
    };
    // ln of the previous accepted error (PI memory), err_old = max(err, 1e-4)
    let mut ln_facold: f64 = 1e-4_f64.ln();
    let mut last_rejected = false;
    let mut steps = 0usize;
    let mut fresh_needed = false;

    'outer: while t < t1 {
        if steps >= opts.max_steps {
            return Err(IntegrateError::MaxStepsReached {
                t,
                max_steps: opts.max_steps,
            });
        }
        steps += 1;
        while bp_idx < bps.len()
            && bps[bp_idx] <= t * (1.0 + 4.0 * f64::EPSILON) + 4.0 * f64::EPSILON
        {
            bp_idx += 1;
        }
        let target = if bp_idx < bps.len() {
            bps[bp_idx].min(t1)
        } else {
            t1
        };
        let mut hh = h.min(h_max);
        let mut lands = false;
        if t + 1.01 * hh >= target {
            hh = target - t;
            lands = true;
        }
        let h_floor = opts.h_min.max(16.0 * f64::EPSILON * t.abs().max(1.0));
        if !(hh > h_floor) && !lands {
            return Err(IntegrateError::StepSizeTooSmall { t, h: hh });
        }
        if fresh_needed {
            let mut f =
                |ts: f64, y: &[f64], dy: &mut [f64]| rhs_at(&store, mode, t, ts, y, dy, &mut xd);
            erk.init(&mut f, t, &x)?;
            fresh_needed = false;
        }
        let err = {
            let mut f =
                |ts: f64, y: &[f64], dy: &mut [f64]| rhs_at(&store, mode, t, ts, y, dy, &mut xd);
            erk.step(&mut f, t, &x, hh, opts.rtol, opts.atol)?
        };
        if opts.fixed_step && err.is_finite() {
            // no error control: accept with the same step
        } else if err > 1.0 {
            stats.rejected += 1;
            if err.is_finite() {
                let fac11 = err.powf(alpha);
                h = hh / (1.0 / fac_min).min(fac11 / opts.safety);
            } else {
                h = hh * 0.25;
            }
            if !(h > h_floor) {
                if !err.is_finite() {
                    let component = erk.ynew.iter().position(|v| !v.is_finite()).unwrap_or(0);
                    return Err(IntegrateError::NonFinite {
                        t,
                        h: hh,
                        component,
                    });
                }
                return Err(IntegrateError::StepSizeTooSmall { t, h });
            }
            last_rejected = true;
            continue;
        }
        // accepted: step-size proposal (PI controller)
        stats.accepted += 1;
        // fac = err^α / err_old^β / safety, with one ln and one exp
        let ln_err = err.max(1e-300).ln();
        let fac = ((alpha * ln_err - beta * ln_facold).exp() / opts.safety)
            .clamp(1.0 / fac_max, 1.0 / fac_min);
        let mut h_new = hh / fac;
        ln_facold = ln_err.max(1e-4_f64.ln());
        if last_rejected {
            h_new = h_new.min(hh);
        }
        if opts.fixed_step {
            h_new = h;
        }
        last_rejected = false;

        let t_next = if lands { target } else { t + hh };
        if need_dense {
            let mut f =
                |ts: f64, y: &[f64], dy: &mut [f64]| rhs_at(&store, mode, t, ts, y, dy, &mut xd);
            erk.dense(&mut f, t, &x, hh, &mut terms)?;
        }
        // full state at the step end (aux by the algebraic solve) and aux nodes
        if need_dense {
            seg[..n].copy_from_slice(&x);
            seg[n..].copy_from_slice(&terms);
        }
        w_new[..n].copy_from_slice(&erk.ynew);
        if na > 0 {
            aux_nodes[..na].copy_from_slice(&w[n..]);
            for j in 1..AUX_NODES {
                let tj = t + hh * (j as f64) / ((AUX_NODES - 1) as f64);
                eval_terms(&seg, n, m, (tj - t) / hh, &mut wj[..n]);
                wj[n..].copy_from_slice(&w[n..]);
                let lk = lookup!();
                lk.fill(tj, t, &mut xd);
                prob.aux(mode, tj, &mut wj, &xd)?;
                stats.algebraic_solves += 1;
                aux_nodes[j * na..(j + 1) * na].copy_from_slice(&wj[n..]);
            }
            w_new[n..].copy_from_slice(&aux_nodes[(AUX_NODES - 1) * na..]);
        }

        // events
        let mut fired: Option<(usize, f64, bool)> = None;
        let specs = prob.events(mode);
        if !specs.is_empty() {
            let mut best: Option<(usize, f64, bool)> = None;
            for (k, sp) in specs.iter().enumerate() {
                let g0 = if just_fired == Some(k) {
                    0.0
                } else {
                    let lk = lookup!();
                    lk.fill(t, t, &mut xd_e);
                    prob.event_value(mode, k, t, &w, &xd_e)
                };
                let g1 = {
                    let lk = lookup!();
                    lk.fill(t_next, t_next, &mut xd_e);
                    prob.event_value(mode, k, t_next, &w_new, &xd_e)
                };
                let mut g = |tt: f64| {
                    eval_seg(&seg, &aux_nodes, n, m, na, (tt - t) / hh, &mut wv);
                    let lk = lookup!();
                    lk.fill(tt, tt, &mut xd_e);
                    prob.event_value(mode, k, tt, &wv, &xd_e)
                };
                let t_lim = best.map(|b| b.1).unwrap_or(t_next);
                if let Some(br) = detect(&mut g, sp.direction, t, t_next, g0, g1, ev.samples) {
                    if br.t_left >= t_lim {
                        continue;
                    }
                    let te = locate(&mut g, br, ev.time_tol, sp.name)?;
                    if te < t_lim || best.is_none() {
                        best = Some((k, te, br.by_dip));
                    }
                }
            }
            fired = best;
        }
        just_fired = None;

        let t_end_seg = fired.map(|f| f.1).unwrap_or(t_next);
        if let Some((_, te, _)) = fired {
            // state at the event from the dense output
            eval_seg(&seg, &aux_nodes, n, m, na, (te - t) / hh, &mut w_ev);
        }
        if keep_store {
            store.push(t, hh, t_end_seg, mode, &x, &terms, &aux_nodes);
            if opts.storage != Storage::Dense {
                store.prune_before(t_end_seg - 1.01 * tau_max);
            }
        }
        let end_state: &[f64] = if fired.is_some() { &w_ev } else { &w_new };
        if keep_steps {
            times.push(t_end_seg);
            states.extend_from_slice(end_state);
        }
        let ctl = obs.on_step(&StepView {
            t0: t,
            t1: t_end_seg,
            mode,
            x0: &x,
            x1: end_state,
            n,
            m,
            h: hh,
            data: if need_dense { &seg } else { &[] },
        });
        h = h_new;

        match fired {
            None => {
                t = t_next;
                x.copy_from_slice(&erk.ynew);
                w.copy_from_slice(&w_new);
                if lands && t < t1 {
                    // a breaking point: derivatives jump, restart the stages (and take the
                    // right limit of the algebraic components)
                    fresh_needed = true;
                    if na > 0 {
                        let lk = lookup!();
                        lk.fill(t, t, &mut xd);
                        prob.aux(mode, t, &mut w, &xd)?;
                    }
                } else {
                    erk.accept_fsal();
                }
            }
            Some((k, te, shallow)) => {
                let sp = prob.events(mode)[k];
                let action = ev.action_for(sp.name, prob.default_action(mode, k));
                stats.events += 1;
                if shallow {
                    stats.dips_found += 1;
                }
                let x_before = w_ev.clone();
                let mode_before = mode;
                {
                    let lk = lookup!();
                    lk.fill(te, te, &mut xd);
                }
                match action {
                    EventAction::Reset => {
                        mode = prob.reset(mode, k, te, &mut w_ev, &xd);
                    }
                    EventAction::Record | EventAction::Stop => {}
                }
                if let Some(i) = w_ev.iter().position(|v| !v.is_finite()) {
                    return Err(IntegrateError::NonFinite {
                        t: te,
                        h: hh,
                        component: i,
                    });
                }
                t = te;
                x.copy_from_slice(&w_ev[..n]);
                w.copy_from_slice(&w_ev);
                if na > 0 && action == EventAction::Reset {
                    prob.aux(mode, t, &mut w, &xd)?;
                }
                let rec = EventRecord {
                    t: te,
                    event: k,
                    name: sp.name,
                    mode_before,
                    mode_after: mode,
                    kind: EventKind::Crossing,
                    action,
                    x_before,
                    x_after: w.clone(),
                    shallow,
                };
                let c2 = obs.on_event(&rec);
                events.push(rec);
                if events.len() > ev.max_events {
                    return Err(IntegrateError::TooManyEvents {
                        t,
                        max_events: ev.max_events,
                    });
                }
                fresh_needed = true;
                // the event that fired counts as zero at the next step start, unless the mode changed
                just_fired = (mode == mode_before).then_some(k);
                if action == EventAction::Stop {
                    termination = Termination::EventStop;
                    break 'outer;
                }
                if c2 == Control::Stop {
                    termination = Termination::ObserverStop;
                    break 'outer;
                }
                if action == EventAction::Reset {
                    if !delays.is_empty() {
                        let mut more = Vec::new();
                        breaking_points(te, delays, levels, t1, &mut more);
                        bps.extend(more);
                        bps.sort_by(|a, b| a.total_cmp(b));
                        bps.dedup_by(|a, b| (*a - *b).abs() <= 1e-13 * a.abs().max(1.0));
                        bp_idx = bps.partition_point(|&b| b <= te);
                    }
                    // accumulation rule
                    if zeno_key != Some((mode_before, k)) || mode != mode_before {
                        zeno_times.clear();
                    }
                    zeno_key = Some((mode_before, k));
                    if mode == mode_before {
                        zeno_times.push(te);
                        if zeno_times.len() > ev.zeno.window.max(4) {
                            zeno_times.remove(0);
                        }
                    } else {
                        zeno_times.clear();
                    }
                    if let Some(t_inf) = zeno_limit(&zeno_times, ev) {
                        // integrate across [te, t_inf] with events suspended, then project
                        let dt = t_inf - te;
                        if dt > 0.0 {
                            let mut f = |ts: f64, y: &[f64], dy: &mut [f64]| {
                                rhs_at(&store, mode, t, ts, y, dy, &mut xd)
                            };
                            erk.init(&mut f, t, &x)?;
                            erk.step(&mut f, t, &x, dt, opts.rtol, opts.atol)?;
                            erk.dense(&mut f, t, &x, dt, &mut terms)?;
                            if keep_store {
                                store.push(t, dt, t_inf, mode, &x, &terms, &aux_nodes);
                            }
                            x.copy_from_slice(&erk.ynew);
                            w[..n].copy_from_slice(&x);
                        }
                        t = t_inf;
                        let x_before = w.clone();
                        {
                            let lk = lookup!();
                            lk.fill(t, t, &mut xd);
                        }
                        match prob.accumulation(mode, k, t, &mut w, &xd) {
                            Some(new_mode) => {
                                let mb = mode;
                                mode = new_mode;
                                x.copy_from_slice(&w[..n]);
                                if na > 0 {
                                    prob.aux(mode, t, &mut w, &xd)?;
                                }
                                stats.accumulations += 1;
                                let rec = EventRecord {
                                    t,
                                    event: k,
                                    name: sp.name,
                                    mode_before: mb,
                                    mode_after: mode,
                                    kind: EventKind::Accumulation,
                                    action: EventAction::Reset,
                                    x_before,
                                    x_after: w.clone(),
                                    shallow: false,
                                };
                                let c3 = obs.on_event(&rec);
                                events.push(rec);
                                zeno_times.clear();
                                if keep_steps {
                                    times.push(t);
                                    states.extend_from_slice(&w);
                                }
                                if !delays.is_empty() {
                                    let mut more = Vec::new();
                                    breaking_points(t, delays, levels, t1, &mut more);
                                    bps.extend(more);
                                    bps.sort_by(|a, b| a.total_cmp(b));
                                    bps.dedup_by(|a, b| {
                                        (*a - *b).abs() <= 1e-13 * a.abs().max(1.0)
                                    });
                                    bp_idx = bps.partition_point(|&b| b <= t);
                                }
                                if c3 == Control::Stop {
                                    termination = Termination::ObserverStop;
                                    break 'outer;
                                }
                            }
                            None => {
                                return Err(IntegrateError::Zeno {
                                    event: sp.name,
                                    t,
                                    count: events.len(),
                                });
                            }
                        }
                    }
                }
            }
        }
        if ctl == Control::Stop {
            termination = Termination::ObserverStop;
            break;
        }
    }
    stats.rhs_evals = erk.evals;
    stats.jacobians = erk.jacobians;
    Ok(Trajectory {
        method,
        t_start: t0,
        t_final: t,
        x_final: w,
        mode_final: mode,
        events,
        stats,
        termination,
        times,
        states,
        dense: if opts.storage == Storage::Dense {
            Some(store)
        } else {
            None
        },
    })
}

/// The accumulation time predicted by [`crate::ZenoRule`] from recent firing times, if the rule
/// applies.
fn zeno_limit(times: &[f64], ev: &EventOptions) -> Option<f64> {
    let z = &ev.zeno;
    let k = times.len();
    if k >= 2 {
        let last = times[k - 1] - times[k - 2];
        if last < z.min_interval {
            return Some(times[k - 1]);
        }
    }
    if k < z.window.max(4) {
        return None;
    }
    let d: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let r: Vec<f64> = d.windows(2).map(|w| w[1] / w[0]).collect();
    let rl = *r.last()?;
    if !(rl > 0.0 && rl < 1.0) {
        return None;
    }
    if r.iter().any(|ri| (ri - rl).abs() > z.ratio_tol * rl) {
        return None;
    }
    let remaining = d[d.len() - 1] * rl / (1.0 - rl);
    (remaining <= z.horizon).then(|| times[k - 1] + remaining)
}
