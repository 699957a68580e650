//! Summaries of a branch in words: where along it a property holds, the located special points.

use super::num;

/// The parameter intervals where `holds` is true along a branch sampled at `at` (consecutive
/// samples), as `[a, b]` texts; a single sample gives `a`.
pub fn intervals(at: &[f64], holds: &[bool]) -> Vec<String> {
    let mut out = Vec::new();
    let mut start: Option<usize> = None;
    for i in 0..=at.len().min(holds.len()) {
        let on = i < at.len() && i < holds.len() && holds[i];
        match (on, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push(if s + 1 == i {
                    num(at[s])
                } else {
                    format!("[{}, {}]", num(at[s]), num(at[i - 1]))
                });
                start = None;
            }
            _ => {}
        }
    }
    out
}

/// `list` joined by `, `, or `none`.
pub fn listed(list: &[String]) -> String {
    if list.is_empty() {
        "none".into()
    } else {
        list.join(", ")
    }
}

/// Intervals of q in words: `q in [1, 2], 4`, or `none`.
pub fn in_q(intervals: &[String]) -> String {
    in_range("q", intervals)
}

/// Intervals of the parameter `symbol` in words: `β in [1, 2], 4`, or `none`.
pub fn in_range(symbol: &str, intervals: &[String]) -> String {
    if intervals.is_empty() {
        "none".into()
    } else {
        format!("{symbol} in {}", intervals.join(", "))
    }
}

/// The indices where `holds` changes between consecutive samples (both sides kept).
pub fn changes(holds: &[bool]) -> Vec<usize> {
    holds
        .windows(2)
        .enumerate()
        .filter(|(_, w)| w[0] != w[1])
        .flat_map(|(i, _)| [i, i + 1])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_of_a_property() {
        let at = [1.0, 2.0, 3.0, 4.0, 5.0];
        let holds = [true, true, false, true, false];
        assert_eq!(intervals(&at, &holds), vec!["[1, 2]", "4"]);
        assert_eq!(listed(&intervals(&at, &[false; 5])), "none");
        assert_eq!(changes(&holds), vec![1, 2, 2, 3, 3, 4]);
    }
}
