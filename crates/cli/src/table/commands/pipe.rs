//! `prv pipe-hopf`, `prv pipe-cycles`: the Hopf points in β of the pipe DDAE with their type and
//! the cycle branch born there.

use crate::table::branch::{branch, col, Mark};
use crate::table::commands::cycles::at_parameter;
use crate::table::commands::hopf::all_rows;
use crate::table::json::{column, list, number, text, words};
use crate::table::page::absolute;
use crate::table::ranges::{changes, in_range, intervals};
use crate::table::{num_or_dash, Page};
use serde_json::Value;
use std::path::PathBuf;

/// The page of `prv pipe-hopf`.
pub fn pipe_hopf_page(title: String, empty: String, points: &[Value]) -> Page {
    if points.is_empty() {
        return Page::new(empty);
    }
    let mut page = Page::new(title);
    page.fact(
        "Hopf points",
        format!(
            "{}; l1 > 0 subcritical (unstable cycles born), l1 < 0 supercritical",
            points.len()
        ),
    )
    .table(all_rows(
        points,
        &[
            col("beta", "β [-]"),
            col("omega", "ω [-]"),
            col("l1", "l1 [-]"),
            col("kind", "kind"),
            col("crossing_speed", "dRe λ/dβ [-]"),
        ],
    ));
    page
}

/// The page of `prv pipe-cycles` from its JSON report; `files[0]` holds every point.
pub fn pipe_cycles_page(title: String, value: &Value, files: &[PathBuf]) -> Page {
    let points = list(value, "points");
    let beta = column(points, "beta");
    let stable: Vec<bool> = points
        .iter()
        .map(|p| p.get("stable").and_then(Value::as_bool) == Some(true))
        .collect();
    let hopf = value.get("hopf").unwrap_or(&Value::Null);
    let diagnostics = value.get("diagnostics").unwrap_or(&Value::Null);
    let (folds, grazing) = (list(value, "folds"), list(value, "grazing"));
    let mut page = Page::new(title);
    page.fact(
        "Hopf point",
        format!(
            "β = {}, ω = {}, l1 = {} ({})",
            num_or_dash(number(hopf, "beta")),
            num_or_dash(number(hopf, "omega")),
            num_or_dash(number(hopf, "l1")),
            text(hopf, "kind").map(words).unwrap_or_default()
        ),
    )
    .fact("folds of cycles", at_parameter(folds, "beta", "β"))
    .fact("grazing (y1 min = 0)", at_parameter(grazing, "beta", "β"))
    .fact("stable cycles", in_range("β", &intervals(&beta, &stable)))
    .fact(
        "branch",
        format!(
            "{} points; NTST {} (refined up to {}), NCOL {} (raised up to {}), trivial-mode \
             residual ≤ {} ({} points above the check, {} of all points with flow reversal), \
             trivial-multiplier error ≤ {}",
            points.len(),
            num_or_dash(number(diagnostics, "ntst")),
            num_or_dash(number(diagnostics, "max_ntst")),
            num_or_dash(number(diagnostics, "ncol")),
            num_or_dash(number(diagnostics, "max_ncol")),
            num_or_dash(number(diagnostics, "max_eigen_residual")),
            num_or_dash(number(diagnostics, "unverified_points")),
            num_or_dash(number(diagnostics, "flow_reversal_points")),
            num_or_dash(number(diagnostics, "max_trivial_multiplier_error"))
        ),
    );
    let mut marks: Vec<Mark> = Vec::new();
    for (items, label) in [(folds, "fold"), (grazing, "grazing")] {
        marks.extend(
            items
                .iter()
                .filter_map(|x| number(x, "beta"))
                .map(|at| Mark {
                    at,
                    label: label.into(),
                }),
        );
    }
    let where_all = files.first().map_or("--format json".to_string(), |f| {
        absolute(f).display().to_string()
    });
    page.table(branch(
        points,
        &[
            col("beta", "β [-]"),
            col("period", "period [-]"),
            col("y1_min", "y1 min [-]"),
            col("y1_max", "y1 max [-]"),
            col("stable", "stable"),
            col("trivial_multiplier_error", "trivial-μ error [-]"),
            col("eigen_residual", "trivial-mode residual [-]"),
        ],
        &marks,
        &changes(&stable),
        &where_all,
    ));
    for f in files {
        page.file(f);
    }
    page
}
