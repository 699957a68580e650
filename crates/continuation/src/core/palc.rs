//! Pseudo-arclength continuation (PALC) of a curve `G(u) = 0`, `G: R^{m+1} → R^m`, with one
//! detection-and-location engine for test functions and parameter bounds.
//!
//! One step from an accepted point `u₀` with unit tangent `t₀` and step `ds` (Keller 1977;
//! Kuznetsov, *Elements of Applied Bifurcation Theory*, §10.2.1):
//!
//! * predictor `v⁰ = u₀ + ds · t₀`;
//! * corrector: Newton on the bordered system
//!   ```text
//!   G(v) = 0,
//!   ⟨t₀, v − u₀⟩ − ds = 0,
//!   ```
//!   whose Jacobian `[G_u(v); (W t₀)ᵀ]` is nonsingular at regular points *and at folds*;
//! * the new tangent solves `[G_u(v); (W t₀)ᵀ] t = (0, …, 0, 1)ᵀ`, normalised to ‖t‖ = 1 (its
//!   orientation is thereby kept: ⟨t, t₀⟩ > 0).
//!
//! `⟨a, b⟩ = Σ wᵢ aᵢ bᵢ` is the Euclidean product unless the problem weighs its unknowns
//! ([`ContinuationProblem::arclength_weights`], [`crate::core::arclength`]); `W = diag(w)`.
//!
//! Step control: after `≤ fast_iterations` Newton iterations the step grows by `grow`, up to
//! `ds_max`; a failed corrector (or a turn of the tangent with `t · t₀ < min_tangent_cos`) halves
//! the step and retries, down to `ds_min`, below which [`ContinuationError::StepSizeTooSmall`]
//! ends the run (the branch computed so far is kept in the error-free part of the result: see
//! [`ContinuationTermination`]).
//!
//! Test functions ψ_k(u, t) are evaluated at every accepted point; when one changes sign over a
//! step, its zero is located by the Illinois variant of regula falsi on the arclength
//! `s ∈ (0, ds)` of that step, each trial point being corrected on the curve. The same engine
//! lands the last point exactly on a parameter bound.

use crate::core::arclength::{arclength_dot, arclength_norm, arclength_row};
use crate::core::error::ContinuationError;
use crate::core::linalg::{dot, norm_inf, Lu};
use std::ops::ControlFlow;

/// A curve `G(u) = 0` with `G: R^{m+1} → R^m` and its test functions.
pub trait ContinuationProblem: Sync {
    /// Number of equations m (the unknowns are m + 1).
    fn equations(&self) -> usize;

    /// Evaluates `G(u)` into `out` (length m).
    fn residual(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError>;

    /// The Jacobian `G_u(u)` (m × (m + 1), row-major).
    fn jacobian(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError>;

    /// Indices in `u` of the free parameters (the first is the one reported and bounded first).
    fn parameter_components(&self) -> Vec<usize>;

    /// Names of the test functions (may be empty).
    fn test_names(&self) -> Vec<&'static str> {
        Vec::new()
    }

    /// Evaluates the test functions at the point `u` with unit tangent `t`.
    fn test_functions(
        &self,
        _u: &[f64],
        _t: &[f64],
        _out: &mut [f64],
    ) -> Result<(), ContinuationError> {
        Ok(())
    }

    /// Solves the bordered system `[G_u(v); borderᵀ] x = rhs` with a method that exploits the
    /// structure of `G_u` (e.g. condensation of collocation unknowns). `None` (the default) makes
    /// the driver assemble `G_u` with [`ContinuationProblem::jacobian`] and use a dense LU.
    fn solve_bordered(
        &self,
        _v: &[f64],
        _border: &[f64],
        _rhs: &[f64],
    ) -> Option<Result<Vec<f64>, ContinuationError>> {
        None
    }

    /// A chord step: the bordered system of [`ContinuationProblem::solve_bordered`] at `v` with
    /// `border` solved for another right-hand side with the factorisation kept by the last
    /// structured solve, if that was at `(v, border)`. `None` (the default, and whenever no such
    /// factorisation is kept) makes the corrector factor again at its current iterate.
    fn solve_bordered_again(
        &self,
        _v: &[f64],
        _border: &[f64],
        _rhs: &[f64],
    ) -> Option<Result<Vec<f64>, ContinuationError>> {
        None
    }

    /// Whether a located zero of test function `k` at `u` is a genuine special point (e.g. a Hopf
    /// test function also vanishes at neutral saddles, which this rejects). Default: yes.
    fn accept_zero(&self, _k: usize, _u: &[f64], _t: &[f64]) -> bool {
        true
    }

    /// The weights `wᵢ > 0` (one per unknown) of the inner product `⟨a, b⟩ = Σ wᵢ aᵢ bᵢ` in
    /// which the arclength is measured: the pseudo-arclength equation `⟨t₀, v − u₀⟩ = ds`, the
    /// tangent's unit length and the tangent-turn test ([`crate::core::arclength`]). `None` (the
    /// default) is the Euclidean product.
    fn arclength_weights(&self) -> Option<&[f64]> {
        None
    }
}

/// Settings of the PALC driver. Every default is documented on its field.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuationSettings {
    /// Initial step length (signed: the sign chooses the initial direction of the first free
    /// parameter). Default 0.01.
    pub ds: f64,
    /// Minimum step length. Default 1e-8.
    pub ds_min: f64,
    /// Maximum step length. Default 0.1.
    pub ds_max: f64,
    /// Maximum number of accepted steps. Default 1000.
    pub max_steps: usize,
    /// Bounds `(min, max)` for the free parameters, in the order of
    /// [`ContinuationProblem::parameter_components`]; missing entries are unbounded. The run stops
    /// at the first bound reached, with the last point located on it.
    pub bounds: Vec<(f64, f64)>,
    /// Newton tolerance on ‖G‖∞ and on the last ‖Δu‖∞. Default 1e-11.
    pub newton_tol: f64,
    /// Maximum Newton iterations per corrector. Default 10.
    pub max_newton: usize,
    /// Step growth factor after a fast corrector. Default 1.5.
    pub grow: f64,
    /// A corrector needing at most this many iterations is "fast". Default 3.
    pub fast_iterations: usize,
    /// Reject a step whose tangent turns by more than `acos(min_tangent_cos)`. Default 0.9.
    pub min_tangent_cos: f64,
    /// Chord steps in the corrector: after a factorisation of the bordered Jacobian, later
    /// iterations reuse it ([`ContinuationProblem::solve_bordered_again`]) as long as every
    /// Newton step is at most this fraction of the one before (`‖Δu_k‖∞ ≤ c ‖Δu_{k−1}‖∞`);
    /// otherwise the Jacobian is factored again at the current iterate. The convergence test is
    /// the same as Newton's. 0 is Newton's method throughout. Default 0.
    pub chord_contraction: f64,
    /// Locate zeros of the test functions. Default true.
    pub detect: bool,
    /// Location tolerance on the arclength of the step. Default 1e-13.
    pub location_tol: f64,
    /// End the run at the first located zero of a test function with one of these names
    /// ([`ContinuationProblem::test_names`]): the step across it is the last one, the zero is in
    /// [`Curve::zeros`] and the run ends with [`ContinuationTermination::SpecialPoint`]. Default: none.
    pub stop_at: Vec<&'static str>,
}

impl Default for ContinuationSettings {
    fn default() -> Self {
        ContinuationSettings {
            ds: 0.01,
            ds_min: 1e-8,
            ds_max: 0.1,
            max_steps: 1000,
            bounds: Vec::new(),
            newton_tol: 1e-11,
            max_newton: 10,
            grow: 1.5,
            fast_iterations: 3,
            min_tangent_cos: 0.9,
            chord_contraction: 0.0,
            detect: true,
            location_tol: 1e-13,
            stop_at: Vec::new(),
        }
    }
}

/// A point of a computed curve.
#[derive(Debug, Clone, PartialEq)]
pub struct CurvePoint {
    /// The unknowns u (length m + 1).
    pub u: Vec<f64>,
    /// The unit tangent at u.
    pub tangent: Vec<f64>,
    /// ‖G(u)‖∞.
    pub residual: f64,
    /// Newton iterations the corrector took.
    pub newton_iterations: usize,
    /// The test functions at u.
    pub tests: Vec<f64>,
}

/// A located zero of a test function.
#[derive(Debug, Clone, PartialEq)]
pub struct LocatedZero {
    /// Index of the test function.
    pub test: usize,
    /// Its name.
    pub name: &'static str,
    /// The located point, with its tangent and test values.
    pub point: CurvePoint,
    /// Index in [`Curve::points`] of the accepted point before the zero.
    pub after: usize,
    /// Illinois iterations used.
    pub iterations: usize,
}

/// Why a run ended.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ContinuationTermination {
    /// `max_steps` accepted steps were taken.
    MaxSteps,
    /// A parameter bound was reached (parameter index, bound value).
    Bound {
        /// Index into [`ContinuationProblem::parameter_components`].
        parameter: usize,
        /// The bound reached.
        value: f64,
    },
    /// The step length fell below `ds_min`; the curve up to there is kept.
    StepTooSmall(ContinuationError),
    /// A zero of a test function named in [`ContinuationSettings::stop_at`] was located.
    SpecialPoint {
        /// The test function's name.
        name: &'static str,
        /// Accepted steps when it stopped.
        steps: usize,
    },
    /// The observer asked to stop after this many accepted steps.
    Stopped {
        /// Accepted steps when it stopped.
        steps: usize,
    },
}

/// What happened during a run.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuationLog {
    /// Rejected steps (failed correctors or tangent turns).
    pub rejections: usize,
    /// Smallest step length tried.
    pub smallest_step: f64,
    /// Largest step length accepted.
    pub largest_step: f64,
    /// ‖G‖∞ at the last point.
    pub final_residual: f64,
    /// Total Newton iterations (including those of location).
    pub newton_iterations: usize,
    /// Residual evaluations.
    pub residual_evaluations: usize,
    /// Why the run ended.
    pub termination: ContinuationTermination,
    /// Zeros that changed sign but could not be located (the errors are kept here).
    pub location_failures: Vec<ContinuationError>,
}

/// A computed curve: its points, the located zeros of the test functions, and the log.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// The accepted points, in order of arclength.
    pub points: Vec<CurvePoint>,
    /// The located special points, in order of arclength.
    pub zeros: Vec<LocatedZero>,
    /// What happened.
    pub log: ContinuationLog,
}

struct Counters {
    newton: usize,
    residuals: usize,
}

/// The Newton corrector and the zero locator of one run: the problem, the settings and the work
/// counters they share.
struct Corrector<'a, P: ?Sized> {
    problem: &'a P,
    settings: &'a ContinuationSettings,
    counters: Counters,
}

/// A sign change over one step from an accepted point: the value `f0` there and `f1` at
/// arclength `s1` along its tangent (of a test function named `name`, or of the distance to a
/// bound).
#[derive(Debug, Clone, Copy)]
struct Bracket {
    s1: f64,
    f0: f64,
    f1: f64,
    name: &'static str,
}

impl<'a, P: ContinuationProblem + ?Sized> Corrector<'a, P> {
    fn new(problem: &'a P, settings: &'a ContinuationSettings) -> Self {
        Corrector {
            problem,
            settings,
            counters: Counters {
                newton: 0,
                residuals: 0,
            },
        }
    }

    /// Newton corrector for `G(v) = 0, t₀·(v − u₀) = s`, starting from `v`. Returns the
    /// iterations and ‖G(v)‖∞.
    fn correct(
        &mut self,
        u0: &[f64],
        t0: &[f64],
        s: f64,
        v: &mut [f64],
    ) -> Result<(usize, f64), ContinuationError> {
        let (problem, settings) = (self.problem, self.settings);
        let m = problem.equations();
        let n = m + 1;
        let mut g = vec![0.0; m];
        let mut jac = Vec::new();
        let mut a = Vec::new();
        let mut rhs = vec![0.0; n];
        let mut last_step = f64::INFINITY;
        // the row of the pseudo-arclength equation ⟨t₀, v − u₀⟩ = s
        let border = arclength_row(problem, t0);
        // the iterate of the factorisation a chord step may reuse, and the step before the last
        let mut factored: Option<Vec<f64>> = None;
        let mut step_before = f64::INFINITY;
        for it in 1..=settings.max_newton {
            problem.residual(v, &mut g)?;
            self.counters.residuals += 1;
            if g.iter().any(|x| !x.is_finite()) {
                return Err(ContinuationError::NonFinite {
                    quantity: "residual",
                    at: v.to_vec(),
                });
            }
            for i in 0..m {
                rhs[i] = -g[i];
            }
            let arc: f64 = border
                .iter()
                .zip(v.iter().zip(u0))
                .map(|(t, (x, y))| t * (x - y))
                .sum();
            rhs[m] = s - arc;
            // already on the curve (e.g. an exact predictor at a singular point): done
            let gn = norm_inf(&g);
            if gn <= settings.newton_tol * (1.0 + norm_inf(v))
                && rhs[m].abs() <= settings.newton_tol * (1.0 + s.abs())
            {
                return Ok((it - 1, gn));
            }
            let chord = match &factored {
                Some(w) if last_step <= settings.chord_contraction * step_before => {
                    problem.solve_bordered_again(w, &border, &rhs)
                }
                _ => None,
            };
            let du = match chord.or_else(|| {
                if settings.chord_contraction > 0.0 {
                    factored = Some(v.to_vec());
                }
                problem.solve_bordered(v, &border, &rhs)
            }) {
                Some(du) => du?,
                None => {
                    jac.resize(m * n, 0.0);
                    a.resize(n * n, 0.0);
                    problem.jacobian(v, &mut jac)?;
                    a[..m * n].copy_from_slice(&jac);
                    a[m * n..].copy_from_slice(&border);
                    Lu::new(&a, n, "bordered Jacobian")?.solve(&rhs)
                }
            };
            for (x, d) in v.iter_mut().zip(&du) {
                *x += d;
            }
            self.counters.newton += 1;
            step_before = last_step;
            last_step = norm_inf(&du);
            let scale = 1.0 + norm_inf(v);
            if last_step <= settings.newton_tol * scale {
                problem.residual(v, &mut g)?;
                self.counters.residuals += 1;
                let r = norm_inf(&g);
                if r <= settings.newton_tol * 10.0 * scale {
                    return Ok((it, r));
                }
            }
        }
        problem.residual(v, &mut g)?;
        Err(ContinuationError::NewtonFailed {
            iterations: settings.max_newton,
            residual: norm_inf(&g),
            step: last_step,
        })
    }

    /// Locates the zero in s ∈ (0, s1) of `f(s) = value` at the point corrected at arclength s
    /// from `p0`, by the Illinois method, from the bracket `f0`, `f1` (of opposite sign) at 0 and
    /// s1. Returns the point and the iterations.
    fn locate<F>(
        &mut self,
        p0: &CurvePoint,
        bracket: Bracket,
        value: F,
    ) -> Result<(CurvePoint, usize), ContinuationError>
    where
        F: Fn(&CurvePoint) -> f64,
    {
        let (problem, settings) = (self.problem, self.settings);
        let Bracket { s1, f0, f1, name } = bracket;
        let (mut a, mut fa, mut b, mut fb) = (0.0, f0, s1, f1);
        let mut side = 0i8;
        let mut best: Option<(f64, CurvePoint)> = None;
        for it in 1..=100 {
            let s = (a * fb - b * fa) / (fb - fa);
            let s = if s.is_finite() && s > a.min(b) && s < a.max(b) {
                s
            } else {
                0.5 * (a + b)
            };
            let mut v: Vec<f64> =
                p0.u.iter()
                    .zip(&p0.tangent)
                    .map(|(x, t)| x + s * t)
                    .collect();
            let (its, r) = self.correct(&p0.u, &p0.tangent, s, &mut v)?;
            // at a singular point (a branch point) the tangent is not defined: keep the old one
            let t = match tangent(problem, &v, &p0.tangent) {
                Err(ContinuationError::SingularMatrix { .. }) => p0.tangent.clone(),
                other => other?,
            };
            let pt = make_point(problem, v, t, r, its)?;
            let fs = value(&pt);
            if !fs.is_finite() {
                return Err(ContinuationError::NonFinite {
                    quantity: "test function",
                    at: pt.u,
                });
            }
            let done = fs == 0.0 || (b - a).abs() <= settings.location_tol * (1.0 + s1.abs());
            if best.as_ref().is_none_or(|(f, _)| fs.abs() < *f) {
                best = Some((fs.abs(), pt.clone()));
            }
            if done {
                return Ok((pt, it));
            }
            if fs.signum() == fb.signum() {
                b = s;
                fb = fs;
                if side == 1 {
                    fa *= 0.5;
                }
                side = 1;
            } else {
                a = s;
                fa = fs;
                if side == -1 {
                    fb *= 0.5;
                }
                side = -1;
            }
            if (b - a).abs() <= settings.location_tol * (1.0 + s1.abs()) {
                let (_, p) = best.expect("at least one evaluation");
                return Ok((p, it));
            }
        }
        Err(ContinuationError::LocationFailed {
            kind: name,
            ds: s1,
            residual: best.map_or(f64::NAN, |b| b.0),
        })
    }
}

/// The unit tangent at `u` oriented along `t_ref`: solves `[G_u; (W t_ref)ᵀ] t = e_{m+1}` and
/// normalises `t` in the arclength inner product ([`ContinuationProblem::arclength_weights`]).
pub fn tangent<P: ContinuationProblem + ?Sized>(
    problem: &P,
    u: &[f64],
    t_ref: &[f64],
) -> Result<Vec<f64>, ContinuationError> {
    let m = problem.equations();
    let n = m + 1;
    let mut e = vec![0.0; n];
    e[m] = 1.0;
    let border = arclength_row(problem, t_ref);
    let mut t = match problem.solve_bordered(u, &border, &e) {
        Some(t) => t?,
        None => {
            let mut a = vec![0.0; n * n];
            problem.jacobian(u, &mut a[..m * n])?;
            a[m * n..].copy_from_slice(&border);
            Lu::new(&a, n, "tangent system")?.solve(&e)
        }
    };
    let nt = arclength_norm(problem, &t);
    t.iter_mut().for_each(|x| *x /= nt);
    if dot(&t, &border) < 0.0 {
        t.iter_mut().for_each(|x| *x = -*x);
    }
    Ok(t)
}

fn make_point<P: ContinuationProblem + ?Sized>(
    problem: &P,
    u: Vec<f64>,
    t: Vec<f64>,
    residual: f64,
    its: usize,
) -> Result<CurvePoint, ContinuationError> {
    let mut tests = vec![0.0; problem.test_names().len()];
    problem.test_functions(&u, &t, &mut tests)?;
    Ok(CurvePoint {
        u,
        tangent: t,
        residual,
        newton_iterations: its,
        tests,
    })
}

/// Corrects an initial guess `u` onto the curve with the free parameter fixed (the bordering row
/// is the unit vector of the first free parameter), then computes its tangent oriented so that the
/// first free parameter moves in the direction of `sign(ds)`.
pub fn initial_point<P: ContinuationProblem + ?Sized>(
    problem: &P,
    u: &[f64],
    settings: &ContinuationSettings,
) -> Result<CurvePoint, ContinuationError> {
    let m = problem.equations();
    let n = m + 1;
    let k = *problem
        .parameter_components()
        .first()
        .ok_or_else(|| ContinuationError::InvalidInput("problem has no free parameter".into()))?;
    if u.len() != n {
        return Err(ContinuationError::InvalidInput(format!(
            "initial point has length {}, expected {n}",
            u.len()
        )));
    }
    let mut e = vec![0.0; n];
    e[k] = 1.0;
    let mut v = u.to_vec();
    let (its, r) = Corrector::new(problem, settings).correct(u, &e, 0.0, &mut v)?;
    let mut t = tangent(problem, &v, &e)?;
    if settings.ds < 0.0 {
        t.iter_mut().for_each(|x| *x = -*x);
    }
    make_point(problem, v, t, r, its)
}

/// Runs PALC from the accepted point `start` (see [`initial_point`]) along its tangent.
pub fn continue_curve<P: ContinuationProblem + ?Sized>(
    problem: &P,
    start: CurvePoint,
    settings: &ContinuationSettings,
) -> Result<Curve, ContinuationError> {
    continue_curve_observed(problem, start, settings, &mut keep_going)
}

/// The observer that never stops a run (for the unobserved entry points).
pub(crate) fn keep_going(_: &StepRecord<'_>) -> ControlFlow<()> {
    ControlFlow::Continue(())
}

/// What an observer sees after every accepted step.
#[derive(Debug, Clone, Copy)]
pub struct StepRecord<'a> {
    /// Index of the accepted point in [`Curve::points`].
    pub index: usize,
    /// The accepted point.
    pub point: &'a CurvePoint,
    /// The step length that produced it.
    pub ds: f64,
    /// Rejections so far.
    pub rejections: usize,
    /// Special points located so far.
    pub zeros: usize,
}

/// Receives a [`StepRecord`] per accepted step (progress bars, CSV writers, user stop criteria);
/// returning `ControlFlow::Break(())` ends the run with [`ContinuationTermination::Stopped`]. Closures
/// `FnMut(&StepRecord) -> ControlFlow<()>` are observers.
pub trait ContinuationObserver {
    /// Called after every accepted step.
    fn observe(&mut self, record: &StepRecord<'_>) -> ControlFlow<()>;
}

impl<F: FnMut(&StepRecord<'_>) -> ControlFlow<()>> ContinuationObserver for F {
    fn observe(&mut self, record: &StepRecord<'_>) -> ControlFlow<()> {
        self(record)
    }
}

/// [`continue_curve`] with an observer called after every accepted step.
pub fn continue_curve_observed<P: ContinuationProblem + ?Sized>(
    problem: &P,
    start: CurvePoint,
    settings: &ContinuationSettings,
    observer: &mut dyn ContinuationObserver,
) -> Result<Curve, ContinuationError> {
    check_steps(settings)?;
    let mut run = Run::new(problem, start, settings)?;
    while run.points.len() <= settings.max_steps {
        if run.step(observer)?.is_break() {
            break;
        }
    }
    Ok(run.finish())
}

/// `0 < ds_min ≤ |ds| ≤ ds_max`.
fn check_steps(settings: &ContinuationSettings) -> Result<(), ContinuationError> {
    if settings.ds_min > 0.0
        && settings.ds_min <= settings.ds_max
        && settings.ds.abs() >= settings.ds_min
    {
        return Ok(());
    }
    Err(ContinuationError::InvalidInput(format!(
        "need 0 < ds_min ≤ |ds| ≤ ds_max (ds = {}, ds_min = {}, ds_max = {})",
        settings.ds, settings.ds_min, settings.ds_max
    )))
}

/// A run of the PALC driver in progress: the accepted points, the located zeros, the log, and
/// the next step length.
struct Run<'a, P: ?Sized> {
    corrector: Corrector<'a, P>,
    names: Vec<&'static str>,
    comps: Vec<usize>,
    ds: f64,
    log: ContinuationLog,
    points: Vec<CurvePoint>,
    zeros: Vec<LocatedZero>,
}

/// The first bound crossed by a step: the linear estimate of the fraction of the step, the index
/// of the parameter in [`ContinuationProblem::parameter_components`] and the bound.
type Crossing = (f64, usize, f64);

impl<'a, P: ContinuationProblem + ?Sized> Run<'a, P> {
    /// A run from `start`, which must lie within the bounds.
    fn new(
        problem: &'a P,
        start: CurvePoint,
        settings: &'a ContinuationSettings,
    ) -> Result<Self, ContinuationError> {
        let names = problem.test_names();
        let comps = problem.parameter_components();
        for (&k, &(lo, hi)) in comps.iter().zip(&settings.bounds) {
            if !(lo..=hi).contains(&start.u[k]) {
                return Err(ContinuationError::InvalidInput(format!(
                    "the start has u[{k}] = {} outside its bounds [{lo}, {hi}]",
                    start.u[k]
                )));
            }
        }
        let ds = settings.ds.abs().min(settings.ds_max);
        let log = ContinuationLog {
            rejections: 0,
            smallest_step: ds,
            largest_step: 0.0,
            final_residual: start.residual,
            newton_iterations: 0,
            residual_evaluations: 0,
            termination: ContinuationTermination::MaxSteps,
            location_failures: Vec::new(),
        };
        Ok(Run {
            corrector: Corrector::new(problem, settings),
            names,
            comps,
            ds,
            log,
            points: vec![start],
            zeros: Vec::new(),
        })
    }

    /// One accepted step from the last point: predictor–corrector with back-off, the landing on a
    /// crossed bound, the location of the zeros of the test functions over the step, and the
    /// observer. `Break` ends the run (its termination is in the log).
    fn step(
        &mut self,
        observer: &mut dyn ContinuationObserver,
    ) -> Result<ControlFlow<()>, ContinuationError> {
        let settings = self.corrector.settings;
        let prev = self.points.last().expect("non-empty").clone();
        let Some((pt, used)) = self.predict_and_correct(&prev)? else {
            return Ok(ControlFlow::Break(()));
        };
        self.log.largest_step = self.log.largest_step.max(used);
        // bounds: land on the first bound crossed (a start exactly on a bound, stepping out,
        // ends the run there)
        let crossed = self.first_bound_crossed(&prev, &pt);
        if let Some((frac, j, bound)) = crossed {
            if frac == 0.0 {
                self.log.termination = ContinuationTermination::Bound {
                    parameter: j,
                    value: bound,
                };
                return Ok(ControlFlow::Break(()));
            }
        }
        let end_point = match crossed {
            Some((_, j, bound)) => self.land_on_bound(&prev, pt, used, (j, bound))?,
            None => pt,
        };
        let stop = if settings.detect {
            self.locate_zeros(&prev, &end_point)
        } else {
            None
        };
        self.log.final_residual = end_point.residual;
        let fast = end_point.newton_iterations <= settings.fast_iterations;
        self.points.push(end_point);
        if crossed.is_some() {
            return Ok(ControlFlow::Break(()));
        }
        if let Some(name) = stop {
            self.log.termination = ContinuationTermination::SpecialPoint {
                name,
                steps: self.points.len() - 1,
            };
            return Ok(ControlFlow::Break(()));
        }
        let record = StepRecord {
            index: self.points.len() - 1,
            point: self.points.last().expect("non-empty"),
            ds: used,
            rejections: self.log.rejections,
            zeros: self.zeros.len(),
        };
        if observer.observe(&record).is_break() {
            self.log.termination = ContinuationTermination::Stopped {
                steps: self.points.len() - 1,
            };
            return Ok(ControlFlow::Break(()));
        }
        if fast {
            self.ds = (self.ds * settings.grow).min(settings.ds_max);
        }
        Ok(ControlFlow::Continue(()))
    }

    /// The tangent predictor `v⁰ = u₀ + ds·t₀` and the Newton corrector, halving ds after a
    /// failed corrector or a tangent turn of more than `acos(min_tangent_cos)`. Returns the
    /// accepted point and the step length used, or `None` (termination
    /// [`ContinuationTermination::StepTooSmall`]) when ds falls below `ds_min`.
    fn predict_and_correct(
        &mut self,
        prev: &CurvePoint,
    ) -> Result<Option<(CurvePoint, f64)>, ContinuationError> {
        let (problem, settings) = (self.corrector.problem, self.corrector.settings);
        loop {
            let ds = self.ds;
            self.log.smallest_step = self.log.smallest_step.min(ds);
            let mut v: Vec<f64> = prev
                .u
                .iter()
                .zip(&prev.tangent)
                .map(|(x, t)| x + ds * t)
                .collect();
            let attempt = self
                .corrector
                .correct(&prev.u, &prev.tangent, ds, &mut v)
                .and_then(|(its, r)| Ok((its, r, tangent(problem, &v, &prev.tangent)?)));
            match attempt {
                Ok((its, r, t))
                    if arclength_dot(problem, &t, &prev.tangent) >= settings.min_tangent_cos =>
                {
                    return Ok(Some((make_point(problem, v, t, r, its)?, ds)));
                }
                Ok(_)
                | Err(ContinuationError::NewtonFailed { .. })
                | Err(ContinuationError::SingularMatrix { .. })
                | Err(ContinuationError::NonFinite { .. }) => {
                    self.log.rejections += 1;
                    self.ds *= 0.5;
                    if self.ds < settings.ds_min {
                        let parameter = self.comps.first().map_or(f64::NAN, |&k| prev.u[k]);
                        self.log.termination = ContinuationTermination::StepTooSmall(
                            ContinuationError::StepSizeTooSmall {
                                ds: self.ds,
                                ds_min: settings.ds_min,
                                parameter,
                            },
                        );
                        return Ok(None);
                    }
                }
                Err(e) => return Err(e),
            }
        }
    }

    /// The bound crossed first along the step from `prev` to `pt` (by linear interpolation of
    /// the parameter), if any.
    fn first_bound_crossed(&self, prev: &CurvePoint, pt: &CurvePoint) -> Option<Crossing> {
        let bounds = &self.corrector.settings.bounds;
        let mut crossed: Option<Crossing> = None;
        for (j, (&k, &(lo, hi))) in self.comps.iter().zip(bounds).enumerate() {
            for (bound, out) in [(lo, pt.u[k] < lo), (hi, pt.u[k] > hi)] {
                if out {
                    let (f0, f1) = (prev.u[k] - bound, pt.u[k] - bound);
                    let frac = if f0 == 0.0 { 0.0 } else { f0 / (f0 - f1) };
                    if crossed.is_none_or(|c| frac < c.0) {
                        crossed = Some((frac, j, bound));
                    }
                }
            }
        }
        crossed
    }

    /// Locates the point of the step (from `prev`, length `used`, ending at `end_point`) on the
    /// crossed bound `(j, bound)` and sets the termination. The crossing fractions were linear
    /// estimates: if the located point violates another bound, that one was crossed first along
    /// the curve — it is located instead.
    fn land_on_bound(
        &mut self,
        prev: &CurvePoint,
        mut end_point: CurvePoint,
        used: f64,
        (mut j, mut bound): (usize, f64),
    ) -> Result<CurvePoint, ContinuationError> {
        let bounds = &self.corrector.settings.bounds;
        for _ in 0..=self.comps.len() {
            let k = self.comps[j];
            let f0 = prev.u[k] - bound;
            let f1 = end_point.u[k] - bound;
            let bracket = Bracket {
                s1: used,
                f0,
                f1,
                name: "bound",
            };
            let (p, _) = self.corrector.locate(prev, bracket, |c| c.u[k] - bound)?;
            let violated =
                self.comps
                    .iter()
                    .zip(bounds)
                    .enumerate()
                    .find_map(|(jj, (&kk, &(lo, hi)))| {
                        let tol = 1e-12 * (1.0 + p.u[kk].abs());
                        if p.u[kk] < lo - tol {
                            Some((jj, lo))
                        } else if p.u[kk] > hi + tol {
                            Some((jj, hi))
                        } else {
                            None
                        }
                    });
            match violated {
                Some((jj, b)) if (jj, b) != (j, bound) => {
                    j = jj;
                    bound = b;
                }
                _ => {
                    end_point = p;
                    break;
                }
            }
        }
        self.log.termination = ContinuationTermination::Bound {
            parameter: j,
            value: bound,
        };
        Ok(end_point)
    }

    /// Locates the zeros of the test functions that change sign over `(prev, end_point]`, keeps
    /// the genuine ones ([`ContinuationProblem::accept_zero`]) in order of arclength, and returns
    /// the name of the first one listed in [`ContinuationSettings::stop_at`], if any.
    fn locate_zeros(&mut self, prev: &CurvePoint, end_point: &CurvePoint) -> Option<&'static str> {
        let (problem, settings) = (self.corrector.problem, self.corrector.settings);
        let mut found: Vec<LocatedZero> = Vec::new();
        for (i, &name) in self.names.iter().enumerate() {
            let (f0, f1) = (prev.tests[i], end_point.tests[i]);
            if f0 == 0.0 || f0.signum() == f1.signum() || !f0.is_finite() || !f1.is_finite() {
                continue;
            }
            let s1 = arclength_dot(
                problem,
                &prev.tangent,
                &end_point
                    .u
                    .iter()
                    .zip(&prev.u)
                    .map(|(a, b)| a - b)
                    .collect::<Vec<_>>(),
            );
            let bracket = Bracket { s1, f0, f1, name };
            match self.corrector.locate(prev, bracket, |c| c.tests[i]) {
                Ok((p, iterations)) => {
                    if problem.accept_zero(i, &p.u, &p.tangent) {
                        found.push(LocatedZero {
                            test: i,
                            name,
                            point: p,
                            after: self.points.len() - 1,
                            iterations,
                        });
                    }
                }
                Err(e) => self.log.location_failures.push(e),
            }
        }
        found.sort_by(|a, b| {
            let sa = arclength_dot(problem, &prev.tangent, &a.point.u);
            let sb = arclength_dot(problem, &prev.tangent, &b.point.u);
            sa.total_cmp(&sb)
        });
        let stop = found
            .iter()
            .map(|z| z.name)
            .find(|n| settings.stop_at.contains(n));
        self.zeros.extend(found);
        stop
    }

    /// The curve, with the work counters in the log.
    fn finish(mut self) -> Curve {
        self.log.newton_iterations = self.corrector.counters.newton;
        self.log.residual_evaluations = self.corrector.counters.residuals;
        Curve {
            points: self.points,
            zeros: self.zeros,
            log: self.log,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit circle `x² + y² − 1 = 0`, parameter y; test function x (zero at the folds in y).
    struct Circle {
        nan_above: f64,
    }

    impl ContinuationProblem for Circle {
        fn equations(&self) -> usize {
            1
        }
        fn residual(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
            out[0] = if u[0] > self.nan_above {
                f64::NAN
            } else {
                u[0] * u[0] + u[1] * u[1] - 1.0
            };
            Ok(())
        }
        fn jacobian(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
            out[0] = 2.0 * u[0];
            out[1] = 2.0 * u[1];
            Ok(())
        }
        fn parameter_components(&self) -> Vec<usize> {
            vec![1]
        }
        fn test_names(&self) -> Vec<&'static str> {
            vec!["x"]
        }
        fn test_functions(
            &self,
            u: &[f64],
            _t: &[f64],
            out: &mut [f64],
        ) -> Result<(), ContinuationError> {
            out[0] = u[0];
            Ok(())
        }
    }

    fn run(settings: &ContinuationSettings, nan_above: f64) -> Curve {
        let pr = Circle { nan_above };
        let start = initial_point(&pr, &[0.99, 0.1], settings).unwrap();
        continue_curve(&pr, start, settings).unwrap()
    }

    #[test]
    fn goes_round_the_circle_through_both_folds_and_respects_the_budget() {
        let settings = ContinuationSettings {
            ds: 0.1,
            ds_max: 0.2,
            max_steps: 60,
            ..Default::default()
        };
        let c = run(&settings, f64::INFINITY);
        assert_eq!(c.points.len(), 61);
        assert_eq!(c.log.termination, ContinuationTermination::MaxSteps);
        // the initial point was corrected at fixed y = 0.1
        assert!(
            (c.points[0].u[1] - 0.1).abs() < 1e-15
                && (c.points[0].u[0] - 0.99f64.sqrt()).abs() < 1e-14
        );
        for p in &c.points {
            assert!((p.u[0].hypot(p.u[1]) - 1.0).abs() < 1e-11);
        }
        // the zeros of x at y = ±1: the folds of the circle in y
        assert!(c.zeros.len() >= 2);
        for z in &c.zeros {
            assert!(
                z.point.u[0].abs() < 1e-12 && (z.point.u[1].abs() - 1.0).abs() < 1e-12,
                "{:?}",
                z.point.u
            );
        }
        // identical reruns give identical curves
        assert_eq!(c, run(&settings, f64::INFINITY));
    }

    #[test]
    fn stop_at_ends_the_run_at_the_first_named_zero() {
        let settings = ContinuationSettings {
            ds: 0.1,
            ds_max: 0.2,
            max_steps: 60,
            stop_at: vec!["x"],
            ..Default::default()
        };
        let c = run(&settings, f64::INFINITY);
        // the first fold of the circle (x = 0 at y = 1) ends the run; the step across it is kept
        assert_eq!(c.zeros.len(), 1);
        let z = &c.zeros[0];
        assert!(z.point.u[0].abs() < 1e-12 && (z.point.u[1] - 1.0).abs() < 1e-12);
        assert_eq!(z.after, c.points.len() - 2);
        assert_eq!(
            c.log.termination,
            ContinuationTermination::SpecialPoint {
                name: "x",
                steps: c.points.len() - 1
            }
        );
        assert!(c.points.last().unwrap().u[0] < 0.0 && c.points[c.points.len() - 2].u[0] > 0.0);
        // a name no test function has changes nothing
        let other = ContinuationSettings {
            stop_at: vec!["no such test"],
            ..settings.clone()
        };
        assert_eq!(run(&other, f64::INFINITY).points.len(), 61);
    }

    #[test]
    fn an_observer_sees_every_step_and_can_stop_the_run() {
        let pr = Circle {
            nan_above: f64::INFINITY,
        };
        let settings = ContinuationSettings {
            ds: 0.1,
            ..Default::default()
        };
        let start = initial_point(&pr, &[0.99, 0.1], &settings).unwrap();
        let mut seen = Vec::new();
        let mut obs = |r: &StepRecord<'_>| {
            seen.push((r.index, r.point.u[1]));
            if r.point.u[1] > 0.9 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        };
        let c = continue_curve_observed(&pr, start, &settings, &mut obs).unwrap();
        assert_eq!(
            c.log.termination,
            ContinuationTermination::Stopped {
                steps: c.points.len() - 1
            }
        );
        assert_eq!(seen.len(), c.points.len() - 1);
        assert!(seen
            .iter()
            .enumerate()
            .all(|(i, s)| s.0 == i + 1 && s.1 == c.points[i + 1].u[1]));
    }

    #[test]
    fn a_start_on_a_bound_stepping_out_stops_at_once() {
        let pr = Circle {
            nan_above: f64::INFINITY,
        };
        let settings = ContinuationSettings {
            ds: -0.1,
            bounds: vec![(0.1, 0.9)],
            ..Default::default()
        };
        let start = initial_point(&pr, &[0.99, 0.1], &settings).unwrap();
        let c = continue_curve(&pr, start, &settings).unwrap();
        assert_eq!(c.points.len(), 1);
        assert_eq!(
            c.log.termination,
            ContinuationTermination::Bound {
                parameter: 0,
                value: 0.1
            }
        );
    }

    #[test]
    fn lands_on_a_bound() {
        let settings = ContinuationSettings {
            ds: 0.1,
            bounds: vec![(-2.0, 0.6)],
            ..Default::default()
        };
        let c = run(&settings, f64::INFINITY);
        let last = c.points.last().unwrap();
        assert_eq!(
            c.log.termination,
            ContinuationTermination::Bound {
                parameter: 0,
                value: 0.6
            }
        );
        assert!((last.u[1] - 0.6).abs() < 1e-13 && (last.u[0] - 0.8).abs() < 1e-12);
    }

    #[test]
    fn backs_off_and_stops_where_the_residual_is_undefined() {
        // going down from y = 0.1 on the right half: x grows to 1 at y = 0; NaN beyond x = 0.999
        let settings = ContinuationSettings {
            ds: -0.05,
            ds_min: 1e-6,
            ..Default::default()
        };
        let c = run(&settings, 0.999);
        assert!(matches!(
            c.log.termination,
            ContinuationTermination::StepTooSmall(ContinuationError::StepSizeTooSmall { .. })
        ));
        assert!(
            c.log.rejections > 5 && c.log.smallest_step < 2e-6,
            "{:?}",
            c.log
        );
        assert!(c.points.last().unwrap().u[0] <= 0.999);
    }

    #[test]
    fn invalid_settings_and_bad_starts_are_errors() {
        let pr = Circle {
            nan_above: f64::INFINITY,
        };
        let bad = ContinuationSettings {
            ds_min: 1.0,
            ds_max: 0.1,
            ..Default::default()
        };
        let start = initial_point(&pr, &[0.9, 0.1], &ContinuationSettings::default()).unwrap();
        assert!(matches!(
            continue_curve(&pr, start, &bad),
            Err(ContinuationError::InvalidInput(_))
        ));
        assert!(matches!(
            initial_point(&pr, &[0.9], &bad),
            Err(ContinuationError::InvalidInput(_))
        ));
        // at y = 2 the circle has no point: Newton at fixed y fails, as an error
        assert!(initial_point(&pr, &[0.5, 2.0], &ContinuationSettings::default()).is_err());
    }

    #[test]
    fn public_types_are_send_and_sync() {
        fn check<T: Send + Sync>() {}
        check::<Curve>();
        check::<ContinuationSettings>();
        check::<ContinuationError>();
        check::<crate::Branch>();
        check::<crate::HopfCurve>();
        check::<crate::BautinCurve>();
        check::<crate::HopfNormalForm>();
    }
}
