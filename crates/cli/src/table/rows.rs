//! Representative rows of a long branch: the ends, the special points and evenly spaced rows in
//! between, so that a table of a few hundred continuation steps stays readable.

/// Rows shown of a long branch (issue 15: "at most ~20 representative rows").
pub const MAX_ROWS: usize = 20;

/// The indices of at most `max` rows out of `n` (fewer if `n` is smaller), sorted: always the
/// first and last row and every index in `keep` (special points, stability changes; these are
/// kept even beyond `max`), the rest evenly spaced over the branch.
pub fn representative(n: usize, keep: &[usize], max: usize) -> Vec<usize> {
    if n <= max {
        return (0..n).collect();
    }
    let mut chosen: Vec<usize> = keep.iter().copied().filter(|&i| i < n).collect();
    chosen.extend([0, n - 1]);
    chosen.sort_unstable();
    chosen.dedup();
    let free = max.saturating_sub(chosen.len());
    // evenly spaced candidates, taken while there is room
    let mut extra: Vec<usize> = (1..=free)
        .map(|k| k * (n - 1) / (free + 1))
        .filter(|i| chosen.binary_search(i).is_err())
        .collect();
    extra.dedup();
    chosen.extend(extra);
    chosen.sort_unstable();
    chosen.dedup();
    chosen
}

/// The index of the entry of `values` closest to `target` (none if `values` is empty).
pub fn nearest(values: &[f64], target: f64) -> Option<usize> {
    values
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .min_by(|(_, a), (_, b)| (*a - target).abs().total_cmp(&(*b - target).abs()))
        .map(|(i, _)| i)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_branches_are_shown_whole() {
        assert_eq!(representative(3, &[1], 20), vec![0, 1, 2]);
    }

    #[test]
    fn long_branches_keep_ends_and_specials() {
        let rows = representative(358, &[37, 200], 20);
        assert!(rows.len() <= 20 && rows.len() >= 18, "{rows:?}");
        for i in [0, 37, 200, 357] {
            assert!(rows.contains(&i), "{i} missing in {rows:?}");
        }
        assert!(rows.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn nearest_value() {
        assert_eq!(nearest(&[1.0, 2.0, 4.0], 3.1), Some(2));
        assert_eq!(nearest(&[], 3.1), None);
    }
}
