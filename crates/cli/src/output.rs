//! Output formats: every command builds a JSON value and prints it as a table, JSON or CSV.
//!
//! CSV is made by flattening the value: nested keys are joined with `.` and array elements are
//! indexed (`eigenvalues[0].re`). An array of objects becomes one row per element. Most commands
//! print their table as a designed page ([`crate::table`]); [`render`]'s flattened table remains
//! for the commands without one (`convert`, `verdict`).

use clap::ValueEnum;
use serde_json::{Map, Value};

/// The output format of a command (`--format`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum Format {
    /// Aligned columns for reading.
    #[default]
    Table,
    /// JSON for scripts.
    Json,
    /// Comma-separated values for spreadsheets.
    Csv,
}

fn flatten_into(prefix: &str, value: &Value, out: &mut Vec<(String, String)>) {
    match value {
        Value::Object(map) => {
            for (k, v) in map {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten_into(&key, v, out);
            }
        }
        Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                flatten_into(&format!("{prefix}[{i}]"), v, out);
            }
        }
        Value::Null => out.push((prefix.to_string(), String::new())),
        Value::String(s) => out.push((prefix.to_string(), s.clone())),
        other => out.push((prefix.to_string(), other.to_string())),
    }
}

/// Flattens an object into (key, value) pairs.
fn flatten(value: &Value) -> Vec<(String, String)> {
    let mut out = Vec::new();
    flatten_into("", value, &mut out);
    out
}

/// Rows of a value: an array of objects gives one row each; anything else is one row.
fn rows(value: &Value) -> Vec<Vec<(String, String)>> {
    match value {
        Value::Array(items) if items.iter().all(Value::is_object) => {
            items.iter().map(flatten).collect()
        }
        other => vec![flatten(other)],
    }
}

/// Renders `value` in `format`; `title` heads a table.
pub fn render(value: &Value, format: Format, title: &str) -> String {
    match format {
        Format::Json => serde_json::to_string_pretty(value).unwrap_or_default(),
        Format::Csv => {
            let rows = rows(value);
            let header: Vec<String> = rows
                .first()
                .map(|r| r.iter().map(|(k, _)| k.clone()).collect())
                .unwrap_or_default();
            let mut w = csv::Writer::from_writer(Vec::new());
            let _ = w.write_record(&header);
            for r in &rows {
                let _ = w.write_record(r.iter().map(|(_, v)| v.as_str()));
            }
            String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
        }
        Format::Table => {
            let rows = rows(value);
            let mut s = format!("{title}\n");
            if rows.len() == 1 {
                let width = rows[0].iter().map(|(k, _)| k.len()).max().unwrap_or(0);
                for (k, v) in &rows[0] {
                    s.push_str(&format!("  {k:<width$}  {v}\n"));
                }
            } else {
                let header: Vec<&str> = rows
                    .first()
                    .map(|r| r.iter().map(|(k, _)| k.as_str()).collect())
                    .unwrap_or_default();
                let widths: Vec<usize> = (0..header.len())
                    .map(|c| {
                        rows.iter()
                            .map(|r| r.get(c).map_or(0, |(_, v)| v.len()))
                            .max()
                            .unwrap_or(0)
                            .max(header[c].len())
                    })
                    .collect();
                let line = |cells: Vec<&str>| {
                    cells
                        .iter()
                        .zip(&widths)
                        .map(|(c, w)| format!("{c:>w$}"))
                        .collect::<Vec<_>>()
                        .join("  ")
                };
                s.push_str(&format!("  {}\n", line(header.clone())));
                for r in &rows {
                    s.push_str(&format!(
                        "  {}\n",
                        line(r.iter().map(|(_, v)| v.as_str()).collect())
                    ));
                }
            }
            s
        }
    }
}

/// CSV of an array of objects with the columns `header` (the keys of one element, in the order
/// [`render`] writes them): the header line even when there are no rows.
pub fn csv_rows(rows: &Value, header: &[&str]) -> String {
    match rows.as_array() {
        Some(items) if !items.is_empty() => render(rows, Format::Csv, ""),
        _ => format!("{}\n", header.join(",")),
    }
}

/// A JSON object from pairs.
pub fn object<I: IntoIterator<Item = (&'static str, Value)>>(pairs: I) -> Value {
    Value::Object(
        pairs
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect::<Map<_, _>>(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn flattens_nested_values() {
        let v = json!({"a": 1.5, "e": [{"re": 1.0, "im": -2.0}], "ok": true});
        let t = render(&v, Format::Table, "T");
        assert!(t.contains("e[0].im") && t.contains("-2.0") && t.contains("true"));
        let c = render(
            &json!([{"x": 1, "y": 2}, {"x": 3, "y": 4}]),
            Format::Csv,
            "",
        );
        assert_eq!(c, "x,y\n1,2\n3,4\n");
    }
}

/// `x` rounded to 4 significant digits, without trailing zeros (`0.3905`, `48.2`, `12`,
/// `1.235e-5`): the numbers of figure titles, legends and file names.
pub fn sig4(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return x.to_string();
    }
    let exponent = x.abs().log10().floor() as i32;
    if !(-4..=5).contains(&exponent) {
        return format!("{x:.3e}");
    }
    let decimals = (3 - exponent).max(0) as usize;
    let text = format!("{x:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

#[cfg(test)]
mod sig4_tests {
    use super::sig4;

    #[test]
    fn four_significant_digits_without_trailing_zeros() {
        assert_eq!(sig4(0.3905412910307948), "0.3905");
        assert_eq!(sig4(48.2), "48.2");
        assert_eq!(sig4(12.0), "12");
        assert_eq!(sig4(0.407851), "0.4079");
        assert_eq!(sig4(0.2), "0.2");
        assert_eq!(sig4(123456.0), "123456");
        assert_eq!(sig4(1234.56), "1235");
        assert_eq!(sig4(-0.03905), "-0.03905");
        assert_eq!(sig4(1.23456e-5), "1.235e-5");
        assert_eq!(sig4(0.0), "0");
    }
}
