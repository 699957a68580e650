//! What a caller sees of a running solve: every accepted step ([`StepView`], with its
//! continuous extension) and every event, and whether to go on ([`Control`]).

use crate::dense::{enclosure, enclosures, eval_terms};
use crate::events::EventRecord;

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
    pub(crate) n: usize,
    pub(crate) m: usize,
    pub(crate) h: f64,
    pub(crate) data: &'a [f64],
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

    /// An enclosure `[lo, hi]` of component `i` of what [`StepView::eval`] returns anywhere on
    /// the step (`t ∈ [t0, t1]`), and of the end state `x1[i]`: the chord's range widened by a
    /// quarter of the higher terms and a rounding margin (`crate::dense::enclosure`, the bound
    /// the event test's skip uses); without a continuous extension (the linear fallback) the
    /// chord's range with that margin.
    #[inline]
    pub fn enclosure(&self, i: usize) -> (f64, f64) {
        if self.data.is_empty() {
            let chord = [self.x0[i], self.x1[i] - self.x0[i]];
            enclosure(&chord, 1, 1, 0, self.x1[i])
        } else {
            enclosure(self.data, self.n, self.m, i, self.x1[i])
        }
    }

    /// [`StepView::enclosure`] of the components `0..out.len()` (at most the dimension), in
    /// one pass for a 3-dimensional step (the same bounds bit for bit).
    #[inline]
    pub fn enclosures(&self, out: &mut [(f64, f64)]) {
        if self.data.is_empty() {
            for (i, o) in out.iter_mut().enumerate() {
                *o = self.enclosure(i);
            }
        } else {
            enclosures(self.data, self.n, self.m, &self.x1[..out.len()], out);
        }
    }

    /// Whether [`StepView::eval`] uses the continuous extension (always, unless the observer
    /// declined it with [`Observer::wants_dense`] on a solve that needs none).
    pub fn has_dense(&self) -> bool {
        !self.data.is_empty()
    }
}

/// Receives every accepted step and every event of a solve, so long runs can be processed
/// without storing them ([`crate::Storage::None`]).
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

#[cfg(test)]
mod tests {
    use super::StepView;
    use crate::test_support::lcg;

    /// Every evaluation of the continuous extension on a 1 001-point grid of the step lies in
    /// the enclosure, for Dopri5's and DOP853's interpolants with higher terms on several
    /// scales; without higher terms the enclosure is the chord's range up to the rounding
    /// margin, and a quadratic bulge `θ(1−θ)` reaches the quarter of `S` the bound allows;
    /// [`StepView::enclosures`] gives every component's bounds bit for bit.
    #[test]
    fn the_enclosure_holds_on_the_whole_step_and_is_tight_for_a_chord() {
        let (n, t0, h) = (3, 2.5, 0.125);
        let mut state = 11u64;
        for m in [4usize, 7] {
            for case in 0..2000 {
                let mut data = vec![0.0; (m + 1) * n];
                for v in data.iter_mut() {
                    *v = lcg(&mut state);
                }
                let scale = [1.0, 0.1, 1e-3, 0.0][case % 4];
                for v in data[2 * n..].iter_mut() {
                    *v *= scale;
                }
                let x0 = data[..n].to_vec();
                let mut x1 = vec![0.0; n];
                let view = |x1: &[f64]| -> (Vec<(f64, f64)>, Vec<[f64; 3]>) {
                    let s = StepView {
                        t0,
                        t1: t0 + h,
                        mode: 0,
                        x0: &x0,
                        x1,
                        n,
                        m,
                        h,
                        data: &data,
                    };
                    let grid = (0..=1000)
                        .map(|k| {
                            let mut out = [0.0; 3];
                            s.eval(t0 + h * k as f64 / 1000.0, &mut out);
                            out
                        })
                        .collect();
                    let each: Vec<(f64, f64)> = (0..n).map(|i| s.enclosure(i)).collect();
                    // all at once: the same bounds bit for bit
                    let mut all = vec![(0.0, 0.0); n];
                    s.enclosures(&mut all);
                    let bits = |b: &[(f64, f64)]| -> Vec<(u64, u64)> {
                        b.iter().map(|(l, h)| (l.to_bits(), h.to_bits())).collect()
                    };
                    assert_eq!(bits(&each), bits(&all));
                    (each, grid)
                };
                let (_, grid) = view(&x1);
                x1.copy_from_slice(&grid[1000]);
                let (boxes, grid) = view(&x1);
                for (i, (lo, hi)) in boxes.iter().enumerate() {
                    assert!(
                        grid.iter().all(|x| *lo <= x[i] && x[i] <= *hi),
                        "m {m}, case {case}"
                    );
                    if scale == 0.0 {
                        let (a, b) = (x0[i], x0[i] + data[n + i]);
                        let slack = 1e-11 * (a.abs() + b.abs());
                        assert!((lo - a.min(b)).abs() <= slack && (hi - a.max(b)).abs() <= slack);
                    }
                }
            }
        }
        // y(θ) = θ(1−θ) G_2 with G_2 = 1 (Dopri5's form, G_1 = G_3 = G_4 = 0): the peak 1/4
        let mut data = vec![0.0; 5];
        data[2] = 1.0;
        let s = StepView {
            t0: 0.0,
            t1: 1.0,
            mode: 0,
            x0: &[0.0],
            x1: &[0.0],
            n: 1,
            m: 4,
            h: 1.0,
            data: &data,
        };
        let mut mid = [0.0];
        s.eval(0.5, &mut mid);
        let (lo, hi) = s.enclosure(0);
        assert_eq!(mid[0], 0.25);
        // the bound is symmetric about the chord: [−1/4, 1/4] up to the rounding margin
        assert!((lo + 0.25).abs() < 1e-11 && (0.25..0.25 + 1e-11).contains(&hi));
    }
}
