//! Bad input never crashes (proptest): the TOML valve loader on random and mutated text and on
//! random, extreme and non-finite field values; the closed forms on any f64. Invalid values give
//! a typed error naming the field; an `Ok` never carries a NaN or an infinity.

use proptest::prelude::*;
use prv_model::closed_form::pipe::pipe_equilibrium;
use prv_model::closed_form::vessel_valve::{
    beta_boundaries, boundary_turning_point, equilibrium, linear_stability, zeta_min,
};
use prv_model::valve::point::PipeValues;
use prv_model::{ModelError, PhysicalValve, PipePoint, ValvePoint};

/// (TOML key, the example valve's value, the admissible set).
const FIELDS: &[(&str, f64, Domain)] = &[
    ("mass", 0.1, Domain::Positive),
    ("stiffness", 1.0e4, Domain::Positive),
    ("damping", 24.7, Domain::NonNegative),
    ("set_pressure", 3.0e5, Domain::Positive),
    ("disc_area", 3.14e-4, Domain::Positive),
    ("seat_diameter", 0.02, Domain::Positive),
    ("discharge_coefficient", 0.6, Domain::UpToOne),
    ("density", 1000.0, Domain::Positive),
    ("bulk_modulus", 1.5e9, Domain::Positive),
    ("vessel_volume", 0.1, Domain::Positive),
    ("inlet_flow", 8.4e-3, Domain::NonNegative),
    ("ambient_pressure", 1.0e5, Domain::Positive),
    ("restitution", 0.9, Domain::Unit),
    ("pipe.length", 0.5, Domain::Positive),
    ("pipe.sound_speed", 1200.0, Domain::Positive),
    ("pipe.area", 4.15e-4, Domain::Positive),
];

#[derive(Clone, Copy)]
enum Domain {
    Positive,
    NonNegative,
    UpToOne,
    Unit,
}

impl Domain {
    fn admits(self, x: f64) -> bool {
        x.is_finite()
            && match self {
                Domain::Positive => x > 0.0,
                Domain::NonNegative => x >= 0.0,
                Domain::UpToOne => x > 0.0 && x <= 1.0,
                Domain::Unit => (0.0..=1.0).contains(&x),
            }
    }
}

fn literal(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x == f64::INFINITY {
        "inf".into()
    } else if x == f64::NEG_INFINITY {
        "-inf".into()
    } else {
        format!("{x:e}")
    }
}

fn toml_with(values: &[f64]) -> String {
    let mut top = String::new();
    let mut pipe = String::from("[pipe]\n");
    for ((key, _, _), v) in FIELDS.iter().zip(values) {
        match key.strip_prefix("pipe.") {
            Some(k) => pipe += &format!("{k} = {}\n", literal(*v)),
            None => top += &format!("{key} = {}\n", literal(*v)),
        }
    }
    top + &pipe
}

fn example_values() -> Vec<f64> {
    FIELDS.iter().map(|f| f.1).collect()
}

fn any_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(f64::MAX),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(1.0),
        -1e300..1e300f64,
        -10.0..10.0f64,
        (-300i32..300).prop_map(|e| 10f64.powi(e)),
    ]
}

fn check_ok_valve(v: &PhysicalValve) -> Result<(), TestCaseError> {
    prop_assert!(v.validate().is_ok());
    for x in [v.set_pressure(), v.precompression()] {
        prop_assert!(x.is_finite() && x > 0.0, "set point {x} of {v:?}");
    }
    // derived quantities: finite, or an error — never a silent NaN
    if let Ok(d) = v.dimensionless() {
        for x in [d.zeta, d.delta, d.beta, d.q]
            .into_iter()
            .chain(d.tau)
            .chain(d.phi)
        {
            prop_assert!(x.is_finite(), "{d:?}");
        }
    }
    if let Ok(s) = v.scales() {
        for x in [s.omega_n, s.z_ref, s.v_ref, s.p_ref, s.q_ref] {
            prop_assert!(x.is_finite(), "{s:?}");
        }
    }
    Ok(())
}

/// Found by the `config_toml` fuzz target (fuzz/corpus/config_toml/precompression_overflow.toml):
/// a valid precompression whose set pressure k z0 / A overflows was accepted, and
/// `set_pressure()` returned infinity without an error.
#[test]
fn a_set_point_whose_other_form_overflows_is_refused_by_name() {
    let base = |set_point: &str, stiffness: &str, area: &str| {
        format!(
            "mass = 1\nstiffness = {stiffness}\ndamping = 0\n{set_point}\ndisc_area = {area}\n\
             seat_diameter = 1\ndischarge_coefficient = 1\ndensity = 1\nbulk_modulus = 1\n\
             vessel_volume = 1\ninlet_flow = 1\n"
        )
    };
    for (text, field) in [
        (
            base("precompression = 1e300", "1e300", "1e-300"),
            "precompression",
        ),
        (
            base("set_pressure = 1e300", "1e-300", "1e300"),
            "set_pressure",
        ),
        (
            base("set_pressure = 1e-300", "1e300", "1e-300"),
            "set_pressure",
        ),
    ] {
        match PhysicalValve::from_toml_str(&text) {
            Err(ModelError::InvalidParameter { name, .. }) => assert_eq!(name, field, "{text}"),
            other => panic!("{text}: {other:?}"),
        }
    }
    let fine = PhysicalValve::from_toml_str(&base("precompression = 1e-2", "1e4", "3e-4")).unwrap();
    assert!(fine.set_pressure().is_finite() && fine.precompression().is_finite());
}

#[test]
fn the_generated_example_loads() {
    let v = PhysicalValve::from_toml_str(&toml_with(&example_values())).unwrap();
    assert!(v.dimensionless().is_ok());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2048))]

    /// One field set to a random, extreme or non-finite value: an invalid value is an
    /// `InvalidParameter` naming exactly that field; a valid one loads.
    #[test]
    fn one_bad_field_is_named(field in 0..FIELDS.len(), x in any_number()) {
        let mut values = example_values();
        values[field] = x;
        let (name, _, domain) = FIELDS[field];
        match PhysicalValve::from_toml_str(&toml_with(&values)) {
            Ok(v) => {
                prop_assert!(domain.admits(x), "{name} = {x} was accepted");
                check_ok_valve(&v)?;
            }
            Err(ModelError::InvalidParameter { name: got, .. }) if domain.admits(x) => {
                // a valid value may still make the precompression z0 = p_set A / k (Eq 2)
                // leave the floating-point range: then the set point is named
                let z0 = values[3] * values[4] / values[1];
                prop_assert!(!(z0.is_finite() && z0 > 0.0), "{name} = {x} was refused");
                prop_assert_eq!(got, "set_pressure");
            }
            Err(ModelError::InvalidParameter { name: got, .. }) => prop_assert_eq!(got, name),
            Err(e) => prop_assert!(false, "{name} = {x}: unexpected {e}"),
        }
    }

    /// Every field random: never a panic; an accepted valve is valid with finite derived values.
    #[test]
    fn random_values_never_panic(values in prop::collection::vec(any_number(), FIELDS.len())) {
        if let Ok(v) = PhysicalValve::from_toml_str(&toml_with(&values)) {
            check_ok_valve(&v)?;
        }
    }

    /// Random text, and the example text with random bytes cut, inserted or replaced: never a
    /// panic, and an error message is one line.
    #[test]
    fn random_and_mutated_text_never_panics(
        noise in ".{0,200}",
        cuts in prop::collection::vec((0usize..2000, 0usize..40, ".{0,8}"), 0..6),
    ) {
        for text in [noise.clone(), {
            let mut t = toml_with(&example_values());
            for (at, len, ins) in &cuts {
                let mut at = (*at).min(t.len());
                while !t.is_char_boundary(at) { at -= 1; }
                let mut end = (at + len).min(t.len());
                while !t.is_char_boundary(end) { end -= 1; }
                t.replace_range(at..end, ins);
            }
            t
        }] {
            match PhysicalValve::from_toml_str(&text) {
                Ok(v) => check_ok_valve(&v)?,
                Err(e) => prop_assert!(!e.to_string().contains('\n'), "{e}"),
            }
        }
    }

    /// The closed forms on any input: an error, or finite numbers.
    #[test]
    fn closed_forms_never_return_nan_without_an_error(
        q in any_number(), beta in any_number(), zeta in any_number(), delta in any_number(),
        phi in any_number(),
    ) {
        // a point that is not admissible is an error of its own, naming the field
        let Ok(point) = ValvePoint::from_vector([zeta, delta, beta, q]) else {
            return Ok(());
        };
        let pipe = PipeValues { tau: 0.0, phi, stiffness: None };
        if let Ok(e) = equilibrium(&point) {
            prop_assert!(e.y1.is_finite() && e.y3.is_finite() && e.y1 > 0.0, "{e:?}");
        }
        if let Ok(s) = linear_stability(&point) {
            prop_assert!(s.zeta_min.is_finite() && s.h2.is_finite() && s.omega.is_finite(), "{s:?}");
            for l in s.eigenvalues {
                prop_assert!(l.re.is_finite() && l.im.is_finite(), "{s:?}");
            }
        }
        if let Ok(z) = zeta_min(&point) {
            prop_assert!(z.is_finite(), "{z}");
        }
        if let Ok(Some((a, b))) = beta_boundaries(&point) {
            prop_assert!(a.is_finite() && b.is_finite(), "{a} {b}");
        }
        if let Ok(Some(t)) = boundary_turning_point(&point) {
            prop_assert!(t.is_finite(), "{t}");
        }
        if let Ok(p) = PipePoint::new(point, pipe).and_then(|pp| pipe_equilibrium(&pp)) {
            prop_assert!(p.f.is_finite() && p.valve.y1.is_finite() && p.valve.y3.is_finite(), "{p:?}");
        }
    }
}
