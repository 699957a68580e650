//! The vessel–valve model (Eqs 11–13): Hopf points found by continuation against the closed forms
//! of Eqs 15–20, and the paper's sub/supercritical cases at ζ = 0.39, δ = 3.

use prv_continuation::{continue_equilibria, Branch, ContinuationSettings, HopfKind};
use prv_model::closed_form::vessel_valve::{equilibrium, zeta_min, Linearisation};
use prv_model::ValvePoint;
use prv_model::{Parameterised, VectorField, VesselValve};

const VALVE: VesselValve = VesselValve {
    seat: prv_model::SeatContact {
        restitution: 0.9,
        stick_velocity: 0.0,
    },
};

mod hyperdual;

const ZETA: f64 = 0.39;
const DELTA: f64 = 3.0;

/// The equilibria in q from q_lo to q_hi at fixed β.
fn branch_in_q(beta: f64, q_lo: f64, q_hi: f64) -> Branch {
    let e = equilibrium(&ValvePoint::from_vector([ZETA, DELTA, beta, q_lo]).unwrap()).unwrap();
    let p = VesselValve::parameters(&ValvePoint::from_vector([ZETA, DELTA, beta, q_lo]).unwrap());
    let settings = ContinuationSettings {
        ds: 0.05,
        ds_max: 0.5,
        max_steps: 2000,
        bounds: vec![(q_lo * 0.5, q_hi)],
        ..Default::default()
    };
    // a perturbed guess: Newton corrects it
    continue_equilibria(
        &VesselValve::default(),
        &[e.y1 * 1.01, 0.0, e.y3 * 0.99],
        &p,
        "q",
        &settings,
    )
    .unwrap()
}

/// The closed-form Hopf points in q: roots of ζ_min(q, β) = ζ, bracketed on a fine grid and
/// bisected to machine precision.
fn closed_form_hopf_q(beta: f64, q_lo: f64, q_hi: f64) -> Vec<f64> {
    let g = |q: f64| {
        zeta_min(&ValvePoint::from_vector([ZETA, DELTA, beta, q]).unwrap()).unwrap() - ZETA
    };
    let n = 20000;
    let mut roots = Vec::new();
    for k in 0..n {
        let (mut a, mut b) = (
            q_lo + (q_hi - q_lo) * k as f64 / n as f64,
            q_lo + (q_hi - q_lo) * (k + 1) as f64 / n as f64,
        );
        if g(a).signum() == g(b).signum() {
            continue;
        }
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if m <= a || m >= b {
                break;
            }
            if g(m).signum() == g(a).signum() {
                a = m;
            } else {
                b = m;
            }
        }
        roots.push(0.5 * (a + b));
    }
    roots
}

#[test]
fn every_hopf_point_in_q_agrees_with_the_closed_form() {
    for &beta in &[0.40785, 3.0, 6.0, 9.7, 12.0, 20.0] {
        let (q_lo, q_hi) = (0.2, 30.0);
        let branch = branch_in_q(beta, q_lo, q_hi);
        let found: Vec<_> = branch.hopf_points().collect();
        let exact = closed_form_hopf_q(beta, q_lo, q_hi);
        assert_eq!(
            found.len(),
            exact.len(),
            "β = {beta}: found {:?}, exact {exact:?}",
            found.iter().map(|h| h.point.parameter).collect::<Vec<_>>()
        );
        for (h, q) in found.iter().zip(&exact) {
            let qf = h.point.parameter;
            assert!(
                (qf - q).abs() < 1e-9 * q.max(1.0),
                "β = {beta}: q = {qf} vs {q}"
            );
            let lin =
                Linearisation::new(&ValvePoint::from_vector([ZETA, DELTA, beta, qf]).unwrap())
                    .unwrap();
            assert!(
                (lin.zeta_min() - ZETA).abs() < 1e-10,
                "ζ_min = {}",
                lin.zeta_min()
            );
            assert!(
                (h.omega - lin.critical_frequency()).abs() < 1e-9,
                "ω = {} vs {}",
                h.omega,
                lin.critical_frequency()
            );
            let e =
                equilibrium(&ValvePoint::from_vector([ZETA, DELTA, beta, qf]).unwrap()).unwrap();
            assert!(
                (h.point.state[0] - e.y1).abs() < 1e-10 && (h.point.state[2] - e.y3).abs() < 1e-10
            );
        }
        // stability along the branch agrees with the sign of the closed-form H2
        for p in branch.points.iter().filter(|p| p.parameter > 0.0) {
            let h2 = Linearisation::new(
                &ValvePoint::from_vector([ZETA, DELTA, beta, p.parameter]).unwrap(),
            )
            .unwrap()
            .hurwitz_h2(ZETA);
            if h2.abs() > 1e-6 {
                assert_eq!(p.stable, h2 > 0.0, "β = {beta}, q = {}", p.parameter);
            }
        }
    }
}

#[test]
fn the_papers_cases_at_zeta_0_39() {
    // Fig 5: q = 5, β ≈ 0.41 supercritical; Fig 6: β = 12 subcritical, β = 6 supercritical
    for &(beta, q_near, kind) in &[
        (0.40785, 5.0, HopfKind::Supercritical),
        (12.0, 4.52, HopfKind::Subcritical),
        (6.0, 8.11, HopfKind::Supercritical),
    ] {
        let branch = branch_in_q(beta, 1.0, 20.0);
        let h = branch
            .hopf_points()
            .min_by(|a, b| {
                (a.point.parameter - q_near)
                    .abs()
                    .total_cmp(&(b.point.parameter - q_near).abs())
            })
            .unwrap();
        assert!(
            (h.point.parameter - q_near).abs() < 0.01,
            "β = {beta}: q = {}",
            h.point.parameter
        );
        assert_eq!(h.kind(), Some(kind), "β = {beta}: l1 = {:?}", h.l1());
        // the finite-difference derivatives give the same l1: l1 is a small difference of
        // O(1) terms here (cancellation), and the eight-point third difference of the square
        // root carries an O(h²) error, so the agreement is ~3e-5 relative (measured), not 1e-8
        let x = &h.point.state;
        let p = VesselValve::parameters(
            &ValvePoint::from_vector([ZETA, DELTA, beta, h.point.parameter]).unwrap(),
        );
        let fd = prv_continuation::first_lyapunov(&FdValve, x, &p).unwrap();
        let l1 = h.l1().unwrap();
        assert!(
            (fd.l1 - l1).abs() < 1e-4 * l1.abs(),
            "β = {beta}: {} vs {l1}",
            fd.l1
        );
        // the branch changes stability at the Hopf point: stable below q_cr at β = 12 and 6
        // (the S_V0 side), stable above it at β = 0.40785 (S_V∞)
        let before = branch
            .points
            .iter()
            .rev()
            .find(|p| p.parameter < h.point.parameter - 0.05)
            .unwrap();
        let after = branch
            .points
            .iter()
            .find(|p| p.parameter > h.point.parameter + 0.05)
            .unwrap();
        assert_ne!(before.stable, after.stable);
        assert_eq!(after.unstable + before.unstable, 2);
    }
}

/// The valve with every derivative by finite differences.
struct FdValve;
impl Parameterised for FdValve {
    fn parameter_names(&self) -> &[&'static str] {
        VALVE.parameter_names()
    }
}
impl VectorField for FdValve {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) {
        VALVE.rhs(x, p, dx)
    }
}

/// The Hopf point at fixed β (from continuation in q) nearest to q_near.
fn hopf_point_in_q(beta: f64, q_near: f64) -> (Vec<f64>, [f64; 4]) {
    let branch = branch_in_q(beta, 1.0, 20.0);
    let h = branch
        .hopf_points()
        .min_by(|a, b| {
            (a.point.parameter - q_near)
                .abs()
                .total_cmp(&(b.point.parameter - q_near).abs())
        })
        .unwrap();
    (
        h.point.state.clone(),
        VesselValve::parameters(
            &ValvePoint::from_vector([ZETA, DELTA, beta, h.point.parameter]).unwrap(),
        ),
    )
}

#[test]
fn hopf_curve_in_q_beta_follows_the_closed_form_through_its_fold_and_finds_the_bautin_point() {
    let (x, p) = hopf_point_in_q(0.40785, 5.0);
    let settings = ContinuationSettings {
        ds: 0.05,
        ds_max: 5.0,
        max_steps: 3000,
        bounds: vec![(0.5, 400.0), (0.05, 40.0)],
        newton_tol: 1e-13,
        ..Default::default()
    };
    let curve =
        prv_continuation::continue_hopf_curve(&VALVE, &x, &p, ["q", "beta"], &settings).unwrap();
    let mut q_max: f64 = 0.0;
    let mut upper = 0;
    for pt in &curve.points {
        let [q, beta] = pt.params;
        let (lo, hi) = prv_model::closed_form::vessel_valve::beta_boundaries(
            &ValvePoint::from_vector([ZETA, DELTA, beta, q]).unwrap(),
        )
        .unwrap()
        .unwrap();
        let err = (beta - lo).abs().min((beta - hi).abs()) / beta;
        let zerr = (zeta_min(&ValvePoint::from_vector([ZETA, DELTA, beta, q]).unwrap()).unwrap()
            - ZETA)
            .abs();
        // distance to the contour ζ_min(q, β) = ζ (Eq 20), well conditioned everywhere
        assert!(zerr < 1e-10, "q = {q}, β = {beta}: ζ_min − ζ = {zerr:e}");
        // β against the closed-form roots at this q: ill conditioned at the fold in q, where the
        // two roots merge (δβ ~ sqrt(δq)); compared where they are 10% apart
        if hi - lo > 0.1 * beta {
            assert!(err < 1e-9, "q = {q}, β = {beta}: closed form {lo}, {hi}");
        }
        let lin =
            Linearisation::new(&ValvePoint::from_vector([ZETA, DELTA, beta, q]).unwrap()).unwrap();
        assert!((pt.omega - lin.critical_frequency()).abs() < 1e-9);
        q_max = q_max.max(q);
        if (beta - hi).abs() < (beta - lo).abs() && hi - lo > 1.0 {
            upper += 1;
        }
    }
    // it went round the fold in q and came back along the upper boundary
    assert!(upper > 10, "only {upper} points on the upper boundary");
    assert!(curve.points.last().unwrap().params[0] < q_max - 1.0);
    assert!(curve.log.final_residual < 1e-10);
    let gh: Vec<_> = curve.bautin_points().collect();
    assert_eq!(
        gh.len(),
        1,
        "{:?}",
        curve
            .special
            .iter()
            .map(|s| s.1.label())
            .collect::<Vec<_>>()
    );
    let b = gh[0];
    let [q_gh, beta_gh] = b.point.params;
    eprintln!(
        "Bautin point on ζ = 0.39: q = {q_gh:.10}, β = {beta_gh:.10}, ω = {:.10}, l2 = {:?}",
        b.point.omega,
        b.l2()
    );
    // the paper reads β ≈ 9.7, q ≈ 5.4 off Fig 4
    assert!((q_gh - 5.4).abs() < 0.15 && (beta_gh - 9.7).abs() < 0.2);
    assert!(b.point.l1.abs() < 1e-12);
    // a second route: the Hopf points in q at fixed β just below and above β_GH, from the
    // equilibrium branch, are super- and subcritical, and at β_GH itself l1 vanishes
    let l1_at = |beta: f64| {
        let branch = branch_in_q(beta, 1.0, 20.0);
        let h = branch
            .hopf_points()
            .min_by(|a, b| {
                (a.point.parameter - q_gh)
                    .abs()
                    .total_cmp(&(b.point.parameter - q_gh).abs())
            })
            .unwrap();
        (h.point.parameter, h.l1().unwrap())
    };
    let (q0, l0) = l1_at(beta_gh);
    assert!((q0 - q_gh).abs() < 1e-9, "{q0} vs {q_gh}");
    let (_, lm) = l1_at(beta_gh - 0.01);
    let (_, lp) = l1_at(beta_gh + 0.01);
    assert!(lm < 0.0 && lp > 0.0);
    // l1 is linear across the GH point: its zero is at β_GH to ~1e-8 relative
    assert!(
        l0.abs() < 1e-8 * (lp - lm).abs(),
        "l1(β_GH) = {l0:e}, slope·0.02 = {:e}",
        lp - lm
    );
    // the cycle branch at a Bautin point with l2 > 0 folds on the supercritical side
    let l2 = b.l2().unwrap();
    assert!(l2 > 0.0);
}

/// The Bautin points of the ζ contour by Hopf-curve continuation in (q, β), from both of its
/// boundaries at q = 5 and in both directions (the contour need not be closed).
fn bautin_on_contour(zeta: f64) -> Vec<prv_continuation::BautinPoint> {
    let (lo, hi) = prv_model::closed_form::vessel_valve::beta_boundaries(
        &ValvePoint::from_vector([zeta, DELTA, 1.0, 5.0]).unwrap(),
    )
    .unwrap()
    .unwrap();
    let e = equilibrium(&ValvePoint::from_vector([ZETA, DELTA, 1.0, 5.0]).unwrap()).unwrap();
    let mut out: Vec<prv_continuation::BautinPoint> = Vec::new();
    for beta in [lo, hi] {
        for ds in [0.05, -0.05] {
            let p = VesselValve::parameters(
                &ValvePoint::from_vector([zeta, DELTA, beta, 5.0]).unwrap(),
            );
            let settings = ContinuationSettings {
                ds,
                ds_max: 5.0,
                max_steps: 3000,
                bounds: vec![(0.5, 600.0), (0.05, 60.0)],
                ..Default::default()
            };
            let curve = prv_continuation::continue_hopf_curve(
                &VALVE,
                &[e.y1, e.y2, e.y3],
                &p,
                ["q", "beta"],
                &settings,
            )
            .unwrap();
            for b in curve.bautin_points() {
                if !out
                    .iter()
                    .any(|o| (o.point.params[0] - b.point.params[0]).abs() < 1e-6)
                {
                    out.push(b.clone());
                }
            }
        }
    }
    out
}

#[test]
fn bautin_line_in_q_beta_zeta() {
    let gh = bautin_on_contour(ZETA);
    let b = &gh[0];
    let [q, beta] = b.point.params;
    let p = VesselValve::parameters(&ValvePoint::from_vector([ZETA, DELTA, beta, q]).unwrap());
    for (dir, end) in [(-1.0, 0.3), (1.0, 0.45)] {
        let settings = ContinuationSettings {
            ds: 0.01 * dir,
            ds_max: 0.2,
            max_steps: 400,
            bounds: vec![(0.3, 0.45), (0.5, 600.0), (0.05, 60.0)],
            ..Default::default()
        };
        let line = prv_continuation::continue_bautin_curve(
            &VALVE,
            &b.point.state,
            &p,
            ["zeta", "q", "beta"],
            &settings,
        )
        .unwrap();
        for pt in &line.points {
            let [z, q, beta] = pt.params;
            assert!(
                (zeta_min(&ValvePoint::from_vector([ZETA, DELTA, beta, q]).unwrap()).unwrap() - z)
                    .abs()
                    < 1e-10
            );
            let pp =
                VesselValve::parameters(&ValvePoint::from_vector([z, DELTA, beta, q]).unwrap());
            let l1 = prv_continuation::first_lyapunov(&VALVE, &pt.state, &pp)
                .unwrap()
                .l1;
            assert!(l1.abs() < 1e-12, "l1 = {l1:e} at {:?}", pt.params);
        }
        assert!(line.log.final_residual < 1e-9 && line.log.rejections == 0);
        let last = line.points.last().unwrap();
        assert!((last.params[0] - end).abs() < 1e-12, "{:?}", last.params);
        // a second route: the Bautin point of the ζ = end contour by Hopf-curve continuation
        let other = bautin_on_contour(end);
        let o = other
            .iter()
            .min_by(|a, b| {
                (a.point.params[0] - last.params[1])
                    .abs()
                    .total_cmp(&(b.point.params[0] - last.params[1]).abs())
            })
            .unwrap();
        assert!((o.point.params[0] - last.params[1]).abs() < 1e-8 * last.params[1]);
        assert!((o.point.params[1] - last.params[2]).abs() < 1e-8 * last.params[2]);
    }
}

/// The valve's D and E exactly (to rounding), by hyper-dual arithmetic on an independent
/// transcription of Eqs 11–13 (y3 > 0 on the open-valve branch, so s(y3) = √y3).
struct JetValve;

fn jet_rhs(y: &[hyperdual::Hd], p: &[f64]) -> Vec<hyperdual::Hd> {
    use hyperdual::{sc, Hd};
    let k = y[0].c.len().trailing_zeros() as usize;
    let (zeta, delta, beta, q) = (p[0], p[1], p[2], p[3]);
    let f1 = y[1].clone();
    let f2 = sc(-2.0 * zeta, &y[1]) - y[0].clone() - Hd::constant(k, delta) + y[2].clone();
    let f3 = sc(beta, &(Hd::constant(k, q) - y[0].clone() * y[2].sqrt()));
    vec![f1, f2, f3]
}

impl prv_continuation::HigherDerivatives for JetValve {
    fn fourth_derivative(&self, x: &[f64], p: &[f64], [u, v, w, z]: [&[f64]; 4], out: &mut [f64]) {
        hyperdual::derivative_of(|y| jet_rhs(y, p), x, &[u, v, w, z], out)
    }
    fn fifth_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        [u, v, w, a, b]: [&[f64]; 5],
        out: &mut [f64],
    ) {
        hyperdual::derivative_of(|y| jet_rhs(y, p), x, &[u, v, w, a, b], out)
    }
}

#[test]
fn l2_at_the_bautin_point_against_exact_higher_derivatives() {
    use prv_continuation::equilibria::normal_form::{
        second_lyapunov, FiniteDifferenceHigher, RhsFiniteDifferenceHigher,
    };
    let b = &bautin_on_contour(ZETA)[0];
    let [q, beta] = b.point.params;
    let p = VesselValve::parameters(&ValvePoint::from_vector([ZETA, DELTA, beta, q]).unwrap());
    let x = &b.point.state;
    // the jets reproduce the analytic third derivative
    let (u, v, w) = ([0.3, -1.0, 0.8], [1.1, 0.2, -0.5], [-0.7, 0.4, 0.9]);
    let (mut ca, mut cj) = ([0.0; 3], [0.0; 3]);
    VALVE.third_derivative(x, &p, &u, &v, &w, &mut ca);
    hyperdual::derivative_of(|y| jet_rhs(y, &p), x, &[&u, &v, &w], &mut cj);
    assert!(
        ca.iter()
            .zip(&cj)
            .all(|(a, b)| (a - b).abs() < 1e-13 * a.abs().max(1.0)),
        "{ca:?} {cj:?}"
    );
    let exact = second_lyapunov(&VALVE, &JetValve, x, &p).unwrap().l2;
    let via_c = second_lyapunov(&VALVE, &FiniteDifferenceHigher(&VALVE), x, &p)
        .unwrap()
        .l2;
    let via_f = second_lyapunov(&VALVE, &RhsFiniteDifferenceHigher(&VALVE), x, &p)
        .unwrap()
        .l2;
    eprintln!(
        "VALVE l2 exact {exact:e}, via C {via_c:e} ({:e}), via rhs {via_f:e} ({:e})",
        (via_c - exact) / exact,
        (via_f - exact) / exact
    );
    assert!(
        (via_c - exact).abs() < 1e-6 * exact.abs(),
        "{via_c} vs {exact}"
    );
    // the Bautin point reported by the Hopf-curve continuation carries the same l2, and with
    // the exact D and E supplied, the exact one
    assert!((b.l2().unwrap() - via_c).abs() < 1e-12 * via_c.abs());
    let (lo, _) = prv_model::closed_form::vessel_valve::beta_boundaries(
        &ValvePoint::from_vector([ZETA, DELTA, beta, 5.0]).unwrap(),
    )
    .unwrap()
    .unwrap();
    let e = equilibrium(&ValvePoint::from_vector([ZETA, DELTA, beta, 5.0]).unwrap()).unwrap();
    let p5 = VesselValve::parameters(&ValvePoint::from_vector([ZETA, DELTA, lo, 5.0]).unwrap());
    let settings = ContinuationSettings {
        ds: 0.05,
        ds_max: 5.0,
        max_steps: 3000,
        bounds: vec![(0.5, 600.0), (0.05, 60.0)],
        ..Default::default()
    };
    let curve = prv_continuation::continue_hopf_curve_with(
        &VALVE,
        &JetValve,
        &[e.y1, e.y2, e.y3],
        &p5,
        ["q", "beta"],
        &settings,
    )
    .unwrap();
    let bj = curve.bautin_points().next().unwrap();
    assert!((bj.point.params[0] - q).abs() < 1e-9 * q);
    assert!((bj.l2().unwrap() - exact).abs() < 1e-10 * exact.abs());
    assert!(exact > 0.0);
}

#[test]
fn hopf_curve_in_q_zeta_at_fixed_beta_is_the_zeta_min_graph() {
    // at β = 12 the Hopf curve in (q, ζ) is ζ = ζ_min(q, 12) (Eq 20); GH where it meets the
    // Bautin line
    let (x, p) = hopf_point_in_q(12.0, 4.52);
    let settings = ContinuationSettings {
        ds: -0.05,
        ds_max: 0.5,
        max_steps: 2000,
        bounds: vec![(0.5, 40.0), (0.01, 2.0)],
        ..Default::default()
    };
    let curve =
        prv_continuation::continue_hopf_curve(&VALVE, &x, &p, ["q", "zeta"], &settings).unwrap();
    assert!(curve.points.len() > 10);
    for pt in &curve.points {
        let [q, zeta] = pt.params;
        assert!(
            (zeta_min(&ValvePoint::from_vector([ZETA, DELTA, 12.0, q]).unwrap()).unwrap() - zeta)
                .abs()
                < 1e-10,
            "q = {q}"
        );
        assert!(
            (pt.omega
                - Linearisation::new(&ValvePoint::from_vector([ZETA, DELTA, 12.0, q]).unwrap())
                    .unwrap()
                    .critical_frequency())
            .abs()
                < 1e-9
        );
    }
    // it ends on a bound, and inside all bounds
    assert!(
        matches!(
            curve.log.termination,
            prv_continuation::ContinuationTermination::Bound { .. }
        ),
        "{:?}",
        curve.log.termination
    );
    let [q_end, zeta_end] = curve.points.last().unwrap().params;
    assert!(
        q_end >= 0.5 - 1e-12 && zeta_end <= 2.0 + 1e-12,
        "({q_end}, {zeta_end})"
    );
    // the GH point on this curve lies on the Bautin line: l1 = 0 there and it is a GH point of
    // its own ζ contour in (q, β)
    let gh: Vec<_> = curve.bautin_points().collect();
    assert_eq!(gh.len(), 1);
    let [q_gh, zeta_gh] = gh[0].point.params;
    let other = bautin_on_contour(zeta_gh);
    let o = other
        .iter()
        .min_by(|a, b| {
            (a.point.params[0] - q_gh)
                .abs()
                .total_cmp(&(b.point.params[0] - q_gh).abs())
        })
        .unwrap();
    assert!(
        (o.point.params[0] - q_gh).abs() < 1e-7 * q_gh
            && (o.point.params[1] - 12.0).abs() < 1e-7 * 12.0,
        "{:?} vs ({q_gh}, 12)",
        o.point.params
    );
}
