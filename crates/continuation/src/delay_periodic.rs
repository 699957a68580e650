//! Branches of periodic orbits of constant-delay DDEs and DDAEs: pseudo-arclength continuation
//! ([`crate::palc`]) of the [`DelayCycleProblem`] in one parameter with the period free, mesh
//! adaptation, Floquet multipliers with the trivial-multiplier check, folds (LPC), PD, NS and
//! grazing, and the start at a delayed Hopf point.
//!
//! The branch is computed in segments of [`CycleSettings::adapt_every`] steps, as
//! [`crate::periodic`]: after each segment the phase reference is moved to the last point and the
//! mesh re-equidistributed if it is off equidistribution by more than
//! [`CycleSettings::adapt_tolerance`] (the last point is then re-corrected on the new mesh).
//!
//! Start at a Hopf point `λ = iω` of the linearisation at the equilibrium `w₀` (from
//! [`crate::delay_hopf`]): with `Δ(iω) q = 0`, `p Δ'(iω) q = 1`, crossing speed `μ' = Re dλ/dα`
//! and `l1 = Re c1/ω` for that q, the normal form `z' = (μ'(α − α₀) + iω) z + c1 z|z|²` gives
//! the cycle `w(t) ≈ w₀(α) + 2 r Re(q e^{2πi t})`, `T ≈ 2π/ω`, with
//! `r² = −μ'(α − α₀)/(ω l1)` (Kuznetsov, *Elements*, §3.5), i.e. `α = α₀ − ω l1 r²/μ'`.

use crate::collocation::{nontrivial, GrazingFn, Mesh, PeriodicOrbit};
use crate::delay_collocation::{CollocationNodes, DelayCycleProblem, DelayedSystem};
use crate::delay_hopf::{HopfPoint, LyapunovCoefficient};
use crate::error::ContinuationError;
use crate::linalg::{dot, norm2, norm_inf, Lu};
use crate::palc::{
    continue_curve, initial_point, tangent, ContinuationLog, ContinuationProblem,
    ContinuationSettings, CurvePoint, Termination,
};
use crate::periodic::{CyclePoint, CycleSettings, CycleSpecialKind, CycleSpecialPoint};
use num_complex::Complex64;

/// Settings of a delayed cycle continuation.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DelayCycleSettings {
    /// The cycle-continuation settings (steps, bounds, mesh adaptation, Hopf amplitude,
    /// stability tolerance), as for ODE cycles.
    pub cycles: CycleSettings,
    /// Where the differential equations are collocated. Default: Gauss points.
    pub nodes: CollocationNodes,
}

/// A branch of periodic orbits of a delayed system, with the run's report.
#[derive(Debug, Clone, PartialEq)]
pub struct DelayCycleBranch {
    /// Name of the free parameter.
    pub parameter: String,
    /// The parameter vector (the free one at its initial value).
    pub params: Vec<f64>,
    /// The accepted points (multipliers from the discretised monodromy operator).
    pub points: Vec<CyclePoint>,
    /// Special points (LPC, PD, NS, GR) in order of arclength.
    pub special: Vec<CycleSpecialPoint>,
    /// The logs of the segments (rejections, Newton iterations, residuals).
    pub logs: Vec<ContinuationLog>,
    /// Why the run ended.
    pub termination: Termination,
    /// Times the mesh was re-equidistributed.
    pub mesh_adaptations: usize,
    /// Sparse LU factorisations of the bordered Jacobian.
    pub factorisations: usize,
}

impl DelayCycleBranch {
    /// The special points of one kind.
    pub fn of_kind(&self, kind: CycleSpecialKind) -> impl Iterator<Item = &CycleSpecialPoint> {
        self.special.iter().filter(move |s| s.kind == kind)
    }

    /// Accepted steps.
    pub fn steps(&self) -> usize {
        self.points.len().saturating_sub(1)
    }

    /// Rejected steps over all segments.
    pub fn rejections(&self) -> usize {
        self.logs.iter().map(|l| l.rejections).sum()
    }

    /// Total Newton iterations.
    pub fn newton_iterations(&self) -> usize {
        self.logs.iter().map(|l| l.newton_iterations).sum()
    }

    /// The largest ‖G‖∞ over the accepted points.
    pub fn max_residual(&self) -> f64 {
        self.points.iter().fold(0.0, |a, p| a.max(p.residual))
    }

    /// The largest `|μ_trivial − 1|` over the accepted points.
    pub fn max_trivial_multiplier_error(&self) -> f64 {
        self.points
            .iter()
            .fold(0.0, |a, p| a.max(p.trivial_multiplier_error))
    }
}

fn cycle_point<S: DelayedSystem + ?Sized>(
    pr: &DelayCycleProblem<'_, S>,
    c: &CurvePoint,
    grazing: Option<GrazingFn<'_>>,
    stab_tol: f64,
) -> Result<CyclePoint, ContinuationError> {
    let nx = pr.period_component();
    let orbit = pr.unpack(&c.u);
    let (multipliers, trivial) = pr.multipliers(&c.u)?;
    let nz = nontrivial(&multipliers, trivial);
    let unstable = nz.iter().filter(|z| z.norm() > 1.0 + stab_tol).count();
    let stable = nz.iter().all(|z| z.norm() < 1.0 - stab_tol);
    let mesh_error = orbit.mesh_error();
    let grazing_value = match (grazing, c.tests.get(3)) {
        (Some(_), Some(v)) => Some(*v),
        (Some(g), None) => Some(orbit.minimum(g).0),
        (None, _) => None,
    };
    Ok(CyclePoint {
        parameter: c.u[nx + 1],
        period: c.u[nx],
        trivial_multiplier_error: (multipliers[trivial] - 1.0).norm(),
        orbit,
        multipliers,
        trivial,
        unstable,
        stable,
        residual: c.residual,
        newton_iterations: c.newton_iterations,
        mesh_error,
        grazing_value,
    })
}

/// Newton on `G(v) = 0, t·(v − u₀) = 0` from `v = u₀` (re-correction after a change of mesh).
fn correct_orthogonal<P: ContinuationProblem + ?Sized>(
    pr: &P,
    u0: &[f64],
    t: &[f64],
    settings: &ContinuationSettings,
) -> Result<(Vec<f64>, usize, f64), ContinuationError> {
    let m = pr.equations();
    let mut v = u0.to_vec();
    let mut g = vec![0.0; m];
    let mut rhs = vec![0.0; m + 1];
    let mut step = f64::INFINITY;
    let mut r = f64::INFINITY;
    for it in 0..=settings.max_newton {
        pr.residual(&v, &mut g)?;
        r = norm_inf(&g);
        if r <= settings.newton_tol * (1.0 + norm_inf(&v)) && step <= 1e3 * settings.newton_tol {
            return Ok((v, it, r));
        }
        if it == settings.max_newton || !r.is_finite() {
            break;
        }
        for i in 0..m {
            rhs[i] = -g[i];
        }
        rhs[m] = -t
            .iter()
            .zip(v.iter().zip(u0))
            .map(|(a, (x, y))| a * (x - y))
            .sum::<f64>();
        let du = match pr.solve_bordered(&v, t, &rhs) {
            Some(d) => d?,
            None => {
                return Err(ContinuationError::InvalidInput(
                    "problem has no structured solve".into(),
                ))
            }
        };
        v.iter_mut().zip(&du).for_each(|(x, d)| *x += d);
        step = norm_inf(&du);
    }
    Err(ContinuationError::NewtonFailed {
        iterations: settings.max_newton,
        residual: r,
        step,
    })
}

/// Continues the periodic orbits of `sys` from the guess `guess` at parameters `params` (the
/// free parameter `parameter` at its value in `params`) in the direction of
/// `sign(settings.continuation.ds)`. The guess is first corrected at fixed parameter.
pub fn continue_delay_cycles<S: DelayedSystem + ?Sized>(
    sys: &S,
    guess: &PeriodicOrbit,
    params: &[f64],
    parameter: &str,
    grazing: Option<GrazingFn<'_>>,
    dsettings: &DelayCycleSettings,
) -> Result<DelayCycleBranch, ContinuationError> {
    let settings = &dsettings.cycles;
    let nodes = dsettings.nodes;
    let index = sys.parameter_index(parameter)?;
    let pr = DelayCycleProblem::new(sys, params, index, guess, grazing, nodes)?;
    let u0 = pr.pack(guess, params[index])?;
    let start = initial_point(&pr, &u0, &settings.continuation)?;
    let cs = &settings.continuation;
    let tol = settings.stability_tol;
    let mut pr = pr;
    let mut points = vec![cycle_point(&pr, &start, grazing, tol)?];
    let mut special = Vec::new();
    let mut logs = Vec::new();
    let mut termination = Termination::MaxSteps;
    let mut cur = start;
    let mut ds = cs.ds.abs();
    let mut adaptations = 0;
    let mut factorisations = 0;
    let every = if settings.adapt_every == 0 {
        usize::MAX
    } else {
        settings.adapt_every
    };
    let mut bounds = cs.bounds.clone();
    bounds.truncate(1);
    if settings.period_max.is_finite() {
        if bounds.is_empty() {
            bounds.push((f64::NEG_INFINITY, f64::INFINITY));
        }
        bounds.push((0.0, settings.period_max));
    }
    while points.len() <= cs.max_steps {
        let seg = ContinuationSettings {
            ds,
            max_steps: every.min(cs.max_steps + 1 - points.len()),
            bounds: bounds.clone(),
            ..cs.clone()
        };
        let curve = continue_curve(&pr, cur.clone(), &seg)?;
        let base = points.len() - 1;
        for z in &curve.zeros {
            let kind = match z.test {
                0 => CycleSpecialKind::Fold,
                1 => CycleSpecialKind::PeriodDoubling,
                2 => CycleSpecialKind::NeimarkSacker,
                _ => CycleSpecialKind::Grazing,
            };
            special.push(CycleSpecialPoint {
                kind,
                after: base + z.after,
                point: cycle_point(&pr, &z.point, grazing, tol)?,
            });
        }
        for c in &curve.points[1..] {
            points.push(cycle_point(&pr, c, grazing, tol)?);
        }
        let done = !matches!(curve.log.termination, Termination::MaxSteps)
            || curve.points.len() < 2
            || points.len() > cs.max_steps;
        // a stop at a special point counts the steps of the whole branch, not of the segment
        termination = match curve.log.termination.clone() {
            Termination::SpecialPoint { name, .. } => Termination::SpecialPoint {
                name,
                steps: points.len() - 1,
            },
            t => t,
        };
        logs.push(curve.log);
        if done {
            break;
        }
        let k = curve.points.len();
        let (prev, last) = (&curve.points[k - 2], &curve.points[k - 1]);
        let diff: Vec<f64> = last.u.iter().zip(&prev.u).map(|(a, b)| a - b).collect();
        let step = dot(&prev.tangent, &diff).abs();
        ds = if last.newton_iterations <= cs.fast_iterations {
            step * cs.grow
        } else {
            step
        }
        .clamp(cs.ds_min, cs.ds_max);
        let orbit = pr.unpack(&last.u);
        let nx = pr.period_component();
        let mut torb = pr.unpack(&last.tangent);
        torb.period = 0.0;
        let new_mesh =
            if settings.adapt_mesh && orbit.equidistribution_defect() > settings.adapt_tolerance {
                orbit.equidistributed_mesh(pr.mesh().ntst)?
            } else {
                pr.mesh().clone()
            };
        let alpha = last.u[nx + 1];
        factorisations += pr.factorisations();
        let mut moved = None;
        if new_mesh != *pr.mesh() {
            // re-correct on the new mesh; if that fails, keep the old one
            let o = orbit.remesh(new_mesh.clone());
            let mut to = torb.remesh(new_mesh);
            to.period = 0.0;
            let npr = DelayCycleProblem::new(sys, params, index, &o, grazing, nodes)?;
            let u = npr.pack(&o, alpha)?;
            let mut t = npr.pack(&to, last.tangent[nx + 1])?;
            t[nx] = last.tangent[nx];
            let nt = norm2(&t);
            t.iter_mut().for_each(|x| *x /= nt);
            let attempt = correct_orthogonal(&npr, &u, &t, cs).and_then(|(u, its, r)| {
                let t = tangent(&npr, &u, &t)?;
                let mut tests = vec![0.0; npr.test_names().len()];
                npr.test_functions(&u, &t, &mut tests)?;
                Ok(CurvePoint {
                    u,
                    tangent: t,
                    residual: r,
                    newton_iterations: its,
                    tests,
                })
            });
            factorisations += npr.factorisations();
            if let Ok(c) = attempt {
                moved = Some((npr, c));
            }
        }
        match moved {
            Some((npr, c)) => {
                adaptations += 1;
                pr = npr;
                let lp = cycle_point(&pr, &c, grazing, tol)?;
                if let Some(p) = points.last_mut() {
                    *p = lp;
                }
                cur = c;
            }
            None => {
                // same mesh: the point still solves the system with itself as phase reference
                // (the Gauss rule integrates w·w' of a polynomial exactly, and ∫ w·w' = 0 over a
                // period); its tangent and test values are kept
                pr = DelayCycleProblem::new(sys, params, index, &orbit, grazing, nodes)?;
                cur = last.clone();
            }
        }
    }
    Ok(DelayCycleBranch {
        parameter: parameter.to_string(),
        params: params.to_vec(),
        points,
        special,
        logs,
        termination,
        mesh_adaptations: adaptations,
        factorisations: factorisations + pr.factorisations(),
    })
}

/// The first cycle of a Hopf start (see the module docs): the orbit guess at amplitude `r` on
/// `mesh` and the parameter value `α₀ − ω l1 r²/μ'`.
///
/// `equilibrium` is `w₀` at `α₀ = hopf.parameter`; `params` holds the other parameters.
#[allow(clippy::too_many_arguments)]
pub fn delay_hopf_cycle_guess<S: DelayedSystem + ?Sized>(
    sys: &S,
    equilibrium: &[f64],
    params: &[f64],
    index: usize,
    hopf: &HopfPoint,
    lyapunov: &LyapunovCoefficient,
    mesh: Mesh,
    amplitude: f64,
) -> Result<(PeriodicOrbit, f64), ContinuationError> {
    let d = sys.dim();
    let (omega, mu, l1) = (hopf.omega, hopf.crossing_speed, lyapunov.l1);
    if equilibrium.len() != d || lyapunov.vectors.q.len() != d {
        return Err(ContinuationError::InvalidInput(format!(
            "Hopf start: equilibrium of length {}, eigenvector of length {}, system dimension {d}",
            equilibrium.len(),
            lyapunov.vectors.q.len()
        )));
    }
    if !(omega > 0.0 && mu != 0.0 && mu.is_finite() && l1 != 0.0 && l1.is_finite()) {
        return Err(ContinuationError::InvalidInput(format!(
            "degenerate Hopf point: ω = {omega}, μ' = {mu}, l1 = {l1}"
        )));
    }
    let dalpha = -omega * l1 * amplitude * amplitude / mu;
    let mut p = params.to_vec();
    p[index] = hopf.parameter;
    // equilibrium drift: (A_0 + Σ A_k) w₀' = −F_α
    let nd = sys.n_delays();
    let mut wd = Vec::with_capacity(d * nd);
    for _ in 0..nd {
        wd.extend_from_slice(equilibrium);
    }
    let mut jac = vec![0.0; d * d * (1 + nd)];
    sys.jacobians(equilibrium, &wd, &p, &mut jac);
    let mut a = vec![0.0; d * d];
    for b in 0..=nd {
        for (x, y) in a.iter_mut().zip(&jac[b * d * d..(b + 1) * d * d]) {
            *x += y;
        }
    }
    let np = p.len();
    let mut fp = vec![0.0; d * np];
    sys.param_jacobian(equilibrium, &wd, &p, &mut fp);
    let fa: Vec<f64> = (0..d).map(|i| -fp[i * np + index]).collect();
    let drift = Lu::new(&a, d, "Jacobian sum at the Hopf point")?.solve(&fa);
    let q = &lyapunov.vectors.q;
    let period = 2.0 * std::f64::consts::PI / omega;
    let orbit = PeriodicOrbit::from_fn(mesh, d, period, |t, out| {
        let e = Complex64::from_polar(1.0, 2.0 * std::f64::consts::PI * t);
        for i in 0..d {
            out[i] = equilibrium[i] + drift[i] * dalpha + 2.0 * amplitude * (q[i] * e).re;
        }
    });
    Ok((orbit, hopf.parameter + dalpha))
}

/// Starts the cycle branch at a delayed Hopf point and continues it away from the Hopf point
/// (on the side `sign(−l1/μ')` where the cycle exists), on `mesh`. The amplitude of the first
/// cycle is [`CycleSettings::hopf_amplitude`] of [`DelayCycleSettings::cycles`] (default `1e-3 · max(1, ‖w₀‖∞)`).
#[allow(clippy::too_many_arguments)]
pub fn delay_cycles_from_hopf<S: DelayedSystem + ?Sized>(
    sys: &S,
    equilibrium: &[f64],
    params: &[f64],
    parameter: &str,
    hopf: &HopfPoint,
    lyapunov: &LyapunovCoefficient,
    mesh: Mesh,
    grazing: Option<GrazingFn<'_>>,
    settings: &DelayCycleSettings,
) -> Result<DelayCycleBranch, ContinuationError> {
    let index = sys.parameter_index(parameter)?;
    let amp = settings
        .cycles
        .hopf_amplitude
        .unwrap_or(1e-3 * norm_inf(equilibrium).max(1.0));
    let (guess, alpha) =
        delay_hopf_cycle_guess(sys, equilibrium, params, index, hopf, lyapunov, mesh, amp)?;
    let mut p = params.to_vec();
    p[index] = alpha;
    let mut s = settings.clone();
    s.cycles.continuation.ds =
        settings.cycles.continuation.ds.abs() * (alpha - hopf.parameter).signum();
    continue_delay_cycles(sys, &guess, &p, parameter, grazing, &s)
}
