//! `prv simulate`: the class of the steady state and its numbers.

use crate::table::json::{flag, number, text};
use crate::table::{num, num_or_dash, Page};
use serde_json::Value;

/// The page of `prv simulate` from its JSON summary.
pub fn page(title: String, value: &Value) -> Page {
    let mut page = Page::new(title);
    page.fact(
        "steady state",
        format!(
            "{}{}",
            text(value, "class").unwrap_or("—"),
            if flag(value, "settled") == Some(false) {
                " (not settled by the end of the run: class from its last half)"
            } else {
                ""
            }
        ),
    )
    .fact(
        "lift y1 [-]",
        format!(
            "from {} to {}",
            num_or_dash(number(value, "y1_min")),
            num_or_dash(number(value, "y1_max"))
        ),
    )
    .fact(
        "period [-]",
        number(value, "period").map_or("none found".to_string(), num),
    )
    .fact(
        "impacts",
        format!(
            "{} per period, {} in the whole run",
            num_or_dash(number(value, "impacts")),
            num_or_dash(number(value, "impacts_total"))
        ),
    )
    .fact("integrator steps", num_or_dash(number(value, "steps")))
    .files_of(value);
    page
}
