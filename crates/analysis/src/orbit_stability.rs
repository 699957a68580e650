//! The stability of a periodic orbit as reported: stable, unstable, or **undetermined** when the
//! accuracy check of its multipliers does not separate them from the unit circle.
//!
//! The trivial multiplier of a periodic orbit is exactly 1; its computed distance from 1,
//! `ε = |μ_trivial − 1|`, measures the error of every computed multiplier. A verdict is given
//! only when the nontrivial multipliers are farther than ε from the unit circle:
//!
//! * **stable**: the continuation found it stable and every nontrivial `|μ| < 1 − ε`;
//! * **unstable**: the continuation found it unstable and some nontrivial `|μ| > 1 + ε`;
//! * **undetermined** otherwise (a multiplier within the error of the unit circle, or ε not
//!   finite): the discretisation cannot tell; refine it (more mesh intervals, more nodes).
//!
//! The old boolean `stable` of the JSON outputs is kept: it is true only for **stable**.

use serde::Serialize;

/// The stability of a periodic orbit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stability {
    /// Every nontrivial multiplier inside the unit circle by more than the trivial error.
    Stable,
    /// A nontrivial multiplier outside it by more than the trivial error.
    Unstable,
    /// The multipliers' error does not separate them from the unit circle.
    Undetermined,
}

/// The stability of an orbit that the continuation called `claimed_stable`, from its
/// nontrivial multiplier moduli and `ε = |μ_trivial − 1|` (see the module documentation).
pub fn orbit_stability(
    claimed_stable: bool,
    nontrivial_moduli: impl IntoIterator<Item = f64>,
    trivial_error: f64,
) -> Stability {
    if !trivial_error.is_finite() {
        return Stability::Undetermined;
    }
    let largest = nontrivial_moduli.into_iter().fold(0.0, f64::max);
    if claimed_stable && largest < 1.0 - trivial_error {
        Stability::Stable
    } else if !claimed_stable && largest > 1.0 + trivial_error {
        Stability::Unstable
    } else {
        Stability::Undetermined
    }
}

/// The nontrivial multiplier moduli of a collocation cycle (all but the trivial one).
pub fn nontrivial_moduli(p: &prv_continuation::CyclePoint) -> impl Iterator<Item = f64> + '_ {
    p.multipliers
        .iter()
        .enumerate()
        .filter(move |(k, _)| *k != p.trivial)
        .map(|(_, z)| z.norm())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_multiplier_within_the_trivial_error_is_undetermined() {
        // the pipe-cycles case: |μ| = 0.9999999 with a trivial error of 4.2e-3
        assert_eq!(
            orbit_stability(false, [0.9999999, 0.5], 4.2e-3),
            Stability::Undetermined
        );
        assert_eq!(
            orbit_stability(true, [0.9999999], 4.2e-3),
            Stability::Undetermined
        );
        assert_eq!(orbit_stability(true, [0.37, 0.0], 1e-8), Stability::Stable);
        assert_eq!(
            orbit_stability(false, [1.5, 0.2], 1e-8),
            Stability::Unstable
        );
        assert_eq!(
            orbit_stability(false, [1.001], 4.2e-3),
            Stability::Undetermined
        );
        assert_eq!(
            orbit_stability(true, [0.3], f64::NAN),
            Stability::Undetermined
        );
    }
}
