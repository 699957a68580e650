//! `prv bistability`: the bistable ranges with the mechanism at each end, the attractors, and
//! the special points they are assembled from (Hopf points, folds and grazing of cycles,
//! boundary crises of the impacting attractor).

use crate::table::branch::{cell, col};
use crate::table::commands::hopf::all_rows;
use crate::table::json::{list, number, text, words};
use crate::table::ranges::listed;
use crate::table::{num, num_or_dash, Page, Rows};
use serde_json::Value;

/// The numbers of `items` as q values: `q = 4.5244, 6.2011` or `none`.
pub fn q_values(items: &[Value]) -> String {
    if items.is_empty() {
        "none".into()
    } else {
        format!("q = {}", values(items))
    }
}

/// The numbers of `items` in words: `4.5244, 6.2011` or `none`.
pub fn values(items: &[Value]) -> String {
    listed(
        &items
            .iter()
            .map(|x| num_or_dash(x.as_f64()))
            .collect::<Vec<_>>(),
    )
}

/// An attractor in words: `stable equilibrium`, `impacting orbit (1 impacts)`.
pub fn attractor(a: &Value) -> String {
    let kind = words(text(a, "kind").unwrap_or("?"));
    match number(a, "impacts") {
        Some(n) => format!("{kind} ({} impacts)", num(n)),
        None => kind,
    }
}

/// The page of `prv bistability` from its JSON report.
pub fn page(title: String, value: &Value) -> Page {
    let ranges = list(value, "ranges");
    let crises = list(value, "crises");
    let failures = list(value, "failures");
    let mut page = Page::new(title);
    page.fact("Hopf points", q_values(list(value, "hopf_q")))
        .fact("folds of cycles", q_values(list(value, "folds_of_cycles")))
        .fact(
            "grazing of cycles",
            q_values(list(value, "grazing_of_cycles")),
        )
        .fact(
            "boundary crises",
            listed(
                &crises
                    .iter()
                    .map(|c| format!("q = {}", num_or_dash(number(c, "q"))))
                    .collect::<Vec<_>>(),
            ),
        )
        .fact(
            "bistable ranges",
            if ranges.is_empty() {
                "none".to_string()
            } else {
                ranges.len().to_string()
            },
        );
    if !failures.is_empty() {
        page.fact(
            "failed parts",
            format!("{} (see --format json, key failures)", failures.len()),
        );
    }
    let mut table = Rows::new(&["q from [-]", "ends by", "q to [-]", "ends by", "attractors"])
        .heading("Bistable ranges (two stable attractors for the same q):");
    for r in ranges {
        let who: Vec<String> = list(r, "attractors").iter().map(attractor).collect();
        table.push(vec![
            cell(r.get("q_min")),
            cell(r.get("lower")),
            cell(r.get("q_max")),
            cell(r.get("upper")),
            who.join(" + "),
        ]);
    }
    page.table(table);
    let mut attractors = Rows::new(&["attractor", "q from [-]", "born at", "q to [-]", "lost at"])
        .heading("Stable attractors:");
    for a in list(value, "attractors") {
        attractors.push(vec![
            attractor(a),
            cell(a.get("q_min")),
            cell(a.get("lower")),
            cell(a.get("q_max")),
            cell(a.get("upper")),
        ]);
    }
    page.table(attractors);
    if !crises.is_empty() {
        page.table(
            all_rows(
                crises,
                &[
                    col("q", "q [-]"),
                    col("peak", "peak y1 [-]"),
                    col("critical", "critical y1 [-]"),
                    col("margin", "margin [-]"),
                ],
            )
            .heading(
                "Boundary crises of the impacting attractor (peak map reaches the critical lift):",
            ),
        );
    }
    page
}
