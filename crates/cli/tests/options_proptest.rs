//! Random values for the options of cheap commands (negative, 0, nan, inf, huge, tiny, malformed
//! and ordinary ones): `prv` never panics, a refusal is one line naming a flag and leaves no file,
//! and an accepted run is consistent (its points did not all fail; a stability verdict agrees
//! with the signs of its eigenvalues, also over the whole accepted range of its parameters).

mod common;
use common::Scratch;
use proptest::prelude::*;
use std::path::Path;
use std::process::{Command, Output};

/// A cheap command: its fixed arguments and its flags with the values to draw from (the first
/// value of each is ordinary).
struct Case {
    command: &'static [&'static str],
    flags: &'static [(&'static str, &'static [&'static str])],
}

const REALS: &[&str] = &[
    "-1", "0", "-0", "nan", "inf", "-inf", "1e308", "1e-300", "1e7", "abc", "",
];
const AXES: &[&str] = &[
    "-1:10:5",
    "5:1:10",
    "1:2:1",
    "1:2:100000",
    "0:1:3",
    "nan:1:3",
    "1:1e308:3",
    "1:2",
    "x",
];
const COUNTS: &[&str] = &["0", "1", "3", "-1", "401", "100000000", "1e3", "nan"];

/// The ordinary value followed by the hostile ones.
macro_rules! values {
    ($ordinary:expr, $hostile:expr) => {{
        const V: &[&str] = &const_concat::<{ 1 + $hostile.len() }>($ordinary, $hostile);
        V
    }};
}

const fn const_concat<const N: usize>(
    first: &'static str,
    rest: &[&'static str],
) -> [&'static str; N] {
    let mut out = [first; N];
    let mut i = 0;
    while i < rest.len() {
        out[i + 1] = rest[i];
        i += 1;
    }
    out
}

const CASES: &[Case] = &[
    Case {
        command: &["stability"],
        flags: &[
            ("--q", values!("3", REALS)),
            ("--beta", values!("6", REALS)),
            ("--zeta", values!("0.39", REALS)),
            ("--delta", values!("3", REALS)),
        ],
    },
    Case {
        command: &["simulate"],
        flags: &[
            ("--q", values!("3", REALS)),
            ("--beta", values!("6", REALS)),
            ("--zeta", values!("0.39", REALS)),
            ("--t-end", values!("20", REALS)),
            ("--samples", values!("50", COUNTS)),
        ],
    },
    Case {
        command: &["pipe-chart", "--q", "3", "--zeta", "0.39"],
        flags: &[
            ("--phi", values!("48.2", REALS)),
            ("--tau", values!("0.1:1:2", AXES)),
            ("--beta", values!("1:40:2", AXES)),
            ("--nodes", values!("12", COUNTS)),
            ("--max-newton", values!("40", COUNTS)),
        ],
    },
    Case {
        command: &["chart", "stability"],
        flags: &[
            ("--zeta", values!("0.3", REALS)),
            ("--q", values!("1:5:4", AXES)),
            ("--beta", values!("1:5:4", AXES)),
        ],
    },
    Case {
        command: &["sweep", "--zeta", "0.39", "--q-min", "5", "--q-max", "5.2"],
        flags: &[
            ("--beta", values!("6", REALS)),
            ("--dq", values!("0.2", REALS)),
            ("--t-run", values!("30", REALS)),
        ],
    },
];

/// A scratch folder of its own for one case, removed when the case ends.
fn scratch(k: u64) -> Scratch {
    Scratch::new("options-proptest", &k.to_string(), true)
}

fn run(dir: &Path, args: &[String]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_prv"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the prv binary runs")
}

/// Checks an accepted run's JSON for consistency.
fn check_accepted(command: &str, v: &serde_json::Value) -> Result<(), TestCaseError> {
    match command {
        "stability" => {
            let all_negative = v["eigenvalues"]
                .as_array()
                .unwrap()
                .iter()
                .all(|l| l["re"].as_f64().unwrap() < 0.0);
            prop_assert_eq!(v["stable"].as_bool(), Some(all_negative), "{}", v);
        }
        "sweep" => {
            let points = v["up"].as_array().unwrap().len() + v["down"].as_array().unwrap().len();
            prop_assert!(v["failures"].as_u64().unwrap() < points as u64, "{}", v);
        }
        "pipe-chart" => {
            let counts = v["unstable_root_counts"].as_object().unwrap();
            prop_assert!(counts.keys().any(|k| k != "failed"), "{}", v);
        }
        _ => {}
    }
    Ok(())
}

/// Runs `case` with `pick(i)` as the value of its flag `i` and checks the outcome: exit 0 or 2,
/// a refusal in one line naming a flag of the case with no file left, an accepted run consistent.
fn check_case(c: &Case, pick: impl Fn(usize) -> &'static str, k: u64) -> Result<(), TestCaseError> {
    let mut args: Vec<String> = c.command.iter().map(|s| s.to_string()).collect();
    for (i, (flag, _)) in c.flags.iter().enumerate() {
        args.push(flag.to_string());
        args.push(pick(i).to_string());
    }
    args.extend(["--format".into(), "json".into()]);
    let dir = scratch(k);
    let o = run(&dir, &args);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    let code = o.status.code();
    prop_assert!(
        code == Some(0) || code == Some(2),
        "{:?}: {:?} {}",
        args,
        code,
        err
    );
    if code == Some(2) {
        let lines: Vec<&str> = err.trim_end().lines().collect();
        prop_assert_eq!(lines.len(), 1, "{:?}: {}", args, err);
        prop_assert!(lines[0].starts_with("error: "), "{:?}: {}", args, err);
        prop_assert!(
            c.flags.iter().any(|(f, _)| err.contains(f)),
            "{:?}: no flag named in {}",
            args,
            err
        );
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().collect();
        prop_assert!(left.is_empty(), "{:?}: files left {:?}", args, left);
    } else {
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        check_accepted(c.command[0], &v)?;
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

/// Every hostile value of every flag, one flag at a time with the others ordinary.
#[test]
fn every_single_hostile_value_is_refused_in_one_line_or_run_consistently() {
    let mut k = 0;
    for c in CASES {
        for (i, (_, values)) in c.flags.iter().enumerate() {
            for &value in &values[1..] {
                k += 1;
                let pick = |j: usize| if j == i { value } else { c.flags[j].1[0] };
                if let Err(e) = check_case(c, pick, k) {
                    panic!("{e}");
                }
            }
        }
    }
}

proptest! {
    // A fixed seed: the same 64 combinations in every run, so that a CI run is reproducible.
    #![proptest_config(ProptestConfig {
        cases: 64,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5052_5631),
        ..ProptestConfig::default()
    })]

    /// Several hostile values at once.
    #[test]
    fn options_never_panic_and_refusals_are_one_line_without_files(
        case in 0..CASES.len(),
        picks in prop::collection::vec(any::<prop::sample::Index>(), 5),
        hostile in prop::collection::vec(any::<bool>(), 5),
        k in any::<u64>(),
    ) {
        let c = &CASES[case];
        let pick = |i: usize| {
            let values = c.flags[i].1;
            if hostile[i] { values[picks[i].index(values.len())] } else { values[0] }
        };
        check_case(c, pick, k)?;
    }
}

/// A value drawn log-uniformly from [1e-6, 1e6], the range of δ, β and q.
fn in_range() -> impl Strategy<Value = f64> {
    (-6.0..=6.0f64).prop_map(|e| 10f64.powf(e).clamp(1e-6, 1e6))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, ..ProptestConfig::default() })]

    /// Over the whole accepted range of ζ, δ, β and q, `prv stability` calls the equilibrium
    /// stable exactly when every eigenvalue of Eq 18 has a negative real part.
    #[test]
    fn stability_agrees_with_its_eigenvalues_over_the_accepted_range(
        q in in_range(),
        beta in in_range(),
        delta in in_range(),
        zeta in prop_oneof![Just(0.0), in_range()],
    ) {
        let args: Vec<String> = [
            "--delta".to_string(), format!("{delta:e}"), "stability".into(),
            "--q".into(), format!("{q:e}"), "--beta".into(), format!("{beta:e}"),
            "--zeta".into(), format!("{zeta:e}"), "--format".into(), "json".into(),
        ].to_vec();
        let o = run(&std::env::temp_dir(), &args);
        prop_assert_eq!(o.status.code(), Some(0), "{:?}: {}", args, String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        check_accepted("stability", &v)?;
    }
}
