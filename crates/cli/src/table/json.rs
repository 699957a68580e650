//! Reading the commands' JSON values for their pages: a missing or mistyped key reads as absent
//! (the page then says "—"), never a panic.

use serde_json::Value;

/// The number at `key`.
pub fn number(v: &Value, key: &str) -> Option<f64> {
    v.get(key).and_then(Value::as_f64)
}

/// The string at `key`.
pub fn text<'a>(v: &'a Value, key: &str) -> Option<&'a str> {
    v.get(key).and_then(Value::as_str)
}

/// The boolean at `key`.
pub fn flag(v: &Value, key: &str) -> Option<bool> {
    v.get(key).and_then(Value::as_bool)
}

/// The array at `key` (empty if absent).
pub fn list<'a>(v: &'a Value, key: &str) -> &'a [Value] {
    v.get(key)
        .and_then(Value::as_array)
        .map_or(&[], Vec::as_slice)
}

/// The numbers at `key` of each element of `items`.
pub fn column(items: &[Value], key: &str) -> Vec<f64> {
    items
        .iter()
        .map(|x| number(x, key).unwrap_or(f64::NAN))
        .collect()
}

/// A snake_case name in words (`boundary_crisis` → `boundary crisis`, `hopf` → `Hopf`).
pub fn words(name: &str) -> String {
    match name {
        "hopf" => "Hopf".into(),
        "range_end" => "end of q range".into(),
        other => other.replace('_', " "),
    }
}
