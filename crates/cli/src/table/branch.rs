//! The table of a branch (a list of points along a parameter): the chosen columns of
//! representative rows, with the special points marked on the rows nearest to them.

use super::json::column;
use super::rows::{nearest, representative, MAX_ROWS};
use super::{num, Rows};
use serde_json::Value;

/// A column of a branch table: the JSON key of each point and the header (with its unit).
#[derive(Debug, Clone, Copy)]
pub struct Column {
    /// Key in each point's JSON object.
    pub key: &'static str,
    /// Header, with the unit (`[-]` for dimensionless).
    pub header: &'static str,
}

/// Shorthand for a [`Column`].
pub const fn col(key: &'static str, header: &'static str) -> Column {
    Column { key, header }
}

/// A special point to mark on the branch: at parameter value `at`, called `label`.
#[derive(Debug, Clone)]
pub struct Mark {
    /// Parameter value of the special point.
    pub at: f64,
    /// What it is (`fold`, `grazing`, `Hopf`…).
    pub label: String,
}

/// One cell: numbers with the table's significant digits, booleans as yes/no, strings in words,
/// arrays as their length, null as `—`.
pub fn cell(v: Option<&Value>) -> String {
    match v {
        Some(Value::Number(n)) => n.as_f64().map_or_else(|| n.to_string(), num),
        Some(Value::Bool(b)) => if *b { "yes" } else { "no" }.into(),
        Some(Value::String(s)) => super::json::words(s),
        Some(Value::Array(a)) => a.len().to_string(),
        Some(Value::Object(_)) | Some(Value::Null) | None => "—".into(),
    }
}

/// The rows of `points` along the parameter `param` (the first column): at most
/// [`MAX_ROWS`] representative rows that always include the ends, the rows in `keep` and the rows
/// nearest to each mark; a last column `point` names the marks. Says where all `N points` are
/// (`where_all`) when rows are left out.
pub fn branch(
    points: &[Value],
    columns: &[Column],
    marks: &[Mark],
    keep: &[usize],
    where_all: &str,
) -> Rows {
    branch_limited(points, columns, marks, keep, where_all, MAX_ROWS)
}

/// [`branch`] with at most `max_rows` representative rows (several branches on one page).
pub fn branch_limited(
    points: &[Value],
    columns: &[Column],
    marks: &[Mark],
    keep: &[usize],
    where_all: &str,
    max_rows: usize,
) -> Rows {
    let at = columns
        .first()
        .map_or_else(Vec::new, |c| column(points, c.key));
    let marked: Vec<(usize, &str)> = marks
        .iter()
        .filter_map(|m| nearest(&at, m.at).map(|i| (i, m.label.as_str())))
        .collect();
    let mut wanted: Vec<usize> = keep.to_vec();
    wanted.extend(marked.iter().map(|(i, _)| *i));
    let shown = representative(points.len(), &wanted, max_rows);
    let mut headers: Vec<&str> = columns.iter().map(|c| c.header).collect();
    if !marks.is_empty() {
        headers.push("point");
    }
    let mut rows = Rows::new(&headers);
    for &i in &shown {
        let mut cells: Vec<String> = columns.iter().map(|c| cell(points[i].get(c.key))).collect();
        if !marks.is_empty() {
            let mut names: Vec<&str> = Vec::new();
            for (_, label) in marked.iter().filter(|(j, _)| *j == i) {
                if !names.contains(label) {
                    names.push(label);
                }
            }
            cells.push(if names.is_empty() {
                String::new()
            } else {
                format!("≈ {}", names.join(", "))
            });
        }
        rows.push(cells);
    }
    rows.of_total(points.len(), "points", where_all)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn marks_land_on_the_nearest_row() {
        let points: Vec<Value> = (0..50)
            .map(|k| json!({"q": k as f64 * 0.1, "stable": k < 20}))
            .collect();
        let marks = [Mark {
            at: 3.02,
            label: "grazing".into(),
        }];
        let rows = branch(
            &points,
            &[col("q", "q [-]"), col("stable", "stable")],
            &marks,
            &[],
            "all.csv",
        );
        let mut page = super::super::Page::new("T");
        page.table(rows);
        let text = page.render();
        assert!(text.contains("\n 3       no       ≈ grazing\n"), "{text}");
        assert!(text.contains("50 points → all.csv (20 shown)"), "{text}");
    }
}
