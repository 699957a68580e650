//! Grid runs: `prv safety-map` and `prv merge` (the emergency-opening map), `prv pipe-chart`,
//! `prv pipe-boundaries`, and the replies of a run stopped by `--max-seconds` or of one shard.

use crate::table::branch::{cell, col};
use crate::table::commands::hopf::all_rows;
use crate::table::json::{list, number, text};
use crate::table::{num, num_or_dash, Page, Rows};
use serde_json::Value;
use std::path::Path;

/// The page of an emergency-opening map (`prv safety-map`, `prv merge`): the classes of the
/// grid's points, with their share.
pub fn safety_map_page(title: String, value: &Value) -> Page {
    let summary = value.get("summary").unwrap_or(&Value::Null);
    let points = number(value, "points").unwrap_or(0.0);
    let share = |n: f64| {
        if points > 0.0 {
            format!("{}%", num(100.0 * n / points))
        } else {
            "—".into()
        }
    };
    let mut rows = Rows::new(&["class", "points", "share", "meaning"]);
    for (key, meaning) in [
        (
            "equilibrium",
            "the opening settles at the equilibrium (safe)",
        ),
        ("oscillation", "impact-free oscillation"),
        ("chatter", "periodic impacts on the seat"),
        ("irregular", "no period found"),
        ("failed", "simulation failed"),
    ] {
        let n = number(summary, key).unwrap_or(0.0);
        rows.push(vec![key.into(), num(n), share(n), meaning.into()]);
    }
    let mut page = Page::new(title);
    page.fact("points", num(points))
        .fact(
            "safe",
            format!(
                "{} ({})",
                num_or_dash(number(summary, "safe")),
                share(number(summary, "safe").unwrap_or(0.0))
            ),
        )
        .fact(
            "unsettled",
            format!(
                "{}: class given by the trend of the run, not a settled state (included above)",
                num_or_dash(number(summary, "unsettled"))
            ),
        )
        .table(rows)
        .files_of(value);
    page
}

/// The page of a run stopped by `--max-seconds`, or of one shard of several.
pub fn run_reply_page(title: String, value: &Value) -> Page {
    let mut page = Page::new(title);
    if let Some(shard) = text(value, "shard") {
        page.fact("shard", shard);
    }
    if let Some(done) = number(value, "done") {
        page.fact(
            "points done",
            format!("{} of {}", num(done), num_or_dash(number(value, "points"))),
        );
    } else {
        page.fact("points", num_or_dash(number(value, "points")));
    }
    if let Some(c) = text(value, "checkpoint") {
        page.fact(
            "checkpoint",
            crate::table::page::absolute(Path::new(c))
                .display()
                .to_string(),
        );
    }
    page
}

/// The page of `prv pipe-chart`: the case, the grid, the unstable-root counts of its cells.
pub fn pipe_chart_page(title: String, value: &Value) -> Page {
    let case = value.get("case").unwrap_or(&Value::Null);
    let grid = value.get("grid").unwrap_or(&Value::Null);
    let axis = |name: &str, symbol: &str| {
        let a = grid.get(name).unwrap_or(&Value::Null);
        format!(
            "{symbol} in [{}, {}] ({} points)",
            num_or_dash(number(a, "min")),
            num_or_dash(number(a, "max")),
            num_or_dash(number(a, "n"))
        )
    };
    let omegas: Vec<String> = list(value, "omegas")
        .iter()
        .map(|w| num_or_dash(w.as_f64()))
        .collect();
    let mut page = Page::new(title);
    page.fact(
        "case",
        format!(
            "q = {}, ζ = {}, φ = {}, δ = {}",
            num_or_dash(number(case, "q")),
            num_or_dash(number(case, "zeta")),
            num_or_dash(number(case, "phi")),
            num_or_dash(number(case, "delta"))
        ),
    )
    .fact(
        "grid",
        format!(
            "{} × {}; {} pseudospectral nodes",
            axis("tau", "τ"),
            axis("beta", "β"),
            num_or_dash(number(grid, "nodes"))
        ),
    )
    .fact(
        "crossing frequencies (Eq 39) [-]",
        if omegas.is_empty() {
            "none (Eq 39 has no real frequency: no boundary of Eq 56)".to_string()
        } else {
            omegas.join(", ")
        },
    );
    let mut counts = Rows::new(&["unstable roots", "cells"]);
    if let Some(map) = value.get("unstable_root_counts").and_then(Value::as_object) {
        for (roots, cells) in map {
            counts.push(vec![roots.clone(), cell(Some(cells))]);
        }
    }
    page.table(counts).files_of(value);
    page
}

/// The page of `prv pipe-boundaries`: per delay, the boundary points of Eq 56 and how the
/// computed roots agree.
pub fn pipe_boundaries_page(title: String, value: &Value) -> Page {
    let mut page = Page::new(title);
    page.fact(
        "boundary points",
        format!(
            "{} (Eq 56); {} not matched by a computed root crossing",
            list(value, "points").len(),
            num_or_dash(number(value, "unmatched"))
        ),
    )
    .fact(
        "Eq 56 against the roots",
        format!(
            "largest relative difference {}",
            num_or_dash(number(value, "max_relative_difference"))
        ),
    )
    .table(all_rows(
        list(value, "delays"),
        &[
            col("tau", "τ [-]"),
            col("points_omega1", "points on ω1"),
            col("points_omega2", "points on ω2"),
            col("located_from_roots", "located from roots"),
            col("max_relative_difference", "max rel. difference"),
            col("max_unstable_roots", "max unstable roots"),
        ],
    ));
    let failures = list(value, "failures");
    if let Some(first) = failures.first() {
        page.fact(
            "failed (τ, q) pairs",
            format!(
                "{} (listed in the JSON); the first at τ = {}, q = {}: {}",
                failures.len(),
                num_or_dash(number(first, "tau")),
                num_or_dash(number(first, "q")),
                text(first, "error").unwrap_or("")
            ),
        );
    }
    page.files_of(value);
    page
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn map_classes_with_their_share_of_the_grid() {
        let v = json!({"points": 36, "summary": {"equilibrium": 18, "oscillation": 0,
            "chatter": 12, "irregular": 6, "failed": 0, "safe": 18, "unsettled": 6},
            "files": ["/x/map.csv"]});
        let text = safety_map_page("Map".into(), &v).render();
        assert!(text.contains("  safe       18 (50%)"), "{text}");
        assert!(text.contains(" chatter       12       33.333%"), "{text}");
        assert!(text.ends_with("Files written:\n  /x/map.csv\n"), "{text}");
    }
}
