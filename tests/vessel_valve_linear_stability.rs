//! The linear stability closed forms (Eqs 15–20) against independent numerics: nalgebra's
//! eigenvalues of the Jacobian, and the paper's statements (Section 3).

use nalgebra::Matrix3;
use proptest::prelude::*;
use prv::model::closed_form::vessel_valve::{
    beta_boundaries, boundary_turning_point, equilibrium, linear_stability, zeta_min, Linearisation,
};
use prv_model::ValvePoint;

/// Eigenvalues of the Jacobian of Eq 17 by nalgebra's real Schur decomposition (independent of
/// the closed-form cubic).
fn schur_eigenvalues(lin: &Linearisation, zeta: f64) -> Vec<num_complex::Complex64> {
    let j = lin.jacobian(zeta);
    let m = Matrix3::from_fn(|r, c| j[r][c]);
    m.complex_eigenvalues()
        .iter()
        .map(|z| num_complex::Complex64::new(z.re, z.im))
        .collect()
}

fn max_real(e: &[num_complex::Complex64]) -> f64 {
    e.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn equilibrium_residual_is_at_machine_precision(u in -6.0f64..6.0, v in -1.0f64..2.0) {
        let (q, delta) = (10f64.powf(u), 10f64.powf(v));
        let e = equilibrium(&ValvePoint::from_vector([0.0, delta, 1.0, q]).unwrap()).unwrap();
        let resid = (e.y1 * e.y1 * (e.y1 + delta) - q * q) / (q * q);
        prop_assert!(resid.abs() < 1e-12, "q={} delta={} resid={}", q, delta, resid);
        prop_assert!(e.y1 > 0.0 && e.y2 == 0.0 && e.y3 == e.y1 + delta);
    }

    #[test]
    fn zeta_min_is_a_hopf_point(u in -3.0f64..3.0, v in -3.0f64..3.0) {
        let (q, beta) = (10f64.powf(u), 10f64.powf(v));
        let lin = Linearisation::new(&ValvePoint::from_vector([0.0, 3.0, beta, q]).unwrap()).unwrap();
        let zm = lin.zeta_min();
        let eig = schur_eigenvalues(&lin, zm);
        let pair: Vec<_> = eig.iter().filter(|z| z.im.abs() > 1e-12).collect();
        let real: Vec<_> = eig.iter().filter(|z| z.im.abs() <= 1e-12).collect();
        prop_assert_eq!(pair.len(), 2);
        prop_assert!(pair.iter().all(|z| z.re.abs() < 1e-9), "{:?}", eig);
        prop_assert!(real.len() == 1 && real[0].re < 0.0, "{:?}", eig);
        // the closed-form critical frequency is the imaginary part of the pair
        prop_assert!((pair[0].im.abs() - lin.critical_frequency()).abs() < 1e-9 * lin.critical_frequency());
        // the closed-form cubic roots agree with the Schur eigenvalues
        for z in lin.eigenvalues(zm) {
            let nearest = eig.iter().map(|w| (w - z).norm()).fold(f64::INFINITY, f64::min);
            prop_assert!(nearest < 1e-9 * (1.0 + z.norm()), "{} not in {:?}", z, eig);
        }
        // slightly more damping is stable, slightly less unstable
        prop_assert!(max_real(&schur_eigenvalues(&lin, zm * (1.0 + 1e-4))) < 0.0);
        prop_assert!(max_real(&schur_eigenvalues(&lin, zm * (1.0 - 1e-4))) > 0.0);
        prop_assert!(lin.hurwitz_h2(zm * (1.0 + 1e-9)) > 0.0 && lin.hurwitz_h2(zm * (1.0 - 1e-9)) < 0.0);
    }

    #[test]
    fn no_undamped_valve_is_stable(u in -3.0f64..3.0, v in -3.0f64..3.0) {
        let (q, beta) = (10f64.powf(u), 10f64.powf(v));
        let s = linear_stability(&ValvePoint::from_vector([0.0, 3.0, beta, q]).unwrap()).unwrap();
        prop_assert!(!s.stable);
        let lin = Linearisation::new(&ValvePoint::from_vector([0.0, 3.0, beta, q]).unwrap()).unwrap();
        prop_assert!(max_real(&schur_eigenvalues(&lin, 0.0)) > 0.0);
    }
}

#[test]
fn paper_point_zeta_039_q5_lies_on_the_boundary() {
    // Section 4.3 / Fig 5: (ζ = 0.39, q = 5, β ≈ 0.41) is on the stability boundary.
    let (lo, hi) = beta_boundaries(&ValvePoint::from_vector([0.39, 3.0, 1.0, 5.0]).unwrap())
        .unwrap()
        .unwrap();
    assert!((lo - 0.40785).abs() < 5e-6, "beta_cr = {lo}");
    assert!(
        (zeta_min(&ValvePoint::from_vector([0.0, 3.0, lo, 5.0]).unwrap()).unwrap() - 0.39).abs()
            < 1e-13
    );
    assert!(hi > 10.0 && hi < 11.0, "upper boundary {hi}");
    // the equilibrium is stable just below and unstable just above the lower boundary
    assert!(
        linear_stability(&ValvePoint::from_vector([0.39, 3.0, lo * 0.999, 5.0]).unwrap())
            .unwrap()
            .stable
    );
    assert!(
        !linear_stability(&ValvePoint::from_vector([0.39, 3.0, lo * 1.001, 5.0]).unwrap())
            .unwrap()
            .stable
    );
}

#[test]
fn low_damping_has_two_separate_stable_domains() {
    // Fig 2b, ζ = 0.2: a stable domain for small β (S_V∞) and another for large β and q (S_V0),
    // separated by an unstable band over the whole window (the turning point is beyond q = 100).
    let mut q = 0.1;
    while q <= 100.0 {
        let (lo, hi) = beta_boundaries(&ValvePoint::from_vector([0.2, 3.0, 1.0, q]).unwrap())
            .unwrap()
            .expect("the boundary exists in the window");
        assert!(
            linear_stability(&ValvePoint::from_vector([0.2, 3.0, 0.5 * lo, q]).unwrap())
                .unwrap()
                .stable
        );
        assert!(
            !linear_stability(&ValvePoint::from_vector([0.2, 3.0, (lo * hi).sqrt(), q]).unwrap())
                .unwrap()
                .stable
        );
        assert!(
            linear_stability(&ValvePoint::from_vector([0.2, 3.0, 2.0 * hi, q]).unwrap())
                .unwrap()
                .stable
        );
        q *= 1.1;
    }
    // the upper domain needs large β, and it reaches lower β as q grows
    let hi_small_q = beta_boundaries(&ValvePoint::from_vector([0.2, 3.0, 1.0, 1.0]).unwrap())
        .unwrap()
        .unwrap()
        .1;
    let hi_large_q = beta_boundaries(&ValvePoint::from_vector([0.2, 3.0, 1.0, 20.0]).unwrap())
        .unwrap()
        .unwrap()
        .1;
    assert!(hi_small_q > 50.0 && hi_large_q < hi_small_q);
    // The paper puts the turning point beyond q = 100; in fact the ζ = 0.2 boundary never turns
    // (that needs 2ζ(1 + ζ) > 1): the domains stay separate at any flow rate.
    assert_eq!(
        boundary_turning_point(&ValvePoint::from_vector([0.2, 3.0, 1.0, 1.0]).unwrap()).unwrap(),
        None
    );
    for q in [1e3, 1e5, 1e6] {
        assert!(
            beta_boundaries(&ValvePoint::from_vector([0.2, 3.0, 1.0, q]).unwrap())
                .unwrap()
                .is_some()
        );
    }
}

#[test]
fn high_damping_boundary_turns_where_the_closed_form_says() {
    // Fig 2b, ζ = 0.6: the boundary turns inside the window; above the turning point every β is stable.
    let qt = boundary_turning_point(&ValvePoint::from_vector([0.6, 3.0, 1.0, 1.0]).unwrap())
        .unwrap()
        .unwrap();
    assert!(qt > 1.0 && qt < 20.0, "{qt}");
    assert!(
        beta_boundaries(&ValvePoint::from_vector([0.6, 3.0, 1.0, qt * (1.0 - 1e-6)]).unwrap())
            .unwrap()
            .is_some()
    );
    assert!(
        beta_boundaries(&ValvePoint::from_vector([0.6, 3.0, 1.0, qt * (1.0 + 1e-6)]).unwrap())
            .unwrap()
            .is_none()
    );
    let (lo, hi) =
        beta_boundaries(&ValvePoint::from_vector([0.6, 3.0, 1.0, qt * (1.0 - 1e-9)]).unwrap())
            .unwrap()
            .unwrap();
    assert!((hi - lo) / lo < 1e-3, "{lo} {hi}");
}
