//! The history of a delayed problem: the initial function for `t ≤ t0`, the continuous
//! extensions of the steps taken (pruned to the window the delays reach back to), and the
//! breaking points where derivatives of the solution jump.
//!
//! Method of steps (Bellen & Zennaro, *Numerical Methods for Delay Differential Equations*,
//! Ch. 4–5; Hairer–Nørsett–Wanner I, Sec. II.17): a mismatch between the initial function and
//! the solution at `t0` (or a reset jump at `te`) propagates to `t0 + Σ k_j τ_j`; these points,
//! up to order p + 1 of the method (to the end time for neutral/renewal equations), are hit
//! exactly as step ends.

use crate::dense::DenseStore;
use std::cell::Cell;

/// Initial history `history(t, out)` for `t ≤ t0` of a delayed problem.
pub(crate) use crate::ivp::History as InitialHistory;

/// The delays, the initial function and the stored steps from which delayed arguments are read.
pub(crate) struct DelayHistory<'a> {
    /// The constant delays τ_j.
    pub delays: Vec<f64>,
    /// Length of one delayed full state (differential plus auxiliary components).
    pub d: usize,
    /// Start time t0 of the solve.
    pub t_start: f64,
    /// The initial function, for delayed arguments before `t_start`.
    pub initial: Option<InitialHistory<'a>>,
    /// The continuous extensions of the steps taken.
    pub store: DenseStore,
    /// Per delay, the stored step of the last lookup: the next delayed argument is almost
    /// always in the same step or the next one.
    pub guesses: Vec<Cell<usize>>,
    /// Whether only the auxiliary components of the stored steps are read (the problem reads
    /// no delayed differential component, [`crate::stepper::Problem::reads_delayed_differential`]):
    /// the differential slots are then filled with NaN, the 7-term extension of x skipped.
    pub aux_only: bool,
}

impl DelayHistory<'_> {
    /// Whether the problem has delays.
    #[inline(always)]
    pub fn is_delayed(&self) -> bool {
        !self.delays.is_empty()
    }

    /// Fills the delayed states `x(ts − τ_j)` at stage time `ts` of a step starting at `tn`
    /// (the left limit at a step start, the right limit inside the step); nothing to do
    /// without delays.
    #[inline(always)]
    pub fn fill(&self, ts: f64, tn: f64, xd: &mut [f64]) {
        if self.is_delayed() {
            self.fill_delayed(ts, tn, xd);
        }
    }

    #[inline]
    fn fill_delayed(&self, ts: f64, tn: f64, xd: &mut [f64]) {
        let right = ts <= tn;
        if let ([tau], [guess]) = (&self.delays[..], &self.guesses[..]) {
            // one delay (the common case) without the loop
            self.fill_one(ts - tau, right, guess, &mut xd[..self.d]);
        } else {
            self.fill_each(ts, right, xd);
        }
    }

    /// [`DelayHistory::fill_delayed`] with several delays, out of line (the one-delay path
    /// keeps a small stack frame).
    #[inline(never)]
    fn fill_each(&self, ts: f64, right: bool, xd: &mut [f64]) {
        for ((tau, guess), out) in self
            .delays
            .iter()
            .zip(&self.guesses)
            .zip(xd.chunks_exact_mut(self.d))
        {
            self.fill_one(ts - tau, right, guess, out);
        }
    }

    /// The delayed state at `td` into `out`: the initial function before the start (at the
    /// start, its value for a left limit), the stored steps after it.
    #[inline(always)]
    fn fill_one(&self, td: f64, right: bool, guess: &Cell<usize>, out: &mut [f64]) {
        if self.reads_initial(td, right) {
            self.fill_initial(td, out);
        } else if self.aux_only {
            self.store.eval_aux_side_near(td, right, guess, out);
        } else {
            self.store.eval_side_near(td, right, guess, out);
        }
    }

    /// The initial function at `td` into `out`, out of line (read in the first delay only).
    #[inline(never)]
    fn fill_initial(&self, td: f64, out: &mut [f64]) {
        if let Some(hf) = self.initial {
            hf(td, out);
        }
    }

    /// Whether the delayed time `td` (a right limit when `right`) reads the initial function:
    /// before the start, at the start for a left limit, or before any step is stored.
    #[inline(always)]
    fn reads_initial(&self, td: f64, right: bool) -> bool {
        td < self.t_start || (!right && td <= self.t_start) || self.store.is_empty()
    }

    /// Fills the time derivatives of the delayed states, `x'(ts − τ_j)`, with the sides of
    /// [`DelayHistory::fill`]: the derivative of the stored steps' continuous extensions, and
    /// before the start a difference quotient of the initial function
    /// ([`initial_slope`]). The delayed time is moved by `4ε max(1, |ts|)` towards the side
    /// asked for, so that a breaking point `t_b + τ` whose `(t_b + τ) − τ` rounds an ulp past
    /// the stored step end `t_b` still reads the slope of the side wanted (the slope jumps
    /// there; a value lookup is continuous in z's value almost everywhere and is not moved).
    pub fn fill_slope(&self, ts: f64, tn: f64, out: &mut [f64]) {
        let right = ts <= tn;
        let nudge = 4.0 * f64::EPSILON * ts.abs().max(1.0);
        for ((tau, guess), o) in self
            .delays
            .iter()
            .zip(&self.guesses)
            .zip(out.chunks_exact_mut(self.d))
        {
            let td = if right {
                ts - tau + nudge
            } else {
                ts - tau - nudge
            };
            if self.reads_initial(td, right) {
                match self.initial {
                    Some(hf) => initial_slope(hf, td, self.t_start, o),
                    None => o.iter_mut().for_each(|v| *v = 0.0),
                }
            } else {
                self.store
                    .slope_side_near(td, right, guess, self.aux_only, o);
            }
        }
    }

    /// The smallest delay (∞ without delays).
    pub fn tau_min(&self) -> f64 {
        self.delays.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// The largest delay (0 without delays).
    pub fn tau_max(&self) -> f64 {
        self.delays.iter().copied().fold(0.0, f64::max)
    }
}

/// The derivative of the initial function at `td ≤ t_start` by a second-order difference
/// quotient with `δ = 1e-5 (1 + |td|)` that never reads past `t_start` (where the solution may
/// jump away from the initial function): central, `(h(td + δ) − h(td − δ))/2δ`, or backward,
/// `(3h(td) − 4h(td − δ) + h(td − 2δ))/2δ`, within δ of the start. Error O(δ²). Allocates:
/// only the steps of the first delay interval read it.
fn initial_slope(hf: InitialHistory<'_>, td: f64, t_start: f64, out: &mut [f64]) {
    let delta = 1e-5 * (1.0 + td.abs());
    let d = out.len();
    let at = |t: f64| {
        let mut v = vec![0.0; d];
        hf(t, &mut v);
        v
    };
    if td + delta <= t_start {
        let (a, b) = (at(td + delta), at(td - delta));
        for i in 0..d {
            out[i] = (a[i] - b[i]) / (2.0 * delta);
        }
    } else {
        let (a, b, c) = (at(td), at(td - delta), at(td - 2.0 * delta));
        for i in 0..d {
            out[i] = (3.0 * a[i] - 4.0 * b[i] + c[i]) / (2.0 * delta);
        }
    }
}

/// The breaking points ahead of the solve, in increasing order, and the next one to hit.
pub(crate) struct BreakingPoints {
    points: Vec<f64>,
    next: usize,
    /// Propagation depth after a reset ([`crate::SolverOptions::reset_break_levels`]; by
    /// default order p + 1 of the method).
    levels: usize,
    t_end: f64,
}

impl BreakingPoints {
    /// The breaking points from `t0` up to `t_end`: `levels` deep, or up to the end time when
    /// jumps recur at every multiple of the delays (`neutral`); those of a later reset
    /// ([`BreakingPoints::add_jump`]) `reset_levels` deep. None without delays.
    pub fn new(
        t0: f64,
        t_end: f64,
        delays: &[f64],
        (levels, reset_levels): (usize, usize),
        neutral: bool,
    ) -> Self {
        let mut points = Vec::new();
        if !delays.is_empty() {
            let tau_min = delays.iter().copied().fold(f64::INFINITY, f64::min);
            let depth = if neutral {
                ((t_end - t0) / tau_min).ceil() as usize + 1
            } else {
                levels
            };
            propagate(t0, delays, depth, t_end, &mut points);
        }
        BreakingPoints {
            points,
            next: 0,
            levels: reset_levels,
            t_end,
        }
    }

    /// The end of the next step from `t` at the latest: the next breaking point after `t`, or
    /// the end time.
    pub fn target(&mut self, t: f64) -> f64 {
        while self.next < self.points.len()
            && self.points[self.next] <= t * (1.0 + 4.0 * f64::EPSILON) + 4.0 * f64::EPSILON
        {
            self.next += 1;
        }
        if self.next < self.points.len() {
            self.points[self.next].min(self.t_end)
        } else {
            self.t_end
        }
    }

    /// Adds the breaking points caused by a jump of the solution at `t` (a reset).
    pub fn add_jump(&mut self, t: f64, delays: &[f64]) {
        let mut more = Vec::new();
        propagate(t, delays, self.levels, self.t_end, &mut more);
        // the points already passed are never looked at again; the rest and the new ones are
        // both sorted, so merging them is the stable sort of the two lists one after the other
        let mut points = merge_sorted(&self.points[self.next..], &more);
        points.dedup_by(|a, b| (*a - *b).abs() <= 1e-13 * a.abs().max(1.0));
        self.points = points;
        self.next = self.points.partition_point(|&b| b <= t);
    }
}

/// The merge of two lists sorted by `total_cmp`, taking `a`'s point first at a tie: what a
/// stable sort of `a` followed by `b` gives.
fn merge_sorted(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        if b[j].total_cmp(&a[i]).is_lt() {
            out.push(b[j]);
            j += 1;
        } else {
            out.push(a[i]);
            i += 1;
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
    out
}

/// Appends to `out` the points `t + Σ k_j τ_j` up to `t_end`, `levels` deep, sorted and
/// without duplicates.
fn propagate(t: f64, delays: &[f64], levels: usize, t_end: f64, out: &mut Vec<f64>) {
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

#[cfg(test)]
mod tests {
    use super::merge_sorted;

    /// The merge is the stable sort of the two sorted lists one after the other, bit for bit
    /// (ties, a signed zero, points within the dedup distance, one list running out first).
    #[test]
    fn merging_two_sorted_lists_is_their_stable_sort() {
        let a = [-0.0, 0.25, 0.5, 0.5, 1.0 + 1e-15, 2.0, 7.5];
        let b = [0.0, 0.5, 1.0, 1.75, 2.0];
        for (x, y) in [(&a[..], &b[..]), (&b[..], &a[..]), (&a[..], &[][..])] {
            let mut sorted: Vec<f64> = x.iter().chain(y).copied().collect();
            sorted.sort_by(|p, q| p.total_cmp(q));
            let merged = merge_sorted(x, y);
            let bits = |v: &[f64]| v.iter().map(|p| p.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&merged), bits(&sorted));
        }
    }
}
