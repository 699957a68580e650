//! The grid and range parsers (`A:B:N`, `A:B`, comma lists, `--shard K/N`): any text either
//! fails with an error naming the option or gives a valid value; axis values are finite, inside
//! the bounds and non-decreasing.
#![no_main]

use libfuzzer_sys::fuzz_target;
use prv_analysis::axis::{parse_list, parse_window};
use prv_analysis::runs::Shard;
use prv_analysis::Axis;

fn check_axis(a: &Axis, text: &str) {
    assert!(
        a.min.is_finite() && a.max.is_finite() && a.min < a.max,
        "{text}: {a:?}"
    );
    assert!((2..=100_000).contains(&a.n), "{text}: {a:?}");
    assert!(!a.log || a.min > 0.0, "{text}: {a:?}");
    assert_eq!(a.value(0), a.min, "{text}");
    assert_eq!(a.value(a.n - 1), a.max, "{text}");
    // a sample of the values (all of them for short axes), in increasing order
    let step = (a.n / 64).max(1);
    let mut idx: Vec<usize> = (0..a.n).step_by(step).chain([a.n - 2, a.n - 1]).collect();
    idx.sort_unstable();
    idx.dedup();
    let mut prev = f64::NEG_INFINITY;
    for i in idx {
        let v = a.value(i);
        assert!(v.is_finite(), "{text}: value {i} = {v}");
        assert!(
            v >= a.min && v <= a.max,
            "{text}: value {i} = {v} outside {a:?}"
        );
        assert!(v >= prev, "{text}: value {i} = {v} below {prev}");
        prev = v;
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for log in [false, true] {
        if let Ok(a) = Axis::parse("--q", text, log) {
            check_axis(&a, text);
        }
    }
    if let Ok((a, b)) = parse_window("--q-window", text) {
        assert!(a.is_finite() && b.is_finite() && 0.0 < a && a < b, "{text}");
    }
    if let Ok(list) = parse_list("--levels", text) {
        assert!(!list.is_empty(), "{text}");
        assert!(list.iter().all(|v| v.is_finite()), "{text}: {list:?}");
        assert_eq!(list.len(), text.split(',').count(), "{text}");
    }
    if let Ok(s) = Shard::parse(text) {
        assert!(1 <= s.k && s.k <= s.n, "{text}: {s:?}");
        assert!(
            s.owns(s.k - 1) && (s.n == 1 || !s.owns(s.k % s.n)),
            "{text}: {s:?}"
        );
    }
});
