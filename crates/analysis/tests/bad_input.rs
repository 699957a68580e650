//! Bad input never crashes (proptest): the `A:B:N` range parser, the `--shard K/N` parser, the
//! checkpoint reader on arbitrary bytes, and the closed-form analysis entry points on random,
//! extreme and non-finite inputs — an error, or finite output.

use proptest::prelude::*;
use prv_analysis::runs::{self, Shard};
use prv_analysis::{
    hopf_points_in_q, stability_boundary, stability_map, zeta_min_map, Axis, MapPoint,
};
use prv_model::ValvePoint;

fn any_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(f64::MAX),
        Just(f64::MIN),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        -1e300..1e300f64,
        -20.0..20.0f64,
        (-300i32..300).prop_map(|e| 10f64.powi(e)),
    ]
}

fn number_text() -> impl Strategy<Value = String> {
    prop_oneof![
        any_number().prop_map(|x| x.to_string()),
        any_number().prop_map(|x| format!("{x:e}")),
        Just("nan".to_string()),
        Just("-inf".to_string()),
        Just(" 1 ".to_string()),
        "[-+0-9.eE]{0,8}",
        ".{0,6}",
    ]
}

fn small_axis() -> impl Strategy<Value = Axis> {
    (any_number(), any_number(), 2usize..5, any::<bool>())
        .prop_filter_map("valid axis", |(a, b, n, log)| {
            Axis::new("--x", a.min(b), a.max(b), n, log).ok()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1024))]

    /// `A:B:N` parses into a valid axis or a typed error naming the option; an axis has `n`
    /// finite, strictly increasing values from `min` to `max`.
    #[test]
    fn range_parser(a in number_text(), b in number_text(), n in number_text(),
                    extra in prop::option::of(".{0,5}"), log in any::<bool>()) {
        let mut text = format!("{a}:{b}:{n}");
        if let Some(e) = extra { text = format!("{text}:{e}"); }
        match Axis::parse("--q", &text, log) {
            Ok(ax) => {
                let v = ax.values();
                prop_assert_eq!(v.len(), ax.n);
                prop_assert_eq!(v[0], ax.min);
                prop_assert_eq!(v[v.len() - 1], ax.max);
                prop_assert!(v.iter().all(|x| x.is_finite()), "{text}: {v:?}");
                prop_assert!(v.windows(2).all(|w| w[0] <= w[1]), "{text}: {v:?}");
            }
            Err(e) => prop_assert!(e.to_string().contains("--q"), "{e}"),
        }
    }

    /// Arbitrary text for the range and the shard: never a panic.
    #[test]
    fn parsers_on_random_text(text in ".{0,40}") {
        let _ = Axis::parse("--q", &text, false);
        let _ = Axis::parse("--q", &text, true);
        if let Ok(s) = Shard::parse(&text) {
            prop_assert!(s.k >= 1 && s.k <= s.n);
        }
    }

    /// The checkpoint reader on arbitrary bytes (and on a valid file with random bytes
    /// spliced in): a typed error or a consistent result, never a panic.
    #[test]
    fn checkpoint_reader_on_random_bytes(
        bytes in prop::collection::vec(any::<u8>(), 0..300),
        at in 0usize..400,
    ) {
        let _ = runs::parse::<MapPoint>("f", &bytes);
        let valid = concat!(
            r#"{"record":"header","format":"prv-checkpoint","version":1,"command":"safety-map","#,
            r#""name":"m","points":4,"grid":{},"options":{},"shard":{"k":1,"n":1}}"#, "\n",
            r#"{"record":"point","version":1,"index":0,"indices":[0,0],"params":{},"result":1.5}"#,
            "\n"
        ).as_bytes().to_vec();
        let at = at.min(valid.len());
        let spliced: Vec<u8> = valid[..at].iter().chain(&bytes).chain(&valid[at..]).copied().collect();
        if let Ok(l) = runs::parse::<f64>("f", &spliced) {
            prop_assert!(l.valid_len as usize <= spliced.len());
            prop_assert!(l.records.keys().all(|&i| i < 4));
        }
    }

    /// The closed-form charts: an error or finite values.
    #[test]
    fn charts_are_finite_or_errors(q in small_axis(), b in small_axis(), zeta in any_number(),
                                   delta in any_number()) {
        if let Ok(m) = zeta_min_map(&q, &b, delta) {
            prop_assert!(m.values.iter().all(|x| x.is_finite()), "{m:?}");
        }
        // an inadmissible point is an error of its own (the model's test names the field)
        let point = ValvePoint::from_vector([zeta, delta, 1.0, 1.0]).ok();
        if let Some(m) = point.and_then(|p| stability_map(&p, &q, &b).ok()) {
            prop_assert!(m.values.iter().all(|x| x.is_finite()), "{m:?}");
        }
        if let Some(pts) = point.and_then(|p| stability_boundary(&p, &q).ok()) {
            for p in pts {
                prop_assert!(p.beta_lower.is_none_or(f64::is_finite), "{p:?}");
                prop_assert!(p.beta_upper.is_none_or(f64::is_finite), "{p:?}");
            }
        }
    }

    /// Closed-form Hopf points in q: an error or finite values.
    #[test]
    fn hopf_points_are_finite_or_errors(beta in any_number(), zeta in any_number(),
                                        delta in any_number(), lo in any_number(), hi in any_number()) {
        let point = ValvePoint::from_vector([zeta, delta, beta, 1.0]).ok();
        if let Some(pts) = point.and_then(|p| hopf_points_in_q(&p, (lo, hi)).ok()) {
            for p in pts {
                prop_assert!(p.q.is_finite() && p.omega.is_finite() && p.re_lambda_prime.is_finite(), "{p:?}");
            }
        }
    }
}
