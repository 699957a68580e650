//! The refined sweep as the report runs it (`ReportPlan::paper_sweep_dq` coarse, the fine
//! Δq = 0.1 near every Hopf point and wherever the diagram changes) against the uniform sweep at
//! Δq = 0.1 on the report's three paper cases
//! (Figs 5, 6a, 6b at ζ = 0.39, δ = 3, ΔT = 1000): the uniform sweep's bistable ranges found,
//! every range and Hopf point resolved at the fine step with the same classes around the Hopf
//! points, a range found only by the refined sweep confirmed by a direct longer simulation, and
//! fewer integrator steps.

use prv_analysis::sweep::same_attractor;
use prv_analysis::*;
use prv_model::closed_form::vessel_valve::beta_boundaries;
use prv_model::ValvePoint;

const ZETA: f64 = 0.39;
const DELTA: f64 = 3.0;
const FINE: f64 = 0.1;

/// The report's coarse step and refinement.
fn report_grid() -> (f64, Refinement) {
    let plan = ReportPlan::default();
    assert!((plan.sweep_refinement.fine_dq - FINE).abs() < 1e-12);
    (plan.paper_sweep_dq, plan.sweep_refinement)
}

fn point(beta: f64, q: f64) -> ValvePoint {
    ValvePoint::from_vector([ZETA, DELTA, beta, q]).unwrap()
}

/// The two sweeps of one case: uniform at Δq = 0.1 and refined as the report refines it.
fn both(beta: f64, q_min: f64, q_max: f64) -> (Sweep, Sweep) {
    let (coarse, refinement) = report_grid();
    let o = |dq| SweepOptions {
        q_min,
        q_max,
        dq,
        ..SweepOptions::default()
    };
    let p = point(beta, q_min);
    let uniform = sweep(&p, &o(FINE), &NoProgress).unwrap();
    let refined = refined_sweep(&p, &o(coarse), &refinement, &NoProgress).unwrap();
    (uniform, refined)
}

/// The steps a sweep's points cost (both branches), from the integrator's counts.
fn steps(s: &Sweep) -> u64 {
    s.up.iter()
        .chain(&s.down)
        .filter_map(|p| p.steady.as_ref())
        .map(|s| s.stats.steps)
        .sum()
}

fn class_at(s: &Sweep, q: f64) -> (Option<SteadyClass>, Option<SteadyClass>) {
    let i = s.q.iter().position(|x| (x - q).abs() < 1e-9).unwrap();
    (
        s.up[i].steady.as_ref().map(|p| p.class),
        s.down[i].steady.as_ref().map(|p| p.class),
    )
}

/// The up and down final states of the sweep `s` at `q`, each run on for 3ΔT: two steady states
/// that are not the same attractor (the sweep's own test, [`same_attractor`] at its tolerances).
fn two_attractors_persist(s: &Sweep, q: f64, label: &str) {
    let i = s.q.iter().position(|x| (x - q).abs() < 1e-9).unwrap();
    let o = SweepOptions::default();
    let long = SteadyOptions {
        t_run: 3.0 * o.steady.t_run,
        ..o.steady.clone()
    };
    let model = long.model().unwrap();
    let params = [ZETA, DELTA, s.beta, q];
    let run = |p: &SweepPoint| {
        let x0 = p.steady.as_ref().unwrap().final_state;
        steady_state(&model, &params, x0, &long).unwrap()
    };
    let (a, b) = (run(&s.up[i]), run(&s.down[i]));
    assert!(
        !same_attractor(&a, &b, o.agree_rtol, o.agree_atol),
        "{label}: q = {q}: one attractor {a:?} {b:?}"
    );
}

fn check_case(label: &str, beta: f64, q_min: f64, q_max: f64) {
    let (u, r) = both(beta, q_min, q_max);
    let coarse = report_grid().0;
    // the refined grid: coarse steps or fine ones, every point on the uniform grid
    for w in r.q.windows(2) {
        let h = w[1] - w[0];
        assert!(
            h > FINE - 1e-9 && h < coarse + 1e-9,
            "{label}: step {h} at {}",
            w[0]
        );
    }
    for q in &r.q {
        assert!(
            u.q.iter().any(|x| (x - q).abs() < 1e-9),
            "{label}: {q} off grid"
        );
    }
    // the bistable ranges: each of the uniform sweep's is found, its ends to within two fine
    // steps (where a range ends at a period doubling of the chatter or at the crisis of the
    // irregular motion, which attractor a sweep lands on depends on the state it carries, so a
    // uniform fine sweep's ends move too)
    let ranges =
        |s: &Sweep| -> Vec<(f64, f64)> { s.bistable.iter().map(|b| (b.q_min, b.q_max)).collect() };
    let (ru, rr) = (ranges(&u), ranges(&r));
    let near = |a: &(f64, f64), b: &(f64, f64)| {
        (a.0 - b.0).abs() < 2.0 * FINE + 1e-9 && (a.1 - b.1).abs() < 2.0 * FINE + 1e-9
    };
    for a in &ru {
        assert!(
            rr.iter().any(|b| near(a, b)),
            "{label}: uniform {ru:?}, refined {rr:?}"
        );
    }
    for b in &rr {
        // the refined sweep resolves each range and its ends at the fine step
        for q in [b.0 - FINE, b.0, b.1, b.1 + FINE] {
            if q > r.q[0] && q < r.q[r.q.len() - 1] {
                assert!(
                    r.q.iter().any(|x| (x - q).abs() < 1e-9),
                    "{label}: range {b:?} not resolved at {q}: {:?}",
                    r.q
                );
            }
        }
        // a range the uniform sweep does not have is a real coexistence: the two attractors
        // the refined sweep found there stay apart in a direct simulation 3 times as long
        if !ru.iter().any(|a| near(a, b)) {
            two_attractors_persist(&r, b.0, label);
        }
    }
    // the same Hopf points, with the fine step within ±0.3 of each and the same classes there
    assert_eq!(u.hopf.len(), r.hopf.len(), "{label}");
    for h in &r.hopf {
        for q in u.q.iter().filter(|q| (*q - h.q).abs() <= 0.3) {
            assert!(
                r.q.iter().any(|x| (x - q).abs() < 1e-9),
                "{label}: {q} near the Hopf point {} missing",
                h.q
            );
            assert_eq!(class_at(&u, *q), class_at(&r, *q), "{label}: q = {q}");
        }
    }
    // cheaper: fewer points and fewer integrator steps
    assert!(r.q.len() < u.q.len(), "{label}: {} points", r.q.len());
    assert!(
        steps(&r) < steps(&u),
        "{label}: {} ≥ {}",
        steps(&r),
        steps(&u)
    );
    eprintln!(
        "{label}: uniform {} points, {} steps; refined {} points, {} steps; ranges {rr:?}",
        u.q.len(),
        steps(&u),
        r.q.len(),
        steps(&r)
    );
}

#[test]
fn fig5_refined_sweep_matches_the_uniform_fine_sweep() {
    let beta = beta_boundaries(&point(1.0, 5.0)).unwrap().unwrap().0;
    check_case("Fig 5", beta, 3.0, 8.0);
}

#[test]
fn fig6a_refined_sweep_matches_the_uniform_fine_sweep() {
    check_case("Fig 6a", 12.0, 0.2, 12.0);
}

#[test]
fn fig6b_refined_sweep_matches_the_uniform_fine_sweep() {
    check_case("Fig 6b", 6.0, 0.2, 12.0);
}

#[test]
fn the_fine_step_must_divide_the_coarse_step() {
    let o = SweepOptions {
        q_min: 1.0,
        q_max: 2.0,
        dq: 0.2,
        ..SweepOptions::default()
    };
    let r = Refinement {
        fine_dq: 0.07,
        ..Refinement::default()
    };
    assert!(refined_sweep(&point(6.0, 1.0), &o, &r, &NoProgress).is_err());
}
