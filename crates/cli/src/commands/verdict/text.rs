//! The verdict as text lines: the sentence, the reasons, "to make it safe" with current and
//! needed values in SI, what does not apply, what is not checked, and the quantities defined.

use prv_analysis::verdict::statement::sig;
use prv_analysis::verdict::{Remedy, Scope, ValveVerdict};
use prv_analysis::Change;
use prv_model::PhysicalValve;
use std::fmt::Write;

/// The scope in words.
fn scope_words(s: Scope) -> &'static str {
    match s {
        Scope::ValveAlone => "the valve alone",
        Scope::WithPipe => "the valve with its pipe",
    }
}

/// One remedy as a line: the change with its current and needed values, and its check.
pub fn remedy_line(r: &Remedy) -> String {
    let (q, u) = (r.change.quantity(), r.change.unit());
    let target = match (r.change, r.stable_range) {
        (Change::PipeLength, Some((a, b))) => format!(
            "{} {u} (inside the linearly stable range {}–{} {u})",
            sig(r.needed),
            sig(a),
            sig(b)
        ),
        _ => format!("≥ {} {u}", sig(r.needed)),
    };
    let bound = match (r.change, r.linear_bound) {
        (Change::Damping, Some(b)) => format!("; linear stability alone needs c > {} {u}", sig(b)),
        (Change::VesselVolume, Some(b)) => {
            format!("; linear stability alone needs V > {} {u}", sig(b))
        }
        _ => String::new(),
    };
    let check = if r.check.safe {
        format!("checked: {} is then safe", scope_words(r.check.scope))
    } else {
        format!(
            "checked: not enough alone, {} still {}; combine with another change",
            scope_words(r.check.scope),
            r.check.remaining.join("; ")
        )
    };
    format!(
        "{q}: now {} {u}, make it {target}{bound} ({check})",
        sig(r.current)
    )
}

/// The verdict of `valve` as text lines (what `prv verdict` prints by default).
pub fn verdict_text(r: &ValveVerdict, valve: &PhysicalValve) -> String {
    let a = &r.assessment;
    let mut s = String::new();
    let word = if a.safe { "SAFE" } else { "UNSAFE" };
    let _ = writeln!(s, "Verdict: {word}. {}", a.sentence);
    let _ = writeln!(s, "\nWhy:");
    for reason in &a.reasons {
        let _ = writeln!(s, "  - {reason}");
    }
    if let Some(scope) = a.remedies_for {
        let _ = writeln!(
            s,
            "\nTo make {} safe (each checked by recomputing the verdict with it applied):",
            scope_words(scope)
        );
        for rem in &a.remedies {
            let _ = writeln!(s, "  - {}", remedy_line(rem));
        }
    }
    if let (Some(p), Some(wp)) = (&r.pipe, &r.with_pipe) {
        if wp.safe && !p.stable_ranges.is_empty() {
            let ranges: Vec<String> = p
                .stable_ranges
                .iter()
                .map(|(x, y)| format!("{}–{} m", sig(*x), sig(*y)))
                .collect();
            let _ = writeln!(
                s,
                "\nTo stay safe:\n  - keep the pipe length inside a linearly stable range: {} (now {} m)",
                ranges.join(", "),
                sig(p.length)
            );
        }
    }
    if !a.not_applicable.is_empty() {
        let _ = writeln!(s, "\nNot applicable here:");
        for n in &a.not_applicable {
            let _ = writeln!(s, "  - {n}");
        }
    }
    let _ = writeln!(s, "\nNot checked:");
    for c in &a.caveats {
        let _ = writeln!(s, "  - {c}");
    }
    let _ = writeln!(
        s,
        "\nQuantities (one δ throughout; set pressure {} Pa):",
        sig(valve.set_pressure())
    );
    for d in &a.definitions {
        let _ = writeln!(
            s,
            "  {} = {:<8} {}: {}",
            d.symbol,
            sig(d.value),
            d.name,
            d.meaning
        );
    }
    s
}
