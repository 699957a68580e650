//! Dense output: the continuous extensions of the accepted steps and the [`Trajectory`].
//!
//! A step from `t_0` of size `h` is stored as `y_0` and correction vectors `G_1 … G_m`, evaluated
//! at `θ = (t − t_0)/h` by the nested form of Hairer's codes,
//!
//! ```text
//! y(t_0 + θh) = y_0 + θ(G_1 + (1−θ)(G_2 + θ(G_3 + (1−θ)(G_4 + …))))
//! ```
//!
//! (m = 4 for Dopri5, a 4th-order interpolant; m = 7 for DOP853, 7th order). A stored step may
//! end before `t_0 + h` when an event truncated it. Auxiliary components (the algebraic states of
//! a DDAE) are stored as their values at five equally spaced points of the step and their end
//! slopes, evaluated by a degree-6 Hermite–Birkhoff interpolant (module `aux_interpolant`)
//! (C¹ across step ends).

use crate::aux_interpolant::{slope_weights, weighted_sum, weights, AUX_VALUES};
use crate::error::IntegrateError;
use crate::events::EventRecord;
use crate::methods::{by_dim, Method};
use std::cell::Cell;

/// Steps walked from a guessed step before a lookup falls back to the binary search.
const NEAR_STEPS: usize = 8;

/// Evaluates `y_0 + θ(G_1 + (1−θ)(G_2 + …))` for one step's data `[y_0, G_1, …, G_m]`; small
/// dimensions with the interpolants of Dopri5 (m = 4) and DOP853 (m = 7) use unrolled
/// fixed-size loops (the same arithmetic).
#[inline(always)]
pub(crate) fn eval_terms(data: &[f64], n: usize, m: usize, theta: f64, out: &mut [f64]) {
    by_dim!(n, N => match m {
            4 => eval_terms_fixed::<N, 4>(data, theta, out),
            7 => eval_terms_fixed::<N, 7>(data, theta, out),
            _ => eval_terms_general(data, n, m, theta, out),
        },
        _ => eval_terms_general(data, n, m, theta, out))
}

/// An enclosure `[lo, hi]` of component `i` of a step's continuous extension `data = [y_0,
/// G_1, …, G_m]` (n components each) for all θ ∈ [0, 1], and of its end value `y_end`.
///
/// The extension `y(θ) = y_0 + θ(G_1 + (1−θ)(G_2 + θ(G_3 + …)))` is
/// `y_0 + θ G_1 + θ(1−θ) R(θ)` with `|R(θ)| ≤ S = Σ_{j≥2} |G_j|` (every factor θ, 1−θ lies
/// in [0, 1]) and `θ(1−θ) ≤ 1/4`, so it lies within `S/4` of the chord between `y_0` and
/// `y_0 + G_1`; `y_end` (equal to `y_0 + G_1` up to rounding) is included. The enclosure is
/// widened by `1e-12 (|y_0| + |G_1| + S)`, far above the rounding of the evaluation (relative
/// `(2m + 4) ε ≈ 4e-15`) and of θ near the step's ends, so it also holds for the evaluated
/// values ([`eval_terms`]). Costs `m` additions, against `2m` multiply-adds for one evaluation.
#[inline]
pub(crate) fn enclosure(data: &[f64], n: usize, m: usize, i: usize, y_end: f64) -> (f64, f64) {
    let s = match (n, m) {
        (3, 7) => higher_terms_fixed::<3, 7>(data, i),
        (3, 4) => higher_terms_fixed::<3, 4>(data, i),
        (_, 4) => higher_terms::<4>(data, n, i),
        (_, 7) => higher_terms::<7>(data, n, i),
        (n, m) => (2..=m).map(|j| data[j * n + i].abs()).sum(),
    };
    chord_within(data[i], data[n + i], s, y_end)
}

/// [`enclosure`] of every component `i < out.len()` (with end values `y_end[i]`), in one pass
/// over the data for a 3-dimensional step: the same sums in the same order, so the same
/// bounds bit for bit.
#[inline]
pub(crate) fn enclosures(data: &[f64], n: usize, m: usize, y_end: &[f64], out: &mut [(f64, f64)]) {
    match (n, m, out.len()) {
        (3, 7, 3) => enclosures_fixed::<3, 7>(data, y_end, out),
        (3, 4, 3) => enclosures_fixed::<3, 4>(data, y_end, out),
        _ => {
            for (i, o) in out.iter_mut().enumerate() {
                *o = enclosure(data, n, m, i, y_end[i]);
            }
        }
    }
}

/// [`enclosures`] of all `N` components of a step with `M` correction vectors.
#[inline(always)]
fn enclosures_fixed<const N: usize, const M: usize>(
    data: &[f64],
    y_end: &[f64],
    out: &mut [(f64, f64)],
) {
    let data = &data[..(M + 1) * N];
    let (y_end, out) = (&y_end[..N], &mut out[..N]);
    let mut s = [0.0; N];
    for j in 2..=M {
        for i in 0..N {
            s[i] += data[j * N + i].abs();
        }
    }
    for i in 0..N {
        out[i] = chord_within(data[i], data[N + i], s[i], y_end[i]);
    }
}

/// The chord from `y0` to `y0 + g1` (and `y_end`) widened by `S/4` and the rounding margin
/// of [`enclosure`], for higher terms summing to `s = S`.
#[inline(always)]
fn chord_within(y0: f64, g1: f64, s: f64, y_end: f64) -> (f64, f64) {
    let reach = 0.25 * s + 1e-12 * (y0.abs() + g1.abs() + s);
    let lo = y0.min(y0 + g1).min(y_end) - reach;
    let hi = y0.max(y0 + g1).max(y_end) + reach;
    (lo, hi)
}

/// `Σ_{j=2}^{M} |G_j|` of component `i` of a step's data `[y_0, G_1, …, G_M]` (n components
/// each), unrolled for the interpolants of Dopri5 (M = 4) and DOP853 (M = 7).
#[inline(always)]
fn higher_terms<const M: usize>(data: &[f64], n: usize, i: usize) -> f64 {
    let column = &data[i..=M * n + i];
    let mut s = 0.0;
    for j in 2..=M {
        s += column[j * n].abs();
    }
    s
}

/// [`higher_terms`] for dimension `N` (the valve's 3): the same sum in the same order, with
/// the data's length and the component's range known, so without bounds checks.
#[inline(always)]
fn higher_terms_fixed<const N: usize, const M: usize>(data: &[f64], i: usize) -> f64 {
    let data = &data[..(M + 1) * N];
    assert!(i < N, "component {i} of {N}");
    let mut s = 0.0;
    for j in 2..=M {
        s += data[j * N + i].abs();
    }
    s
}

/// [`eval_terms`] for dimension `N` and `M` correction vectors.
#[inline(always)]
fn eval_terms_fixed<const N: usize, const M: usize>(data: &[f64], theta: f64, out: &mut [f64]) {
    let data = &data[..(M + 1) * N];
    let out = &mut out[..N];
    let th1 = 1.0 - theta;
    for i in 0..N {
        let mut acc = data[M * N + i];
        for j in (1..M).rev() {
            // bracket starting with G_{j+1} carries θ when j+1 is odd, 1−θ when even
            let fac = if (j + 1) % 2 == 1 { theta } else { th1 };
            acc = data[j * N + i] + fac * acc;
        }
        out[i] = data[i] + theta * acc;
    }
}

/// Component `i` of [`eval_terms`] alone: the same operations as that component's (each
/// component of the nested form is evaluated on its own), so the same value bit for bit.
#[inline(always)]
pub(crate) fn eval_component(data: &[f64], n: usize, m: usize, theta: f64, i: usize) -> f64 {
    // the valve's sizes as constants: the inlined loop unrolled, without bounds checks
    match (n, m) {
        (3, 7) => nested_component(data, 3, 7, theta, i),
        (3, 4) => nested_component(data, 3, 4, theta, i),
        _ => nested_component(data, n, m, theta, i),
    }
}

/// Component `i` of the nested form of [`eval_terms`] on the data of `n` components and `m`
/// correction vectors.
#[inline(always)]
fn nested_component(data: &[f64], n: usize, m: usize, theta: f64, i: usize) -> f64 {
    let data = &data[..(m + 1) * n];
    assert!(i < n, "component {i} of {n}");
    let th1 = 1.0 - theta;
    let mut acc = data[m * n + i];
    for j in (1..m).rev() {
        let fac = if (j + 1) % 2 == 1 { theta } else { th1 };
        acc = data[j * n + i] + fac * acc;
    }
    data[i] + theta * acc
}

#[inline(always)]
fn eval_terms_general(data: &[f64], n: usize, m: usize, theta: f64, out: &mut [f64]) {
    let th1 = 1.0 - theta;
    for i in 0..n {
        let mut acc = data[m * n + i];
        let mut j = m - 1;
        while j >= 1 {
            // bracket starting with G_{j+1} carries θ when j+1 is odd, 1−θ when even
            let fac = if (j + 1) % 2 == 1 { theta } else { th1 };
            acc = data[j * n + i] + fac * acc;
            j -= 1;
        }
        out[i] = data[i] + theta * acc;
    }
}

/// `d/dθ` of [`eval_terms`]: the nested form differentiated term by term (each bracket's
/// factor θ or 1 − θ has the derivative +1 or −1).
fn eval_terms_slope(data: &[f64], n: usize, m: usize, theta: f64, out: &mut [f64]) {
    let th1 = 1.0 - theta;
    for i in 0..n {
        let mut acc = data[m * n + i];
        let mut slope = 0.0;
        for j in (1..m).rev() {
            let (fac, dfac) = if (j + 1) % 2 == 1 {
                (theta, 1.0)
            } else {
                (th1, -1.0)
            };
            slope = dfac * acc + fac * slope;
            acc = data[j * n + i] + fac * acc;
        }
        out[i] = acc + theta * slope;
    }
}

/// One step's continuous extension `[y_0, G_1, …, G_M, aux values]` at `θ` for dimension `N`,
/// `M` correction vectors and `A` auxiliary components: the arithmetic of [`eval_terms`] and
/// of the auxiliary interpolant with the sizes known.
#[inline(always)]
fn eval_point_fixed<const N: usize, const M: usize, const A: usize>(
    d: &[f64],
    theta: f64,
    out: &mut [f64],
) {
    eval_terms_fixed::<N, M>(d, theta, out);
    if A > 0 {
        let v = &d[(M + 1) * N..(M + 1) * N + AUX_VALUES * A];
        let l = weights(theta);
        for i in 0..A {
            out[N + i] = weighted_sum(&l, v, A, i);
        }
    }
}

/// Evaluates one step's continuous extension `[y_0, G_1, …, G_m]` (n components) and the
/// interpolant of its `aux_values` (`aux` components) at `θ`, into `out` (n + aux).
#[inline(always)]
pub(crate) fn eval_step(
    data: &[f64],
    aux_values: &[f64],
    n: usize,
    m: usize,
    aux: usize,
    theta: f64,
    out: &mut [f64],
) {
    eval_terms(data, n, m, theta, &mut out[..n]);
    let l = weights(theta);
    for i in 0..aux {
        out[n + i] = weighted_sum(&l, aux_values, aux, i);
    }
}

/// One step as stored: start `t0`, size `h`, end `t_end` (before `t0 + h` when an event
/// truncated it), mode, start state `y0` (n), correction vectors `terms` (m·n) and the auxiliary
/// interpolant's values `aux` (7·aux, module `aux_interpolant`).
pub(crate) struct StepData<'s> {
    pub t0: f64,
    pub h: f64,
    pub t_end: f64,
    pub mode: usize,
    pub y0: &'s [f64],
    pub terms: &'s [f64],
    pub aux: &'s [f64],
}

/// The continuous extensions of a sequence of steps, kept in flat vectors.
#[derive(Debug, Clone)]
pub struct DenseStore {
    n: usize,
    m: usize,
    aux: usize,
    t0: Vec<f64>,
    h: Vec<f64>,
    t_end: Vec<f64>,
    mode: Vec<usize>,
    data: Vec<f64>,
}

impl DenseStore {
    pub(crate) fn new(method: Method, n: usize, aux: usize) -> Self {
        DenseStore {
            n,
            m: method.dense_terms(),
            aux,
            t0: Vec::new(),
            h: Vec::new(),
            t_end: Vec::new(),
            mode: Vec::new(),
            data: Vec::new(),
        }
    }

    fn width(&self) -> usize {
        (self.m + 1) * self.n + AUX_VALUES * self.aux
    }

    /// Number of stored steps.
    pub fn len(&self) -> usize {
        self.t0.len()
    }

    /// Whether no step is stored.
    pub fn is_empty(&self) -> bool {
        self.t0.is_empty()
    }

    /// Dimension of an evaluated point (differential plus auxiliary components).
    pub fn dim(&self) -> usize {
        self.n + self.aux
    }

    /// First stored time.
    pub fn t_first(&self) -> f64 {
        self.t0.first().copied().unwrap_or(f64::NAN)
    }

    /// Last stored time.
    pub fn t_last(&self) -> f64 {
        self.t_end.last().copied().unwrap_or(f64::NAN)
    }

    /// Appends a step.
    pub(crate) fn push(&mut self, step: StepData<'_>) {
        self.t0.push(step.t0);
        self.h.push(step.h);
        self.t_end.push(step.t_end);
        self.mode.push(step.mode);
        self.data.extend_from_slice(step.y0);
        self.data.extend_from_slice(step.terms);
        self.data.extend_from_slice(step.aux);
    }

    /// Drops steps that end before `t` (keeping the step containing `t`), in amortised chunks.
    pub(crate) fn prune_before(&mut self, t: f64) {
        let k = self.t_end.partition_point(|&te| te < t);
        if k > 0 && k * 2 >= self.len() && k > 64 {
            let w = self.width();
            self.t0.drain(..k);
            self.h.drain(..k);
            self.t_end.drain(..k);
            self.mode.drain(..k);
            self.data.drain(..k * w);
        }
    }

    /// Index of the step used at time `t`: with `right` the last step starting at or before
    /// `t` (right limit at a jump), otherwise the last starting strictly before `t` (left limit).
    #[inline]
    fn index(&self, t: f64, right: bool) -> usize {
        let k = if right {
            self.t0.partition_point(|&s| s <= t)
        } else {
            self.t0.partition_point(|&s| s < t)
        };
        k.saturating_sub(1)
    }

    /// Evaluates the stored solution at `t` into `out` (length [`DenseStore::dim`]); `right`
    /// chooses the right limit at a jump. Times slightly beyond the last step extrapolate it.
    #[inline]
    pub(crate) fn eval_side(&self, t: f64, right: bool, out: &mut [f64]) {
        let k = self.index(t, right);
        self.eval_in(k, t, out);
    }

    /// [`DenseStore::eval_side`] with the index of a nearby earlier lookup as a guess (updated):
    /// two comparisons when `t` lies in the guessed step or the next, a binary search otherwise;
    /// the same step, so the same value, as [`DenseStore::eval_side`].
    #[inline]
    pub(crate) fn eval_side_near(&self, t: f64, right: bool, guess: &Cell<usize>, out: &mut [f64]) {
        let k = self.index_near(t, right, guess.get());
        guess.set(k);
        self.eval_in(k, t, out);
    }

    /// [`DenseStore::eval_side_near`] for the auxiliary components only: `out[n..]` gets the
    /// same values, the differential slots `out[..n]` NaN (a caller that reads none of them).
    /// Inlined into the delayed lookup of the stages (one call fewer per lookup).
    #[inline(always)]
    pub(crate) fn eval_aux_side_near(
        &self,
        t: f64,
        right: bool,
        guess: &Cell<usize>,
        out: &mut [f64],
    ) {
        let k = self.index_near(t, right, guess.get());
        guess.set(k);
        let (n, w, aux) = (self.n, self.width(), self.aux);
        let base = k * w + (self.m + 1) * n;
        let values = &self.data[base..base + AUX_VALUES * aux];
        let l = weights((t - self.t0[k]) / self.h[k]);
        if let [y1, y2, y3] = &mut out[..n] {
            // three differential slots (the pipe's valve): no loop
            (*y1, *y2, *y3) = (f64::NAN, f64::NAN, f64::NAN);
        } else {
            out[..n].iter_mut().for_each(|v| *v = f64::NAN);
        }
        if aux == 1 {
            // one algebraic component (the pipe's flow): the sizes known, no bounds checks
            out[n] = weighted_sum(&l, &values[..AUX_VALUES], 1, 0);
        } else {
            for i in 0..aux {
                out[n + i] = weighted_sum(&l, values, aux, i);
            }
        }
    }

    /// [`DenseStore::index`] found from `guess` by a short walk (the last step starting before
    /// `t`: forward while the next step starts before `t`, backward while this one does not),
    /// by the binary search when `t` is more than [`NEAR_STEPS`] steps away; the same step.
    #[inline(always)]
    fn index_near(&self, t: f64, right: bool, guess: usize) -> usize {
        let before = |s: f64| if right { s <= t } else { s < t };
        let len = self.t0.len();
        if guess >= len {
            return self.index(t, right);
        }
        let mut k = guess;
        if before(self.t0[k]) {
            for _ in 0..NEAR_STEPS {
                if k + 1 == len || !before(self.t0[k + 1]) {
                    return k;
                }
                k += 1;
            }
        } else {
            for _ in 0..NEAR_STEPS {
                if k == 0 {
                    return 0;
                }
                k -= 1;
                if before(self.t0[k]) {
                    return k;
                }
            }
        }
        self.index(t, right)
    }

    #[inline]
    fn eval_in(&self, k: usize, t: f64, out: &mut [f64]) {
        let w = self.width();
        let d = &self.data[k * w..(k + 1) * w];
        let theta = (t - self.t0[k]) / self.h[k];
        by_dim!(self.n, N => match (self.m, self.aux) {
                (4, 0) => eval_point_fixed::<N, 4, 0>(d, theta, out),
                (4, 1) => eval_point_fixed::<N, 4, 1>(d, theta, out),
                (7, 0) => eval_point_fixed::<N, 7, 0>(d, theta, out),
                (7, 1) => eval_point_fixed::<N, 7, 1>(d, theta, out),
                _ => self.eval_general(d, theta, out),
            },
            _ => self.eval_general(d, theta, out))
    }

    /// The step data `d` at `θ` for any sizes (kept out of line: the fixed sizes are the
    /// common case, and its index arithmetic would otherwise be set up at every lookup).
    #[inline(never)]
    fn eval_general(&self, d: &[f64], theta: f64, out: &mut [f64]) {
        let base = (self.m + 1) * self.n;
        eval_terms(d, self.n, self.m, theta, &mut out[..self.n]);
        let l = weights(theta);
        for i in 0..self.aux {
            out[self.n + i] = weighted_sum(&l, &d[base..], self.aux, i);
        }
    }

    /// The time derivative of the stored solution at `t` into `out` (length
    /// [`DenseStore::dim`]), in the step [`DenseStore::eval_side_near`] would use: the
    /// derivative of the step's continuous extension and of the auxiliary interpolant.
    /// With `aux_only` the differential slots get NaN, as in [`DenseStore::eval_aux_side_near`].
    pub(crate) fn slope_side_near(
        &self,
        t: f64,
        right: bool,
        guess: &Cell<usize>,
        aux_only: bool,
        out: &mut [f64],
    ) {
        let k = self.index_near(t, right, guess.get());
        guess.set(k);
        let (n, w, h) = (self.n, self.width(), self.h[k]);
        let d = &self.data[k * w..(k + 1) * w];
        let theta = (t - self.t0[k]) / h;
        if aux_only {
            out[..n].iter_mut().for_each(|v| *v = f64::NAN);
        } else {
            eval_terms_slope(d, n, self.m, theta, &mut out[..n]);
        }
        let l = slope_weights(theta);
        let base = (self.m + 1) * n;
        for i in 0..self.aux {
            out[n + i] = weighted_sum(&l, &d[base..], self.aux, i);
        }
        out.iter_mut().take(n + self.aux).for_each(|v| *v /= h);
    }

    /// Mode of the step used at `t` (right limit).
    pub fn mode_at(&self, t: f64) -> usize {
        self.mode.get(self.index(t, true)).copied().unwrap_or(0)
    }

    /// Evaluates at `t` (right limit at jumps); errors outside the stored interval.
    pub fn eval(&self, t: f64, out: &mut [f64]) -> Result<(), IntegrateError> {
        let (a, b) = (self.t_first(), self.t_last());
        if self.is_empty() || !(t >= a && t <= b) {
            return Err(IntegrateError::OutOfRange {
                t,
                t_start: a,
                t_end: b,
            });
        }
        self.eval_side(t, true, out);
        Ok(())
    }

    /// The stored step boundaries `(t0, t_end, mode)`.
    pub fn steps(&self) -> impl Iterator<Item = (f64, f64, usize)> + '_ {
        (0..self.len()).map(|k| (self.t0[k], self.t_end[k], self.mode[k]))
    }
}

/// Counts reported by every solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    /// Right-hand-side evaluations (every stage, including dense-output stages).
    pub rhs_evals: u64,
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Events that fired (crossings located and acted on).
    pub events: u64,
    /// Accumulation (Zeno) points resolved.
    pub accumulations: u64,
    /// Shallow crossings found only by the dip test (both step ends on the same side).
    pub dips_found: u64,
    /// Algebraic solves (DDAE stages and interpolation nodes).
    pub algebraic_solves: u64,
    /// Jacobian evaluations, each followed by one LU factorisation (stiff method only).
    pub jacobians: u64,
    /// Event tests left out on accepted steps because the event is a level crossing
    /// ([`prv_model::Hybrid::event_component`]) whose component provably keeps its side of
    /// the level on the whole step.
    pub event_tests_skipped: u64,
}

/// Why an integration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// The end time was reached.
    Completed,
    /// An event with [`crate::EventAction::Stop`] fired.
    EventStop,
    /// The observer asked to stop.
    ObserverStop,
}

/// The result of a solve: final state, events, statistics, and (if stored) the dense solution.
#[derive(Debug, Clone)]
pub struct Trajectory {
    /// The method used.
    pub method: Method,
    /// Start time.
    pub t_start: f64,
    /// Final time reached.
    pub t_final: f64,
    /// Final state (differential components, then auxiliary ones for a DDAE).
    pub x_final: Vec<f64>,
    /// Final mode (0 for non-hybrid systems).
    pub mode_final: usize,
    /// Events in order of occurrence.
    pub events: Vec<EventRecord>,
    /// Solver statistics.
    pub stats: Stats,
    /// Why the solve ended.
    pub termination: Termination,
    /// Accepted step end times (including `t_start`), if [`crate::Storage::Steps`] or
    /// [`crate::Storage::Dense`].
    pub times: Vec<f64>,
    /// States at [`Trajectory::times`], flattened, if stored.
    pub states: Vec<f64>,
    /// The continuous solution, if [`crate::Storage::Dense`].
    pub dense: Option<DenseStore>,
}

impl Trajectory {
    /// Dimension of a state.
    pub fn dim(&self) -> usize {
        self.x_final.len()
    }

    /// Dense evaluation at any time of the solve (right limit at a jump).
    pub fn eval(&self, t: f64, out: &mut [f64]) -> Result<(), IntegrateError> {
        match &self.dense {
            Some(d) => d.eval(t, out),
            None => Err(IntegrateError::OutOfRange {
                t,
                t_start: self.t_start,
                t_end: self.t_start,
            }),
        }
    }

    /// Dense evaluation returning a new vector.
    pub fn at(&self, t: f64) -> Result<Vec<f64>, IntegrateError> {
        let mut v = vec![0.0; self.dim()];
        self.eval(t, &mut v)?;
        Ok(v)
    }

    /// The stored state at step `i`.
    pub fn state(&self, i: usize) -> &[f64] {
        let d = self.dim();
        &self.states[i * d..(i + 1) * d]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A store of `steps` steps of varying sizes with data that are not round numbers.
    fn store(method: Method, n: usize, aux: usize, steps: usize) -> DenseStore {
        let mut s = DenseStore::new(method, n, aux);
        let m = method.dense_terms();
        let mut t = 0.0;
        for k in 0..steps {
            let h = 0.1 + 0.05 * ((k * 7 % 5) as f64);
            let val = |i: usize| ((k * 31 + i * 17) as f64 * 0.37).sin();
            let y0: Vec<f64> = (0..n).map(val).collect();
            let terms: Vec<f64> = (0..m * n).map(|i| val(i + 100)).collect();
            let nodes: Vec<f64> = (0..AUX_VALUES * aux).map(|i| val(i + 200)).collect();
            s.push(StepData {
                t0: t,
                h,
                t_end: t + h,
                mode: 0,
                y0: &y0,
                terms: &terms,
                aux: &nodes,
            });
            t += h;
        }
        s
    }

    const SIZES: [(Method, usize, usize); 7] = [
        (Method::Dop853, 3, 1),
        (Method::Dopri5, 3, 1),
        (Method::Dop853, 4, 0),
        (Method::Dopri5, 2, 0),
        (Method::Dopri5, 1, 1),
        (Method::Rosenbrock23, 3, 1),
        (Method::Dop853, 6, 2),
    ];

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn lookups_from_a_guess_find_the_step_of_the_binary_search() {
        for (method, n, aux) in SIZES {
            let s = store(method, n, aux, 40);
            let (a, b) = (s.t_first(), s.t_last());
            let mut times: Vec<f64> = (0..=400)
                .map(|i| a - 0.05 + (b - a + 0.1) * i as f64 / 400.0)
                .collect();
            times.extend(s.steps().map(|(t0, _, _)| t0));
            let (mut want, mut got) = (vec![0.0; s.dim()], vec![0.0; s.dim()]);
            for t in times {
                for right in [true, false] {
                    s.eval_side(t, right, &mut want);
                    for g in [0, 1, 3, 17, 38, 39, 40, 1000] {
                        let guess = Cell::new(g);
                        s.eval_side_near(t, right, &guess, &mut got);
                        assert_eq!(guess.get(), s.index(t, right), "t = {t}, guess {g}");
                        assert_eq!(bits(&got), bits(&want), "t = {t}, guess {g}");
                    }
                }
            }
        }
    }

    #[test]
    fn auxiliary_lookups_give_the_auxiliary_values_of_the_full_lookup() {
        for (method, n, aux) in SIZES.into_iter().filter(|s| s.2 > 0) {
            let s = store(method, n, aux, 40);
            let (a, b) = (s.t_first(), s.t_last());
            let (mut full, mut part) = (vec![0.0; s.dim()], vec![0.0; s.dim()]);
            let (mut full_slope, mut part_slope) = (vec![0.0; s.dim()], vec![0.0; s.dim()]);
            for i in 0..=300 {
                let t = a + (b - a) * i as f64 / 300.0;
                for right in [true, false] {
                    let guess = Cell::new(i % 37);
                    s.eval_side_near(t, right, &guess, &mut full);
                    s.slope_side_near(t, right, &guess, false, &mut full_slope);
                    let guess = Cell::new(0);
                    s.eval_aux_side_near(t, right, &guess, &mut part);
                    s.slope_side_near(t, right, &guess, true, &mut part_slope);
                    assert_eq!(bits(&part[n..]), bits(&full[n..]), "{method:?} t = {t}");
                    assert_eq!(bits(&part_slope[n..]), bits(&full_slope[n..]));
                    assert!(part[..n].iter().chain(&part_slope[..n]).all(|v| v.is_nan()));
                }
            }
        }
    }

    /// A component evaluated alone (`eval_component`, what the event test of a level crossing
    /// evaluates) is the one `eval_terms` gives, bit for bit, for the fixed and the general
    /// sizes.
    #[test]
    fn one_component_evaluates_as_in_the_whole_state() {
        let mut state = 5u64;
        for n in 1..=5 {
            for m in [2usize, 4, 7] {
                let data: Vec<f64> = (0..(m + 1) * n)
                    .map(|_| crate::test_support::lcg(&mut state))
                    .collect();
                let mut out = vec![0.0; n];
                for k in 0..=40 {
                    let theta = k as f64 / 36.0 - 0.05;
                    eval_terms(&data, n, m, theta, &mut out);
                    for (i, v) in out.iter().enumerate() {
                        let one = eval_component(&data, n, m, theta, i);
                        assert_eq!(one.to_bits(), v.to_bits(), "n {n}, m {m}, θ {theta}");
                    }
                }
            }
        }
    }

    #[test]
    fn fixed_size_kernels_round_as_the_general_evaluation() {
        for (method, n, aux) in SIZES {
            let s = store(method, n, aux, 12);
            let w = s.width();
            let (mut fixed, mut general) = (vec![0.0; s.dim()], vec![0.0; s.dim()]);
            for k in 0..s.len() {
                for i in 0..=20 {
                    let t = s.t0[k] + s.h[k] * (i as f64 / 20.0 - 0.1);
                    s.eval_in(k, t, &mut fixed);
                    let theta = (t - s.t0[k]) / s.h[k];
                    s.eval_general(&s.data[k * w..(k + 1) * w], theta, &mut general);
                    assert_eq!(bits(&fixed), bits(&general), "{method:?} n = {n}, t = {t}");
                }
            }
        }
    }

    #[test]
    fn slopes_are_the_derivatives_of_the_stored_steps() {
        for (method, n, aux) in SIZES {
            let s = store(method, n, aux, 12);
            let guess = Cell::new(0);
            let (mut slope, mut a, mut b) =
                (vec![0.0; s.dim()], vec![0.0; s.dim()], vec![0.0; s.dim()]);
            for k in 0..s.len() {
                for i in 1..10 {
                    let (t, e) = (s.t0[k] + s.h[k] * i as f64 / 10.0, 1e-6 * s.h[k]);
                    s.slope_side_near(t, true, &guess, false, &mut slope);
                    s.eval_side(t + e, true, &mut a);
                    s.eval_side(t - e, true, &mut b);
                    for c in 0..s.dim() {
                        let diff = (a[c] - b[c]) / (2.0 * e);
                        let tol = 1e-6 * (1.0 + diff.abs());
                        assert!(
                            (slope[c] - diff).abs() < tol,
                            "{method:?} {c}: {} {diff}",
                            slope[c]
                        );
                    }
                }
            }
        }
    }
}
