//! The TOML valve loader: any text either fails with an error or gives a valve whose every
//! field is finite and valid, that writes back to TOML reading as the same valve, and whose
//! derived quantities (scales, dimensionless parameters and their inverse) are finite or errors.
#![no_main]

use libfuzzer_sys::fuzz_target;
use prv_model::physical::SetPoint;
use prv_model::PhysicalValve;

fn fields(v: &PhysicalValve) -> Vec<(&'static str, f64)> {
    let mut f = vec![
        ("mass", v.mass),
        ("stiffness", v.stiffness),
        ("damping", v.damping),
        ("disc_area", v.disc_area),
        ("seat_diameter", v.seat_diameter),
        ("discharge_coefficient", v.discharge_coefficient),
        ("density", v.density),
        ("bulk_modulus", v.bulk_modulus),
        ("vessel_volume", v.vessel_volume),
        ("inlet_flow", v.inlet_flow),
        ("ambient_pressure", v.ambient_pressure),
        ("restitution", v.restitution),
        ("set_pressure()", v.set_pressure()),
        ("precompression()", v.precompression()),
    ];
    f.push(match v.set_point {
        SetPoint::SetPressure(p) => ("set_pressure", p),
        SetPoint::Precompression(z) => ("precompression", z),
    });
    if let Some(p) = v.pipe {
        f.extend([
            ("pipe.length", p.length),
            ("pipe.sound_speed", p.sound_speed),
            ("pipe.area", p.area),
        ]);
    }
    f
}

fn check(v: &PhysicalValve, what: &str) {
    assert!(
        v.validate().is_ok(),
        "{what}: an accepted valve fails validate: {v:?}"
    );
    for (name, x) in fields(v) {
        assert!(
            x.is_finite(),
            "{what}: `{name}` = {x} without an error: {v:?}"
        );
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(v) = PhysicalValve::from_toml_str(text) else {
        return;
    };
    check(&v, "loaded");
    let back = PhysicalValve::from_toml_str(&v.to_toml_string())
        .unwrap_or_else(|e| panic!("the written TOML does not read back: {e}\n{v:?}"));
    assert_eq!(back, v, "TOML round trip");
    if let Ok(s) = v.scales() {
        for x in [s.omega_n, s.z_ref, s.v_ref, s.p_ref, s.q_ref] {
            assert!(x.is_finite() && x > 0.0, "scales {s:?} of {v:?}");
        }
    }
    let Ok(d) = v.dimensionless() else {
        return;
    };
    for x in [
        Some(d.zeta),
        Some(d.delta),
        Some(d.beta),
        Some(d.q),
        d.tau,
        d.phi,
    ]
    .into_iter()
    .flatten()
    {
        assert!(x.is_finite(), "dimensionless {d:?} of {v:?}");
    }
    if let Ok(w) = v.with_dimensionless(&d) {
        check(&w, "with_dimensionless");
    }
});
