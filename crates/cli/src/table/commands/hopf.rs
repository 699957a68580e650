//! `prv hopf`, `prv bautin`, `prv bautin-line`: the Hopf points with their type, the Bautin
//! points, the Bautin line.

use crate::table::branch::{branch, cell, col, Column};
use crate::table::json::{column, number, text};
use crate::table::page::absolute;
use crate::table::{num, num_or_dash, Page, Rows};
use serde_json::Value;
use std::path::PathBuf;

/// The rows of a short list (no sampling): every point, the given columns.
pub fn all_rows(points: &[Value], columns: &[Column]) -> Rows {
    let headers: Vec<&str> = columns.iter().map(|c| c.header).collect();
    let mut rows = Rows::new(&headers);
    for p in points {
        rows.push(columns.iter().map(|c| cell(p.get(c.key))).collect());
    }
    rows
}

/// The page of `prv hopf`: `title` says the range and parameters, `empty` the one line for no
/// Hopf point.
pub fn hopf_page(title: String, empty: String, points: &[Value]) -> Page {
    if points.is_empty() {
        return Page::new(empty);
    }
    let mut page = Page::new(title);
    let subcritical = points
        .iter()
        .filter(|p| text(p, "kind") == Some("subcritical"))
        .count();
    page.fact(
        "Hopf points",
        format!(
            "{} ({subcritical} subcritical, {} supercritical or degenerate)",
            points.len(),
            points.len() - subcritical
        ),
    )
    .fact(
        "type",
        "l1 > 0 subcritical (unstable cycles born: a jump to large oscillation), l1 < 0 supercritical",
    )
    .fact("amplitude", "r ≈ coefficient · √|q − q_Hopf|")
    .table(all_rows(
        points,
        &[
            col("q", "q [-]"),
            col("omega", "ω [-]"),
            col("l1", "l1 [-]"),
            col("kind", "kind"),
            col("amplitude_coefficient", "amplitude coefficient [-]"),
        ],
    ));
    page
}

/// The page of `prv bautin`.
pub fn bautin_page(title: String, empty: String, points: &[Value]) -> Page {
    if points.is_empty() {
        return Page::new(empty);
    }
    let mut page = Page::new(title);
    page.fact(
        "Bautin points",
        format!(
            "{}: l1 = 0 there; the Hopf point changes type (l2 > 0: subcritical side widens)",
            points.len()
        ),
    )
    .table(all_rows(
        points,
        &[
            col("q", "q [-]"),
            col("beta", "β [-]"),
            col("omega", "ω [-]"),
            col("l2", "l2 [-]"),
        ],
    ));
    page
}

/// The page of `prv bautin-line`; `files[0]` is the CSV with every point.
pub fn bautin_line_page(title: String, empty: String, points: &[Value], files: &[PathBuf]) -> Page {
    let mut page = Page::new(title);
    if points.is_empty() {
        page.note(empty);
    } else {
        let zeta = column(points, "zeta");
        let l2 = column(points, "l2");
        let end = |i: usize| {
            let p = &points[i];
            format!(
                "ζ = {} at q = {}, β = {}",
                num_or_dash(number(p, "zeta")),
                num_or_dash(number(p, "q")),
                num_or_dash(number(p, "beta"))
            )
        };
        let (lo, hi) = l2
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        page.fact("points", format!("{} along ζ", zeta.len()))
            .fact("from", end(0))
            .fact("to", end(points.len() - 1))
            .fact("l2", format!("from {} to {}", num(lo), num(hi)));
        let where_all = files.first().map_or("--format csv".to_string(), |f| {
            absolute(f).display().to_string()
        });
        page.table(branch(
            points,
            &[
                col("zeta", "ζ [-]"),
                col("q", "q [-]"),
                col("beta", "β [-]"),
                col("omega", "ω [-]"),
                col("l2", "l2 [-]"),
            ],
            &[],
            &[],
            &where_all,
        ));
    }
    for f in files {
        page.file(f);
    }
    page
}
