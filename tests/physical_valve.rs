//! Physical ↔ dimensionless conversion (Eqs 1, 2, 9, 10, 14, 38): round trips and hand-computed
//! values.

use proptest::prelude::*;
use prv::model::{Dimensionless, ModelError, PhysicalValve, PipeGeometry, SetPoint};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

prop_compose! {
    fn valve()(m in -3.0f64..1.0, k in 2.0f64..7.0, c in -2.0f64..3.0, ps in 4.0f64..7.0, pre in any::<bool>(),
               a in -6.0f64..-2.0, d in -3.0f64..-0.5, cd in 0.3f64..1.0, rho in 2.5f64..3.5, kb in 8.0f64..10.0,
               v in -4.0f64..1.0, qin in -5.0f64..-1.0, p0 in 4.5f64..6.0, pipe in any::<bool>(),
               l in -1.0f64..2.0, sp in 2.5f64..3.5, ap in -5.0f64..-2.0) -> PhysicalValve {
        let e = |x: f64| 10f64.powf(x);
        PhysicalValve {
            mass: e(m), stiffness: e(k), damping: e(c),
            set_point: if pre { SetPoint::Precompression(e(ps - 7.0)) } else { SetPoint::SetPressure(e(ps)) },
            disc_area: e(a), seat_diameter: e(d), discharge_coefficient: cd, density: e(rho),
            bulk_modulus: e(kb), vessel_volume: e(v), inlet_flow: e(qin), ambient_pressure: e(p0),
            restitution: 0.9,
            pipe: pipe.then(|| PipeGeometry { length: e(l), sound_speed: e(sp), area: e(ap) }),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn physical_to_dimensionless_and_back(v in valve()) {
        let d = v.dimensionless().unwrap();
        let back = v.with_dimensionless(&d).unwrap();
        for (a, b) in [(back.damping, v.damping), (back.vessel_volume, v.vessel_volume), (back.inlet_flow, v.inlet_flow),
                       (back.precompression(), v.precompression()), (back.set_pressure(), v.set_pressure())] {
            prop_assert!(rel(a, b) < 1e-12, "{} vs {}", a, b);
        }
        if let (Some(p), Some(q)) = (back.pipe, v.pipe) {
            prop_assert!(rel(p.length, q.length) < 1e-12 && rel(p.area, q.area) < 1e-12);
        }
        // and dimensionless → physical → dimensionless
        let d2 = back.dimensionless().unwrap();
        for (a, b) in [(d2.zeta, d.zeta), (d2.delta, d.delta), (d2.beta, d.beta), (d2.q, d.q)] {
            prop_assert!(rel(a, b) < 1e-12);
        }
    }

    #[test]
    fn toml_round_trip(v in valve()) {
        let text = v.to_toml_string();
        prop_assert_eq!(PhysicalValve::from_toml_str(&text).unwrap(), v);
    }
}

#[test]
fn hand_computed_scales_of_the_example_file() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/valve.toml"))
        .unwrap();
    let v = PhysicalValve::from_toml_str(&text).unwrap();
    let s = v.scales().unwrap();
    // ω_n = √(1e4 / 0.1) = 316.227766…; z_ref = A p0 / k; Q_ref = C_d D π z_ref √(2 p0 / ρ)
    assert!(rel(s.omega_n, 316.227_766_016_837_94) < 1e-14);
    assert!(rel(s.z_ref, 3.14159e-4 * 1e5 / 1e4) < 1e-14);
    let q_ref = 0.6 * 0.02 * std::f64::consts::PI * s.z_ref * (2.0f64 * 1e5 / 1000.0).sqrt();
    assert!(rel(s.q_ref, q_ref) < 1e-14);
    let d = v.dimensionless().unwrap();
    assert!(rel(d.zeta, 24.7 / (2.0 * 0.1 * s.omega_n)) < 1e-14);
    assert!(rel(d.delta, 3.0) < 1e-14);
    assert!(rel(d.beta, 1.5e9 * q_ref / (0.1 * s.omega_n * 1e5)) < 1e-14);
    assert!(rel(d.q, 8.4e-3 / q_ref) < 1e-14);
    assert!(rel(d.tau.unwrap(), 2.0 * 0.5 * s.omega_n / 1200.0) < 1e-14);
    assert!(rel(d.phi.unwrap(), 1000.0 * 1200.0 * q_ref / (4.15e-4 * 1e5)) < 1e-14);
    // Eq 2: the set pressure and the precompression describe the same spring
    assert!(rel(v.precompression(), 3.0e5 * 3.14159e-4 / 1e4) < 1e-14);
}

#[test]
fn invalid_values_name_their_field() {
    let base = PhysicalValve::example().to_toml_string();
    for (field, bad) in [
        ("mass", "mass = -1.0"),
        ("vessel_volume", "vessel_volume = 0.0"),
        ("discharge_coefficient", "discharge_coefficient = 1.5"),
        ("density", "density = nan"),
    ] {
        let key = field.to_string() + " = ";
        let text: String = base
            .lines()
            .map(|l| {
                if l.starts_with(&key) {
                    bad.to_string()
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        let e = PhysicalValve::from_toml_str(&text).unwrap_err();
        assert!(
            matches!(&e, ModelError::InvalidParameter { name, .. } if name == field),
            "{field}: {e}"
        );
    }
    let e = PhysicalValve::from_toml_str(&base.replace("mass", "mas")).unwrap_err();
    assert!(matches!(e, ModelError::Config(_)));
    let d = Dimensionless {
        zeta: 0.4,
        delta: 3.0,
        beta: -1.0,
        q: 5.0,
        tau: None,
        phi: None,
    };
    let mut no_pipe = PhysicalValve::example();
    no_pipe.pipe = None;
    assert!(no_pipe.with_dimensionless(&d).is_err());
}
