//! Event detection and location on the dense output.
//!
//! An event function `h(t) = h_k(x(t))` of the current mode fires when it crosses zero in its
//! [`Crossing`] direction. Orienting it as `u = ±h` (`+` for falling, `−` for rising), a firing
//! is a passage of `u` from `> 0` to `≤ 0`. On every accepted step the engine
//!
//! 1. samples `u` on the continuous extension at `M + 1` equally spaced points
//!    ([`EventOptions::samples`] = M),
//! 2. **dip test**: at every sampled local minimum with `u > 0` (and at the step ends when a
//!    one-sided difference shows `u` turning), minimises `u` on the neighbouring sample
//!    interval by golden-section search, stopping as soon as a value `≤ 0` appears; likewise a
//!    local maximum with `u ≤ 0` is maximised (an excursion that arms and fires the event inside
//!    one sample interval, e.g. a very short rebound after an impact). A shallow crossing whose
//!    function dips below zero and comes back within one step is therefore found although both
//!    step ends have the same sign.
//! 3. takes the first bracket `u(a) > 0 ≥ u(b)` and locates the root by the Illinois variant of
//!    regula falsi (Dowell & Jarratt 1971) until the bracket is narrower than
//!    [`EventOptions::time_tol`]; the event time is the secant root of the final bracket. The
//!    event that fired counts as zero at the start of the next step, so it cannot fire twice.

use crate::dense::enclosure;
use crate::error::IntegrateError;
use prv_model::Crossing;

/// What an event does when it fires.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventAction {
    /// End the integration at the event.
    Stop,
    /// Record the event and continue unchanged.
    Record,
    /// Apply the system's reset map (hybrid systems; for plain events this is `Record`).
    Reset,
}

/// How an event record came about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventKind {
    /// A located zero crossing.
    Crossing,
    /// The limit of an accumulating (Zeno) sequence of crossings: the system's
    /// [`prv_model::Hybrid::accumulation`] was applied.
    Accumulation,
}

/// One fired event.
#[derive(Debug, Clone, PartialEq)]
pub struct EventRecord {
    /// Event time.
    pub t: f64,
    /// Index of the event in the mode's event list.
    pub event: usize,
    /// Event name.
    pub name: &'static str,
    /// Mode before the event.
    pub mode_before: usize,
    /// Mode after the event.
    pub mode_after: usize,
    /// Crossing or accumulation.
    pub kind: EventKind,
    /// The action applied.
    pub action: EventAction,
    /// State just before the event.
    pub x_before: Vec<f64>,
    /// State just after the event (after the reset map).
    pub x_after: Vec<f64>,
    /// Whether the crossing was found only by the dip test (same sign at both step ends).
    pub shallow: bool,
}

/// The rule that ends a Zeno sequence.
///
/// After each firing of a resetting event, the intervals `d_k = t_k − t_{k−1}` between the last
/// [`ZenoRule::window`] firings of the same event in the same mode are examined. When their
/// ratios `r_k = d_k / d_{k−1}` agree to [`ZenoRule::ratio_tol`] (relative) with `0 < r < 1`, the
/// sequence is taken as geometric with limit `t_∞ = t_k + d_k r/(1 − r)`. If the remaining time
/// `t_∞ − t_k` is below [`ZenoRule::horizon`], the engine integrates the current mode across
/// `[t_k, t_∞]` with events suspended (one step) and calls [`prv_model::Hybrid::accumulation`]
/// there. Independently, an interval below [`ZenoRule::min_interval`] triggers the accumulation
/// at once, so the solver never stalls. If the system has no accumulation rule the solve ends
/// with [`IntegrateError::Zeno`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZenoRule {
    /// Number of firings examined (≥ 4: three intervals, two ratios).
    pub window: usize,
    /// Relative agreement required between consecutive ratios.
    pub ratio_tol: f64,
    /// Largest remaining time to the accumulation point that is jumped over.
    pub horizon: f64,
    /// An interval between firings below this triggers the accumulation unconditionally.
    pub min_interval: f64,
}

impl Default for ZenoRule {
    fn default() -> Self {
        ZenoRule {
            window: 4,
            ratio_tol: 1e-3,
            horizon: 1e-6,
            min_interval: 1e-11,
        }
    }
}

/// Options of the event engine.
#[derive(Debug, Clone, PartialEq)]
pub struct EventOptions {
    /// Absolute tolerance of the located event time (the bracket width at termination).
    pub time_tol: f64,
    /// Number M of sample intervals per step for the dip test (1 ≤ M ≤ [`MAX_SAMPLES`]; 4 by
    /// default).
    pub samples: usize,
    /// Maximum number of events before [`IntegrateError::TooManyEvents`].
    pub max_events: usize,
    /// The accumulation rule.
    pub zeno: ZenoRule,
    /// Per-event-name overrides of the action (default: [`EventAction::Reset`] for hybrid
    /// systems).
    pub actions: Vec<(&'static str, EventAction)>,
}

impl Default for EventOptions {
    fn default() -> Self {
        EventOptions {
            time_tol: 1e-12,
            samples: 4,
            max_events: 10_000_000,
            zeno: ZenoRule::default(),
            actions: Vec::new(),
        }
    }
}

impl EventOptions {
    pub(crate) fn action_for(&self, name: &str, default: EventAction) -> EventAction {
        self.actions
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, a)| *a)
            .unwrap_or(default)
    }
}

/// Largest number of sample intervals per step ([`EventOptions::samples`] is capped here).
pub const MAX_SAMPLES: usize = 32;

/// A bracket `[t_left, t_right]` with `u(t_left) > 0 ≥ u(t_right)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bracket {
    pub t_left: f64,
    pub u_left: f64,
    pub t_right: f64,
    pub u_right: f64,
    pub by_dip: bool,
    pub sign: f64,
}

const INV_PHI: f64 = 0.618_033_988_749_894_9;

/// Golden-section search for an extremum of `s·u` (`s = 1` minimum, `s = −1` maximum) on
/// `[a, b]`, stopping early once `u` reaches the other side of zero. Returns `(t, u)`.
fn golden<G: FnMut(f64) -> f64>(u: &mut G, mut a: f64, mut b: f64, s: f64) -> (f64, f64) {
    let hit = |v: f64| if s > 0.0 { v <= 0.0 } else { v > 0.0 };
    let mut c = b - INV_PHI * (b - a);
    let mut d = a + INV_PHI * (b - a);
    let mut fc = u(c);
    if hit(fc) {
        return (c, fc);
    }
    let mut fd = u(d);
    if hit(fd) {
        return (d, fd);
    }
    for _ in 0..80 {
        if (b - a).abs() <= 1e-13 * (1.0 + a.abs().max(b.abs())) {
            break;
        }
        if s * fc < s * fd {
            b = d;
            d = c;
            fd = fc;
            c = b - INV_PHI * (b - a);
            fc = u(c);
            if hit(fc) {
                return (c, fc);
            }
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + INV_PHI * (b - a);
            fd = u(d);
            if hit(fd) {
                return (d, fd);
            }
        }
    }
    if s * fc < s * fd {
        (c, fc)
    } else {
        (d, fd)
    }
}

/// Whether component `i` of a step's continuous extension `data = [y_0, G_1, …, G_m]` (n
/// components each, the nested form of `crate::dense`), whose end value is `y_end`, stays
/// strictly on one side of the level `c` for all θ ∈ [0, 1]: its enclosure
/// (`crate::dense::enclosure`, the chord within a quarter of the higher terms) lies on one
/// side of `c` with a margin of `1e-12 |c|` for the rounding of the event function `y_i − c`.
/// Then every evaluation of the event function on the step has the sign of its ends, and
/// [`detect`] finds no bracket in any direction.
pub(crate) fn keeps_sign(data: &[f64], n: usize, m: usize, i: usize, y_end: f64, c: f64) -> bool {
    let (lo, hi) = enclosure(data, n, m, i, y_end);
    let margin = 1e-12 * c.abs();
    lo - c > margin || hi - c < -margin
}

/// Sample intervals up to which [`detect`] works in small buffers (the default is 4).
const FEW_SAMPLES: usize = 8;

/// Finds the first bracket of a firing of the event with raw values `g(t)` on `[t0, t1]`.
/// `g0 = g(t0)` and `g1 = g(t1)` are given; `m` is the number of sample intervals.
#[inline]
pub(crate) fn detect<G: FnMut(f64) -> f64>(
    g: &mut G,
    dir: Crossing,
    t0: f64,
    t1: f64,
    g0: f64,
    g1: f64,
    m: usize,
) -> Option<Bracket> {
    let m = m.clamp(1, MAX_SAMPLES);
    if m <= FEW_SAMPLES {
        detect_in::<G, { FEW_SAMPLES + 2 }, { 2 * FEW_SAMPLES + 3 }>(g, dir, (t0, t1), (g0, g1), m)
    } else {
        detect_in::<G, { MAX_SAMPLES + 2 }, { 2 * MAX_SAMPLES + 3 }>(g, dir, (t0, t1), (g0, g1), m)
    }
}

/// [`detect`] with buffers for up to `L − 2 ≥ m` sample intervals (`P = 2L − 1` points with
/// the extrema): fixed-size, so no allocation per step, and small for the usual `m` (zeroing
/// buffers for [`MAX_SAMPLES`] on every step cost about as much as the samples).
#[inline(always)]
fn detect_in<G: FnMut(f64) -> f64, const L: usize, const P: usize>(
    g: &mut G,
    dir: Crossing,
    (t0, t1): (f64, f64),
    (g0, g1): (f64, f64),
    m: usize,
) -> Option<Bracket> {
    let h = t1 - t0;
    let mut ts = [0.0; L];
    let mut us = [0.0; L];
    ts[0] = t0;
    us[0] = g0;
    for j in 1..m {
        let t = t0 + h * (j as f64) / (m as f64);
        ts[j] = t;
        us[j] = g(t);
    }
    ts[m] = t1;
    us[m] = g1;
    let sign = match dir {
        Crossing::Falling => 1.0,
        Crossing::Rising => -1.0,
        Crossing::Either => match us[..=m].iter().find(|v| **v != 0.0) {
            Some(v) if *v > 0.0 => 1.0,
            Some(_) => -1.0,
            None => return None,
        },
    };
    for v in us[..=m].iter_mut() {
        *v *= sign;
    }
    let mut u = |t: f64| sign * g(t);
    let mut extra = [(0.0, 0.0); L];
    let mut ne = 0usize;
    let eps_t = h * 1e-7;
    // interior sampled extrema
    for j in 1..m {
        let (a, b, c) = (us[j - 1], us[j], us[j + 1]);
        if b > 0.0 && b <= a && b <= c {
            extra[ne] = golden(&mut u, ts[j - 1], ts[j + 1], 1.0);
            ne += 1;
        } else if b <= 0.0 && b >= a && b >= c {
            extra[ne] = golden(&mut u, ts[j - 1], ts[j + 1], -1.0);
            ne += 1;
        }
    }
    // start of the step
    if us[0] > 0.0 && us[1] > 0.0 && us[1] >= us[0] {
        if u(t0 + eps_t) < us[0] {
            extra[ne] = golden(&mut u, t0, ts[1], 1.0);
            ne += 1;
        }
    } else if us[0] <= 0.0 && us[1] <= 0.0 && us[1] <= us[0] && u(t0 + eps_t) > us[0] {
        extra[ne] = golden(&mut u, t0, ts[1], -1.0);
        ne += 1;
    }
    // end of the step
    if us[m] > 0.0 && us[m - 1] > 0.0 && us[m] <= us[m - 1] {
        if u(t1 - eps_t) < us[m] {
            extra[ne] = golden(&mut u, ts[m - 1], t1, 1.0);
            ne += 1;
        }
    } else if us[m] <= 0.0 && us[m - 1] <= 0.0 && us[m] >= us[m - 1] && u(t1 - eps_t) > us[m] {
        extra[ne] = golden(&mut u, ts[m - 1], t1, -1.0);
        ne += 1;
    }
    let same_ends = us_first_last_same(us[0], us[m]);
    let bracket = |ta: f64, ua: f64, tb: f64, ub: f64, dip: bool| Bracket {
        t_left: ta,
        u_left: ua,
        t_right: tb,
        u_right: ub,
        by_dip: dip && same_ends,
        sign,
    };
    if ne == 0 {
        // common case: only the samples
        for j in 0..m {
            if us[j] > 0.0 && us[j + 1] <= 0.0 {
                return Some(bracket(ts[j], us[j], ts[j + 1], us[j + 1], false));
            }
        }
        return None;
    }
    let mut pts = [(0.0, 0.0, false); P];
    for j in 0..=m {
        pts[j] = (ts[j], us[j], false);
    }
    for (k, (t, v)) in extra[..ne].iter().enumerate() {
        pts[m + 1 + k] = (*t, *v, true);
    }
    let np = m + 1 + ne;
    pts[..np].sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    for w in pts[..np].windows(2) {
        let (ta, ua, da) = w[0];
        let (tb, ub, db) = w[1];
        if ua > 0.0 && ub <= 0.0 {
            return Some(bracket(ta, ua, tb, ub, da || db));
        }
    }
    None
}

fn us_first_last_same(a: f64, b: f64) -> bool {
    (a > 0.0 && b > 0.0) || (a <= 0.0 && b <= 0.0)
}

/// Locates the crossing in a bracket by the Illinois method until the bracket is narrower than
/// `tol`; returns the secant root of the final bracket.
pub(crate) fn locate<G: FnMut(f64) -> f64>(
    g: &mut G,
    br: Bracket,
    tol: f64,
    name: &'static str,
) -> Result<f64, IntegrateError> {
    let s = br.sign;
    let (mut a, mut fa) = (br.t_left, br.u_left);
    let (mut b, mut fb) = (br.t_right, br.u_right);
    let mut side = 0i32;
    for _ in 0..200 {
        let tol_here = tol.max(4.0 * f64::EPSILON * a.abs().max(b.abs()));
        if (b - a).abs() <= tol_here {
            // final secant estimate inside the bracket (superlinear, so far below `tol`)
            let c = if fa != fb {
                a - fa * (b - a) / (fb - fa)
            } else {
                b
            };
            return Ok(if c >= a && c <= b { c } else { b });
        }
        let mut c = if fa != fb {
            b - fb * (b - a) / (fb - fa)
        } else {
            0.5 * (a + b)
        };
        // keep c strictly inside, away from the ends by a fraction of the tolerance
        let lo = a + 0.5 * tol_here;
        let hi = b - 0.5 * tol_here;
        if !(c > lo && c < hi) {
            c = 0.5 * (a + b);
        }
        let fc = s * g(c);
        if !fc.is_finite() {
            return Err(IntegrateError::EventLocation {
                event: name,
                t_left: a,
                t_right: b,
            });
        }
        if fc > 0.0 {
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
    Err(IntegrateError::EventLocation {
        event: name,
        t_left: a,
        t_right: b,
    })
}

#[cfg(test)]
mod tests {
    use super::keeps_sign;
    use crate::dense::eval_terms;
    use crate::test_support::lcg;

    /// Whenever the bound says the level is not reached, the continuous extension evaluated
    /// on a fine grid of θ (and at the ends) keeps the sign of its ends; the bound is not
    /// vacuous (it holds on a good share of the cases, including ones with curvature) and it
    /// fails where the extension crosses the level.
    #[test]
    fn keeps_sign_holds_on_the_whole_continuous_extension() {
        let (n, i) = (3, 1);
        let mut state = 7u64;
        let (mut certified, mut crossing) = (0, 0);
        for m in [4usize, 7] {
            for case in 0..4000 {
                // level, start, chord and higher terms on scales that put some cases near
                // the level and some far from it
                let c = 0.5 * lcg(&mut state);
                let mut data = vec![0.0; (m + 1) * n];
                for v in data.iter_mut() {
                    *v = lcg(&mut state);
                }
                let scale = [1.0, 0.1, 0.01, 1e-4][case % 4];
                for j in 2..=m {
                    data[j * n + i] *= scale;
                }
                let mut end = vec![0.0; n];
                eval_terms(&data, n, m, 1.0, &mut end);
                let says = keeps_sign(&data, n, m, i, end[i], c);
                let mut out = vec![0.0; n];
                let mut signs = [false, false];
                for k in 0..=2000 {
                    eval_terms(&data, n, m, k as f64 / 2000.0, &mut out);
                    signs[usize::from(out[i] - c > 0.0)] = true;
                }
                if says {
                    certified += 1;
                    assert!(
                        !(signs[0] && signs[1]),
                        "m = {m}, case {case}: {data:?}, c = {c}"
                    );
                }
                if signs[0] && signs[1] {
                    crossing += 1;
                    assert!(!says);
                }
            }
        }
        assert!(certified > 2000 && crossing > 500, "{certified} {crossing}");
    }

    /// The bound is attained: `1 − 4θ(1 − θ)` has its minimum 0 at θ = 1/2 exactly `S/4`
    /// below its chord, so a level just under the minimum is certified and the levels at and
    /// just above it are not.
    #[test]
    fn keeps_sign_is_tight_where_the_curvature_bound_is_attained() {
        // y(θ) = 1 + θ(0 + (1 − θ)(−4)) = 1 − 4θ(1 − θ)
        let n = 1;
        let touching = [1.0, 0.0, -4.0, 0.0, 0.0];
        assert!(!keeps_sign(&touching, n, 4, 0, 1.0, 0.0));
        assert!(!keeps_sign(&touching, n, 4, 0, 1.0, 1e-9));
        assert!(keeps_sign(&touching, n, 4, 0, 1.0, -1e-9));
        // below the level everywhere
        assert!(keeps_sign(&[-1.0, 0.5, 0.3, 0.0, 0.0], n, 4, 0, -0.5, 0.0));
    }
}
