//! Events of a step: the first crossing located on the step's dense output (dip test and
//! Illinois location of [`crate::events`]), the event's action (reset map, record, stop),
//! and the accumulation rule for Zeno sequences ([`crate::ZenoRule`]): when the firing times of
//! one event in one mode shrink geometrically, `t_k − t_{k−1} ≈ r (t_{k−1} − t_{k−2})` with
//! `0 < r < 1`, the sequence accumulates at `t_∞ = t_k + (t_k − t_{k−1}) r / (1 − r)`; the solve
//! integrates across `[t_k, t_∞]` with events suspended and applies the system's accumulation
//! map there.

use super::{stage_rhs, Observer, Problem, Stepper};
use crate::dense::{eval_component, eval_step, StepData, Termination};
use crate::error::IntegrateError;
use crate::events::{
    detect, keeps_sign, locate, EventAction, EventKind, EventOptions, EventRecord,
};

/// The first event located in a step.
#[derive(Debug, Clone, Copy)]
pub(super) struct Crossing {
    /// Index of the event in its mode.
    pub event: usize,
    /// Event time.
    pub t: f64,
    /// Whether the dip test found it (a shallow double crossing).
    pub shallow: bool,
}

/// The recent firing times of one event in one mode, for the accumulation rule.
#[derive(Debug, Default)]
pub(super) struct ZenoTracker {
    /// (mode, event) of the sequence being tracked.
    key: Option<(usize, usize)>,
    times: Vec<f64>,
    /// The event that fired at the step start (counted as zero there, unless the mode
    /// changed).
    pub just_fired: Option<usize>,
}

impl ZenoTracker {
    /// Records a reset of `event` in `mode_before` at `t` (into `mode_after`) and returns the
    /// accumulation time if the rule applies.
    fn record(
        &mut self,
        (mode_before, event): (usize, usize),
        mode_after: usize,
        t: f64,
        ev: &EventOptions,
    ) -> Option<f64> {
        if self.key != Some((mode_before, event)) || mode_after != mode_before {
            self.times.clear();
        }
        self.key = Some((mode_before, event));
        if mode_after == mode_before {
            self.times.push(t);
            if self.times.len() > ev.zeno.window.max(4) {
                self.times.remove(0);
            }
        } else {
            self.times.clear();
        }
        zeno_limit(&self.times, ev)
    }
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

impl<P: Problem> Stepper<'_, P> {
    /// The earliest event of the current mode in the accepted step `[t, a.t_next]`, located on
    /// its dense output.
    pub(super) fn first_crossing(
        &mut self,
        a: &super::Accepted,
    ) -> Result<Option<Crossing>, IntegrateError> {
        let mode = self.mode;
        let specs = self.problem.events(mode);
        if specs.is_empty() {
            return Ok(None);
        }
        let (n, m, na, t, t_next, hh) = (self.n, self.m, self.na, self.t, a.t_next, a.h);
        let (problem, history, w) = (&self.problem, &self.history, &self.w);
        let super::Scratch {
            seg,
            aux_nodes,
            xd_e,
            w_new,
            wv,
            ..
        } = &mut self.scratch;
        let mut best: Option<Crossing> = None;
        for (k, sp) in specs.iter().enumerate() {
            // a level crossing whose component provably stays on one side of the level on
            // the whole step cannot fire: the test below would return no bracket
            let fired_at_start = self.zeno.just_fired == Some(k);
            let level = problem.event_component(mode, k);
            if let (false, Some((i, c))) = (fired_at_start, level) {
                if keeps_sign(seg, n, m, i, w_new[i], c) {
                    self.stats.event_tests_skipped += 1;
                    continue;
                }
            }
            // the event function: `x_i − c` of a level crossing from the differential
            // components alone (no delayed lookup, no auxiliary interpolant), else the
            // problem's on the full state
            let value = |tt: f64, state: &[f64], xd_e: &mut [f64]| match level {
                Some((i, c)) => state[i] - c,
                None => {
                    history.fill(tt, tt, xd_e);
                    problem.event_value(mode, k, tt, state, xd_e)
                }
            };
            let g0 = if fired_at_start {
                0.0
            } else {
                value(t, w, xd_e)
            };
            let g1 = value(t_next, w_new, xd_e);
            // a level crossing reads its component alone (`eval_component`, the value
            // `eval_terms` gives it)
            let mut g = |tt: f64| {
                let theta = (tt - t) / hh;
                match level {
                    Some((i, _)) => wv[i] = eval_component(seg, n, m, theta, i),
                    None => eval_step(seg, aux_nodes, n, m, na, theta, wv),
                }
                value(tt, wv, xd_e)
            };
            let t_lim = best.map(|b| b.t).unwrap_or(t_next);
            if let Some(br) = detect(&mut g, sp.direction, t, t_next, g0, g1, self.ev.samples) {
                if br.t_left >= t_lim {
                    continue;
                }
                let te = locate(&mut g, br, self.ev.time_tol, sp.name)?;
                if te < t_lim || best.is_none() {
                    best = Some(Crossing {
                        event: k,
                        t: te,
                        shallow: br.by_dip,
                    });
                }
            }
        }
        Ok(best)
    }

    /// Applies the action of the event that ended a step of size `hh` (the state at the event
    /// is in the scratch `w_ev`): the reset map, the event record, and after a reset the
    /// breaking points it causes and the accumulation rule. Returns the reason if the solve
    /// ends here.
    pub(super) fn apply_event<O: Observer>(
        &mut self,
        obs: &mut O,
        c: Crossing,
        hh: f64,
    ) -> Result<Option<Termination>, IntegrateError> {
        let (k, te, n) = (c.event, c.t, self.n);
        let sp = self.problem.events(self.mode)[k];
        let action = self
            .ev
            .action_for(sp.name, self.problem.default_action(self.mode, k));
        self.stats.events += 1;
        if c.shallow {
            self.stats.dips_found += 1;
        }
        let s = &mut self.scratch;
        let x_before = s.w_ev.clone();
        let mode_before = self.mode;
        self.history.fill(te, te, &mut s.xd);
        if action == EventAction::Reset {
            self.mode = self.problem.reset(self.mode, k, te, &mut s.w_ev, &s.xd);
        }
        if let Some(i) = s.w_ev.iter().position(|v| !v.is_finite()) {
            return Err(IntegrateError::NonFinite {
                t: te,
                h: hh,
                component: i,
            });
        }
        self.t = te;
        self.x.copy_from_slice(&s.w_ev[..n]);
        self.w.copy_from_slice(&s.w_ev);
        if self.na > 0 && action == EventAction::Reset {
            self.problem.aux(self.mode, te, &mut self.w, &s.xd)?;
        }
        let rec = EventRecord {
            t: te,
            event: k,
            name: sp.name,
            mode_before,
            mode_after: self.mode,
            kind: EventKind::Crossing,
            action,
            x_before,
            x_after: self.w.clone(),
            shallow: c.shallow,
        };
        let ctl = obs.on_event(&rec);
        self.events.push(rec);
        if self.events.len() > self.ev.max_events {
            return Err(IntegrateError::TooManyEvents {
                t: self.t,
                max_events: self.ev.max_events,
            });
        }
        self.fresh_needed = true;
        self.zeno.just_fired = (self.mode == mode_before).then_some(k);
        if action == EventAction::Stop {
            return Ok(Some(Termination::EventStop));
        }
        if ctl == super::Control::Stop {
            return Ok(Some(Termination::ObserverStop));
        }
        if action != EventAction::Reset {
            return Ok(None);
        }
        if self.history.is_delayed() {
            self.breaks.add_jump(te, &self.history.delays);
        }
        match self.zeno.record((mode_before, k), self.mode, te, &self.ev) {
            Some(t_inf) => self.accumulate(obs, k, sp.name, t_inf),
            None => Ok(None),
        }
    }

    /// The accumulation rule: integrates across `[t, t_inf]` with events suspended, then
    /// applies the system's accumulation map for `event` (a [`IntegrateError::Zeno`] if it
    /// has none).
    fn accumulate<O: Observer>(
        &mut self,
        obs: &mut O,
        event: usize,
        name: &'static str,
        t_inf: f64,
    ) -> Result<Option<Termination>, IntegrateError> {
        let (n, t) = (self.n, self.t);
        let dt = t_inf - t;
        if dt > 0.0 {
            let s = &mut self.scratch;
            {
                let mut f = stage_rhs(&self.problem, &self.history, &mut s.xd, self.mode, t);
                let (rtol, atol) = (self.opts.rtol, self.opts.atol);
                self.stages.init(&mut f, t, &self.x)?;
                self.stages.step(&mut f, t, &self.x, dt, rtol, atol)?;
                self.stages.dense(&mut f, t, &self.x, dt, &mut s.seg[n..])?;
            }
            if self.keep_store {
                self.history.store.push(StepData {
                    t0: t,
                    h: dt,
                    t_end: t_inf,
                    mode: self.mode,
                    y0: &self.x,
                    terms: &s.seg[n..],
                    aux: &s.aux_nodes,
                });
            }
            self.x.copy_from_slice(&self.stages.ynew);
            self.w[..n].copy_from_slice(&self.x);
        }
        self.t = t_inf;
        let x_before = self.w.clone();
        let xd = &mut self.scratch.xd;
        self.history.fill(t_inf, t_inf, xd);
        let Some(new_mode) = self
            .problem
            .accumulation(self.mode, event, t_inf, &mut self.w, xd)
        else {
            return Err(IntegrateError::Zeno {
                event: name,
                t: t_inf,
                count: self.events.len(),
            });
        };
        let mode_before = self.mode;
        self.mode = new_mode;
        self.x.copy_from_slice(&self.w[..n]);
        if self.na > 0 {
            self.problem.aux(self.mode, t_inf, &mut self.w, xd)?;
        }
        self.stats.accumulations += 1;
        let rec = EventRecord {
            t: t_inf,
            event,
            name,
            mode_before,
            mode_after: self.mode,
            kind: EventKind::Accumulation,
            action: EventAction::Reset,
            x_before,
            x_after: self.w.clone(),
            shallow: false,
        };
        let ctl = obs.on_event(&rec);
        self.events.push(rec);
        self.zeno.times.clear();
        if self.keep_steps {
            self.times.push(t_inf);
            self.states.extend_from_slice(&self.w);
        }
        if self.history.is_delayed() {
            self.breaks.add_jump(t_inf, &self.history.delays);
        }
        Ok((ctl == super::Control::Stop).then_some(Termination::ObserverStop))
    }
}
