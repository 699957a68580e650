//! `prv report` (standard output): where the page is, the verdict in one line, the valve's
//! point, and one row per paper case and Fig 10 case with their special points.

use crate::table::commands::bistability::values;
use crate::table::json::{flag, list, number, text, words};
use crate::table::ranges::listed;
use crate::table::{num, num_or_dash, Page, Rows};
use serde_json::Value;
use std::path::Path;

/// Bistable ranges `[a, b] (lower mechanism → upper mechanism)`, or `none`.
fn ranges_with_mechanisms(items: &[Value]) -> String {
    listed(
        &items
            .iter()
            .map(|r| {
                let end = |k: &str| text(r, k).map(words).unwrap_or_default();
                format!(
                    "[{}, {}] ({} → {})",
                    num_or_dash(number(r, "q_min")),
                    num_or_dash(number(r, "q_max")),
                    end("lower"),
                    end("upper")
                )
            })
            .collect::<Vec<_>>(),
    )
}

/// Ranges `[a, b]` of a list of `{q_min, q_max}`, or `none`.
fn ranges(items: &[Value]) -> String {
    listed(
        &items
            .iter()
            .map(|r| {
                format!(
                    "[{}, {}]",
                    num_or_dash(number(r, "q_min")),
                    num_or_dash(number(r, "q_max"))
                )
            })
            .collect::<Vec<_>>(),
    )
}

/// The table of the paper's reference cases (Figs 5, 6a, 6b): a case by its figure
/// (`Fig 6a`), the heading names them in full.
fn paper_cases(cases: &[Value]) -> Rows {
    let names: Vec<&str> = cases.iter().filter_map(|c| text(c, "case")).collect();
    let mut rows = Rows::new(&[
        "case",
        "β [-]",
        "Hopf q [-]",
        "bistable q from continuation (ends)",
        "bistable q from sweeps",
        "grazing q [-]",
    ])
    .heading(format!(
        "The paper's cases at ζ = 0.39: {}",
        names.join(", ")
    ));
    for c in cases {
        let continuation = match text(c, "bistability_error") {
            Some(e) => format!("not computed ({e})"),
            None => ranges_with_mechanisms(list(c, "bistable_from_continuation")),
        };
        let name = text(c, "case").unwrap_or("?");
        rows.push(vec![
            name.split(" (").next().unwrap_or(name).to_string(),
            num_or_dash(number(c, "beta")),
            values(list(c, "hopf_q")),
            continuation,
            ranges(list(c, "bistable")),
            num_or_dash(number(c, "grazing_up")),
        ]);
    }
    rows
}

/// The table of Fig 10's pipe cases: the Hopf point in β with its type, folds and grazing.
fn fig10_cases(cases: &[Value]) -> Rows {
    let mut rows = Rows::new(&[
        "q [-]",
        "τ [-]",
        "Hopf β [-]",
        "l1 [-]",
        "kind",
        "folds β [-]",
        "grazing β [-]",
    ])
    .heading("Fig 10, cycles of the pipe DDAE in β:");
    for c in cases {
        rows.push(vec![
            num_or_dash(number(c, "q")),
            num_or_dash(number(c, "tau")),
            num_or_dash(number(c, "hopf_beta")),
            num_or_dash(number(c, "l1")),
            text(c, "kind").map(words).unwrap_or_default(),
            values(list(c, "folds")),
            values(list(c, "grazing")),
        ]);
    }
    rows
}

/// Counts of the classes of an emergency-opening map summary, in words.
pub fn class_counts(summary: &Value) -> String {
    let keys = [
        "equilibrium",
        "oscillation",
        "chatter",
        "irregular",
        "failed",
    ];
    keys.iter()
        .filter_map(|k| number(summary, k).map(|n| format!("{k} {}", num(n))))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The page of `prv report` from its JSON summary, written to `summary`; `written` files are in
/// the report's folder (listed: the page and the summary; the rest counted).
pub fn page(value: &Value, summary: &Path, written: usize) -> Page {
    let report = text(value, "report").unwrap_or("?");
    let verdict = value.get("verdict").unwrap_or(&Value::Null);
    let point = verdict.get("dimensionless").unwrap_or(&Value::Null);
    let reasons: Vec<String> = list(value, "reasons")
        .iter()
        .filter_map(|r| r.as_str().map(words))
        .collect();
    let mut page = Page::new(format!("Report written: {report}"));
    // the verdict on the valve as specified (with its pipe when it has one), then the valve alone
    page.fact("verdict", text(value, "sentence").unwrap_or("—"))
        .fact(
            "valve alone",
            match flag(value, "safe") {
                Some(true) => "safe".to_string(),
                Some(false) => format!("unsafe: {}", listed(&reasons)),
                None => "—".to_string(),
            },
        )
    .fact(
        "valve",
        format!(
            "ζ = {}, β = {}, q = {}, δ = {}; ζ_min = {}",
            num_or_dash(number(point, "zeta")),
            num_or_dash(number(point, "beta")),
            num_or_dash(number(point, "q")),
            num_or_dash(number(point, "delta")),
            num_or_dash(number(verdict, "zeta_min")),
        ),
    )
    .fact(
        "emergency opening",
        verdict
            .get("emergency_opening")
            .and_then(|e| text(e, "class"))
            .unwrap_or("—"),
    )
    .fact(
        "figures",
        format!(
            "{} in the page; {written} files in its folder (each figure as PNG and SVG, its data as CSV and JSON)",
            num_or_dash(number(value, "figures"))
        ),
    );
    if let Some(pipe) = value.get("pipe_map_summary").filter(|p| p.is_object()) {
        page.fact("pipe emergency map", class_counts(pipe));
    }
    page.table(paper_cases(list(value, "paper_cases")))
        .table(fig10_cases(list(value, "fig10_cases")))
        .file(Path::new(report))
        .file(summary);
    page
}
