//! Continuation and normal forms on textbook systems with closed-form answers.

use prv_continuation::equilibria::normal_form::{
    first_lyapunov, second_lyapunov, FiniteDifferenceHigher, RhsFiniteDifferenceHigher,
};
use prv_continuation::{
    continue_equilibria, ContinuationSettings, ContinuationTermination, HopfKind, SpecialPoint,
};
use prv_zoo::{Bautin, FdOnly, FoldNormalForm, Quadratic, Transcritical};

#[test]
fn fold_of_x_dot_p_minus_x_squared_is_located_to_1e_10() {
    // start on the upper branch x = +1 at α = 1, go down in α through the fold at α = 0
    let settings = ContinuationSettings {
        ds: -0.05,
        ds_max: 0.2,
        max_steps: 80,
        bounds: vec![(-1.0, 2.0)],
        ..Default::default()
    };
    let branch = continue_equilibria(&FoldNormalForm, &[1.2], &[1.0], "alpha", &settings).unwrap();
    let folds: Vec<_> = branch.folds().collect();
    assert_eq!(folds.len(), 1, "{:?}", branch.special);
    let f = &folds[0].point;
    assert!(f.parameter.abs() < 1e-10, "fold at α = {:e}", f.parameter);
    assert!(f.state[0].abs() < 1e-5, "x = {:e}", f.state[0]);
    // the branch came back: the last point is on the lower branch x = −√α, at the bound α = 2
    let last = branch.points.last().unwrap();
    assert!(
        matches!(branch.log.termination, ContinuationTermination::Bound { value, .. } if value == 2.0)
    );
    assert!((last.parameter - 2.0).abs() < 1e-12);
    assert!((last.state[0] + 2f64.sqrt()).abs() < 1e-10);
    // stability: upper branch stable (eigenvalue −2x), lower unstable
    assert!(branch.points[0].stable && !last.stable && last.unstable == 1);
    // every point is on the curve
    for p in &branch.points {
        assert!((p.parameter - p.state[0] * p.state[0]).abs() < 1e-10);
    }
    assert!(branch.log.final_residual < 1e-10);
}

#[test]
fn transcritical_branch_point_is_detected() {
    // the trivial branch x = 0 through α = 0
    let settings = ContinuationSettings {
        ds: 0.03,
        ds_max: 0.1,
        max_steps: 100,
        bounds: vec![(-1.0, 1.0)],
        ..Default::default()
    };
    let branch =
        continue_equilibria(&Transcritical, &[0.0, 0.0], &[-0.5], "alpha", &settings).unwrap();
    let bps: Vec<_> = branch
        .special
        .iter()
        .filter(|(_, s)| matches!(s, SpecialPoint::BranchPoint(_)))
        .collect();
    assert_eq!(bps.len(), 1, "{:?}", branch.special);
    assert!(bps[0].1.point().parameter.abs() < 1e-10);
    assert_eq!(branch.folds().count(), 0);
}

#[test]
fn hopf_normal_form_l1_amplitude_and_location() {
    // ż = (α + iω) z + (a + ib) z|z|²: Hopf at α = 0 with l1 = 2a/ω, μ' = 1, r² = −α/(2a)
    for &(omega, a, b) in &[(1.3, -0.7, 0.4), (2.0, 0.25, -1.5)] {
        let p = [-0.4, omega, a, b, 0.0, 0.0];
        let settings = ContinuationSettings {
            ds: 0.05,
            max_steps: 50,
            bounds: vec![(-1.0, 0.5)],
            ..Default::default()
        };
        let branch = continue_equilibria(&Bautin, &[0.01, -0.02], &p, "beta1", &settings).unwrap();
        let hopf: Vec<_> = branch.hopf_points().collect();
        assert_eq!(hopf.len(), 1);
        let h = hopf[0];
        assert!(h.point.parameter.abs() < 1e-10);
        assert!((h.omega - omega).abs() < 1e-12);
        let an = h.analysis.as_ref().unwrap();
        let l1 = 2.0 * a / omega;
        assert!(
            (an.normal_form.l1 - l1).abs() < 1e-8 * l1.abs(),
            "{} vs {l1}",
            an.normal_form.l1
        );
        assert_eq!(
            h.kind(),
            Some(if a < 0.0 {
                HopfKind::Supercritical
            } else {
                HopfKind::Subcritical
            })
        );
        assert!(
            (an.eigenvalue_derivative.re - 1.0).abs() < 1e-8,
            "{}",
            an.eigenvalue_derivative
        );
        assert!((an.amplitude_coefficient - (1.0 / (2.0 * a.abs())).sqrt()).abs() < 1e-8);
        assert_eq!(an.cycle_side, -a.signum());
    }
}

#[test]
fn first_lyapunov_with_finite_differences_to_1e_5() {
    let p = [0.0, 1.3, -0.7, 0.4, 0.3, 0.2];
    let nf = first_lyapunov(&FdOnly(Bautin), &[0.0, 0.0], &p).unwrap();
    let l1 = 2.0 * -0.7 / 1.3;
    assert!((nf.l1 - l1).abs() < 1e-5 * l1.abs(), "{} vs {l1}", nf.l1);
}

#[test]
fn first_lyapunov_with_quadratic_terms_matches_guckenheimer_holmes() {
    let cases = [
        [
            0.0, 1.0, 0.3, -0.5, 0.8, -0.4, 0.2, 0.6, 0.1, -0.7, 0.3, -0.2,
        ],
        [
            0.0, 2.5, -1.0, 0.4, 0.2, 0.5, -0.3, 0.9, -0.8, 0.3, -0.6, 0.1,
        ],
    ];
    for p in cases {
        let expect = Quadratic::l1(&p);
        let nf = first_lyapunov(&Quadratic, &[0.0, 0.0], &p).unwrap();
        assert!(
            (nf.l1 - expect).abs() < 1e-8 * expect.abs().max(1e-3),
            "analytic: {} vs {expect}",
            nf.l1
        );
        let fd = first_lyapunov(&FdOnly(Quadratic), &[0.0, 0.0], &p).unwrap();
        assert!(
            (fd.l1 - expect).abs() < 1e-5 * expect.abs().max(1e-3),
            "fd: {} vs {expect}",
            fd.l1
        );
    }
}

#[test]
fn second_lyapunov_on_the_bautin_normal_form() {
    // β₂ = 0 (l1 = 0) with a nonzero Im c₁: l2 = 4s/ω
    for &(omega, b, s, d) in &[(1.3, 0.4, -0.9, 0.5), (0.8, -1.1, 0.6, -0.2)] {
        let p = [0.0, omega, 0.0, b, s, d];
        let l2 = 4.0 * s / omega;
        let an = second_lyapunov(&Bautin, &Bautin, &[0.0, 0.0], &p).unwrap();
        assert!(an.first.l1.abs() < 1e-12);
        assert_eq!(an.first.kind, HopfKind::Degenerate);
        assert!(
            (an.l2 - l2).abs() < 1e-8 * l2.abs(),
            "analytic: {} vs {l2}",
            an.l2
        );
        // D and E by differences of the analytic third derivative
        let fd =
            second_lyapunov(&Bautin, &FiniteDifferenceHigher(&Bautin), &[0.0, 0.0], &p).unwrap();
        assert!(
            (fd.l2 - l2).abs() < 1e-5 * l2.abs(),
            "fd: {} vs {l2}",
            fd.l2
        );
        // every derivative by finite differences: B, C from the trait defaults, D and E from the
        // right-hand side directly
        let m = FdOnly(Bautin);
        let all = second_lyapunov(&m, &RhsFiniteDifferenceHigher(&m), &[0.0, 0.0], &p).unwrap();
        assert!(
            (all.l2 - l2).abs() < 1e-5 * l2.abs(),
            "all fd: {} vs {l2}",
            all.l2
        );
    }
}

#[test]
fn bogdanov_takens_point_ends_the_hopf_curve() {
    use prv_continuation::{continue_hopf_curve, Codim2Point};
    let settings = ContinuationSettings {
        ds: 0.05,
        ds_max: 0.1,
        max_steps: 60,
        bounds: vec![(-1.0, 1.0), (-2.0, 1.0)],
        ..Default::default()
    };
    // start at β₂ = −1 and move β₂ up: the first parameter is β₂ here
    let curve = continue_hopf_curve(
        &prv_zoo::BogdanovTakens,
        &[0.0, 0.0],
        &[0.0, -1.0],
        ["beta2", "beta1"],
        &settings,
    )
    .unwrap();
    for pt in curve.points.iter().filter(|p| p.omega > 0.0) {
        assert!(
            pt.params[1].abs() < 1e-12 && (pt.omega * pt.omega + pt.params[0]).abs() < 1e-10,
            "{pt:?}"
        );
    }
    let bt: Vec<_> = curve
        .special
        .iter()
        .filter_map(|(_, s)| match s {
            Codim2Point::BogdanovTakens(p) => Some(p),
            _ => None,
        })
        .collect();
    assert_eq!(
        bt.len(),
        1,
        "{:?}",
        curve
            .special
            .iter()
            .map(|s| s.1.label())
            .collect::<Vec<_>>()
    );
    assert!(
        bt[0].params[0].abs() < 1e-10 && bt[0].params[1].abs() < 1e-10,
        "{:?}",
        bt[0].params
    );
}

#[test]
fn zero_hopf_point_on_the_hopf_parabola() {
    use prv_continuation::{continue_hopf_curve, Codim2Point};
    let settings = ContinuationSettings {
        ds: -0.05,
        ds_max: 0.1,
        max_steps: 40,
        bounds: vec![(-1.5, 1.5), (-3.0, 1.0)],
        ..Default::default()
    };
    let curve = continue_hopf_curve(
        &prv_zoo::ZeroHopf,
        &[0.0, 0.0, -1.0],
        &[1.0, -1.0],
        ["beta1", "beta2"],
        &settings,
    )
    .unwrap();
    for pt in &curve.points {
        let [b1, b2] = pt.params;
        assert!(
            (b2 + b1 * b1).abs() < 1e-10
                && (pt.state[2] + b1).abs() < 1e-10
                && (pt.omega - 1.0).abs() < 1e-10
        );
    }
    let zh: Vec<_> = curve
        .special
        .iter()
        .filter_map(|(_, s)| match s {
            Codim2Point::ZeroHopf(p) => Some(p),
            _ => None,
        })
        .collect();
    assert_eq!(zh.len(), 1);
    assert!(
        zh[0].params[0].abs() < 1e-10
            && zh[0].params[1].abs() < 1e-10
            && zh[0].state[2].abs() < 1e-10
    );
    assert!(
        curve.points.last().unwrap().params[0] < -1.0,
        "the curve passes the ZH point"
    );
}

#[test]
fn a_neutral_saddle_is_not_a_hopf_point() {
    let settings = ContinuationSettings {
        ds: 0.05,
        max_steps: 100,
        bounds: vec![(-0.5, 0.5)],
        ..Default::default()
    };
    let branch = continue_equilibria(
        &prv_zoo::NeutralSaddle,
        &[0.0, 0.0],
        &[-0.5],
        "alpha",
        &settings,
    )
    .unwrap();
    assert!(
        branch.special.is_empty(),
        "{:?}",
        branch
            .special
            .iter()
            .map(|s| s.1.label())
            .collect::<Vec<_>>()
    );
    assert!(branch.points.iter().all(|p| p.unstable == 1));
    assert!(matches!(
        branch.log.termination,
        ContinuationTermination::Bound { .. }
    ));
}

#[test]
fn unknown_parameter_and_bad_state_are_typed_errors() {
    let s = ContinuationSettings::default();
    let e = continue_equilibria(&FoldNormalForm, &[1.0], &[1.0], "beta", &s).unwrap_err();
    assert!(
        matches!(
            e,
            prv_continuation::ContinuationError::Model(
                prv_model::ModelError::UnknownParameter { .. }
            )
        ),
        "{e}"
    );
    let e = continue_equilibria(&FoldNormalForm, &[1.0, 2.0], &[1.0], "alpha", &s).unwrap_err();
    assert!(matches!(
        e,
        prv_continuation::ContinuationError::InvalidInput(_)
    ));
    // x' = α − x² has no equilibrium at α = −1: Newton fails, as an error
    let e = continue_equilibria(&FoldNormalForm, &[0.5], &[-1.0], "alpha", &s).unwrap_err();
    assert!(
        matches!(
            e,
            prv_continuation::ContinuationError::NewtonFailed { .. }
                | prv_continuation::ContinuationError::SingularMatrix { .. }
        ),
        "{e}"
    );
    // l1 where there is no pair ±iω
    let e = first_lyapunov(&FoldNormalForm, &[1.0], &[1.0]).unwrap_err();
    assert!(
        matches!(e, prv_continuation::ContinuationError::NotHopf { .. }),
        "{e}"
    );
}
