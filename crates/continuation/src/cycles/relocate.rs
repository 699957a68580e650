//! A grazing point located again on a mesh of its own: the mesh equidistributed for the located
//! orbit, so that the reported value does not depend on the mesh the branch happened to carry
//! when it crossed the point (which depends on the step history through the re-meshings).
//!
//! Why grazing and not the other special points: the grazing test `min_t g(x(t))` reads the
//! collocation polynomial between the mesh points, where its error is `O(h^{m+1})` and depends
//! on the mesh (≈ 1e-8 in q for the valve at NTST 50, NCOL 4), while the period, the parameter
//! and the multipliers — the fold, PD and NS tests — are superconvergent (`O(h^{2m})`, de Boor–
//! Swartz 1973) and move by ≈ 1e-13 between meshes.
//!
//! The relocation: the orbit and tangent of the located point are started at the orbit's
//! minimum of the test (a time shift, [`crate::PeriodicOrbit::remesh_shifted`]), so that the
//! minimum falls on the mesh point t = 0, where the collocation solution is superconvergent
//! (`O(h^{2m})`, and so is the minimum's value: near it `x'` is `O(h^m)` and moves the minimum by
//! `O(h^{2m})`); they are moved to the mesh equidistributed for that orbit
//! ([`crate::PeriodicOrbit::equidistributed_mesh`]), re-corrected
//! there on the hyperplane orthogonal to the tangent, and the zero of the test is found by the
//! secant method in the arclength s along that tangent, each trial point corrected on the curve
//! (`⟨t, v − u_c − s t⟩ = 0`). This is repeated [`RELOCATION_PASSES`] times from the relocated
//! orbit, the mesh converging to the one equidistributed for the grazing orbit itself.

use super::branch::{correct_orthogonal, recorrect};
use super::CycleCollocation;
use crate::core::error::ContinuationError;
use crate::core::palc::{tangent, ContinuationProblem, ContinuationSettings, CurvePoint};

/// Passes of re-meshing and relocation.
const RELOCATION_PASSES: usize = 2;

/// Secant iterations per pass before the relocation fails.
const MAX_SECANT: usize = 30;

/// The grazing point at the located point `z` of problem `pr`, relocated on its own
/// equidistributed mesh: the problem on that mesh, the point (with its tangent and test
/// functions), and the condensations spent by the intermediate problems.
pub(crate) fn relocate_grazing<P: CycleCollocation>(
    pr: &P,
    z: &CurvePoint,
    cs: &ContinuationSettings,
) -> Result<(P, CurvePoint, usize), ContinuationError> {
    let g = pr
        .grazing_fn()
        .ok_or_else(|| ContinuationError::InvalidInput("no grazing function".into()))?;
    let mut work = 0;
    let mut cur: Option<(P, CurvePoint)> = None;
    for _ in 0..RELOCATION_PASSES {
        let (from, point) = match &cur {
            Some((p, c)) => (p, c),
            None => (pr, z),
        };
        let orbit = from.unpack_orbit(&point.u);
        let mut torb = from.unpack_orbit(&point.tangent);
        torb.period = 0.0;
        // the orbit started at its minimum, so that the minimum is a mesh point (t = 0)
        let t_min = orbit.minimum(g).1;
        let started = orbit.remesh_shifted(orbit.mesh.clone(), t_min);
        let mesh = started.equidistributed_mesh(from.orbit_mesh().ntst)?;
        let (o, to) = (
            orbit.remesh_shifted(mesh.clone(), t_min),
            torb.remesh_shifted(mesh, t_min),
        );
        let npr = from.with_reference(&o)?;
        let start = recorrect(&npr, &o, &to, point, cs)?;
        let found = secant_zero(&npr, &start, cs)?;
        if let Some((p, _)) = cur.replace((npr, found)) {
            work += p.work();
        }
    }
    let (npr, point) = cur.expect("at least one pass");
    Ok((npr, point, work))
}

/// The zero of the grazing test `min_t g(x(t))` along the curve through `start`, by the secant
/// method in the arclength along `start.tangent` to `location_tol`; the point with its tangent
/// and all test functions.
fn secant_zero<P: CycleCollocation>(
    pr: &P,
    start: &CurvePoint,
    cs: &ContinuationSettings,
) -> Result<CurvePoint, ContinuationError> {
    let g = pr
        .grazing_fn()
        .ok_or_else(|| ContinuationError::InvalidInput("no grazing function".into()))?;
    let t = &start.tangent;
    let at = |s: f64| -> Result<(Vec<f64>, usize, f64, f64), ContinuationError> {
        let u0: Vec<f64> = start.u.iter().zip(t).map(|(x, d)| x + s * d).collect();
        let (u, its, r) = correct_orthogonal(pr, &u0, t, cs)?;
        let f = pr.unpack_orbit(&u).minimum(g).0;
        Ok((u, its, r, f))
    };
    let (mut s0, mut f0) = (0.0, pr.unpack_orbit(&start.u).minimum(g).0);
    let mut s1 = 1e-6;
    let mut p1 = at(s1)?;
    for _ in 0..MAX_SECANT {
        let f1 = p1.3;
        if f1 == 0.0 || (s1 - s0).abs() <= cs.location_tol * (1.0 + s1.abs()) {
            let (u, its, r, _) = p1;
            let tn = tangent(pr, &u, t)?;
            let mut tests = vec![0.0; pr.test_names().len()];
            pr.test_functions(&u, &tn, &mut tests)?;
            return Ok(CurvePoint {
                u,
                tangent: tn,
                residual: r,
                newton_iterations: its,
                tests,
            });
        }
        let s2 = s1 - f1 * (s1 - s0) / (f1 - f0);
        if !s2.is_finite() {
            break;
        }
        (s0, f0) = (s1, f1);
        s1 = s2;
        p1 = at(s1)?;
    }
    Err(ContinuationError::LocationFailed {
        kind: "GR",
        ds: s1,
        residual: p1.3.abs(),
    })
}
