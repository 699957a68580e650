//! The Hopf points in β of the pipe models as the JSON of `prv pipe-hopf --format json`.

use crate::pipe::PipeHopf;
use serde_json::{json, Value};

/// The Hopf points as a JSON array: per point `beta`, `omega` (dimensionless angular
/// frequency), `l1` (first Lyapunov coefficient for a unit lift component; < 0 supercritical),
/// `kind`, `crossing_speed` (Re dλ/dβ), `l1_unit_norm` (l1 for a unit-norm eigenvector) and
/// `residual_re` (|Re λ| left at the located β).
pub fn pipe_hopf_json(points: &[PipeHopf]) -> Value {
    Value::Array(
        points
            .iter()
            .map(|h| {
                json!({
                    "beta": h.beta,
                    "omega": h.omega,
                    "l1": h.l1,
                    "kind": h.kind,
                    "crossing_speed": h.crossing_speed,
                    "l1_unit_norm": h.l1_unit_norm,
                    "residual_re": h.residual_re,
                })
            })
            .collect(),
    )
}
