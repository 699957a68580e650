//! `prv sweep`: the closed-form Hopf points, the bistable ranges where the up and down sweeps
//! disagree, grazing, and representative rows of both sweeps side by side.

use crate::table::branch::{branch, col, Mark};
use crate::table::json::{flag, list, number, text};
use crate::table::page::absolute;
use crate::table::ranges::listed;
use crate::table::{num_or_dash, Page};
use serde_json::Value;

/// Class changes shown as rows of their own when there are at most this many.
const MAX_KEPT_CHANGES: usize = 10;

/// The Hopf points of a sweep in words, with the side where the equilibrium is stable.
fn hopf_text(hopf: &[Value]) -> String {
    listed(
        &hopf
            .iter()
            .map(|h| {
                let side = match flag(h, "stable_below") {
                    Some(true) => ", equilibrium stable below",
                    Some(false) => ", equilibrium stable above",
                    None => "",
                };
                format!(
                    "q = {} (ω = {}{side})",
                    num_or_dash(number(h, "q")),
                    num_or_dash(number(h, "omega"))
                )
            })
            .collect::<Vec<_>>(),
    )
}

/// A grazing point of one sweep direction (`grazing_up`, `grazing_down`), or `none`.
fn grazing_text(v: &Value, key: &str) -> String {
    match v.get(key).filter(|g| !g.is_null()) {
        Some(g) => format!("q ≈ {}", num_or_dash(number(g, "q"))),
        None => "none".into(),
    }
}

/// The page of `prv sweep`: `value` is its JSON report, `rows` the per-q rows of both sweeps
/// (the CSV of `--format csv`), `csv_file` the file with every row.
pub fn page(title: String, value: &Value, rows: &[Value], csv_file: Option<&str>) -> Page {
    let bistable = list(value, "bistable");
    let hopf = list(value, "hopf");
    let mut page = Page::new(title);
    page.fact("Hopf points (Eq 17)", hopf_text(hopf))
        .fact(
            "bistable (sweeps differ)",
            listed(
                &bistable
                    .iter()
                    .map(|b| {
                        format!(
                            "q in [{}, {}]",
                            num_or_dash(number(b, "q_min")),
                            num_or_dash(number(b, "q_max"))
                        )
                    })
                    .collect::<Vec<_>>(),
            ),
        )
        .fact(
            "grazing",
            format!(
                "up sweep {}, down sweep {}",
                grazing_text(value, "grazing_up"),
                grazing_text(value, "grazing_down")
            ),
        )
        .fact(
            "steps",
            format!(
                "{} values of q, each simulated up and down; {} failed",
                rows.len(),
                num_or_dash(number(value, "failures"))
            ),
        );
    if let Some(b) = value.get("cycle_branch") {
        match text(b, "error") {
            Some(e) => page.fact("cycle branch overlay", format!("not drawn ({e})")),
            None => page.fact(
                "cycle branch overlay",
                format!("{} points", num_or_dash(number(b, "points"))),
            ),
        };
    }
    let mut marks: Vec<Mark> = hopf
        .iter()
        .filter_map(|h| number(h, "q"))
        .map(|at| Mark {
            at,
            label: "Hopf".into(),
        })
        .collect();
    for b in bistable {
        for (key, end) in [("q_min", "bistable from"), ("q_max", "bistable to")] {
            if let Some(at) = number(b, key) {
                marks.push(Mark {
                    at,
                    label: end.into(),
                });
            }
        }
    }
    let up: Vec<Option<&str>> = rows.iter().map(|r| text(r, "up_class")).collect();
    let down: Vec<Option<&str>> = rows.iter().map(|r| text(r, "down_class")).collect();
    let mut class_changes: Vec<usize> = (1..rows.len())
        .filter(|&i| up[i] != up[i - 1] || down[i] != down[i - 1])
        .flat_map(|i| [i - 1, i])
        .collect();
    // many changes (chatter and irregular alternating): the even spread shows them better
    if class_changes.len() > MAX_KEPT_CHANGES {
        class_changes.clear();
    }
    page.table(branch(
        rows,
        &[
            col("q", "q [-]"),
            col("up_class", "up: class"),
            col("up_y1_min", "y1 min [-]"),
            col("up_y1_max", "y1 max [-]"),
            col("down_class", "down: class"),
            col("down_y1_min", "y1 min [-]"),
            col("down_y1_max", "y1 max [-]"),
        ],
        &marks,
        &class_changes,
        &csv_file.map_or("--format csv".to_string(), |f| {
            absolute(std::path::Path::new(f)).display().to_string()
        }),
    ));
    page.files_of(value);
    page
}
