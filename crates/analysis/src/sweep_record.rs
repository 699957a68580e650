//! A sweep (Section 4.3, Figs 5–6) as the JSON of `prv sweep --format json`, shared by the CLI and
//! the Python package so that both print the same record.

use crate::sweep::{Sweep, SweepPoint};
use serde_json::{json, Map, Value};

/// One step of a sweep as a record of `prv sweep --format json` (nulls for a failed step).
fn point_json(p: &SweepPoint) -> Value {
    match &p.steady {
        Some(s) => json!({
            "q": p.q, "class": s.class.name(), "settled": s.settled,
            "y1_min": s.y1_min, "y1_max": s.y1_max, "impacts": s.impacts,
            "period": s.period, "steps": s.stats.steps, "rejected": s.stats.rejected,
            "runs": s.stats.runs, "error": null,
        }),
        None => json!({
            "q": p.q, "class": null, "settled": false, "y1_min": null, "y1_max": null,
            "impacts": null, "period": null, "steps": null, "rejected": null, "runs": null,
            "error": p.error,
        }),
    }
}

/// The sweep as the JSON of `prv sweep --format json`.
pub fn sweep_json(s: &Sweep) -> Value {
    Value::Object(Map::from_iter(
        [
            ("zeta", json!(s.zeta)),
            ("beta", json!(s.beta)),
            ("delta", json!(s.delta)),
            ("up", json!(s.up.iter().map(point_json).collect::<Vec<_>>())),
            (
                "down",
                json!(s.down.iter().map(point_json).collect::<Vec<_>>()),
            ),
            (
                "bistable",
                json!(s
                    .bistable
                    .iter()
                    .map(|b| json!({"q_min": b.q_min, "q_max": b.q_max}))
                    .collect::<Vec<_>>()),
            ),
            (
                "hopf",
                json!(s
                    .hopf
                    .iter()
                    .map(
                        |h| json!({"q": h.q, "omega": h.omega, "stable_below": h.stable_below,
                                 "re_lambda_prime": h.re_lambda_prime})
                    )
                    .collect::<Vec<_>>()),
            ),
            ("unconfirmed", json!(s.unconfirmed)),
            ("grazing_up", json!(s.grazing_up)),
            ("grazing_down", json!(s.grazing_down)),
            ("failures", json!(s.failures)),
        ]
        .map(|(k, v)| (k.to_string(), v)),
    ))
}
