//! `prv cycles` and `prv impact-cycles` with `--max-seconds`: the continuation observer stops the
//! branch, the command still succeeds with valid JSON that says it was stopped, with fewer points
//! than the full run.

use std::process::{Command, Output};

fn prv(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_prv"))
        .args(args)
        .output()
        .expect("the prv binary runs")
}

fn json_of(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("valid JSON on stdout")
}

fn scratch(name: &str) -> String {
    let d = std::env::temp_dir().join(format!("prv-cli-budget-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d.to_string_lossy().into_owned()
}

#[test]
fn cycles_max_seconds_returns_the_branch_so_far() {
    let dir = scratch("cycles");
    let args = [
        "cycles", "--zeta", "0.39", "--beta", "6", "--q-max", "12", "--out", &dir, "--format",
        "json",
    ];
    let full = json_of(&prv(&args));
    let stopped = json_of(&prv(&[&args[..], &["--max-seconds", "0"]].concat()));
    let n_full = full["points"].as_array().unwrap().len();
    let n_stopped = stopped["points"].as_array().unwrap().len();
    assert!(
        n_stopped >= 1 && n_stopped < n_full,
        "{n_stopped} vs {n_full}"
    );
    assert_eq!(stopped["termination"], "max_seconds");
    assert!(full.get("termination").is_none());
    assert_eq!(stopped["hopf"], full["hopf"]);
    // the one-line start and finish messages when standard error is not a terminal
    let o = prv(&[&args[..], &["--max-seconds", "0"]].concat());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("started") && err.contains("stopped by --max-seconds"),
        "{err}"
    );
    let bad = prv(&[&args[..], &["--max-seconds", "-1"]].concat());
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn impact_cycles_max_seconds_returns_the_families_so_far() {
    let args = [
        "impact-cycles",
        "--zeta",
        "0.39",
        "--beta",
        "12",
        "--restitution",
        "0",
        "--max-events",
        "2",
        "--q-start",
        "0.5",
        "--q-min",
        "0.3",
        "--q-max",
        "0.7",
        "--doublings",
        "0",
        "--format",
        "json",
    ];
    let full = json_of(&prv(&args));
    let stopped = json_of(&prv(&[&args[..], &["--max-seconds", "0"]].concat()));
    let points = |v: &serde_json::Value| -> usize {
        v["families"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["points"].as_array().unwrap().len())
            .sum()
    };
    assert!(
        points(&stopped) < points(&full),
        "{} vs {}",
        points(&stopped),
        points(&full)
    );
    assert_eq!(stopped["termination"], "max_seconds");
    assert!(full.get("termination").is_none());
}
