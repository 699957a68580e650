//! The seat: the impact law of Eqs 22–24 and the rule for coming to rest on the seat.

use crate::error::{require_non_negative, ModelError};
use crate::system::hybrid::{Crossing, EventSpec};

/// Events of the free-flight mode: the impact with the seat.
pub(crate) const FREE_EVENTS: [EventSpec; 1] = [EventSpec {
    name: "impact",
    direction: Crossing::Falling,
}];
/// Events of the seated mode: the re-opening.
pub(crate) const SEATED_EVENTS: [EventSpec; 1] = [EventSpec {
    name: "reopen",
    direction: Crossing::Rising,
}];

/// Contact of the valve disc with its seat.
///
/// * Impact (Eqs 22–24): `y1⁺ = 0`, `y2⁺ = −e·y2⁻`, other states unchanged.
/// * Sticking: if the rebound velocity `e·|y2⁻|` is at most `stick_velocity` and the net force
///   on the closed disc does not push it open, the disc stays on the seat (`y2⁺ = 0`, seated
///   mode). The default `stick_velocity = 0` sticks only on an impact of exactly zero velocity;
///   an infinite chatter sequence is then ended by the integrator's accumulation rule, which calls
///   [`crate::Hybrid::accumulation`] (the same projection onto the seat).
/// * Re-opening: the seated disc leaves the seat when the net force, pressure minus spring
///   precompression, rises through zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeatContact {
    /// Coefficient of restitution e ∈ [0, 1] (paper: 0.9).
    pub restitution: f64,
    /// Rebound velocity at or below which the disc sticks to the seat (dimensionless, ≥ 0).
    pub stick_velocity: f64,
}

impl Default for SeatContact {
    fn default() -> Self {
        SeatContact {
            restitution: 0.9,
            stick_velocity: 0.0,
        }
    }
}

impl SeatContact {
    /// A seat with restitution e and the default sticking rule; e must lie in [0, 1].
    pub fn new(restitution: f64) -> Result<Self, ModelError> {
        let c = SeatContact {
            restitution,
            ..SeatContact::default()
        };
        c.validate()?;
        Ok(c)
    }

    /// Checks e ∈ [0, 1] and stick_velocity ≥ 0.
    pub fn validate(&self) -> Result<(), ModelError> {
        if !(self.restitution.is_finite() && (0.0..=1.0).contains(&self.restitution)) {
            return Err(ModelError::InvalidParameter {
                name: "restitution".into(),
                value: self.restitution,
                requirement: "must lie in [0, 1]".into(),
            });
        }
        require_non_negative("stick_velocity", self.stick_velocity)?;
        Ok(())
    }

    /// Applies the impact law to `(y1, y2)` given the net opening force on the disc at the seat;
    /// returns the new mode.
    pub(crate) fn impact(&self, x: &mut [f64], opening_force: f64) -> usize {
        let rebound = -self.restitution * x[1].min(0.0);
        x[0] = 0.0;
        if rebound <= self.stick_velocity && opening_force <= 0.0 {
            x[1] = 0.0;
            super::SEATED
        } else {
            x[1] = rebound;
            super::FREE
        }
    }

    /// The limit of an accumulating impact sequence: the disc at rest on the seat.
    pub(crate) fn accumulate(x: &mut [f64], opening_force: f64) -> usize {
        x[0] = 0.0;
        x[1] = 0.0;
        if opening_force <= 0.0 {
            super::SEATED
        } else {
            super::FREE
        }
    }

    /// The mode of a state: seated when the disc is on the seat, not moving away and not pushed
    /// open.
    pub(crate) fn mode_of(x: &[f64], opening_force: f64, force_rate: f64) -> usize {
        if x[0] <= 0.0
            && x[1] <= 0.0
            && (opening_force < 0.0 || (opening_force == 0.0 && force_rate <= 0.0))
        {
            super::SEATED
        } else {
            super::FREE
        }
    }
}
