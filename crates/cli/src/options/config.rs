//! The check of a valve file: its dimensionless parameters (Eqs 1, 14, 38) must lie in the
//! ranges of the corresponding options, and a value out of range is reported with the file and
//! the TOML fields it comes from.

use super::{Real, MAX_PARAMETER};
use crate::error::CliError;
use prv_model::PhysicalValve;
use std::path::Path;

/// A valve's ζ and τ: 0 ≤ x ≤ [`MAX_PARAMETER`] (a valve file's values go into no file name, so
/// no smallest size).
const NON_NEGATIVE: Real = Real::at_least(0.0, MAX_PARAMETER);
/// A valve's δ, β, q and φ: 0 < x ≤ [`MAX_PARAMETER`].
const POSITIVE: Real = Real::above(0.0, MAX_PARAMETER);

/// Checks the valve of the file `path` (the built-in valve when `None`): every dimensionless
/// parameter in its option's range (ζ ≥ 0, δ, β, q, φ > 0, τ ≥ 0, each ≤
/// [`super::MAX_PARAMETER`]); the error names the file and the fields the value comes from.
pub fn check_valve(valve: &PhysicalValve, path: Option<&Path>) -> Result<(), CliError> {
    let source = path.map_or("the built-in valve".to_string(), |p| {
        p.display().to_string()
    });
    let d = valve.dimensionless().map_err(|e| CliError::Config {
        file: source.clone(),
        message: e.to_string(),
    })?;
    let checks: [(&str, Option<f64>, Real, &str); 6] = [
        ("ζ", Some(d.zeta), NON_NEGATIVE, "damping, mass, stiffness"),
        (
            "δ",
            Some(d.delta),
            POSITIVE,
            "set_pressure or precompression, ambient_pressure",
        ),
        (
            "β",
            Some(d.beta),
            POSITIVE,
            "bulk_modulus, vessel_volume, mass, stiffness, disc_area",
        ),
        (
            "q",
            Some(d.q),
            POSITIVE,
            "inlet_flow against seat_diameter, discharge_coefficient, density",
        ),
        (
            "τ",
            d.tau,
            NON_NEGATIVE,
            "pipe.length, pipe.sound_speed, mass, stiffness",
        ),
        ("φ", d.phi, POSITIVE, "pipe.area, pipe.sound_speed, density"),
    ];
    for (symbol, value, range, fields) in checks {
        if let Some(x) = value {
            if let Some(requirement) = range.violation(x) {
                return Err(CliError::Config {
                    file: source,
                    message: format!(
                        "the valve gives {symbol} = {} (from {fields}), which {requirement}",
                        super::shown(x)
                    ),
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_valve_passes_and_a_huge_mass_is_named() {
        let valve = PhysicalValve::example();
        check_valve(&valve, None).unwrap();
        let heavy = PhysicalValve {
            mass: 1e308,
            ..valve
        };
        let e = check_valve(&heavy, Some(Path::new("heavy.toml"))).unwrap_err();
        let text = e.to_string();
        assert!(text.starts_with("heavy.toml: "), "{text}");
        assert!(text.contains("β = ") && text.contains("mass"), "{text}");
        let dry = PhysicalValve {
            inlet_flow: 0.0,
            ..valve
        };
        let text = check_valve(&dry, Some(Path::new("dry.toml")))
            .unwrap_err()
            .to_string();
        assert!(
            text.contains("q = 0") && text.contains("inlet_flow"),
            "{text}"
        );
    }
}
