//! The critical frequencies of Fig 7 as the JSON of `prv frequencies --format json`.

use crate::frequencies::{ContourHopfPoint, FrequencyRow};
use serde_json::{json, Value};

/// One row: `q`, `omega_1`, `omega_2` (Eq 39, dimensionless angular frequencies), the Hopf
/// points on the lower and upper boundary of the contour (`beta`, `q`, `omega`, and
/// `difference` = |ω_Hopf − ω_Eq39|) and `max_difference`.
pub fn frequency_row_json(r: &FrequencyRow) -> Value {
    let hopf = |h: Option<ContourHopfPoint>| {
        h.map(|h| json!({"beta": h.beta, "q": h.q_hopf, "omega": h.omega, "difference": h.difference}))
    };
    json!({
        "q": r.q,
        "omega_1": r.omega_1,
        "omega_2": r.omega_2,
        "hopf_lower": hopf(r.hopf_lower),
        "hopf_upper": hopf(r.hopf_upper),
        "max_difference": r.max_difference(),
    })
}

/// The rows as a JSON array (one [`frequency_row_json`] per flow rate).
pub fn frequencies_json(rows: &[FrequencyRow]) -> Value {
    Value::Array(rows.iter().map(frequency_row_json).collect())
}
