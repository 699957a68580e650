//! `prv equilibrium`, `prv stability`, `prv chart …`: the closed forms (Eqs 15–20) and the
//! charts they draw.

use crate::table::json::{flag, list, number, text};
use crate::table::{num, num_or_dash, Page, Rows};
use serde_json::Value;

/// The page of `prv equilibrium` (Eq 15).
pub fn equilibrium_page(title: String, value: &Value) -> Page {
    let mut page = Page::new(title);
    page.fact("y1, lift [-]", num_or_dash(number(value, "y1")))
        .fact("y2, velocity [-]", num_or_dash(number(value, "y2")))
        .fact("y3, vessel pressure [-]", num_or_dash(number(value, "y3")));
    page
}

/// A complex number `re ± im i`: `-0.97922`, `0.0020148 + 1.0744i`.
pub fn complex(re: f64, im: f64) -> String {
    let im_text = num(im.abs());
    if im_text == "0" {
        num(re)
    } else {
        let sign = if im < 0.0 { '-' } else { '+' };
        format!("{} {sign} {im_text}i", num(re))
    }
}

/// Eigenvalues in the JSON's order, a conjugate pair as one `re ± im i`.
pub fn eigenvalues(items: &[Value]) -> Vec<String> {
    let pairs: Vec<(f64, f64)> = items
        .iter()
        .map(|e| {
            (
                number(e, "re").unwrap_or(f64::NAN),
                number(e, "im").unwrap_or(f64::NAN),
            )
        })
        .collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < pairs.len() {
        let (re, im) = pairs[i];
        let conjugate = pairs
            .get(i + 1)
            .is_some_and(|&(r2, i2)| num(r2) == num(re) && num(i2) == num(-im) && num(im) != "0");
        if conjugate {
            out.push(format!("{} ± {}i", num(re), num(im.abs())));
            i += 2;
        } else {
            out.push(complex(re, im));
            i += 1;
        }
    }
    out
}

/// The page of `prv stability` (Eqs 17–20).
pub fn stability_page(title: String, value: &Value) -> Page {
    let stable = flag(value, "stable");
    let mut page = Page::new(title);
    page.fact(
        "stable",
        match stable {
            Some(true) => "yes (H2 > 0: every eigenvalue has Re < 0)",
            Some(false) => "no (H2 ≤ 0: an eigenvalue pair has Re ≥ 0)",
            None => "—",
        },
    )
    .fact(
        "eigenvalues [-]",
        eigenvalues(list(value, "eigenvalues")).join(", "),
    )
    .fact("H2 (Eq 19) [-]", num_or_dash(number(value, "h2")))
    .fact(
        "ζ_min (Eq 20) [-]",
        format!(
            "{} (stable for ζ > ζ_min)",
            num_or_dash(number(value, "zeta_min"))
        ),
    )
    .fact(
        "ω at ζ_min [-]",
        format!("{} (× ω_n for rad/s)", num_or_dash(number(value, "omega"))),
    );
    page
}

/// The grid of a chart in words: `q in [0.1, 20] (200 points) × β in [0.1, 15] (150, log)`.
fn grid_text(grid: &Value) -> String {
    let axis = |name: &str, symbol: &str| {
        let a = grid.get(name).unwrap_or(&Value::Null);
        format!(
            "{symbol} in [{}, {}] ({} points{})",
            num_or_dash(number(a, "min")),
            num_or_dash(number(a, "max")),
            num_or_dash(number(a, "n")),
            if flag(a, "log") == Some(true) {
                ", log"
            } else {
                ""
            }
        )
    };
    format!("{} × {}", axis("q", "q"), axis("beta", "β"))
}

/// The facts of one chart (its grid and result) onto `page`.
fn chart_facts(page: &mut Page, chart: &Value) {
    let name = text(chart, "chart").unwrap_or("chart");
    page.fact(
        &format!("{name}: grid"),
        grid_text(chart.get("grid").unwrap_or(&Value::Null)),
    );
    if let Some(r) = chart.get("zeta_min_range").and_then(Value::as_array) {
        let at = |i: usize| num_or_dash(r.get(i).and_then(Value::as_f64));
        page.fact(
            &format!("{name}: ζ_min"),
            format!("from {} to {}", at(0), at(1)),
        );
    }
    if let Some(f) = number(chart, "stable_fraction") {
        page.fact(
            &format!("{name}: stable"),
            format!(
                "{}% of the grid at ζ = {}",
                num(100.0 * f),
                num_or_dash(number(chart, "zeta"))
            ),
        );
    }
    if let Some(f) = number(chart, "subcritical_fraction") {
        page.fact(
            &format!("{name}: subcritical"),
            format!(
                "{}% of the grid (l1 > 0); {} failed points; Bautin line {} points",
                num(100.0 * f),
                num_or_dash(number(chart, "failed_points")),
                num_or_dash(number(chart, "bautin_line_points"))
            ),
        );
    }
    page.files_of(chart);
}

/// The page of `prv chart zeta-min | stability | hopf-type`.
pub fn chart_page(title: String, value: &Value) -> Page {
    let mut page = Page::new(title);
    chart_facts(&mut page, value);
    page
}

/// The page of `prv chart paper`: the valve's point and its three charts.
pub fn paper_charts_page(title: String, value: &Value) -> Page {
    let valve = value.get("valve").unwrap_or(&Value::Null);
    let mut page = Page::new(title);
    let mut point = Rows::new(&[
        "ζ [-]",
        "β [-]",
        "q [-]",
        "δ [-]",
        "ζ_min [-]",
        "linearly stable",
    ])
    .heading("The valve's point:");
    point.push(
        ["zeta", "beta", "q", "delta", "zeta_min"]
            .iter()
            .map(|k| num_or_dash(number(valve, k)))
            .chain([crate::table::branch::cell(valve.get("linearly_stable"))])
            .collect(),
    );
    for chart in list(value, "charts") {
        chart_facts(&mut page, chart);
    }
    page.table(point);
    page
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn eigenvalues_real_part_first_and_conjugate_pairs_joined() {
        let e = json!([
            {"re": -0.979217831870741, "im": 0.0},
            {"re": 9.3598e-4, "im": 1.0751},
            {"re": 9.3598e-4, "im": -1.0751},
            {"re": -2.0, "im": -0.5}
        ]);
        assert_eq!(
            eigenvalues(e.as_array().unwrap()),
            ["-0.97922", "9.3598e-4 ± 1.0751i", "-2 - 0.5i"]
        );
    }
}
