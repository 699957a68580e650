//! Cycles of the vessel–valve–pipe models (Fig 10 case τ = 0.25, ζ = 0.39, φ = 48.2, δ = 3)
//! against independent facts: long direct simulations by the delay solvers, the Hopf normal form
//! with the first Lyapunov coefficient, and the paper's sub/supercritical verdicts.

use prv_analysis::pipe::PipeCase;
use prv_analysis::pipe_cycles::{pipe_cycle_branch, pipe_cycles, PipeCycleOptions};
use prv_continuation::CyclePoint;
use prv_integrate::{solve_ddae, solve_dde, Method, NoObserver, SolverOptions, Trajectory};
use prv_model::{VesselValvePipe, VesselValvePipeStiff};

fn case(q: f64) -> PipeCase {
    PipeCase {
        q,
        zeta: 0.39,
        phi: 48.2,
        delta: 3.0,
    }
}

/// Up-crossings of `y1 = level` in `[t0, t1]`, located by bisection on the dense output.
fn crossings(tr: &Trajectory, level: f64, t0: f64, t1: f64) -> Vec<f64> {
    let mut w = vec![0.0; tr.x_final.len()];
    let mut g = |t: f64| {
        tr.dense.as_ref().unwrap().eval(t, &mut w).unwrap();
        w[0] - level
    };
    let n = ((t1 - t0) / 0.01) as usize;
    let mut out = Vec::new();
    let mut a = t0;
    let mut ga = g(a);
    for i in 1..=n {
        let b = t0 + (t1 - t0) * i as f64 / n as f64;
        let gb = g(b);
        if ga < 0.0 && gb >= 0.0 {
            let (mut lo, mut hi) = (a, b);
            for _ in 0..60 {
                let m = 0.5 * (lo + hi);
                if g(m) < 0.0 {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            out.push(0.5 * (lo + hi));
        }
        a = b;
        ga = gb;
    }
    out
}

/// max y1 over `[t0, t1]` (dense sampling refined by golden section).
fn max_y1(tr: &Trajectory, t0: f64, t1: f64) -> f64 {
    let mut w = vec![0.0; tr.x_final.len()];
    let mut f = |t: f64| {
        tr.dense.as_ref().unwrap().eval(t, &mut w).unwrap();
        w[0]
    };
    let n = ((t1 - t0) / 0.005) as usize;
    let (mut tb, mut fb) = (t0, f64::NEG_INFINITY);
    for i in 0..=n {
        let t = t0 + (t1 - t0) * i as f64 / n as f64;
        let v = f(t);
        if v > fb {
            fb = v;
            tb = t;
        }
    }
    let (mut a, mut b) = (tb - 0.005, tb + 0.005);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (c, d) = (b - r * (b - a), a + r * (b - a));
        if f(c) > f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    f(0.5 * (a + b))
}

/// Simulates from the cycle's own history for `periods` periods and compares the period (mean
/// of the last five crossing intervals) and max y1 (last period) with the collocation values.
fn compare_with_simulation(c: &CyclePoint, stiffness: Option<f64>, periods: f64) -> (f64, f64) {
    let t = c.period;
    let orbit = c.orbit.clone();
    let history = move |s: f64, out: &mut [f64]| orbit.eval(s / t, out);
    let t_end = periods * t;
    let opts = SolverOptions::with(Method::Dop853, 1e-11, 1e-13);
    let tr = match stiffness {
        None => {
            let p = c_params(c, None);
            solve_ddae(
                &VesselValvePipe::default(),
                &p,
                &history,
                (0.0, t_end),
                &opts,
                &mut NoObserver,
            )
            .unwrap()
        }
        Some(s) => {
            let p = c_params(c, Some(s));
            solve_dde(
                &VesselValvePipeStiff::default(),
                &p,
                &history,
                (0.0, t_end),
                &opts,
                &mut NoObserver,
            )
            .unwrap()
        }
    };
    let (lo, hi) = c.component_range(0);
    let x = crossings(&tr, 0.5 * (lo + hi), t_end - 6.5 * t, t_end);
    assert!(x.len() >= 6, "{} crossings", x.len());
    let k = x.len();
    let period = (x[k - 1] - x[k - 6]) / 5.0;
    let amp = max_y1(&tr, x[k - 2], x[k - 1]);
    ((period - t).abs(), (amp - hi).abs())
}

fn c_params(c: &CyclePoint, stiffness: Option<f64>) -> Vec<f64> {
    case(Q_SIM)
        .parameters(c.parameter, 0.25, stiffness)
        .unwrap()
}

const Q_SIM: f64 = 3.0;

fn branch(q: f64, stiffness: Option<f64>, ntst: usize, steps: usize) -> Vec<CyclePoint> {
    let o = PipeCycleOptions {
        stiffness,
        ntst,
        max_steps: steps,
        ds_max: 3.0,
        ..Default::default()
    };
    pipe_cycle_branch(&case(q), &o).unwrap().1.points
}

/// The first stable cycle of lift amplitude (max − min) above 1.
fn first_stable_large(pts: &[CyclePoint]) -> &CyclePoint {
    pts.iter()
        .find(|p| {
            let (lo, hi) = p.component_range(0);
            p.stable && hi - lo > 1.0
        })
        .expect("a stable cycle of amplitude > 1")
}

#[test]
fn stable_ddae_cycle_agrees_with_a_long_simulation() {
    let pts = branch(Q_SIM, None, 80, 30);
    // a stable cycle of clearly finite amplitude, away from the Hopf point
    let c = first_stable_large(&pts);
    let (lo, hi) = c.component_range(0);
    assert!(hi - lo > 0.5 && lo > 0.1, "y1 in [{lo}, {hi}]");
    assert!(c.trivial_multiplier_error < 1e-8);
    let (dt, da) = compare_with_simulation(c, None, 40.0);
    assert!(
        dt < 1e-6 && da < 1e-6,
        "period error {dt:e}, amplitude error {da:e}"
    );
}

#[test]
fn stable_stiff_cycle_agrees_with_a_long_simulation() {
    let pts = branch(Q_SIM, Some(100.0), 80, 30);
    let c = first_stable_large(&pts);
    let (lo, hi) = c.component_range(0);
    assert!(hi - lo > 0.5 && lo > 0.1, "y1 in [{lo}, {hi}]");
    assert!(c.trivial_multiplier_error < 1e-8);
    let (dt, da) = compare_with_simulation(c, Some(100.0), 40.0);
    assert!(
        dt < 1e-6 && da < 1e-6,
        "period error {dt:e}, amplitude error {da:e}"
    );
}

#[test]
fn amplitude_near_the_hopf_point_follows_l1() {
    // normal form: (lift amplitude)² = 4 μ'(β − β_cr)/(−ω l1) + O((β − β_cr)²), l1 for q_{y1} = 1.
    // The slope d(a²)/dβ along the computed branch is compared (insensitive to the O(1e-7)
    // offset between the collocation's and the spectral method's Hopf points).
    for stiffness in [None, Some(100.0)] {
        let o = PipeCycleOptions {
            stiffness,
            ntst: 40,
            max_steps: 6,
            ds_max: 0.05,
            ..Default::default()
        };
        let (h, b) = pipe_cycle_branch(&case(3.0), &o).unwrap();
        assert_eq!(h.kind, "supercritical");
        let predicted = 4.0 * h.crossing_speed / (-h.omega * h.l1);
        let a2: Vec<(f64, f64)> = b
            .points
            .iter()
            .map(|p| {
                let (lo, hi) = p.component_range(0);
                (p.parameter, (0.5 * (hi - lo)).powi(2))
            })
            .collect();
        assert!(a2.len() >= 5);
        for w in a2[2..].windows(2) {
            let slope = (w[1].1 - w[0].1) / (w[1].0 - w[0].0);
            assert!(
                (slope / predicted - 1.0).abs() < 1e-4,
                "S = {stiffness:?}: slope {slope} vs {predicted} at β − β_cr = {:e}",
                w[1].0 - h.beta
            );
        }
    }
}

#[test]
fn fig10_cases_sub_and_supercritical_with_fold_near_the_hopf_point() {
    // q = 3: supercritical, stable branch to the grazing point
    let o = PipeCycleOptions {
        max_steps: 60,
        ds_max: 3.0,
        ..Default::default()
    };
    let r = pipe_cycles(&case(3.0), &o).unwrap();
    assert!((r.hopf.beta - 7.1512275973).abs() < 1e-8, "{}", r.hopf.beta);
    assert_eq!(r.hopf.kind, "supercritical");
    let large: Vec<_> = r
        .points
        .iter()
        .filter(|p| p.y1_max - p.y1_min > 0.05 && p.y1_min > 0.1)
        .collect();
    assert!(large.len() > 5 && large.iter().all(|p| p.stable));
    assert!(large.iter().all(|p| p.trivial_multiplier_error < 1e-6));
    // the run stops at the grazing point (nothing is computed past it) and ends with it
    assert!(
        r.diagnostics
            .termination
            .starts_with("SpecialPoint { name: \"GR\""),
        "{}",
        r.diagnostics.termination
    );
    assert!(r.diagnostics.steps < o.max_steps);
    assert_eq!(r.grazing.len(), 1);
    let last = r.points.last().unwrap();
    assert_eq!(last.beta, r.grazing[0].beta);
    assert!(last.y1_min.abs() < 1e-9, "{}", last.y1_min);
    // q = 10: subcritical, the unstable branch folds back at a β within 1e-2 of β_cr
    let r = pipe_cycles(&case(10.0), &o).unwrap();
    assert!((r.hopf.beta - 7.8006181229).abs() < 1e-8, "{}", r.hopf.beta);
    assert!((r.hopf.l1 - 8.929e-5).abs() < 1e-7, "{}", r.hopf.l1);
    assert_eq!(r.hopf.kind, "subcritical");
    let fold = &r.folds[0];
    assert!(
        fold.beta < r.hopf.beta && r.hopf.beta - fold.beta < 1e-2,
        "{fold:?}"
    );
    assert!(fold.trivial_multiplier_error < 1e-8);
    // unstable between the Hopf point and the fold, stable beyond it
    let (before, after): (Vec<_>, Vec<_>) = r.points[1..]
        .iter()
        .filter(|p| p.y1_max - p.y1_min > 0.05 && p.y1_min > 0.1)
        .partition(|p| p.beta > fold.beta && p.y1_max - p.y1_min < fold.y1_max - fold.y1_min);
    assert!(!before.is_empty() && before.iter().all(|p| !p.stable));
    assert!(!after.is_empty() && after.iter().all(|p| p.stable));
}

#[test]
fn s_model_converges_to_the_ddae_at_first_order_in_one_over_s() {
    // q = 10: β_cr, ω, l1 and the fold of cycles near the Hopf point; the error at S = 100 is ten
    // times that at S = 1000 (first order in 1/S), to within 10 %
    let o = PipeCycleOptions {
        max_steps: 30,
        ..Default::default()
    };
    let rows =
        prv_analysis::pipe_cycles::convergence_in_stiffness(&case(10.0), &o, &[100.0, 1000.0])
            .unwrap();
    let (a, b, lim) = (&rows[0], &rows[1], &rows[2]);
    assert_eq!(lim.stiffness, None);
    let fold = |r: &prv_analysis::pipe_cycles::StiffnessRow| r.fold_beta.unwrap();
    for (name, x100, x1000, x) in [
        ("beta_cr", a.beta_cr, b.beta_cr, lim.beta_cr),
        ("omega", a.omega, b.omega, lim.omega),
        ("l1", a.l1, b.l1, lim.l1),
        ("fold", fold(a), fold(b), fold(lim)),
    ] {
        let ratio = (x100 - x) / (x1000 - x);
        assert!(
            (ratio - 10.0).abs() < 1.0,
            "{name}: {x100} {x1000} → {x}, ratio {ratio}"
        );
    }
    assert!(lim.fold_trivial_multiplier_error.unwrap() < 1e-8);
    assert!(fold(lim) < lim.beta_cr && lim.beta_cr - fold(lim) < 1e-2);
}

/// Fig 10's branch at `q` (DDAE) on `ntst` intervals, verified by local mesh refinement of the
/// trivial-multiplier check if `refine`.
fn fig10_branch(q: f64, ntst: usize, refine: bool) -> prv_analysis::pipe_cycles::PipeCycleReport {
    let o = PipeCycleOptions {
        ntst,
        refinement: refine.then(|| prv_continuation::MeshRefinement {
            check: prv_continuation::VerificationCheck::TrivialMultiplier,
            ..Default::default()
        }),
        ..PipeCycleOptions::default()
    };
    pipe_cycles(&case(q), &o).unwrap()
}

#[test]
fn fig10_q3_refinement_reduces_the_multiplier_error_and_the_fold_is_mesh_independent() {
    let plain = fig10_branch(3.0, 100, false);
    let (a, b) = (fig10_branch(3.0, 100, true), fig10_branch(3.0, 140, true));
    let tol = prv_continuation::MeshRefinement::default().tolerance;
    // the same branch: the refined cycles replace the failing ones at their place
    assert_eq!(plain.points.len(), a.points.len());
    let failing = plain
        .points
        .iter()
        .filter(|p| p.trivial_multiplier_error > tol)
        .count();
    assert!(failing > 0, "the q = 3 branch has cycles to refine");
    // a cycle is replaced only if a refined mesh improves it
    assert!(a.diagnostics.refined_points > 0 && a.diagnostics.refined_points <= failing);
    assert!(a.diagnostics.max_ntst > 100);
    let mut gains = Vec::new();
    for (p, r) in plain.points.iter().zip(&a.points) {
        assert!((p.beta - r.beta).abs() < 1e-3, "{} vs {}", p.beta, r.beta);
        if p.trivial_multiplier_error > tol {
            assert!(r.trivial_multiplier_error <= p.trivial_multiplier_error);
            gains.push(p.trivial_multiplier_error / r.trivial_multiplier_error);
        } else {
            assert_eq!(p, r);
        }
    }
    // near the fold and the grazing point (a second multiplier close to the trivial one) a
    // finer mesh gains a factor of 1 to 6 only: the check is limited there by the conditioning
    // of the multiplier, not by the mesh
    eprintln!("error reduction factors of the refined cycles: {gains:?}");
    assert!(gains.iter().any(|g| *g > 1.5), "{gains:?}");
    assert!(a.diagnostics.unverified_points <= failing);
    // the fold located again on the refined meshes of two base meshes agrees to 1e-6, while
    // the unrefined location moves by more than that between the two base meshes
    assert_eq!(plain.folds.len(), 1);
    assert_eq!(a.folds.len(), 1);
    assert_eq!(b.folds.len(), 1);
    let (fa, fb) = (a.folds[0].beta, b.folds[0].beta);
    eprintln!(
        "fold: plain {} refined {fa} / {fb}; unverified {} of {failing}",
        plain.folds[0].beta, a.diagnostics.unverified_points
    );
    assert!((fa - fb).abs() < 1e-6, "fold {fa} vs {fb}");
    assert!((plain.folds[0].beta - fa).abs() > 1e-7);
}

/// The folds of Fig 10's branch at `q` on `ntst` intervals, each located again on refined meshes
/// until a round moves it by at most the default fold tolerance (the cycles themselves are not
/// refined: a check tolerance of 1).
fn relocated_folds(q: f64, ntst: usize) -> Vec<(f64, usize)> {
    let o = PipeCycleOptions {
        ntst,
        refinement: Some(prv_continuation::MeshRefinement {
            tolerance: 1.0,
            ..Default::default()
        }),
        ..PipeCycleOptions::default()
    };
    let r = pipe_cycles(&case(q), &o).unwrap();
    r.folds.iter().map(|f| (f.beta, f.ntst)).collect()
}

#[test]
fn fig10_folds_agree_to_1e_6_between_two_mesh_sizes() {
    for (q, count) in [(3.0, 1), (10.0, 3)] {
        let (a, b) = (relocated_folds(q, 100), relocated_folds(q, 140));
        eprintln!("q = {q}: folds from NTST 100 {a:?}, from NTST 140 {b:?}");
        assert_eq!(a.len(), count, "q = {q}: {a:?}");
        assert_eq!(b.len(), count, "q = {q}: {b:?}");
        for ((fa, na), (fb, nb)) in a.iter().zip(&b) {
            assert!((fa - fb).abs() < 1e-6, "q = {q}: fold {fa} vs {fb}");
            assert!(
                *na > 100 && *nb > 140,
                "located on refined meshes: {na}, {nb}"
            );
        }
    }
}
