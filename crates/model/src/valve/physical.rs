//! Physical valves and their dimensionless parameters (Eqs 1, 2, 9, 10, 14, 38).
//!
//! A [`PhysicalValve`] holds the SI data of a valve in its hydraulic surroundings; it converts to
//! the dimensionless `(ζ, δ, β, q, τ, φ)` of the models ([`Dimensionless`]) and keeps the
//! reference scales ([`ReferenceScales`]) that turn dimensionless results back into SI units.
//! [`PhysicalValve::with_dimensionless`] is the inverse: it keeps the valve hardware (m, k, A, D,
//! C_d), the fluid (ρ, K) and p0, and returns the damping, set point, vessel volume, inlet flow,
//! pipe length and pipe area that realise a dimensionless point, which is how design margins are
//! reported in SI units.

use super::point::{PipePoint, PipeValues, ValvePoint, ValveValues};
use crate::error::{require_non_negative, require_positive, ModelError};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::path::Path;

/// How the spring preload is given: the set pressure (Eq 2) or the precompression itself.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SetPoint {
    /// Gauge set pressure p_set \[Pa\]; the precompression is `z0 = p_set A / k` (Eq 2).
    SetPressure(f64),
    /// Spring precompression z0 \[m\].
    Precompression(f64),
}

/// A downstream pipe (Section 5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PipeGeometry {
    /// Pipe length l \[m\].
    pub length: f64,
    /// Speed of sound in the pipe a [m/s].
    pub sound_speed: f64,
    /// Pipe cross-section A_p \[m²\].
    pub area: f64,
}

/// The SI description of a valve, its vessel and (optionally) its downstream pipe.
///
/// In a TOML file every field is a key of the same name (units in the field docs); the set
/// point is given by exactly one of `set_pressure` \[Pa, gauge\] and `precompression` \[m\]; the pipe
/// is an optional `[pipe]` table. See `examples/valve.toml`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhysicalValve {
    /// Modal mass of the moving parts m \[kg\].
    pub mass: f64,
    /// Spring stiffness k [N/m].
    pub stiffness: f64,
    /// Viscous damping coefficient c [N·s/m].
    pub damping: f64,
    /// Spring preload: set pressure or precompression.
    pub set_point: SetPoint,
    /// Disc area A on which the pressure acts \[m²\].
    pub disc_area: f64,
    /// Orifice (seat) diameter D \[m\]; the flow area is `D π z`.
    pub seat_diameter: f64,
    /// Discharge coefficient C_d [-], in (0, 1].
    pub discharge_coefficient: f64,
    /// Fluid density ρ [kg/m³].
    pub density: f64,
    /// Fluid bulk modulus K \[Pa\].
    pub bulk_modulus: f64,
    /// Vessel volume V \[m³\].
    pub vessel_volume: f64,
    /// Inlet volume flow rate Q_in [m³/s].
    pub inlet_flow: f64,
    /// Ambient (reference) pressure p0 [Pa, absolute].
    pub ambient_pressure: f64,
    /// Coefficient of restitution of the seat impacts e [-] (Eq 23).
    pub restitution: f64,
    /// The downstream pipe, if any.
    pub pipe: Option<PipeGeometry>,
}

/// The on-disk form of [`PhysicalValve`].
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ValveFile {
    mass: f64,
    stiffness: f64,
    damping: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    set_pressure: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    precompression: Option<f64>,
    disc_area: f64,
    seat_diameter: f64,
    discharge_coefficient: f64,
    density: f64,
    bulk_modulus: f64,
    vessel_volume: f64,
    inlet_flow: f64,
    #[serde(default = "default_ambient")]
    ambient_pressure: f64,
    #[serde(default = "default_restitution")]
    restitution: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pipe: Option<PipeGeometry>,
}

fn default_ambient() -> f64 {
    1.0e5
}
fn default_restitution() -> f64 {
    0.9
}

/// The dimensionless parameters of the models.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Dimensionless {
    /// Damping ratio ζ = c / (2 m ω_n) (Eq 1).
    pub zeta: f64,
    /// Set pressure δ = z0 / z_ref = p_set / p0 (Eq 14).
    pub delta: f64,
    /// System stiffness β = K Q_ref / (V ω_n p0) (Eq 14).
    pub beta: f64,
    /// Flow rate q = Q_in / Q_ref (Eq 14).
    pub q: f64,
    /// Delay τ = 2 l ω_n / a (Section 5), with a pipe.
    pub tau: Option<f64>,
    /// Pipe parameter φ = ρ a Q_ref / (A_p p0) (Eq 38), with a pipe.
    pub phi: Option<f64>,
}

impl Dimensionless {
    /// The valve point (ζ, δ, β, q), validated.
    pub fn valve_point(&self) -> Result<ValvePoint, ModelError> {
        ValvePoint::new(ValveValues {
            zeta: self.zeta,
            delta: self.delta,
            beta: self.beta,
            q: self.q,
        })
    }

    /// The pipe point (the valve point with τ and φ, no artificial stiffness), or `None` without
    /// a pipe.
    pub fn pipe_point(&self) -> Result<Option<PipePoint>, ModelError> {
        let (Some(tau), Some(phi)) = (self.tau, self.phi) else {
            return Ok(None);
        };
        let pipe = PipeValues {
            tau,
            phi,
            stiffness: None,
        };
        PipePoint::new(self.valve_point()?, pipe).map(Some)
    }
}

/// The reference scales of the nondimensionalisation (Eqs 1, 7–10).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReferenceScales {
    /// Natural angular frequency ω_n = √(k/m) [rad/s] (Eq 1); dimensionless time T = ω_n t.
    pub omega_n: f64,
    /// Lift scale z_ref = A p0 / k \[m\] (Eq 9).
    pub z_ref: f64,
    /// Velocity scale v_ref = ω_n z_ref [m/s] (Eq 9).
    pub v_ref: f64,
    /// Pressure scale p_ref = p0 \[Pa\] (Eq 9).
    pub p_ref: f64,
    /// Flow scale Q_ref = C_d D π z_ref √(2 p0 / ρ) [m³/s] (Eq 10).
    pub q_ref: f64,
}

impl ReferenceScales {
    /// Lift in metres of a dimensionless lift y1.
    pub fn lift(&self, y1: f64) -> f64 {
        y1 * self.z_ref
    }
    /// Velocity in m/s of a dimensionless y2.
    pub fn velocity(&self, y2: f64) -> f64 {
        y2 * self.v_ref
    }
    /// Gauge pressure in Pa of a dimensionless y3.
    pub fn pressure(&self, y3: f64) -> f64 {
        y3 * self.p_ref
    }
    /// Time in seconds of a dimensionless time T.
    pub fn time(&self, t: f64) -> f64 {
        t / self.omega_n
    }
    /// Frequency in Hz of a dimensionless angular frequency ω.
    pub fn frequency_hz(&self, omega: f64) -> f64 {
        omega * self.omega_n / (2.0 * PI)
    }
    /// Volume flow in m³/s of a dimensionless flow q.
    pub fn flow(&self, q: f64) -> f64 {
        q * self.q_ref
    }
}

impl PhysicalValve {
    /// Parses a valve from TOML text and validates it.
    pub fn from_toml_str(text: &str) -> Result<Self, ModelError> {
        let file: ValveFile =
            toml::from_str(text).map_err(|e| ModelError::Config(one_line_toml_error(text, &e)))?;
        let set_point = match (file.set_pressure, file.precompression) {
            (Some(p), None) => SetPoint::SetPressure(p),
            (None, Some(z)) => SetPoint::Precompression(z),
            (Some(_), Some(_)) => {
                return Err(ModelError::Config(
                    "give either `set_pressure` or `precompression`, not both".into(),
                ))
            }
            (None, None) => {
                return Err(ModelError::Config(
                    "missing the set point: give `set_pressure` [Pa] or `precompression` [m]"
                        .into(),
                ))
            }
        };
        let valve = PhysicalValve {
            mass: file.mass,
            stiffness: file.stiffness,
            damping: file.damping,
            set_point,
            disc_area: file.disc_area,
            seat_diameter: file.seat_diameter,
            discharge_coefficient: file.discharge_coefficient,
            density: file.density,
            bulk_modulus: file.bulk_modulus,
            vessel_volume: file.vessel_volume,
            inlet_flow: file.inlet_flow,
            ambient_pressure: file.ambient_pressure,
            restitution: file.restitution,
            pipe: file.pipe,
        };
        valve.validate()?;
        Ok(valve)
    }

    /// Reads and parses a TOML file.
    pub fn from_file(path: &Path) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ModelError::Config(format!("cannot read {}: {e}", path.display())))?;
        Self::from_toml_str(&text).map_err(|e| match e {
            ModelError::Config(m) => ModelError::Config(format!("{}: {m}", path.display())),
            other => other,
        })
    }

    /// The valve as TOML text (the format [`PhysicalValve::from_toml_str`] reads).
    pub fn to_toml_string(&self) -> String {
        let (set_pressure, precompression) = match self.set_point {
            SetPoint::SetPressure(p) => (Some(p), None),
            SetPoint::Precompression(z) => (None, Some(z)),
        };
        let file = ValveFile {
            mass: self.mass,
            stiffness: self.stiffness,
            damping: self.damping,
            set_pressure,
            precompression,
            disc_area: self.disc_area,
            seat_diameter: self.seat_diameter,
            discharge_coefficient: self.discharge_coefficient,
            density: self.density,
            bulk_modulus: self.bulk_modulus,
            vessel_volume: self.vessel_volume,
            inlet_flow: self.inlet_flow,
            ambient_pressure: self.ambient_pressure,
            restitution: self.restitution,
            pipe: self.pipe,
        };
        toml::to_string(&file).unwrap_or_default()
    }

    /// Checks every field; the error names the first invalid one.
    pub fn validate(&self) -> Result<(), ModelError> {
        require_positive("mass", self.mass)?;
        require_positive("stiffness", self.stiffness)?;
        require_non_negative("damping", self.damping)?;
        match self.set_point {
            SetPoint::SetPressure(p) => require_positive("set_pressure", p)?,
            SetPoint::Precompression(z) => require_positive("precompression", z)?,
        };
        require_positive("disc_area", self.disc_area)?;
        // the other form of the set point (Eq 2) must exist too
        let (name, value, other) = match self.set_point {
            SetPoint::SetPressure(p) => ("set_pressure", p, self.precompression()),
            SetPoint::Precompression(z) => ("precompression", z, self.set_pressure()),
        };
        if !(other.is_finite() && other > 0.0) {
            return Err(ModelError::InvalidParameter {
                name: name.into(),
                value,
                requirement: format!(
                    "with this stiffness and disc area it gives {} = {other}, outside the \
                     floating-point range",
                    if name == "set_pressure" {
                        "a precompression"
                    } else {
                        "a set pressure"
                    }
                ),
            });
        }
        require_positive("seat_diameter", self.seat_diameter)?;
        require_positive("discharge_coefficient", self.discharge_coefficient)?;
        if self.discharge_coefficient > 1.0 {
            return Err(ModelError::InvalidParameter {
                name: "discharge_coefficient".into(),
                value: self.discharge_coefficient,
                requirement: "must lie in (0, 1]".into(),
            });
        }
        require_positive("density", self.density)?;
        require_positive("bulk_modulus", self.bulk_modulus)?;
        require_positive("vessel_volume", self.vessel_volume)?;
        require_non_negative("inlet_flow", self.inlet_flow)?;
        require_positive("ambient_pressure", self.ambient_pressure)?;
        if !(self.restitution.is_finite() && (0.0..=1.0).contains(&self.restitution)) {
            return Err(ModelError::InvalidParameter {
                name: "restitution".into(),
                value: self.restitution,
                requirement: "must lie in [0, 1]".into(),
            });
        }
        if let Some(pipe) = self.pipe {
            require_positive("pipe.length", pipe.length)?;
            require_positive("pipe.sound_speed", pipe.sound_speed)?;
            require_positive("pipe.area", pipe.area)?;
        }
        Ok(())
    }

    /// The reference scales (Eqs 1, 9, 10).
    pub fn scales(&self) -> Result<ReferenceScales, ModelError> {
        self.validate()?;
        let omega_n = (self.stiffness / self.mass).sqrt();
        let z_ref = self.disc_area * self.ambient_pressure / self.stiffness;
        let q_ref = self.discharge_coefficient
            * self.seat_diameter
            * PI
            * z_ref
            * (2.0 * self.ambient_pressure / self.density).sqrt();
        let sc = ReferenceScales {
            omega_n,
            z_ref,
            v_ref: omega_n * z_ref,
            p_ref: self.ambient_pressure,
            q_ref,
        };
        for (name, v) in [
            ("omega_n", sc.omega_n),
            ("z_ref", sc.z_ref),
            ("v_ref", sc.v_ref),
            ("q_ref", sc.q_ref),
        ] {
            finite_derived("reference scales", name, v)?;
        }
        Ok(sc)
    }

    /// The precompression z0 \[m\] (from the set pressure by Eq 2 if that is what was given).
    pub fn precompression(&self) -> f64 {
        match self.set_point {
            SetPoint::SetPressure(p) => p * self.disc_area / self.stiffness,
            SetPoint::Precompression(z) => z,
        }
    }

    /// The set pressure p_set = k z0 / A \[Pa\] (Eq 2).
    pub fn set_pressure(&self) -> f64 {
        match self.set_point {
            SetPoint::SetPressure(p) => p,
            SetPoint::Precompression(z) => self.stiffness * z / self.disc_area,
        }
    }

    /// The dimensionless parameters (Eqs 1, 14, 38 and τ = 2 l ω_n / a).
    pub fn dimensionless(&self) -> Result<Dimensionless, ModelError> {
        let sc = self.scales()?;
        let delta = match self.set_point {
            SetPoint::SetPressure(p) => p / self.ambient_pressure,
            SetPoint::Precompression(z) => z / sc.z_ref,
        };
        let d = Dimensionless {
            zeta: self.damping / (2.0 * self.mass * sc.omega_n),
            delta,
            beta: self.bulk_modulus * sc.q_ref
                / (self.vessel_volume * sc.omega_n * self.ambient_pressure),
            q: self.inlet_flow / sc.q_ref,
            tau: self
                .pipe
                .map(|p| 2.0 * p.length * sc.omega_n / p.sound_speed),
            phi: self.pipe.map(|p| {
                self.density * p.sound_speed * sc.q_ref / (p.area * self.ambient_pressure)
            }),
        };
        for (name, v) in [
            ("zeta", Some(d.zeta)),
            ("delta", Some(d.delta)),
            ("beta", Some(d.beta)),
            ("q", Some(d.q)),
            ("tau", d.tau),
            ("phi", d.phi),
        ] {
            if let Some(v) = v {
                finite_derived("dimensionless parameters", name, v)?;
            }
        }
        Ok(d)
    }

    /// The valve that realises the dimensionless point `d` with this valve's hardware, fluid and
    /// ambient pressure (and pipe sound speed): the inverse of [`PhysicalValve::dimensionless`].
    /// Returns the damping `c = 2 m ω_n ζ`, the set point (in the form this valve gives it),
    /// `V = K Q_ref / (β ω_n p0)`, `Q_in = q Q_ref`, `l = τ a / (2 ω_n)` and
    /// `A_p = ρ a Q_ref / (φ p0)`.
    pub fn with_dimensionless(&self, d: &Dimensionless) -> Result<PhysicalValve, ModelError> {
        let sc = self.scales()?;
        require_non_negative("zeta", d.zeta)?;
        require_positive("delta", d.delta)?;
        require_positive("beta", d.beta)?;
        require_non_negative("q", d.q)?;
        let set_point = match self.set_point {
            SetPoint::SetPressure(_) => SetPoint::SetPressure(d.delta * self.ambient_pressure),
            SetPoint::Precompression(_) => SetPoint::Precompression(d.delta * sc.z_ref),
        };
        let pipe = match (self.pipe, d.tau, d.phi) {
            (Some(p), Some(tau), Some(phi)) => {
                require_positive("tau", tau)?;
                require_positive("phi", phi)?;
                Some(PipeGeometry {
                    length: tau * p.sound_speed / (2.0 * sc.omega_n),
                    sound_speed: p.sound_speed,
                    area: self.density * p.sound_speed * sc.q_ref / (phi * self.ambient_pressure),
                })
            }
            (None, None, None) => None,
            _ => {
                return Err(ModelError::Config(
                    "τ and φ need a valve with a pipe (its sound speed), and a pipe needs both"
                        .into(),
                ))
            }
        };
        let out = PhysicalValve {
            damping: 2.0 * self.mass * sc.omega_n * d.zeta,
            set_point,
            vessel_volume: self.bulk_modulus * sc.q_ref
                / (d.beta * sc.omega_n * self.ambient_pressure),
            inlet_flow: d.q * sc.q_ref,
            pipe,
            ..*self
        };
        out.validate()?;
        Ok(out)
    }

    /// The built-in default valve: a 20 mm water relief valve set at 3 bar gauge on a 100 L
    /// vessel with a 0.5 m downstream pipe (δ = 3, ζ ≈ 0.39, β ≈ 0.79, q ≈ 5).
    pub fn example() -> PhysicalValve {
        PhysicalValve {
            mass: 0.1,
            stiffness: 1.0e4,
            damping: 24.7,
            set_point: SetPoint::SetPressure(3.0e5),
            disc_area: PI * 0.01 * 0.01,
            seat_diameter: 0.02,
            discharge_coefficient: 0.6,
            density: 1000.0,
            bulk_modulus: 1.5e9,
            vessel_volume: 0.1,
            inlet_flow: 8.4e-3,
            ambient_pressure: 1.0e5,
            restitution: 0.9,
            pipe: Some(PipeGeometry {
                length: 0.5,
                sound_speed: 1200.0,
                area: 4.15e-4,
            }),
        }
    }
}

/// A derived quantity that over- or underflowed (the inputs are valid but extreme).
fn finite_derived(quantity: &'static str, name: &str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() && v != 0.0 || name == "q" && v == 0.0 || name == "zeta" && v == 0.0 {
        return Ok(());
    }
    Err(ModelError::NoSolution {
        quantity,
        reason: format!(
            "`{name}` = {v} is outside the floating-point range: the valve's values are too extreme"
        ),
    })
}

/// One line for a TOML error: the position and the message, without the source excerpt.
fn one_line_toml_error(text: &str, e: &toml::de::Error) -> String {
    let msg = e.message().trim().replace('\n', " ");
    match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let col = before
                .rfind('\n')
                .map_or(before.len(), |i| before.len() - i - 1)
                + 1;
            format!("line {line}, column {col}: {msg}")
        }
        None => msg,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn example_round_trips_through_toml_and_dimensionless() {
        let v = PhysicalValve::example();
        let back = PhysicalValve::from_toml_str(&v.to_toml_string()).unwrap();
        assert_eq!(v, back);
        let d = v.dimensionless().unwrap();
        assert!((d.delta - 3.0).abs() < 1e-12);
        let again = v.with_dimensionless(&d).unwrap();
        assert!((again.vessel_volume - v.vessel_volume).abs() < 1e-12 * v.vessel_volume);
    }

    #[test]
    fn errors_name_the_field() {
        let mut v = PhysicalValve::example();
        v.mass = -1.0;
        assert!(
            matches!(v.validate(), Err(ModelError::InvalidParameter { ref name, .. }) if name == "mass")
        );
        let text = PhysicalValve::example()
            .to_toml_string()
            .replace("vessel_volume = 0.1", "vessel_volume = 0.0");
        let e = PhysicalValve::from_toml_str(&text).unwrap_err();
        assert!(e.to_string().contains("vessel_volume"), "{e}");
        let e = PhysicalValve::from_toml_str("mass = [").unwrap_err();
        assert!(
            !e.to_string().contains('\n') && e.to_string().contains("line 1"),
            "{e}"
        );
    }
}
