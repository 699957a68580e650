//! Cycle branches of the vessel–valve model (Eqs 11–13, impacts ignored) at ζ = 0.39, δ = 3.

use prv_continuation::{
    continue_equilibria, cycles_from_hopf, Branch, ContinuationSettings, CycleBranch,
    CycleSettings, CycleSpecialKind, HopfPoint, Mesh,
};
use prv_model::closed_form::vessel_valve::equilibrium;
use prv_model::ValvePoint;
use prv_model::VesselValve;

const ZETA: f64 = 0.39;
const DELTA: f64 = 3.0;

fn equilibria(beta: f64) -> Branch {
    let e = equilibrium(&ValvePoint::from_vector([ZETA, DELTA, beta, 1.0]).unwrap()).unwrap();
    let p = VesselValve::parameters(&ValvePoint::from_vector([ZETA, DELTA, beta, 1.0]).unwrap());
    continue_equilibria(
        &VesselValve::default(),
        &[e.y1, 0.0, e.y3],
        &p,
        "q",
        &ContinuationSettings {
            ds: 0.05,
            ds_max: 0.5,
            max_steps: 2000,
            bounds: vec![(0.5, 20.0)],
            ..Default::default()
        },
    )
    .unwrap()
}

fn hopf_near(b: &Branch, q: f64) -> HopfPoint {
    b.hopf_points()
        .min_by(|a, c| {
            (a.point.parameter - q)
                .abs()
                .total_cmp(&(c.point.parameter - q).abs())
        })
        .unwrap()
        .clone()
}

fn y1(x: &[f64]) -> f64 {
    x[0]
}

fn cycles(beta: f64, q_hopf: f64, ntst: usize, q_max: f64) -> (HopfPoint, CycleBranch) {
    let eq = equilibria(beta);
    let h = hopf_near(&eq, q_hopf);
    let s = CycleSettings {
        continuation: ContinuationSettings {
            ds: 0.01,
            ds_max: 0.2,
            max_steps: 600,
            bounds: vec![(0.1, q_max)],
            ..CycleSettings::default().continuation
        },
        ..Default::default()
    };
    let br = cycles_from_hopf(
        &VesselValve::default(),
        &eq,
        &h,
        Mesh::uniform(ntst, 4).unwrap(),
        Some(&y1),
        &s,
    )
    .unwrap();
    (h, br)
}

fn located(br: &CycleBranch, kind: CycleSpecialKind) -> Vec<f64> {
    br.of_kind(kind).map(|s| s.point.parameter).collect()
}

/// Near q_cr the cycle's y1 amplitude follows Eq 21 (with ⟨q, q⟩ = 1:
/// `2|q₁| κ sqrt|q − q_cr|`) with a relative error O(|q − q_cr|).
fn check_amplitude_near_hopf(h: &HopfPoint, br: &CycleBranch) {
    let an = h.analysis.as_ref().unwrap();
    for p in br.points.iter().take(6) {
        let dq = p.parameter - h.point.parameter;
        assert_eq!(dq.signum(), an.cycle_side);
        let (lo, hi) = p.component_range(0);
        let pred =
            2.0 * an.normal_form.eig.q[0].norm() * an.amplitude_coefficient * dq.abs().sqrt();
        let rel = ((hi - lo) / 2.0 - pred).abs() / pred;
        assert!(
            rel < 20.0 * dq.abs() + 1e-5,
            "Δq = {dq:e}: relative error {rel:e}"
        );
    }
}

#[test]
fn beta_12_unstable_cycle_grows_to_grazing_without_fold() {
    let (h, br) = cycles(12.0, 4.52, 50, 8.0);
    assert!(h.l1().unwrap() > 0.0);
    check_amplitude_near_hopf(&h, &br);
    let gr = located(&br, CycleSpecialKind::Grazing);
    assert_eq!(gr.len(), 1, "{gr:?}");
    assert!(located(&br, CycleSpecialKind::Fold).is_empty());
    let q_gr = gr[0];
    // all cycles up to grazing (off the immediate Hopf neighbourhood) are unstable, on q > q_cr
    for p in br
        .points
        .iter()
        .filter(|p| p.parameter > h.point.parameter + 1e-3)
    {
        assert!(!p.stable && p.unstable == 1, "q = {}", p.parameter);
        assert!(p.trivial_multiplier_error < 1e-8);
    }
    // ... which is the stable-equilibrium side
    let eq = equilibria(12.0);
    assert!(eq
        .points
        .iter()
        .filter(|p| p.parameter > h.point.parameter + 0.01 && p.parameter < q_gr)
        .all(|p| p.stable));
    // grazing: min y1 = 0 there, converged in NTST
    let g = br.of_kind(CycleSpecialKind::Grazing).next().unwrap();
    assert!(g.point.grazing_value.unwrap().abs() < 1e-10);
    let (_, br100) = cycles(12.0, 4.52, 100, 8.0);
    let q100 = located(&br100, CycleSpecialKind::Grazing)[0];
    assert!((q_gr - q100).abs() < 1e-6, "{q_gr} vs {q100}");
    assert!((q100 - 6.201_089_56).abs() < 1e-7, "{q100}");
}

#[test]
fn beta_6_stable_cycle_folds_near_hopf_and_returns_unstable() {
    let (h, br) = cycles(6.0, 8.11, 50, 12.0);
    assert!(h.l1().unwrap() < 0.0);
    check_amplitude_near_hopf(&h, &br);
    let folds: Vec<_> = br.of_kind(CycleSpecialKind::Fold).collect();
    assert_eq!(folds.len(), 1);
    let f = folds[0];
    let q_lpc = f.point.parameter;
    assert!(q_lpc < h.point.parameter && h.point.parameter - q_lpc < 0.3);
    // stable before the fold, unstable after
    for (i, p) in br.points.iter().enumerate() {
        if (p.parameter - h.point.parameter).abs() < 1e-3 {
            continue;
        }
        let before = i <= f.after;
        assert_eq!(p.stable, before, "point {i}, q = {}", p.parameter);
    }
    // the fold multiplier: a second multiplier at 1
    let near_one = f
        .point
        .multipliers
        .iter()
        .filter(|z| (*z - 1.0).norm() < 1e-5)
        .count();
    assert_eq!(near_one, 2, "{:?}", f.point.multipliers);
    let gr = located(&br, CycleSpecialKind::Grazing);
    assert_eq!(gr.len(), 1);
    assert!(gr[0] > q_lpc);
    let (_, br100) = cycles(6.0, 8.11, 100, 12.0);
    let q100 = located(&br100, CycleSpecialKind::Fold)[0];
    let g100 = located(&br100, CycleSpecialKind::Grazing)[0];
    assert!((q_lpc - q100).abs() < 1e-9, "{q_lpc} vs {q100}");
    assert!((gr[0] - g100).abs() < 1e-6, "{} vs {g100}", gr[0]);
    // brute force: RK4 from the fold cycle settles on a cycle just above q_LPC and decays to the
    // equilibrium just below it
    let x0 = f.point.orbit.point(0).to_vec();
    let amp_above = simulate_amplitude(&x0, 6.0, q_lpc + 0.02);
    let amp_below = simulate_amplitude(&x0, 6.0, q_lpc - 0.02);
    let on_branch = br
        .points
        .iter()
        .take(f.after + 1)
        .min_by(|a, b| {
            (a.parameter - q_lpc - 0.02)
                .abs()
                .total_cmp(&(b.parameter - q_lpc - 0.02).abs())
        })
        .unwrap();
    let (lo, hi) = on_branch.component_range(0);
    assert!(
        (amp_above - (hi - lo) / 2.0).abs() < 0.05,
        "simulated {amp_above} vs branch {} at q = {}",
        (hi - lo) / 2.0,
        on_branch.parameter
    );
    assert!(amp_below < 1e-3, "below the fold: amplitude {amp_below}");
}

/// y1 half-amplitude over the last 20 time units of an RK4 run of 4000 time units.
fn simulate_amplitude(x0: &[f64], beta: f64, q: f64) -> f64 {
    let (lo, hi) = simulate_range(x0, beta, q);
    (hi - lo) / 2.0
}

/// (min, max) of y1 over the last 20 time units of an RK4 run (h = 0.01) of 4000 time units of
/// the smooth model (no impacts).
fn simulate_range(x0: &[f64], beta: f64, q: f64) -> (f64, f64) {
    use prv_model::VectorField;
    let p = VesselValve::parameters(&ValvePoint::from_vector([ZETA, DELTA, beta, q]).unwrap());
    let v = VesselValve::default();
    let mut x = [x0[0], x0[1], x0[2]];
    let h = 0.01;
    let steps = 400_000;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let f = |x: &[f64; 3]| {
        let mut d = [0.0; 3];
        v.rhs(x, &p, &mut d);
        d
    };
    for k in 0..steps {
        let k1 = f(&x);
        let a = |c: f64, k: &[f64; 3]| [x[0] + c * k[0], x[1] + c * k[1], x[2] + c * k[2]];
        let k2 = f(&a(h / 2.0, &k1));
        let k3 = f(&a(h / 2.0, &k2));
        let k4 = f(&a(h, &k3));
        for i in 0..3 {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        if k >= steps - 2000 {
            lo = lo.min(x[0]);
            hi = hi.max(x[0]);
        }
    }
    (lo, hi)
}

#[test]
fn beta_0_40785_stable_cycle_grazes_without_fold() {
    let (h, br) = cycles(0.40785, 5.0, 50, 9.0);
    assert!(h.l1().unwrap() < 0.0);
    check_amplitude_near_hopf(&h, &br);
    assert!(located(&br, CycleSpecialKind::Fold).is_empty());
    let gr = located(&br, CycleSpecialKind::Grazing);
    assert_eq!(gr.len(), 1);
    for p in br
        .points
        .iter()
        .filter(|p| p.parameter > h.point.parameter + 1e-3)
    {
        assert!(p.stable, "q = {}", p.parameter);
    }
    let (_, br100) = cycles(0.40785, 5.0, 100, 9.0);
    let g100 = located(&br100, CycleSpecialKind::Grazing)[0];
    assert!((gr[0] - g100).abs() < 1e-8, "{} vs {g100}", gr[0]);
    // brute force: the attracting cycle found by RK4 clears the seat 0.005 below q_GR and
    // crosses it 0.005 above (the smooth model, impacts ignored)
    let g = br.of_kind(CycleSpecialKind::Grazing).next().unwrap();
    let x0 = g.point.orbit.point(0).to_vec();
    let (lo_below, _) = simulate_range(&x0, 0.40785, gr[0] - 0.005);
    let (lo_above, _) = simulate_range(&x0, 0.40785, gr[0] + 0.005);
    assert!(lo_below > 0.0 && lo_above < 0.0, "{lo_below} {lo_above}");
}

/// The numbers of the report: `cargo test --release --test valve_cycles -- --ignored --nocapture`.
#[test]
#[ignore]
fn report_ntst_convergence() {
    for &(beta, qh) in &[(12.0, 4.52), (6.0, 8.11), (0.40785, 5.0)] {
        for ntst in [50, 100, 200] {
            let t0 = std::time::Instant::now();
            let (h, br) = cycles(beta, qh, ntst, 12.0);
            let dt = t0.elapsed();
            let sp: Vec<String> = br
                .special
                .iter()
                .map(|s| {
                    format!(
                        "{} q = {:.10} T = {:.8}",
                        s.kind.label(),
                        s.point.parameter,
                        s.point.period
                    )
                })
                .collect();
            eprintln!(
                "β = {beta}, NTST = {ntst}: Hopf q = {:.10}, l1 = {:.4e}; {} points, {} Newton, {} condensations, {} rejections, {} re-meshes, {:?}; {}",
                h.point.parameter,
                h.l1().unwrap(),
                br.points.len(),
                br.newton_iterations(),
                br.condensations,
                br.logs.iter().map(|l| l.rejections).sum::<usize>(),
                br.mesh_adaptations,
                dt,
                sp.join("; ")
            );
        }
    }
}

#[test]
fn reruns_are_identical_and_types_are_send_sync() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<CycleBranch>();
    send_sync::<prv_continuation::CyclePoint>();
    send_sync::<CycleSettings>();
    send_sync::<prv_continuation::PeriodicOrbit>();
    send_sync::<prv_continuation::CycleProblem<'static, VesselValve>>();
    let (_, a) = cycles(0.40785, 5.0, 20, 7.0);
    let (_, b) = cycles(0.40785, 5.0, 20, 7.0);
    assert_eq!(a, b);
}

/// A grazing point relocated on its own equidistributed mesh grazes there: min y1 = 0 on its
/// orbit (to the secant's tolerance), its mesh is that of its own orbit (equidistributed to
/// within the re-meshing's tolerance), the minimum is at the mesh point t = 0, and its trivial
/// multiplier is as accurate as the branch's.
#[test]
fn a_relocated_grazing_point_grazes_on_its_own_mesh() {
    let eq = equilibria(12.0);
    let h = hopf_near(&eq, 0.0);
    let s = CycleSettings {
        continuation: ContinuationSettings {
            ds: 0.01,
            ds_max: 0.2,
            max_steps: 600,
            bounds: vec![(0.1, 7.0)],
            ..CycleSettings::default().continuation
        },
        relocate_grazing: true,
        ..Default::default()
    };
    let mesh = Mesh::uniform(50, 4).unwrap();
    let br = cycles_from_hopf(&VesselValve::default(), &eq, &h, mesh, Some(&y1), &s).unwrap();
    let g: Vec<_> = br.of_kind(CycleSpecialKind::Grazing).collect();
    assert_eq!(g.len(), 1);
    let p = &g[0].point;
    let min = p.orbit.minimum(&y1).0;
    assert!(min.abs() < 1e-12, "min y1 = {min:e} at q = {}", p.parameter);
    assert_eq!(p.grazing_value.map(|v| v.abs() < 1e-12), Some(true));
    let defect = p.orbit.equidistribution_defect();
    assert!(defect < 0.05, "defect {defect}");
    // the orbit starts at its minimum: the graze is the mesh point t = 0 (≡ 1)
    let t_min = p.orbit.minimum(&y1).1;
    let from_start = t_min.min(1.0 - t_min);
    assert!(from_start < 1e-6, "minimum at t = {t_min}");
    assert!(
        p.trivial_multiplier_error < 1e-8,
        "{}",
        p.trivial_multiplier_error
    );
    assert!(
        (p.parameter - 6.2010896).abs() < 1e-6,
        "q = {}",
        p.parameter
    );
}
