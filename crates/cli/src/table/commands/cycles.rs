//! `prv cycles`: the Hopf point with its type, the folds of cycles, grazing, where the cycles are
//! stable, and representative points of the branch.

use crate::table::branch::{branch, col, Mark};
use crate::table::json::{column, list, number, text};
use crate::table::page::absolute;
use crate::table::ranges::in_q;
use crate::table::ranges::{changes, intervals, listed};
use crate::table::{num_or_dash, Page};
use serde_json::Value;
use std::path::PathBuf;

/// The Hopf point of a cycles report: `q = …, ω = …, l1 = … (subcritical|supercritical)`.
pub fn hopf_text(hopf: &Value) -> String {
    let l1 = number(hopf, "l1");
    let kind = match l1 {
        Some(l) if l > 0.0 => " (subcritical: unstable cycles born)",
        Some(l) if l < 0.0 => " (supercritical: stable cycles born)",
        _ => "",
    };
    format!(
        "q = {}, ω = {}, l1 = {}{kind}",
        num_or_dash(number(hopf, "q")),
        num_or_dash(number(hopf, "omega")),
        num_or_dash(l1)
    )
}

/// The values of the parameter `key` (printed as `symbol`) of a list of special points:
/// `q = 7.9465, …` or `none`.
pub fn at_parameter(items: &[Value], key: &str, symbol: &str) -> String {
    listed(
        &items
            .iter()
            .map(|x| format!("{symbol} = {}", num_or_dash(number(x, key))))
            .collect::<Vec<_>>(),
    )
}

/// The page of `prv cycles` from its JSON report; `files` are the files written, the first the
/// JSON with every point.
pub fn page(title: String, value: &Value, files: &[PathBuf]) -> Page {
    let points = list(value, "points");
    let q = column(points, "q");
    let stable: Vec<bool> = points
        .iter()
        .map(|p| p.get("stable").and_then(Value::as_bool) == Some(true))
        .collect();
    let folds = list(value, "folds");
    let grazing = list(value, "grazing");
    let diagnostics = value.get("diagnostics").unwrap_or(&Value::Null);
    let mut page = Page::new(title);
    page.fact(
        "Hopf point",
        hopf_text(value.get("hopf").unwrap_or(&Value::Null)),
    )
    .fact("folds of cycles", at_parameter(folds, "q", "q"))
    .fact("grazing (y1 min = 0)", at_parameter(grazing, "q", "q"))
    .fact("stable cycles", in_q(&intervals(&q, &stable)))
    .fact(
        "branch",
        format!(
            "{} points, q from {} to {}; NTST {}, NCOL {}, trivial-multiplier error ≤ {}",
            points.len(),
            num_or_dash(q.first().copied()),
            num_or_dash(q.last().copied()),
            num_or_dash(number(diagnostics, "ntst")),
            num_or_dash(number(diagnostics, "ncol")),
            num_or_dash(number(diagnostics, "max_trivial_multiplier_error")),
        ),
    );
    if let Some(t) = text(value, "termination") {
        page.fact("stopped", format!("{t}: the branch so far"));
    }
    let mut marks: Vec<Mark> = folds
        .iter()
        .filter_map(|f| number(f, "q"))
        .map(|at| Mark {
            at,
            label: "fold".into(),
        })
        .collect();
    marks.extend(
        grazing
            .iter()
            .filter_map(|g| number(g, "q"))
            .map(|at| Mark {
                at,
                label: "grazing".into(),
            }),
    );
    let where_all = files.first().map_or("--format json".to_string(), |f| {
        absolute(f).display().to_string()
    });
    if points.is_empty() {
        page.note("no cycle points on the branch");
    }
    page.table(branch(
        points,
        &[
            col("q", "q [-]"),
            col("period", "period [-]"),
            col("y1_min", "y1 min [-]"),
            col("y1_max", "y1 max [-]"),
            col("stable", "stable"),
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
