//! Continuation of periodic orbits: the branch driver (PALC in one parameter with the period free,
//! by [`crate::core::palc`] on the [`CycleProblem`]), mesh adaptation, Floquet stability, folds of
//! cycles (LPC), period doubling (PD), Neimark–Sacker (NS), grazing, and the start of a cycle
//! branch at a Hopf point.
//!
//! The branch is computed in segments of [`CycleSettings::adapt_every`] steps (AUTO's IAD). After
//! each segment the phase reference is moved to the last point and, if adaptation is on, the mesh
//! is re-equidistributed ([`PeriodicOrbit::equidistributed_mesh`]); the last point is then
//! re-corrected on the new mesh (Newton on the hyperplane orthogonal to its tangent) and the
//! tangent recomputed; if that re-correction fails, the branch goes on on the old mesh. Every
//! pair of consecutive points lies in one segment, so the test functions are compared on one
//! discretisation. The same driver serves the delayed cycles of [`crate::delay::branch`].
//!
//! Start at a Hopf point (Kuznetsov, *Elements*, §3.5 and §10.3.3): with `A q = iωq`,
//! ⟨q, q⟩ = 1, the critical eigenvalue `μ(α) + iω(α)` and l1, the cycle near `α₀` is
//! `x(t) ≈ x₀(α) + 2 r Re(q e^{2πi t})` with `T ≈ 2π/ω` and `r² ≈ −μ'(α₀)(α − α₀)/(ω l1)`
//! ([`crate::equilibria::normal_form`]). The guess at amplitude r on the side where `r² > 0` is corrected by
//! Newton's method at fixed α and continued away from the Hopf point.

use crate::core::arclength::{arclength_dot, arclength_norm, arclength_row};
use crate::core::error::ContinuationError;
use crate::core::linalg::{norm_inf, Lu};
use crate::core::palc::{
    continue_curve_observed, initial_point, keep_going, tangent, ContinuationLog,
    ContinuationObserver, ContinuationProblem, ContinuationSettings, ContinuationTermination,
    CurvePoint, LocatedZero, StepRecord,
};
use crate::cycles::relocate::relocate_grazing;
use crate::cycles::test_functions::nontrivial;
use crate::cycles::{CycleCollocation, CycleProblem, GrazingFn, Mesh, PeriodicOrbit};
use crate::equilibria::equilibrium::{Branch, HopfPoint};
use num_complex::Complex64;
use prv_model::VectorField;

/// Settings of a cycle continuation. Every default is documented on its field.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleSettings {
    /// The PALC settings (step lengths are in the norm `(∫|Δx|² dt + ΔT² + Δα²)^{1/2}`, the
    /// integral by default as the mean of `|Δx|²` over the representation points, with
    /// `integral_arclength` by their quadrature as AUTO's). `bounds` applies to the free
    /// parameter.
    /// Default: ds = 0.01, ds_max = 0.2, max_steps = 500, Newton tolerance 1e-10, chord steps
    /// while the Newton steps contract by 0.1 or better.
    pub continuation: ContinuationSettings,
    /// Steps between re-anchoring the phase condition and re-equidistributing the mesh (AUTO's
    /// IAD). Default 3.
    pub adapt_every: usize,
    /// Re-equidistribute the mesh at a re-anchoring. Default true.
    pub adapt_mesh: bool,
    /// Re-mesh only when the current mesh is off equidistribution by more than this: when
    /// `max_j (h_j φ_j) / mean_j (h_j φ_j) − 1` exceeds it ([`PeriodicOrbit::error_density`]).
    /// 0 re-meshes at every re-anchoring, as AUTO does. Default 0.2.
    pub adapt_tolerance: f64,
    /// Stop when the period exceeds this (approach to a homoclinic orbit). Default ∞.
    pub period_max: f64,
    /// Amplitude r of the first cycle of a Hopf start (`x ≈ x₀ + 2r Re(q e^{2πit})`); the
    /// parameter offset is then `r²/κ²`. Default: 1e-3 · max(1, ‖x₀‖∞).
    pub hopf_amplitude: Option<f64>,
    /// A multiplier counts as unstable if `|μ| > 1 + stability_tol`. Default 1e-6.
    pub stability_tol: f64,
    /// Measure the arclength of ODE cycles in AUTO's norm, the quadrature
    /// `(∫|Δx|² dt + ΔT² + Δα²)^{1/2}` over the representation points, instead of the Euclidean
    /// norm of the scaled unknowns (the mean of `|Δx|²` over the points;
    /// [`CycleProblem::with_integral_arclength`]). Fewer steps at the same `ds_max` on adapted
    /// meshes; a different step history. Default false.
    pub integral_arclength: bool,
    /// Locate each grazing point again on the mesh equidistributed for its own orbit
    /// (`cycles::relocate`), so that its value does not depend on the mesh the branch carried
    /// there. Default false.
    pub relocate_grazing: bool,
}

impl Default for CycleSettings {
    fn default() -> Self {
        CycleSettings {
            continuation: ContinuationSettings {
                ds: 0.01,
                ds_max: 0.2,
                ds_min: 1e-8,
                max_steps: 500,
                newton_tol: 1e-10,
                chord_contraction: 0.1,
                ..Default::default()
            },
            adapt_every: 3,
            adapt_mesh: true,
            adapt_tolerance: 0.2,
            period_max: f64::INFINITY,
            hopf_amplitude: None,
            stability_tol: 1e-6,
            integral_arclength: false,
            relocate_grazing: false,
        }
    }
}

/// A point of a cycle branch.
#[derive(Debug, Clone, PartialEq)]
pub struct CyclePoint {
    /// The free parameter α.
    pub parameter: f64,
    /// The period T.
    pub period: f64,
    /// The orbit (collocation representation on its mesh).
    pub orbit: PeriodicOrbit,
    /// Floquet multipliers by decreasing modulus (the trivial one included).
    pub multipliers: Vec<Complex64>,
    /// Index of the trivial multiplier in `multipliers`.
    pub trivial: usize,
    /// `|μ_trivial − 1|`: a diagnostic of the discretisation.
    pub trivial_multiplier_error: f64,
    /// Non-trivial multipliers outside the unit circle.
    pub unstable: usize,
    /// Orbitally asymptotically stable.
    pub stable: bool,
    /// ‖G‖∞ of the collocation system.
    pub residual: f64,
    /// Newton iterations of the corrector.
    pub newton_iterations: usize,
    /// The mesh error estimate [`PeriodicOrbit::mesh_error`].
    pub mesh_error: f64,
    /// `min_t g(x(t))` if a grazing function was given.
    pub grazing_value: Option<f64>,
}

impl CyclePoint {
    /// `(min, max)` over the orbit of component i.
    pub fn component_range(&self, i: usize) -> (f64, f64) {
        let lo = self.orbit.minimum(&|x: &[f64]| x[i]).0;
        let hi = -self.orbit.minimum(&|x: &[f64]| -x[i]).0;
        (lo, hi)
    }
}

/// Kinds of special points on a cycle branch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum CycleSpecialKind {
    /// Fold of cycles (LPC).
    Fold,
    /// Period doubling (PD), a multiplier −1.
    PeriodDoubling,
    /// Neimark–Sacker (NS), a complex pair on the unit circle.
    NeimarkSacker,
    /// `min_t g(x(t)) = 0`: the orbit grazes the surface g = 0.
    Grazing,
}

impl CycleSpecialKind {
    /// "LPC", "PD", "NS" or "GR".
    pub fn label(&self) -> &'static str {
        match self {
            CycleSpecialKind::Fold => "LPC",
            CycleSpecialKind::PeriodDoubling => "PD",
            CycleSpecialKind::NeimarkSacker => "NS",
            CycleSpecialKind::Grazing => "GR",
        }
    }
}

/// A located special point of a cycle branch.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleSpecialPoint {
    /// What it is.
    pub kind: CycleSpecialKind,
    /// Index in [`CycleBranch::points`] of the point before it.
    pub after: usize,
    /// The cycle there.
    pub point: CyclePoint,
}

/// A branch of periodic orbits.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleBranch {
    /// Name of the free parameter.
    pub parameter: String,
    /// The parameter vector (the free one at its initial value).
    pub params: Vec<f64>,
    /// The accepted points.
    pub points: Vec<CyclePoint>,
    /// Special points in order of arclength.
    pub special: Vec<CycleSpecialPoint>,
    /// The logs of the segments.
    pub logs: Vec<ContinuationLog>,
    /// Why the run ended (termination of the last segment).
    pub termination: ContinuationTermination,
    /// Times the mesh was re-equidistributed.
    pub mesh_adaptations: usize,
    /// Factorisations of the structured collocation Jacobian (the dominant cost) over all
    /// segments: condensations for ODE cycles, forward-sweep block LUs for delayed cycles.
    pub condensations: usize,
}

impl CycleBranch {
    /// The special points of one kind.
    pub fn of_kind(&self, kind: CycleSpecialKind) -> impl Iterator<Item = &CycleSpecialPoint> {
        self.special.iter().filter(move |s| s.kind == kind)
    }

    /// Total Newton iterations over all segments.
    pub fn newton_iterations(&self) -> usize {
        self.logs.iter().map(|l| l.newton_iterations).sum()
    }

    /// Accepted steps.
    pub fn steps(&self) -> usize {
        self.points.len().saturating_sub(1)
    }

    /// Rejected steps over all segments.
    pub fn rejections(&self) -> usize {
        self.logs.iter().map(|l| l.rejections).sum()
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

/// The branch point of the curve point `c` of `pr`: its orbit, Floquet multipliers and
/// stability (by `stab_tol`), residual, mesh error and grazing value.
pub(crate) fn cycle_point<P: CycleCollocation>(
    pr: &P,
    c: &CurvePoint,
    stab_tol: f64,
) -> Result<CyclePoint, ContinuationError> {
    let nx = pr.period_index();
    let orbit = pr.unpack_orbit(&c.u);
    let (multipliers, trivial) = pr.floquet(&c.u)?;
    let nz = nontrivial(&multipliers, trivial);
    let unstable = nz.iter().filter(|z| z.norm() > 1.0 + stab_tol).count();
    let stable = nz.iter().all(|z| z.norm() < 1.0 - stab_tol);
    let mesh_error = orbit.mesh_error();
    // the GR test function is min_t g(x(t)) (already evaluated at the point)
    let grazing_value = match (pr.grazing_fn(), c.tests.get(3)) {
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

/// Newton on `G(v) = 0, ⟨t, v − u₀⟩ = 0` from `v = u₀` (re-correction after a change of mesh;
/// `⟨·,·⟩` the problem's arclength inner product).
pub(crate) fn correct_orthogonal<P: ContinuationProblem + ?Sized>(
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
    let border = arclength_row(pr, t);
    for it in 0..=settings.max_newton {
        pr.residual(&v, &mut g)?;
        r = norm_inf(&g);
        if !r.is_finite() {
            return Err(ContinuationError::NonFinite {
                quantity: "residual",
                at: v.iter().take(8).copied().collect(),
            });
        }
        if r <= settings.newton_tol * (1.0 + norm_inf(&v)) && step <= 1e3 * settings.newton_tol {
            return Ok((v, it, r));
        }
        if it == settings.max_newton {
            return Err(ContinuationError::NewtonFailed {
                iterations: it,
                residual: r,
                step,
            });
        }
        for i in 0..m {
            rhs[i] = -g[i];
        }
        let arc: f64 = border
            .iter()
            .zip(v.iter().zip(u0))
            .map(|(a, (x, y))| a * (x - y))
            .sum();
        rhs[m] = -arc;
        let du = match pr.solve_bordered(&v, &border, &rhs) {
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

/// Continues the periodic orbits of `model` from the guess `guess` at parameters `params` (the
/// free parameter `parameter` at its value in `params`), in the direction of
/// `sign(settings.continuation.ds)` of the parameter. The guess is first corrected by Newton's
/// method at fixed parameter (its phase is fixed by the integral condition against itself).
pub fn continue_cycles<M: VectorField + ?Sized>(
    model: &M,
    guess: &PeriodicOrbit,
    params: &[f64],
    parameter: &str,
    grazing: Option<GrazingFn<'_>>,
    settings: &CycleSettings,
) -> Result<CycleBranch, ContinuationError> {
    continue_cycles_observed(
        model,
        guess,
        params,
        parameter,
        grazing,
        settings,
        &mut keep_going,
    )
}

/// [`continue_cycles`] with an observer called after every accepted step of the branch (its
/// [`StepRecord::index`] counts the points of the whole branch); `Break` ends the branch there
/// with [`ContinuationTermination::Stopped`].
pub fn continue_cycles_observed<M: VectorField + ?Sized>(
    model: &M,
    guess: &PeriodicOrbit,
    params: &[f64],
    parameter: &str,
    grazing: Option<GrazingFn<'_>>,
    settings: &CycleSettings,
    observer: &mut dyn ContinuationObserver,
) -> Result<CycleBranch, ContinuationError> {
    let index = model.parameter_index(parameter)?;
    model.check_parameters(params)?;
    let pr = CycleProblem::new(model, params, index, guess, grazing)?
        .with_integral_arclength(settings.integral_arclength);
    let start = BranchStart {
        guess,
        parameter,
        params,
        alpha: params[index],
    };
    continue_segments(pr, start, settings, observer)
}

/// Where a cycle branch starts: the guess, the free parameter's name and value α, and the other
/// parameters.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BranchStart<'a> {
    /// The orbit guess (corrected at α first).
    pub(crate) guess: &'a PeriodicOrbit,
    /// The free parameter's name.
    pub(crate) parameter: &'a str,
    /// All parameters.
    pub(crate) params: &'a [f64],
    /// The free parameter's value at the guess.
    pub(crate) alpha: f64,
}

/// The last point `last` of a segment moved to the problem `npr` on a new mesh: `orbit` (the
/// orbit of `last` on the new mesh) and `torb` (the state part of its tangent there, with the
/// T- and α-components of `last.tangent`), re-corrected by Newton on the hyperplane orthogonal
/// to the tangent, with its new tangent and test functions.
pub(crate) fn recorrect<P: CycleCollocation>(
    npr: &P,
    orbit: &PeriodicOrbit,
    torb: &PeriodicOrbit,
    last: &CurvePoint,
    cs: &ContinuationSettings,
) -> Result<CurvePoint, ContinuationError> {
    let nx = npr.period_index();
    let u = npr.pack_orbit(orbit, last.u[nx + 1])?;
    let mut t = npr.pack_orbit(torb, last.tangent[nx + 1])?;
    t[nx] = last.tangent[nx];
    let nt = arclength_norm(npr, &t);
    t.iter_mut().for_each(|x| *x /= nt);
    let (u, its, r) = correct_orthogonal(npr, &u, &t, cs)?;
    let t = tangent(npr, &u, &t)?;
    let mut tests = vec![0.0; npr.test_names().len()];
    npr.test_functions(&u, &t, &mut tests)?;
    Ok(CurvePoint {
        u,
        tangent: t,
        residual: r,
        newton_iterations: its,
        tests,
    })
}

/// The special point of a located zero `z` of a segment of problem `pr` whose first point is
/// point `base` of the branch (0 LPC, 1 PD, 2 NS, 3 GR; a grazing point relocated on its own
/// mesh with [`CycleSettings::relocate_grazing`], kept where it was located if that fails), and
/// the condensations spent by the relocation's problems.
fn special_point<P: CycleCollocation>(
    pr: &P,
    z: &LocatedZero,
    base: usize,
    settings: &CycleSettings,
) -> Result<(CycleSpecialPoint, usize), ContinuationError> {
    let tol = settings.stability_tol;
    let kind = match z.test {
        0 => CycleSpecialKind::Fold,
        1 => CycleSpecialKind::PeriodDoubling,
        2 => CycleSpecialKind::NeimarkSacker,
        _ => CycleSpecialKind::Grazing,
    };
    let relocated = match kind {
        CycleSpecialKind::Grazing if settings.relocate_grazing => {
            relocate_grazing(pr, &z.point, &settings.continuation).ok()
        }
        _ => None,
    };
    let (point, spent) = match relocated {
        Some((npr, p, spent)) => (cycle_point(&npr, &p, tol)?, spent + npr.work()),
        None => (cycle_point(pr, &z.point, tol)?, 0),
    };
    let sp = CycleSpecialPoint {
        kind,
        after: base + z.after,
        point,
    };
    Ok((sp, spent))
}

/// The segmented branch driver of ODE and delayed cycles (see the module docs).
///
/// Corrects `guess` at parameter `alpha` on the curve of `pr` and continues it by PALC in
/// segments of [`CycleSettings::adapt_every`] steps, up to
/// `settings.continuation.max_steps` steps in all, within the bound of the free parameter and
/// [`CycleSettings::period_max`]. The located zeros of the test functions (0 LPC, 1 PD, 2 NS,
/// 3 GR) become special points. Between segments the step length is carried over (grown after a
/// fast last step), the phase condition is re-anchored at the last point and, if the mesh is off
/// equidistribution by more than [`CycleSettings::adapt_tolerance`], the last point is moved to
/// the equidistributed mesh and re-corrected there; if that re-correction fails, the branch
/// continues on the old mesh.
///
/// `parameter` and `params` (the free parameter at `alpha`) are reported with the branch, whose
/// `condensations` are the summed [`CycleCollocation::work`] of all the problems of the run.
pub(crate) fn continue_segments<P: CycleCollocation>(
    mut pr: P,
    branch_start: BranchStart<'_>,
    settings: &CycleSettings,
    observer: &mut dyn ContinuationObserver,
) -> Result<CycleBranch, ContinuationError> {
    let BranchStart {
        guess,
        parameter,
        params,
        alpha,
    } = branch_start;
    let cs = &settings.continuation;
    let tol = settings.stability_tol;
    let u0 = pr.pack_orbit(guess, alpha)?;
    let start = initial_point(&pr, &u0, cs)?;
    let mut points = vec![cycle_point(&pr, &start, tol)?];
    let mut special = Vec::new();
    let mut logs = Vec::new();
    let mut termination = ContinuationTermination::MaxSteps;
    let mut cur = start;
    let mut ds = cs.ds.abs();
    let mut adaptations = 0;
    let mut work = 0;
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
        let base = points.len() - 1;
        let mut on_branch = |r: &StepRecord<'_>| {
            observer.observe(&StepRecord {
                index: base + r.index,
                ..*r
            })
        };
        let curve = continue_curve_observed(&pr, cur.clone(), &seg, &mut on_branch)?;
        for z in &curve.zeros {
            let (sp, spent) = special_point(&pr, z, base, settings)?;
            special.push(sp);
            work += spent;
        }
        for c in &curve.points[1..] {
            points.push(cycle_point(&pr, c, tol)?);
        }
        let done = !matches!(curve.log.termination, ContinuationTermination::MaxSteps)
            || curve.points.len() < 2
            || points.len() > cs.max_steps;
        // a stop at a special point or by the observer counts the steps of the whole branch,
        // not of the segment
        termination = match curve.log.termination.clone() {
            ContinuationTermination::SpecialPoint { name, .. } => {
                ContinuationTermination::SpecialPoint {
                    name,
                    steps: points.len() - 1,
                }
            }
            ContinuationTermination::Stopped { .. } => ContinuationTermination::Stopped {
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
        let step = arclength_dot(&pr, &prev.tangent, &diff).abs();
        ds = if last.newton_iterations <= cs.fast_iterations {
            step * cs.grow
        } else {
            step
        }
        .clamp(cs.ds_min, cs.ds_max);
        // re-anchor the phase condition (and re-mesh)
        let orbit = pr.unpack_orbit(&last.u);
        let mut torb = pr.unpack_orbit(&last.tangent);
        torb.period = 0.0;
        work += pr.work();
        let mut moved = None;
        if settings.adapt_mesh && orbit.equidistribution_defect() > settings.adapt_tolerance {
            let mesh = orbit.equidistributed_mesh(pr.orbit_mesh().ntst)?;
            if mesh != *pr.orbit_mesh() {
                let (o, to) = (orbit.remesh(mesh.clone()), torb.remesh(mesh));
                let npr = pr.with_reference(&o)?;
                match recorrect(&npr, &o, &to, last, cs) {
                    Ok(c) => moved = Some((npr, c)),
                    Err(_) => work += npr.work(),
                }
            }
        }
        match moved {
            Some((npr, c)) => {
                adaptations += 1;
                pr = npr;
                // replace the stored last point by its re-meshed version (same cycle)
                let lp = cycle_point(&pr, &c, tol)?;
                if let Some(p) = points.last_mut() {
                    *p = lp;
                }
                cur = c;
            }
            None => {
                // same mesh: the point still solves the system with itself as phase reference
                // (the phase integral of an orbit against itself vanishes exactly under the
                // Gauss rule); its tangent and test values are kept (the multipliers do not
                // depend on the phase reference, and the tangent is only a predictor direction
                // and a transversal hyperplane for the next step)
                pr = pr.into_reference(&orbit)?;
                cur = last.clone();
            }
        }
    }
    Ok(CycleBranch {
        parameter: parameter.to_string(),
        params: params.to_vec(),
        points,
        special,
        logs,
        termination,
        mesh_adaptations: adaptations,
        condensations: work + pr.work(),
    })
}

/// The first cycle of a Hopf start: the guess from the normal form at amplitude `r`.
///
/// Returns the orbit guess on `mesh` and the parameter value `α₀ + side·r²/κ²`.
pub fn hopf_cycle_guess<M: VectorField + ?Sized>(
    model: &M,
    hopf: &HopfPoint,
    params: &[f64],
    index: usize,
    mesh: Mesh,
    amplitude: f64,
) -> Result<(PeriodicOrbit, f64), ContinuationError> {
    let an = hopf.analysis.as_ref().map_err(|e| e.clone())?;
    let nf = &an.normal_form;
    let n = model.dim();
    let kappa = an.amplitude_coefficient;
    if !(kappa.is_finite() && kappa > 0.0 && nf.eig.omega > 0.0) {
        return Err(ContinuationError::InvalidInput(format!(
            "degenerate Hopf point: κ = {kappa}, ω = {}",
            nf.eig.omega
        )));
    }
    let dalpha = an.cycle_side * (amplitude / kappa).powi(2);
    let alpha = hopf.point.parameter + dalpha;
    // equilibrium drift ẋ = −F_x⁻¹ F_α
    let x0 = &hopf.point.state;
    let mut p = params.to_vec();
    p[index] = hopf.point.parameter;
    let np = p.len();
    let mut fp = vec![0.0; n * np];
    model.param_jacobian(x0, &p, &mut fp);
    let fa: Vec<f64> = (0..n).map(|i| -fp[i * np + index]).collect();
    let xdot = Lu::new(&nf.eig.jacobian, n, "Jacobian at the Hopf point")?.solve(&fa);
    let q = &nf.eig.q;
    let period = 2.0 * std::f64::consts::PI / nf.eig.omega;
    let orbit = PeriodicOrbit::from_fn(mesh, n, period, |t, out| {
        let e = Complex64::from_polar(1.0, 2.0 * std::f64::consts::PI * t);
        for i in 0..n {
            out[i] = x0[i] + xdot[i] * dalpha + 2.0 * amplitude * (q[i] * e).re;
        }
    });
    Ok((orbit, alpha))
}

/// Starts the cycle branch at the Hopf point `hopf` of the equilibrium branch `branch` and
/// continues it away from the Hopf point (on the side where the cycle exists, from the sign of
/// `−μ'/l1`), on the discretisation `mesh`.
pub fn cycles_from_hopf<M: VectorField + ?Sized>(
    model: &M,
    branch: &Branch,
    hopf: &HopfPoint,
    mesh: Mesh,
    grazing: Option<GrazingFn<'_>>,
    settings: &CycleSettings,
) -> Result<CycleBranch, ContinuationError> {
    cycles_from_hopf_observed(
        model,
        branch,
        hopf,
        mesh,
        grazing,
        settings,
        &mut keep_going,
    )
}

/// [`cycles_from_hopf`] with an observer (see [`continue_cycles_observed`]).
pub fn cycles_from_hopf_observed<M: VectorField + ?Sized>(
    model: &M,
    branch: &Branch,
    hopf: &HopfPoint,
    mesh: Mesh,
    grazing: Option<GrazingFn<'_>>,
    settings: &CycleSettings,
    observer: &mut dyn ContinuationObserver,
) -> Result<CycleBranch, ContinuationError> {
    let index = model.parameter_index(&branch.parameter)?;
    let an = hopf.analysis.as_ref().map_err(|e| e.clone())?;
    let amp = settings
        .hopf_amplitude
        .unwrap_or(1e-3 * norm_inf(&hopf.point.state).max(1.0));
    let (guess, alpha) = hopf_cycle_guess(model, hopf, &branch.params, index, mesh, amp)?;
    let mut params = branch.params.clone();
    params[index] = alpha;
    let mut s = settings.clone();
    s.continuation.ds = settings.continuation.ds.abs() * an.cycle_side;
    continue_cycles_observed(
        model,
        &guess,
        &params,
        &branch.parameter,
        grazing,
        &s,
        observer,
    )
}
