//! `prv impact-cycles`: per family of impacting orbits (impacts per period), its special points
//! (folds, period doublings, grazing, zero impact velocity) and representative orbits; the
//! bistable ranges with the stable equilibrium.

use crate::table::branch::{branch_limited, col, Mark};
use crate::table::commands::bistability::q_values;
use crate::table::json::{column, list, number, text, words};
use crate::table::ranges::{in_q, intervals, listed};
use crate::table::rows::MAX_ROWS;
use crate::table::{num_or_dash, Page};
use serde_json::Value;

/// The special points of a family in words: `grazing q = 4.1904, period doubling q = 6.1709`.
fn specials(family: &Value) -> String {
    listed(
        &list(family, "special")
            .iter()
            .map(|s| {
                format!(
                    "{} q = {}",
                    words(text(s, "kind").unwrap_or("?")),
                    num_or_dash(number(s, "q"))
                )
            })
            .collect::<Vec<_>>(),
    )
}

/// `[a, b]` ranges of a list of `{q_min, q_max}` objects, or `none`.
fn spans(items: &[Value]) -> String {
    listed(
        &items
            .iter()
            .map(|b| {
                format!(
                    "q in [{}, {}]",
                    num_or_dash(number(b, "q_min")),
                    num_or_dash(number(b, "q_max"))
                )
            })
            .collect::<Vec<_>>(),
    )
}

/// The page of `prv impact-cycles` from its JSON report.
pub fn page(title: String, value: &Value) -> Page {
    let families = list(value, "families");
    let mut page = Page::new(title);
    page.fact("Hopf points", q_values(list(value, "hopf_q")))
        .fact(
            "bistable (stable equilibrium + stable physical orbit)",
            spans(list(value, "bistable")),
        );
    let failures = list(value, "failures");
    if !failures.is_empty() {
        page.fact(
            "failed",
            format!(
                "{} continuations (see --format json, key failures)",
                failures.len()
            ),
        );
    }
    if let Some(t) = text(value, "termination") {
        page.fact("stopped", format!("{t}: the branches so far"));
    }
    if families.is_empty() {
        page.note("no impacting periodic orbit found");
    }
    let rows_each = (MAX_ROWS / families.len().max(1)).max(6);
    for family in families {
        let points = list(family, "points");
        let q = column(points, "q");
        let stable_physical: Vec<bool> = points
            .iter()
            .map(|p| {
                p.get("stable").and_then(Value::as_bool) == Some(true)
                    && p.get("physical").and_then(Value::as_bool) == Some(true)
            })
            .collect();
        let impacts = num_or_dash(number(family, "impacts"));
        page.fact(
            &format!("{impacts}-impact orbits"),
            format!(
                "{} points; stable and physical: {}; {}",
                points.len(),
                in_q(&intervals(&q, &stable_physical)),
                specials(family)
            ),
        );
        let marks: Vec<Mark> = list(family, "special")
            .iter()
            .filter_map(|s| {
                Some(Mark {
                    at: number(s, "q")?,
                    label: words(text(s, "kind")?),
                })
            })
            .collect();
        page.table(
            branch_limited(
                points,
                &[
                    col("q", "q [-]"),
                    col("period", "period [-]"),
                    col("y1_max", "y1 max [-]"),
                    col("y1_interior_min", "y1 min off seat [-]"),
                    col("stable", "stable"),
                    col("physical", "physical"),
                ],
                &marks,
                &[],
                "--format json",
                rows_each,
            )
            .heading(format!("Orbits with impacts per period = {impacts}:")),
        );
    }
    page
}
