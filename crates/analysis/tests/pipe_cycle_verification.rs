//! Verification of Fig 10's cycles (τ = 0.25, ζ = 0.39, φ = 48.2, δ = 3) as the report does it:
//! a cycle whose trivial-mode residual exceeds 1e-6 is recomputed at degree 7 and then on
//! refined meshes, unless the valve flow reverses on its orbit. Checked against independent
//! facts: the valve flow `f(T) + f(T − τ)` of Eq 37 read off the orbits for the flow-reversal
//! flags, and the convergence of the residual at the collocation order on uniform meshes.

use prv_analysis::pipe::PipeCase;
use prv_analysis::pipe_cycles::{
    flow_reverses, pipe_cycle_branch, pipe_cycles, PipeCycleOptions, PipeCycleReport,
    REFINED_DEGREE,
};
use prv_analysis::pipe_flow_reversal::{
    orbit_eigen_residual, pressure_drop_zeros, refine_flow_reversal_cycle, FlowReversalRefinement,
    FlowReversalSequence, SolvedFlowPipe,
};
use prv_analysis::pipe_flow_reversal_branch::{
    branch_flow_reversal_refinement, verify_flow_reversal_cycles,
};
use prv_continuation::{
    delay_cycle_floquet, integrated_trivial_mode_residual, refine_delay_cycle, CollocationNodes,
    ContinuationProblem, CyclePoint, Ddae, DelayCycleProblem, DelayCycleSettings, DelayedSystem,
    IntegratedCheckOptions, Mesh, MeshRefinement, SubspaceIteration,
};
use prv_model::VesselValvePipe;

const TAU: f64 = 0.25;

fn case(q: f64) -> PipeCase {
    PipeCase {
        q,
        zeta: 0.39,
        phi: 48.2,
        delta: 3.0,
    }
}

/// The report's options of Fig 10 (NTST 100, 4 refinement rounds from degree 7), without the
/// relocation of the folds (tested elsewhere).
fn options(refine: bool) -> PipeCycleOptions {
    PipeCycleOptions {
        tau: TAU,
        ntst: 100,
        refinement: refine.then(|| MeshRefinement {
            max_rounds: 4,
            raise_degree: Some(REFINED_DEGREE),
            fold_max_ntst: 100,
            ..Default::default()
        }),
        ..PipeCycleOptions::default()
    }
}

/// Whether the pressure drop across the valve `u = y3 − f(t) + f(t − τ/T)` (the signed root's
/// argument in Eq 37) takes both signs on the orbit, sampled at 64 points per interval.
fn pressure_drop_changes_sign(c: &CyclePoint) -> bool {
    let orbit = &c.orbit;
    let (mut w, mut wd) = ([0.0; 4], [0.0; 4]);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for j in 0..orbit.mesh.ntst {
        for i in 0..64 {
            let t = orbit.mesh.t[j] + orbit.mesh.h(j) * i as f64 / 64.0;
            orbit.eval(t, &mut w);
            orbit.eval(t - TAU / orbit.period, &mut wd);
            let u = w[2] - w[3] + wd[3];
            (lo, hi) = (lo.min(u), hi.max(u));
        }
    }
    lo < 0.0 && hi > 0.0
}

fn report(q: f64) -> PipeCycleReport {
    pipe_cycles(&case(q), &options(true)).unwrap()
}

#[test]
fn fig10_every_cycle_without_flow_reversal_is_verified_and_the_flags_match_the_valve_flow() {
    for (q, reversing) in [(3.0, false), (10.0, true)] {
        let r = report(q);
        let (_, raw) = pipe_cycle_branch(&case(q), &options(false)).unwrap();
        let d = &r.diagnostics;
        eprintln!(
            "q = {q}: {} points, {} refined, {} unverified, {} with flow reversal, NTST ≤ {}",
            r.points.len(),
            d.refined_points,
            d.unverified_points,
            d.flow_reversal_points,
            d.max_ntst
        );
        assert_eq!(raw.points.len(), r.points.len());
        assert!(
            d.refined_points > 0 && d.max_ncol == REFINED_DEGREE,
            "{d:?}"
        );
        // every cycle is verified except those on which the flow reverses
        assert_eq!(d.unverified_smooth_points, 0, "{d:?}");
        for p in &r.points {
            assert_eq!(p.verified, p.eigen_residual <= 1e-6);
            assert!(p.verified || p.flow_reversal, "β = {}: {p:?}", p.beta);
        }
        assert_eq!(d.flow_reversal_points > 0, reversing, "{d:?}");
        // the flags agree with the sign of the pressure drop on a finer sampling of the computed
        // orbits (the flagged cycles are not refined: their orbits are the branch's)
        for (p, c) in r.points.iter().zip(&raw.points) {
            if p.flow_reversal || p.ncol == 4 {
                assert_eq!(
                    p.flow_reversal,
                    pressure_drop_changes_sign(c),
                    "β = {}",
                    p.beta
                );
            }
        }
    }
}

/// Newton at fixed β for the orbit of `c` interpolated onto `mesh`; the trivial-mode residual
/// of the corrected cycle.
fn residual_on(c: &CyclePoint, params: &[f64], mesh: Mesh) -> f64 {
    let sys = Ddae(&VesselValvePipe::default());
    let index = sys.parameter_index("beta").unwrap();
    let orbit = c.orbit.remesh(mesh);
    let pr =
        DelayCycleProblem::new(&sys, params, index, &orbit, None, CollocationNodes::Radau).unwrap();
    let mut u = pr.pack(&orbit, c.parameter).unwrap();
    let m = pr.equations();
    let mut border = vec![0.0; m + 1];
    border[pr.period_component() + 1] = 1.0;
    let mut g = vec![0.0; m];
    for _ in 0..20 {
        pr.residual(&u, &mut g).unwrap();
        let rhs: Vec<f64> = g.iter().map(|x| -x).chain([0.0]).collect();
        let du = pr.solve_bordered(&u, &border, &rhs).unwrap().unwrap();
        u.iter_mut().zip(&du).for_each(|(x, d)| *x += d);
        if du.iter().fold(0.0_f64, |a, x| a.max(x.abs())) < 1e-12 {
            break;
        }
    }
    pr.residual(&u, &mut g).unwrap();
    assert!(g.iter().all(|x| x.abs() < 1e-9), "Newton converged");
    pr.trivial_mode_residual(&u).unwrap()
}

#[test]
fn fig10_q10_residual_of_a_refined_cycle_falls_at_the_collocation_order() {
    // the refined cycle that needed the most intervals: nearest the flow reversal
    let r = report(10.0);
    let (k, _) = r
        .points
        .iter()
        .enumerate()
        .filter(|(_, p)| !p.flow_reversal)
        .max_by_key(|(_, p)| p.ntst)
        .unwrap();
    assert!(r.points[k].ntst > 100 && r.points[k].verified);
    let (_, raw) = pipe_cycle_branch(&case(10.0), &options(false)).unwrap();
    let c = &raw.points[k];
    let mut params = raw.params.clone();
    params[2] = c.parameter;
    let sizes = [100, 150, 200];
    let res: Vec<f64> = sizes
        .iter()
        .map(|&n| residual_on(c, &params, Mesh::uniform(n, REFINED_DEGREE).unwrap()))
        .collect();
    let degree4 = residual_on(c, &params, Mesh::uniform(100, 4).unwrap());
    eprintln!(
        "β = {}: degree 4 {degree4:.2e}, degree 7 on {sizes:?}: {res:?}",
        c.parameter
    );
    // the residual of the derivative falls like h^m (m = 7) once the valve's near-closure is
    // resolved: at least h^(m − 1) from 100 to 200 intervals, and at every refinement
    let order = (res[0] / res[2]).ln() / 2f64.ln();
    assert!(
        order > 6.0,
        "order {order} from 100 to 200 intervals: {res:?}"
    );
    assert!(res.windows(2).all(|p| p[1] < 0.5 * p[0]), "{res:?}");
    assert!(degree4 > 100.0 * res[0]);
    assert!(res[2] <= 1e-6);
}

#[test]
fn fig10_q10_refinement_does_not_verify_a_cycle_with_flow_reversal() {
    // why such cycles are not refined: the signed root is not differentiable where the pressure
    // drop vanishes, and refinement does not bring the residual down
    let r = report(10.0);
    let k = r.points.iter().position(|p| p.flow_reversal).unwrap();
    let k = k + (r.points.len() - k) / 4;
    assert!(r.points[k].flow_reversal && !r.points[k].verified);
    let (_, raw) = pipe_cycle_branch(&case(10.0), &options(false)).unwrap();
    // the report's refinement (degree 7, then up to 3 rounds of splitting) does not verify it:
    // either a correction on the finer mesh fails (Newton at the signed root's infinite slope)
    // or the residual stays above the check
    let sys = Ddae(&VesselValvePipe::default());
    let settings = DelayCycleSettings {
        nodes: CollocationNodes::Radau,
        ..Default::default()
    };
    let refinement = options(true).refinement.unwrap();
    let c = refine_delay_cycle(&sys, &raw, k, None, &settings, &refinement).unwrap();
    eprintln!(
        "β = {}: residual {:.2e} → {:.2e} after {} rounds (NTST {}, degree {})",
        r.points[k].beta,
        r.points[k].eigen_residual,
        c.error,
        c.rounds,
        c.point.orbit.mesh.ntst,
        c.point.orbit.mesh.ncol
    );
    assert!(!c.verified && c.error > 1e-5, "{}", c.error);
}

#[test]
fn fig10_q10_flow_reversal_cycle_is_verified_on_a_mesh_aligned_to_the_pressure_drop_zeros() {
    let (_, raw) = pipe_cycle_branch(&case(10.0), &options(false)).unwrap();
    let first = raw
        .points
        .iter()
        .position(|c| flow_reverses(c, TAU))
        .unwrap();
    // the cycle of the test above (β = 8.15699): the degree-7 correction failed there
    let k = first + (raw.points.len() - first) / 4;
    let c = &raw.points[k];
    let mut params = raw.params.clone();
    params[2] = c.parameter;
    // the solved form of Eq 37 gives today's check on the branch's own orbits (the implicit rows
    // divided by their slope in f), on a smooth cycle and on this one
    let settings = DelayCycleSettings {
        nodes: CollocationNodes::Radau,
        ..Default::default()
    };
    let sys = Ddae(&VesselValvePipe::default());
    for j in [first / 2, k] {
        let p = &raw.points[j];
        let mut pj = raw.params.clone();
        pj[2] = p.parameter;
        let today = delay_cycle_floquet(&sys, &raw, p, &settings)
            .unwrap()
            .eigen_residual;
        let solved = orbit_eigen_residual(&p.orbit, p.parameter, &pj).unwrap();
        assert!(
            (today - solved).abs() <= 1e-6 * today,
            "cycle {j}: {today:e} vs {solved:e}"
        );
    }
    let aligned =
        refine_flow_reversal_cycle(c, &params, &FlowReversalRefinement::default()).unwrap();
    let uniform = FlowReversalRefinement {
        base_ntst: 400,
        grading: 0,
        rounds: 1,
        ..Default::default()
    };
    let uniform = refine_flow_reversal_cycle(c, &params, &uniform).unwrap();
    eprintln!(
        "β = {}: aligned NTST {} residual {:.2e} T {:.12}, uniform NTST 400 residual {:.2e} \
         T {:.12}, zeros {:?}",
        c.parameter,
        aligned.orbit.mesh.ntst,
        aligned.eigen_residual,
        aligned.orbit.period,
        uniform.eigen_residual,
        uniform.orbit.period,
        aligned.zeros
    );
    // the flow reverses twice a period, and the cycle passes the check on the aligned mesh
    assert_eq!(aligned.zeros.len(), 2);
    assert!(aligned.eigen_residual <= 1e-6, "{}", aligned.eigen_residual);
    // on the uniform mesh of degree 7 it does not, although the period agrees (second method)
    assert!(uniform.eigen_residual > 1e-5, "{}", uniform.eigen_residual);
    let dt = (aligned.orbit.period - uniform.orbit.period).abs();
    assert!(dt < 1e-9 * aligned.orbit.period, "{dt:e}");
    // a wrong cycle fails the check: f perturbed by 1e-4 of its amplitude
    let wrong = with_flow_perturbed(&aligned.orbit, 1e-4);
    let rho = orbit_eigen_residual(&wrong, c.parameter, &params).unwrap();
    eprintln!("perturbed: {rho:.2e}");
    assert!(rho > 1e-5, "{rho}");
}

#[test]
fn fig10_q10_integrated_check_agrees_with_the_collocation_check_and_does_not_verify_a_flow_reversal_cycle(
) {
    // the trivial mode checked a second way: M v by integrating the DDAE linearised along the
    // orbit (prv-integrate's adaptive DDAE stepper) instead of the collocation's discretised M
    let (_, raw) = pipe_cycle_branch(&case(10.0), &options(false)).unwrap();
    let sys = SolvedFlowPipe::default();
    let o = IntegratedCheckOptions::default();
    let params_at = |beta: f64| {
        let mut p = raw.params.clone();
        p[2] = beta;
        p
    };
    let (mut compared, mut resolved) = (0, 0);
    for c in raw.points.iter().step_by(3) {
        let p = params_at(c.parameter);
        let collocation = orbit_eigen_residual(&c.orbit, c.parameter, &p).unwrap();
        let integrated = integrated_trivial_mode_residual(&sys, &c.orbit, &p, &o)
            .unwrap()
            .eigen_residual;
        if collocation > 1e-5 {
            // where the orbit's own error dominates, both methods measure it
            let ratio = integrated / collocation;
            assert!(
                (0.5..2.0).contains(&ratio),
                "β = {}: {integrated:e} vs {collocation:e}",
                c.parameter
            );
            compared += 1;
        } else if collocation <= 1e-7 {
            // and a resolved cycle passes both (the integration error is below the check)
            assert!(integrated <= 1e-6, "β = {}: {integrated:e}", c.parameter);
            resolved += 1;
        }
    }
    eprintln!("{compared} cycles compared above 1e-5, {resolved} resolved");
    assert!(compared >= 10 && resolved >= 10, "{compared}, {resolved}");
    // the flow-reversal cycle of the tests above on a uniform mesh of degree 7: the integrated
    // check fails it too, so the collocation check failed on the orbit's derivative (the jump of
    // f'' between mesh points), not on the discretisation of M
    let first = raw
        .points
        .iter()
        .position(|c| flow_reverses(c, TAU))
        .unwrap();
    let c = &raw.points[first + (raw.points.len() - first) / 4];
    let p = params_at(c.parameter);
    let uniform = FlowReversalRefinement {
        base_ntst: 400,
        grading: 0,
        rounds: 1,
        ..Default::default()
    };
    let f = refine_flow_reversal_cycle(c, &p, &uniform).unwrap();
    let integrated = integrated_trivial_mode_residual(&sys, &f.orbit, &p, &o)
        .unwrap()
        .eigen_residual;
    eprintln!(
        "β = {}: uniform NTST 400 degree 7: collocation {:.2e}, integrated {integrated:.2e}",
        c.parameter, f.eigen_residual
    );
    assert!(
        integrated > 5e-6 && f.eigen_residual > 5e-6,
        "{integrated:e}"
    );
    // a wrong cycle fails the integrated check: f of a resolved cycle perturbed by 1e-4 of its
    // amplitude
    let good = &raw.points[first / 2];
    let mut wrong = good.orbit.clone();
    let fmax = wrong
        .values
        .chunks(4)
        .map(|w| w[3].abs())
        .fold(0.0, f64::max);
    for (k, w) in wrong.values.chunks_mut(4).enumerate() {
        let t = wrong.mesh.time(k);
        w[3] += 1e-4 * fmax * (2.0 * std::f64::consts::PI * t).sin();
    }
    let p = params_at(good.parameter);
    let (before, after) = (
        integrated_trivial_mode_residual(&sys, &good.orbit, &p, &o)
            .unwrap()
            .eigen_residual,
        integrated_trivial_mode_residual(&sys, &wrong, &p, &o)
            .unwrap()
            .eigen_residual,
    );
    eprintln!("resolved cycle {before:.2e}, perturbed {after:.2e}");
    assert!(before <= 1e-6 && after > 1e-5, "{before:e} → {after:e}");
}

#[test]
fn fig10_q10_flow_reversal_cycle_near_grazing_is_verified_with_the_zeros_as_unknowns() {
    // cycle 110 of the branch (β = 8.16647, near grazing): on meshes aligned to the zeros of
    // the previous correction it ended at 4.9e-6 (three rounds, ≈ 1 000 intervals); with the
    // zeros as unknowns every break is a mesh point after one correction
    let (_, raw) = pipe_cycle_branch(&case(10.0), &options(false)).unwrap();
    let c = &raw.points[110];
    assert!(flow_reverses(c, TAU));
    let mut params = raw.params.clone();
    params[2] = c.parameter;
    let moving = FlowReversalRefinement {
        uniform_start: true,
        zeros_as_unknowns: true,
        ..Default::default()
    };
    let aligned = refine_flow_reversal_cycle(c, &params, &moving).unwrap();
    eprintln!(
        "β = {}: NTST {}, residual {:.2e}, T {:.12}, zeros {:?}",
        c.parameter,
        aligned.orbit.mesh.ntst,
        aligned.eigen_residual,
        aligned.orbit.period,
        aligned.zeros
    );
    assert!(aligned.eigen_residual <= 1e-6, "{}", aligned.eigen_residual);
    // the zeros followed are those of the pressure drop (found again by bisection on the
    // result; u ≈ c|c|/a² vanishes quadratically, so its sign change is located only to
    // ≈ √ε of the phase), and each is a mesh boundary
    let bisected = pressure_drop_zeros(&aligned.orbit, TAU, 16);
    assert_eq!(bisected.len(), 2, "{bisected:?}");
    for (z, b) in aligned.zeros.iter().zip(&bisected) {
        assert!((z - b).abs() < 1e-7, "{z} vs {b}");
        assert!(
            aligned.orbit.mesh.t.iter().any(|&t| (t - z).abs() < 1e-14),
            "zero {z} not a mesh point"
        );
    }
    // the same cycle as the third of a sequence (cycles 108, 109, 110: each started from the
    // secant through its aligned neighbours, the Jacobian kept while the chord steps contract):
    // every one verified, and cycle 110 the standalone one (the period to 1e-9, the zeros to
    // 1e-7: the meshes differ, the layout chosen at other start zeros)
    let mut sequence = FlowReversalSequence::new(&raw.params, &moving);
    let mut last = None;
    for k in [108, 109, 110] {
        let f = sequence.refine(&raw.points[k]).unwrap();
        let a = f.correction.as_ref().unwrap();
        eprintln!(
            "sequence, cycle {k}: NTST {}, residual {:.2e}, {} Jacobians, steps {:?}",
            f.orbit.mesh.ntst, f.eigen_residual, a.jacobians, a.steps
        );
        assert!(f.eigen_residual <= 1e-6, "cycle {k}: {}", f.eigen_residual);
        last = Some(f);
    }
    let last = last.unwrap();
    assert!((last.orbit.period - aligned.orbit.period).abs() < 1e-9);
    for (a, b) in last.zeros.iter().zip(&aligned.zeros) {
        assert!(
            (a - b).abs() < 1e-7,
            "{:?} vs {:?}",
            last.zeros,
            aligned.zeros
        );
    }
    // the period agrees with the uniform degree-7 correction of 400 intervals (a second mesh,
    // the breaks off it: its check fails)
    let uniform = FlowReversalRefinement {
        base_ntst: 400,
        grading: 0,
        rounds: 1,
        ..Default::default()
    };
    let uniform = refine_flow_reversal_cycle(c, &params, &uniform).unwrap();
    assert!(uniform.eigen_residual > 1e-5, "{}", uniform.eigen_residual);
    let dt = (aligned.orbit.period - uniform.orbit.period).abs();
    assert!(dt < 1e-8 * aligned.orbit.period, "{dt:e}");
    // a wrong cycle fails the check: f perturbed by 1e-5 of its amplitude
    let wrong = with_flow_perturbed(&aligned.orbit, 1e-5);
    let rho = orbit_eigen_residual(&wrong, c.parameter, &params).unwrap();
    eprintln!("perturbed: {rho:.2e}");
    assert!(rho > 1e-5, "{rho}");
}

/// The orbit with its pipe flow f perturbed by `relative` of its amplitude times
/// sin(2π t/T): a wrong cycle that the trivial-mode check must fail.
fn with_flow_perturbed(
    orbit: &prv_continuation::PeriodicOrbit,
    relative: f64,
) -> prv_continuation::PeriodicOrbit {
    let mut wrong = orbit.clone();
    let fmax = wrong
        .values
        .chunks(4)
        .map(|w| w[3].abs())
        .fold(0.0, f64::max);
    for (p, w) in wrong.values.chunks_mut(4).enumerate() {
        let t = wrong.mesh.time(p);
        w[3] += relative * fmax * (2.0 * std::f64::consts::PI * t).sin();
    }
    wrong
}

#[test]
fn fig10_q10_dominant_multipliers_by_subspace_iteration_are_the_dense_monodromys() {
    // cycle 110 (flow reversal, near grazing) corrected on 200 uniform intervals of degree 7:
    // its monodromy operator has 284 rows, so that its dense eigenvalues (the independent
    // method) are cheap; the subspace iteration applies the same operator factored once
    let (_, raw) = pipe_cycle_branch(&case(10.0), &options(false)).unwrap();
    let c = &raw.points[110];
    let mut params = raw.params.clone();
    params[2] = c.parameter;
    let uniform = FlowReversalRefinement {
        grading: 0,
        rounds: 1,
        ..Default::default()
    };
    let f = refine_flow_reversal_cycle(c, &params, &uniform).unwrap();
    let sys = SolvedFlowPipe::default();
    let index = sys.parameter_index("beta").unwrap();
    let pr = DelayCycleProblem::new(
        &sys,
        &params,
        index,
        &f.orbit,
        None,
        CollocationNodes::Radau,
    )
    .unwrap();
    let u = pr.pack(&f.orbit, c.parameter).unwrap();
    let dense = pr.deflated_floquet(&u).unwrap();
    let iterated = pr
        .dominant_multipliers(&u, &SubspaceIteration::default())
        .unwrap();
    eprintln!(
        "dense {:?}\niterated {:?} residuals {:?} in {} iterations",
        &dense.multipliers[..4],
        iterated.multipliers,
        iterated.residuals,
        iterated.iterations
    );
    assert!(iterated.converged);
    // the check is the one without forming M, to the last bit, and the dense one to rounding
    assert_eq!(
        iterated.eigen_residual.to_bits(),
        pr.trivial_mode_residual(&u).unwrap().to_bits()
    );
    assert!((iterated.eigen_residual - dense.eigen_residual).abs() < 1e-9 * dense.eigen_residual);
    assert!((iterated.trivial - 1.0).abs() <= iterated.eigen_residual);
    // the dominant non-trivial multiplier (real, ≈ 0.98: the cycle is stable) is the dense
    // deflated one; every other Ritz value is within ten times its residual of a dense
    // eigenvalue (those beyond the dominant one need not have converged)
    let dominant = iterated.multipliers[0];
    assert!(
        dominant.im == 0.0 && dominant.re > 0.95 && dominant.re < 1.0,
        "{dominant}"
    );
    assert!(
        (dominant - dense.multipliers[0]).norm() < 1e-9,
        "{dominant}"
    );
    for (z, r) in iterated.multipliers.iter().zip(&iterated.residuals) {
        let nearest = dense
            .multipliers
            .iter()
            .map(|d| (d - z).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest <= 10.0 * r.max(1e-10),
            "{z}: {nearest:e}, residual {r:e}"
        );
    }
}

#[test]
fn fig10_q10_flow_reversal_cycles_of_a_branch_are_verified_with_their_stability() {
    // cycles 78–85 of the branch as a branch of their own, recomputed in turn as the report's
    // option does (the mesh layout and the Jacobian kept from cycle to cycle)
    let (_, raw) = pipe_cycle_branch(&case(10.0), &options(false)).unwrap();
    let settings = DelayCycleSettings {
        nodes: CollocationNodes::Radau,
        ..Default::default()
    };
    let sys = Ddae(&VesselValvePipe::default());
    let checks: Vec<_> = (78..86)
        .map(|k| delay_cycle_floquet(&sys, &raw, &raw.points[k], &settings).unwrap())
        .collect();
    let mut part = raw.clone();
    part.points = raw.points[78..86].to_vec();
    let refinement = branch_flow_reversal_refinement();
    let verified = verify_flow_reversal_cycles(&part, TAU, &refinement);
    assert_eq!(verified.len(), 8);
    let mut ntst = Vec::new();
    for (v, coarse) in verified.iter().zip(&checks) {
        let (p, f) = (&v.point, &v.floquet);
        eprintln!(
            "β = {}: NTST {}, ρ {:.2e}, dominant {} (branch, NTST 100 degree 4: {}, ρ {:.1e}), \
             error {:.1e}",
            p.parameter,
            p.orbit.mesh.ntst,
            f.eigen_residual,
            f.multipliers[0],
            coarse.multipliers[0],
            coarse.eigen_residual,
            v.multiplier_error
        );
        assert!(p.orbit.mesh.ntst > 900 && p.orbit.mesh.ncol == 7);
        assert!(f.eigen_residual <= 1e-6, "{}", f.eigen_residual);
        // the stability the branch knows (stable, the dominant multiplier ≈ 0.98 on its coarse
        // mesh, within its own check), now decided within the verified discretisation's error
        assert!(p.stable && coarse.multipliers[0].norm() < 1.0);
        assert!(f.multipliers[0].norm() < 1.0 - v.multiplier_error);
        assert!((f.multipliers[0] - coarse.multipliers[0]).norm() < 10.0 * coarse.eigen_residual);
        assert!(p.trivial_multiplier_error <= f.eigen_residual);
        ntst.push(p.orbit.mesh.ntst);
    }
    // the layout is kept: most cycles on a mesh of the same size as their neighbour's
    let same = ntst.windows(2).filter(|w| w[0] == w[1]).count();
    assert!(same >= 5, "{ntst:?}");
}
