//! Typed parameter points of the valves, validated on construction.
//!
//! The dimensionless vessel–valve system (Eqs 11–13) has four parameters: the damping ratio ζ, the
//! set pressure δ, the system stiffness β and the flow rate q. A [`ValvePoint`] holds the four,
//! checked once (finite, ζ ≥ 0, δ, β, q > 0, a typed error naming the field), so that no closed form
//! or analysis takes them as loose numbers in some order. A [`PipePoint`] adds the pipe of
//! Eqs 34–37: the delay τ (Eq 38), the pipe parameter φ and, for the artificial-stiffness DDE of
//! Eqs 40–43, the stiffness S. A function that scans one parameter takes a point and the name of
//! the scanned parameter ([`ValveParameter`], like a lens), and [`ValvePoint::with`] moves the point
//! along it.

use crate::error::{require_non_negative, require_positive, ModelError};
use serde::{Deserialize, Serialize};

/// One of the four parameters of a [`ValvePoint`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ValveParameter {
    /// Damping ratio ζ.
    Zeta,
    /// Set pressure δ.
    Delta,
    /// System stiffness β.
    Beta,
    /// Flow rate q.
    Q,
}

impl ValveParameter {
    /// The parameter's name, as in the models' parameter vectors (`"zeta"`, `"delta"`, `"beta"`,
    /// `"q"`).
    pub fn name(self) -> &'static str {
        match self {
            ValveParameter::Zeta => "zeta",
            ValveParameter::Delta => "delta",
            ValveParameter::Beta => "beta",
            ValveParameter::Q => "q",
        }
    }

    /// The parameter's index in the vector `[ζ, δ, β, q]` of [`ValvePoint::to_vector`] (the
    /// leading entries of every valve model's parameter vector).
    pub fn index(self) -> usize {
        match self {
            ValveParameter::Zeta => 0,
            ValveParameter::Delta => 1,
            ValveParameter::Beta => 2,
            ValveParameter::Q => 3,
        }
    }
}

/// The four numbers of a valve point, unchecked and named: the argument of [`ValvePoint::new`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ValveValues {
    /// Damping ratio ζ (≥ 0).
    pub zeta: f64,
    /// Set pressure δ (> 0).
    pub delta: f64,
    /// System stiffness β (> 0).
    pub beta: f64,
    /// Flow rate q (> 0).
    pub q: f64,
}

/// A validated parameter point (ζ, δ, β, q) of the vessel–valve system (Eqs 11–13).
///
/// ```
/// use prv_model::{ValveParameter, ValvePoint};
/// use prv_model::valve::point::ValveValues;
/// let p = ValvePoint::new(ValveValues { zeta: 0.39, delta: 3.0, beta: 20.0, q: 5.0 }).unwrap();
/// assert_eq!(p.to_vector(), [0.39, 3.0, 20.0, 5.0]);
/// assert_eq!(p.with(ValveParameter::Q, 7.0).unwrap().q(), 7.0);
/// assert!(p.with(ValveParameter::Beta, -1.0).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ValveValues", into = "ValveValues")]
pub struct ValvePoint {
    zeta: f64,
    delta: f64,
    beta: f64,
    q: f64,
}

impl ValvePoint {
    /// Validates the four values: all finite, ζ ≥ 0, δ > 0, β > 0, q > 0. The error names the
    /// first field that fails.
    pub fn new(values: ValveValues) -> Result<Self, ModelError> {
        Ok(ValvePoint {
            zeta: require_non_negative("zeta", values.zeta)?,
            delta: require_positive("delta", values.delta)?,
            beta: require_positive("beta", values.beta)?,
            q: require_positive("q", values.q)?,
        })
    }

    /// Damping ratio ζ.
    pub fn zeta(&self) -> f64 {
        self.zeta
    }

    /// Set pressure δ.
    pub fn delta(&self) -> f64 {
        self.delta
    }

    /// System stiffness β.
    pub fn beta(&self) -> f64 {
        self.beta
    }

    /// Flow rate q.
    pub fn q(&self) -> f64 {
        self.q
    }

    /// The value of one parameter.
    pub fn get(&self, parameter: ValveParameter) -> f64 {
        self.to_vector()[parameter.index()]
    }

    /// The point with one parameter set to `value` (validated as in [`ValvePoint::new`]).
    pub fn with(&self, parameter: ValveParameter, value: f64) -> Result<Self, ModelError> {
        let mut values = self.values();
        match parameter {
            ValveParameter::Zeta => values.zeta = value,
            ValveParameter::Delta => values.delta = value,
            ValveParameter::Beta => values.beta = value,
            ValveParameter::Q => values.q = value,
        }
        ValvePoint::new(values)
    }

    /// The four values, named.
    pub fn values(&self) -> ValveValues {
        ValveValues {
            zeta: self.zeta,
            delta: self.delta,
            beta: self.beta,
            q: self.q,
        }
    }

    /// The parameter vector `[ζ, δ, β, q]` of [`crate::VesselValve`].
    pub fn to_vector(&self) -> [f64; 4] {
        [self.zeta, self.delta, self.beta, self.q]
    }

    /// The point of a parameter vector `[ζ, δ, β, q]` (the leading entries of every valve model's
    /// parameter vector), validated as in [`ValvePoint::new`].
    pub fn from_vector(p: [f64; 4]) -> Result<Self, ModelError> {
        let [zeta, delta, beta, q] = p;
        ValvePoint::new(ValveValues {
            zeta,
            delta,
            beta,
            q,
        })
    }
}

impl TryFrom<ValveValues> for ValvePoint {
    type Error = ModelError;

    fn try_from(values: ValveValues) -> Result<Self, ModelError> {
        ValvePoint::new(values)
    }
}

impl From<ValvePoint> for ValveValues {
    fn from(point: ValvePoint) -> Self {
        point.values()
    }
}

/// One of the parameters of a [`PipePoint`]: a valve parameter, or the pipe's τ or φ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PipeParameter {
    /// One of ζ, δ, β, q.
    Valve(ValveParameter),
    /// The delay τ (Eq 38).
    Tau,
    /// The pipe parameter φ (Eq 38).
    Phi,
}

/// The pipe's numbers of a pipe point, unchecked and named: an argument of [`PipePoint::new`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PipeValues {
    /// The wave's travel time τ there and back (≥ 0; Eq 38).
    pub tau: f64,
    /// The pipe parameter φ (> 0; Eq 38).
    pub phi: f64,
    /// The artificial stiffness S of Eqs 40–43 (> 0), or `None` for the DDAE of Eqs 34–37.
    pub stiffness: Option<f64>,
}

/// A validated parameter point of the vessel–valve–pipe system: a [`ValvePoint`], the delay τ,
/// the pipe parameter φ and the optional artificial stiffness S (Eqs 34–43).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PipePoint {
    valve: ValvePoint,
    tau: f64,
    phi: f64,
    stiffness: Option<f64>,
}

impl PipePoint {
    /// Validates the pipe's numbers: τ finite and ≥ 0, φ finite and > 0, S finite and > 0 when
    /// given. The error names the field that fails.
    pub fn new(valve: ValvePoint, pipe: PipeValues) -> Result<Self, ModelError> {
        Ok(PipePoint {
            valve,
            tau: require_non_negative("tau", pipe.tau)?,
            phi: require_positive("phi", pipe.phi)?,
            stiffness: pipe
                .stiffness
                .map(|s| require_positive("stiffness", s))
                .transpose()?,
        })
    }

    /// The valve's point (ζ, δ, β, q).
    pub fn valve(&self) -> &ValvePoint {
        &self.valve
    }

    /// The delay τ.
    pub fn tau(&self) -> f64 {
        self.tau
    }

    /// The pipe parameter φ.
    pub fn phi(&self) -> f64 {
        self.phi
    }

    /// The artificial stiffness S, or `None` for the DDAE.
    pub fn stiffness(&self) -> Option<f64> {
        self.stiffness
    }

    /// The pipe's numbers, named.
    pub fn pipe_values(&self) -> PipeValues {
        PipeValues {
            tau: self.tau,
            phi: self.phi,
            stiffness: self.stiffness,
        }
    }

    /// The point with one parameter set to `value` (validated as in [`PipePoint::new`]).
    pub fn with(&self, parameter: PipeParameter, value: f64) -> Result<Self, ModelError> {
        let mut pipe = self.pipe_values();
        let valve = match parameter {
            PipeParameter::Valve(v) => self.valve.with(v, value)?,
            PipeParameter::Tau => {
                pipe.tau = value;
                self.valve
            }
            PipeParameter::Phi => {
                pipe.phi = value;
                self.valve
            }
        };
        PipePoint::new(valve, pipe)
    }

    /// The point with a different valve point and the same pipe.
    pub fn with_valve(&self, valve: ValvePoint) -> Self {
        PipePoint { valve, ..*self }
    }

    /// The point with the artificial stiffness S set (`None`: the DDAE).
    pub fn with_stiffness(&self, stiffness: Option<f64>) -> Result<Self, ModelError> {
        let mut pipe = self.pipe_values();
        pipe.stiffness = stiffness;
        PipePoint::new(self.valve, pipe)
    }

    /// The parameter vector `[ζ, δ, β, q, τ, φ]` of [`crate::VesselValvePipe`].
    pub fn to_vector(&self) -> [f64; 6] {
        let [zeta, delta, beta, q] = self.valve.to_vector();
        [zeta, delta, beta, q, self.tau, self.phi]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAPER: ValveValues = ValveValues {
        zeta: 0.39,
        delta: 3.0,
        beta: 20.0,
        q: 5.0,
    };

    fn field_of(e: ModelError) -> String {
        match e {
            ModelError::InvalidParameter { name, .. } => name,
            other => panic!("not an invalid parameter: {other}"),
        }
    }

    #[test]
    fn every_invalid_valve_field_is_named() {
        let bad = |values: ValveValues| field_of(ValvePoint::new(values).unwrap_err());
        assert_eq!(
            bad(ValveValues {
                zeta: -0.1,
                ..PAPER
            }),
            "zeta"
        );
        assert_eq!(
            bad(ValveValues {
                zeta: f64::NAN,
                ..PAPER
            }),
            "zeta"
        );
        assert_eq!(
            bad(ValveValues {
                delta: 0.0,
                ..PAPER
            }),
            "delta"
        );
        assert_eq!(
            bad(ValveValues {
                delta: f64::INFINITY,
                ..PAPER
            }),
            "delta"
        );
        assert_eq!(
            bad(ValveValues {
                beta: -2.0,
                ..PAPER
            }),
            "beta"
        );
        assert_eq!(bad(ValveValues { q: 0.0, ..PAPER }), "q");
        assert_eq!(
            bad(ValveValues {
                q: f64::NAN,
                ..PAPER
            }),
            "q"
        );
        let p = ValvePoint::new(ValveValues { zeta: 0.0, ..PAPER }).unwrap();
        assert_eq!(p.to_vector(), [0.0, 3.0, 20.0, 5.0]);
    }

    #[test]
    fn the_lens_moves_one_parameter_and_validates_it() {
        let p = ValvePoint::new(PAPER).unwrap();
        for (parameter, value) in [
            (ValveParameter::Zeta, 0.2),
            (ValveParameter::Delta, 1.5),
            (ValveParameter::Beta, 6.0),
            (ValveParameter::Q, 8.0),
        ] {
            let moved = p.with(parameter, value).unwrap();
            assert_eq!(moved.get(parameter), value);
            assert_eq!(moved.to_vector()[parameter.index()], value);
            let e = p.with(parameter, -1.0).unwrap_err();
            assert_eq!(field_of(e), parameter.name());
        }
    }

    #[test]
    fn every_invalid_pipe_field_is_named() {
        let valve = ValvePoint::new(PAPER).unwrap();
        let pipe = PipeValues {
            tau: 0.5,
            phi: 48.2,
            stiffness: None,
        };
        let bad = |p: PipeValues| field_of(PipePoint::new(valve, p).unwrap_err());
        assert_eq!(bad(PipeValues { tau: -0.1, ..pipe }), "tau");
        assert_eq!(
            bad(PipeValues {
                tau: f64::NAN,
                ..pipe
            }),
            "tau"
        );
        assert_eq!(bad(PipeValues { phi: 0.0, ..pipe }), "phi");
        assert_eq!(
            bad(PipeValues {
                stiffness: Some(0.0),
                ..pipe
            }),
            "stiffness"
        );
        let p = PipePoint::new(valve, pipe).unwrap();
        assert_eq!(p.to_vector(), [0.39, 3.0, 20.0, 5.0, 0.5, 48.2]);
        assert_eq!(p.with(PipeParameter::Tau, 0.0).unwrap().tau(), 0.0);
        let e = p
            .with(PipeParameter::Valve(ValveParameter::Q), 0.0)
            .unwrap_err();
        assert_eq!(field_of(e), "q");
    }

    #[test]
    fn a_point_serialises_with_its_field_names_and_deserialises_validated() {
        let p = ValvePoint::new(PAPER).unwrap();
        let back: ValvePoint = toml::from_str(&toml::to_string(&p).unwrap()).unwrap();
        assert_eq!(back, p);
        assert!(
            toml::from_str::<ValvePoint>("zeta = 0.39\ndelta = 3.0\nbeta = -1.0\nq = 5.0").is_err()
        );
    }
}
