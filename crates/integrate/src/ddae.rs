//! DDAEs in semi-explicit form with a renewal (difference) part, `x' = f(w, w(t−τ))`,
//! `0 = g(w, w(t−τ))`, `w = (x, z)` — the exact pipe model, Eqs 34–37.
//!
//! Method of steps on the continuous extension (as [`crate::dde`]), with the algebraic part
//! eliminated stage by stage (the "state-space form" approach of Hairer–Wanner II,
//! Sec. VI.1 applied to the delayed case): at every Runge–Kutta stage the algebraic
//! equation is solved for z by [`prv_model::DelayAlgebraicSystem::solve_algebraic`], given the
//! stage x and the stored history `w(t − τ)`; then `f` is evaluated. z is kept dense too: at five
//! equally spaced nodes of each accepted step it is re-solved from the dense x, and interpolated
//! (4th order) between them, so later steps read `z(t − τ)` from a continuous history.
//!
//! The renewal equation is of neutral type: a jump of z at `t0` (history inconsistent with the
//! algebraic equation) is not smoothed, it recurs at `t0 + kτ` for every k. All these breaking
//! points up to the end time are hit exactly. A failed algebraic solve (residual above
//! tolerance or non-finite) ends the solve with [`IntegrateError::AlgebraicSolve`], never a NaN.

use crate::error::IntegrateError;
use crate::events::EventOptions;
use crate::ivp::{DdaeDims, DelayIvp, History};
use crate::options::SolverOptions;
use crate::stepper::{Observer, Problem, StartSpec, Stepper};
use crate::Trajectory;
use prv_model::{AlgebraicSlopeInput, DelayAlgebraicSystem, EventSpec, HybridDelayAlgebraic};
use std::cell::RefCell;

/// Relative residual accepted from the algebraic solve.
const ALG_TOL: f64 = 1e-9;

/// The algebraic part as the stepper needs it: one mode-aware solve.
trait Algebraic {
    fn n(&self) -> usize;
    fn m(&self) -> usize;
    fn reads_delayed_differential(&self) -> bool;
    fn solve(&self, mode: usize, w: &mut [f64], wd: &[f64]) -> f64;
    fn differential(&self, mode: usize, w: &[f64], wd: &[f64], dx: &mut [f64]);
    fn slope(
        &self,
        mode: usize,
        w: &[f64],
        wd: &[f64],
        slopes: AlgebraicSlopeInput<'_>,
        dz: &mut [f64],
    );
}

struct Plain<'a, F: ?Sized> {
    f: &'a F,
    p: &'a [f64],
}

impl<F: DelayAlgebraicSystem + ?Sized> Algebraic for Plain<'_, F> {
    fn n(&self) -> usize {
        self.f.dim_differential()
    }
    fn m(&self) -> usize {
        self.f.dim_algebraic()
    }
    fn reads_delayed_differential(&self) -> bool {
        self.f.reads_delayed_differential()
    }
    #[inline(always)]
    fn solve(&self, _mode: usize, w: &mut [f64], wd: &[f64]) -> f64 {
        self.f.solve_algebraic(w, wd, self.p)
    }
    #[inline(always)]
    fn differential(&self, _mode: usize, w: &[f64], wd: &[f64], dx: &mut [f64]) {
        self.f.differential(w, wd, self.p, dx)
    }
    fn slope(
        &self,
        _mode: usize,
        w: &[f64],
        wd: &[f64],
        slopes: AlgebraicSlopeInput<'_>,
        dz: &mut [f64],
    ) {
        self.f.algebraic_slope(w, wd, slopes, self.p, dz)
    }
}

struct Moded<'a, F: ?Sized> {
    f: &'a F,
    p: &'a [f64],
    n: usize,
    m: usize,
}

impl<F: HybridDelayAlgebraic + ?Sized> Algebraic for Moded<'_, F> {
    fn n(&self) -> usize {
        self.n
    }
    fn m(&self) -> usize {
        self.m
    }
    fn reads_delayed_differential(&self) -> bool {
        self.f.reads_delayed_differential()
    }
    #[inline(always)]
    fn solve(&self, mode: usize, w: &mut [f64], wd: &[f64]) -> f64 {
        self.f.mode_solve_algebraic(mode, w, wd, self.p)
    }
    #[inline(always)]
    fn differential(&self, mode: usize, w: &[f64], wd: &[f64], dx: &mut [f64]) {
        self.f.mode_differential(mode, w, wd, self.p, dx)
    }
    fn slope(
        &self,
        mode: usize,
        w: &[f64],
        wd: &[f64],
        slopes: AlgebraicSlopeInput<'_>,
        dz: &mut [f64],
    ) {
        self.f
            .mode_algebraic_slope(mode, (self.n, w, wd), slopes, self.p, dz)
    }
}

struct Ddae<'a, A, H: ?Sized> {
    alg: A,
    hybrid: Option<(&'a H, &'a [f64])>,
    scratch: RefCell<Vec<f64>>,
    /// The differential right-hand side at a step end, for the algebraic slope.
    slope_scratch: RefCell<Vec<f64>>,
}

/// The algebraic solve with its residual test; inlined into the stages' right-hand side.
#[inline(always)]
fn checked_solve<A: Algebraic>(
    alg: &A,
    mode: usize,
    t: f64,
    w: &mut [f64],
    wd: &[f64],
) -> Result<(), IntegrateError> {
    let n = alg.n();
    let r = alg.solve(mode, w, wd);
    // the scale is at least 1: a residual within ALG_TOL passes without it; the NaN of
    // delayed slots a system does not read are skipped by `max`
    let within = r <= ALG_TOL
        || r <= ALG_TOL
            * (1.0
                + w[n..]
                    .iter()
                    .chain(wd.iter())
                    .fold(0.0_f64, |a, v| a.max(v.abs())));
    let finite = match w {
        // the pipe's four components (its valve and flow): no loop
        [y1, y2, y3, f] => y1.is_finite() & y2.is_finite() & y3.is_finite() & f.is_finite(),
        _ => w.iter().all(|v| v.is_finite()),
    };
    if !within || !finite {
        return Err(IntegrateError::AlgebraicSolve {
            t,
            residual: if r.is_finite() { r } else { f64::INFINITY },
            mode,
        });
    }
    Ok(())
}

impl<A: Algebraic, H: prv_model::Hybrid + ?Sized> Problem for Ddae<'_, A, H> {
    fn dim(&self) -> usize {
        self.alg.n()
    }
    fn aux_dim(&self) -> usize {
        self.alg.m()
    }
    fn rhs(
        &self,
        mode: usize,
        t: f64,
        x: &[f64],
        xd: &[f64],
        dx: &mut [f64],
    ) -> Result<(), IntegrateError> {
        let n = self.alg.n();
        let mut w = self.scratch.borrow_mut();
        if let ([w0, w1, w2], [x0, x1, x2]) = (&mut w[..n], x) {
            // three differential components (the pipe's valve): no call of `memcpy`
            (*w0, *w1, *w2) = (*x0, *x1, *x2);
        } else {
            w[..n].copy_from_slice(x);
        }
        checked_solve(&self.alg, mode, t, &mut w, xd)?;
        self.alg.differential(mode, &w, xd, dx);
        Ok(())
    }
    fn aux(&self, mode: usize, t: f64, w: &mut [f64], xd: &[f64]) -> Result<(), IntegrateError> {
        checked_solve(&self.alg, mode, t, w, xd)?;
        let n = self.alg.n();
        self.scratch.borrow_mut()[n..].copy_from_slice(&w[n..]);
        Ok(())
    }
    fn aux_slope(
        &self,
        mode: usize,
        t: f64,
        w: &[f64],
        xd: &[f64],
        xd_slope: &[f64],
        dz: &mut [f64],
    ) -> Result<(), IntegrateError> {
        let mut dx = self.slope_scratch.borrow_mut();
        self.alg.differential(mode, w, xd, &mut dx);
        let slopes = AlgebraicSlopeInput {
            dx: &dx,
            wd_slope: xd_slope,
        };
        self.alg.slope(mode, w, xd, slopes, dz);
        if let Some(i) = dz.iter().position(|v| !v.is_finite()) {
            return Err(IntegrateError::NonFinite {
                t,
                h: 0.0,
                component: self.alg.n() + i,
            });
        }
        Ok(())
    }
    fn reads_delayed_differential(&self) -> bool {
        self.alg.reads_delayed_differential()
    }
    fn neutral(&self) -> bool {
        true
    }
    fn n_modes(&self) -> usize {
        self.hybrid.map(|(h, _)| h.modes().len()).unwrap_or(1)
    }
    fn events(&self, mode: usize) -> &[EventSpec] {
        match self.hybrid {
            Some((h, _)) => h.events(mode),
            None => &[],
        }
    }
    fn event_value(&self, mode: usize, k: usize, _t: f64, w: &[f64], xd: &[f64]) -> f64 {
        match self.hybrid {
            Some((h, p)) => h.event_value(mode, k, w, xd, p),
            None => 1.0,
        }
    }
    fn event_component(&self, mode: usize, k: usize) -> Option<(usize, f64)> {
        self.hybrid.and_then(|(h, p)| h.event_component(mode, k, p))
    }
    fn reset(&self, mode: usize, k: usize, _t: f64, w: &mut [f64], xd: &[f64]) -> usize {
        match self.hybrid {
            Some((h, p)) => h.reset(mode, k, w, xd, p),
            None => mode,
        }
    }
    fn accumulation(
        &self,
        mode: usize,
        k: usize,
        _t: f64,
        w: &mut [f64],
        xd: &[f64],
    ) -> Option<usize> {
        self.hybrid
            .and_then(|(h, p)| h.accumulation(mode, k, w, xd, p))
    }
}

fn delays_of<F: prv_model::Delays + ?Sized>(f: &F, p: &[f64]) -> Result<Vec<f64>, IntegrateError> {
    if f.parameter_names().len() != p.len() {
        return Err(IntegrateError::InvalidInput {
            name: "p",
            value: p.len() as f64,
            requirement: "parameter vector must have the model's length",
        });
    }
    let mut tau = vec![0.0; f.n_delays()];
    f.delays(p, &mut tau);
    Ok(tau)
}

/// Marker for a DDAE without hybrid structure.
struct NoHybrid;
impl prv_model::Parameterised for NoHybrid {
    fn parameter_names(&self) -> &[&'static str] {
        &[]
    }
}
impl prv_model::Hybrid for NoHybrid {
    fn modes(&self) -> &[&'static str] {
        &["smooth"]
    }
    fn initial_mode(&self, _: &[f64], _: &[f64], _: &[f64]) -> usize {
        0
    }
    fn events(&self, _: usize) -> &[EventSpec] {
        &[]
    }
    fn event_value(&self, _: usize, _: usize, _: &[f64], _: &[f64], _: &[f64]) -> f64 {
        1.0
    }
    fn reset(&self, mode: usize, _: usize, _: &mut [f64], _: &[f64], _: &[f64]) -> usize {
        mode
    }
}

/// Solves the DDAE of a [`DelayAlgebraicSystem`] on `span` with the history `history(t, out)`
/// of the full state `w = (x, z)` for `t ≤ t0`. `z(t0)` is re-solved from `x(t0)`; the result's
/// states are full `w`.
pub fn solve_ddae<F: DelayAlgebraicSystem + ?Sized, O: Observer>(
    f: &F,
    p: &[f64],
    history: History<'_>,
    span: (f64, f64),
    opts: &SolverOptions,
    obs: &mut O,
) -> Result<Trajectory, IntegrateError> {
    let delays = delays_of(f, p)?;
    let d = f.dim_differential() + f.dim_algebraic();
    let mut w0 = vec![0.0; d];
    history(span.0, &mut w0);
    let ev = EventOptions::default();
    let prob: Ddae<'_, _, NoHybrid> = Ddae {
        alg: Plain { f, p },
        hybrid: None,
        scratch: RefCell::new(w0.clone()),
        slope_scratch: RefCell::new(vec![0.0; f.dim_differential()]),
    };
    let start = StartSpec {
        span,
        x0: &w0,
        mode0: 0,
        delays,
        history: Some(history),
        opts,
        ev: &ev,
    };
    Stepper::new(prob, start)?.run(obs)
}

/// Solves a hybrid DDAE ([`HybridDelayAlgebraic`], e.g. the pipe model with impacts and the
/// seated phase): the mode's algebraic solve at every stage, events, resets and the
/// accumulation rule as in [`crate::solve_hybrid`]. `dims` splits the history's components
/// into differential and algebraic ones.
pub fn solve_hybrid_ddae<F: HybridDelayAlgebraic + ?Sized, O: Observer>(
    ivp: &DelayIvp<'_, F>,
    dims: DdaeDims,
    opts: &SolverOptions,
    ev: &EventOptions,
    obs: &mut O,
) -> Result<Trajectory, IntegrateError> {
    let (f, p, history, span) = (ivp.system, ivp.params, ivp.history, ivp.span);
    let delays = delays_of(f, p)?;
    let (n, m) = (dims.differential, dims.algebraic);
    let d = n + m;
    let mut w0 = vec![0.0; d];
    history(span.0, &mut w0);
    let mut wd = vec![0.0; d * delays.len()];
    for (j, t) in delays.iter().enumerate() {
        history(span.0 - t, &mut wd[j * d..(j + 1) * d]);
    }
    let mode = ivp.mode0.unwrap_or_else(|| f.initial_mode(&w0, &wd, p));
    let prob = Ddae {
        alg: Moded { f, p, n, m },
        hybrid: Some((f, p)),
        scratch: RefCell::new(w0.clone()),
        slope_scratch: RefCell::new(vec![0.0; n]),
    };
    let start = StartSpec {
        span,
        x0: &w0,
        mode0: mode,
        delays,
        history: Some(history),
        opts,
        ev,
    };
    Stepper::new(prob, start)?.run(obs)
}
