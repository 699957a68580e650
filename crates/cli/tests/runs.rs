//! Runs as a batch job sees them: a valid run whose every point failed exits 2 with the first
//! error in one line and writes no file, a run with some failed points keeps the others, and
//! the long commands print one start and one finish line on standard error when it is not a
//! terminal (here: a pipe).
mod common;
use common::Scratch;

use std::path::Path;
use std::process::{Command, Output};

fn prv_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_prv"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the prv binary runs")
}

/// A scratch folder of its own for one test, removed when the test ends.
fn scratch(name: &str) -> Scratch {
    Scratch::new("runs-test", name, true)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// Exit 2, the error in one line (the last of standard error, the only one starting with
/// `error:`) containing every needle, nothing on standard output and no file in `dir`.
fn assert_all_failed(o: &Output, dir: &Path, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "stderr: {err}");
    assert_eq!(
        err.trim_end().lines().last(),
        Some(errors[0]),
        "stderr: {err}"
    );
    for needle in needles {
        assert!(errors[0].contains(needle), "{needle} not in: {err}");
    }
    assert!(!err.contains("panicked"), "stderr: {err}");
    assert!(
        o.stdout.is_empty(),
        "stdout: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    let left: Vec<_> = std::fs::read_dir(dir).unwrap().flatten().collect();
    assert!(left.is_empty(), "files left: {left:?}");
}

/// `prv verdict` with an integrator budget of one step: the emergency opening and every point of
/// both sweeps fail, so there is no verdict to give.
#[test]
fn verdict_exits_2_with_the_first_error_when_every_simulation_failed() {
    let dir = scratch("verdict-all-failed");
    let o = prv_in(&dir, &["verdict", "--max-steps", "1", "--format", "json"]);
    assert_all_failed(
        &o,
        &dir,
        &[
            "every one of the",
            "failed; the first:",
            "maximum number of steps (1)",
        ],
    );
    // the same budget refused when it is not a count of at least one step
    let o = prv_in(&dir, &["verdict", "--max-steps", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--max-steps"), "{}", stderr(&o));
}

/// `prv pipe-boundaries` at ζ = 0.9: Eq 39 has no real frequency for q ≥ 5, so every (τ, q) pair
/// of `--q 5:20:4` fails; over `--q 0.1:20:6` only those pairs fail, each recorded with its
/// error, and they are exactly the flow rates where `prv frequencies` finds no ω₁ of Eq 39.
#[test]
fn pipe_boundaries_exits_2_when_every_pair_failed_and_records_the_failed_pairs_otherwise() {
    let base = [
        "pipe-boundaries",
        "--zeta",
        "0.9",
        "--phi",
        "48.2",
        "--tau",
        "0.1,0.3",
        "--beta",
        "0.2:100:8",
        "--format",
        "json",
    ];
    let dir = scratch("pipe-boundaries-all-failed");
    let o = prv_in(&dir, &[&base[..], &["--q", "5:20:4"]].concat());
    assert_all_failed(
        &o,
        &dir,
        &[
            "every one of the 8 points of the pipe stability boundaries failed",
            "the first: at τ = 0.1, q = 5:",
            "Eq 39",
        ],
    );

    let dir = scratch("pipe-boundaries-some-failed");
    let o = prv_in(&dir, &[&base[..], &["--q", "0.1:20:6"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let failures = v["failures"].as_array().unwrap();
    let failed_q = |tau: f64| -> Vec<f64> {
        failures
            .iter()
            .filter(|f| f["tau"].as_f64() == Some(tau))
            .map(|f| f["q"].as_f64().unwrap())
            .collect()
    };
    let f = prv_in(
        &dir,
        &[
            "frequencies",
            "--zeta",
            "0.9",
            "--q",
            "0.1:20:6",
            "--format",
            "json",
        ],
    );
    assert!(f.status.success(), "{}", stderr(&f));
    let rows: serde_json::Value = serde_json::from_slice(&f.stdout).unwrap();
    let without_eq39: Vec<f64> = rows
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["omega_1"].is_null())
        .map(|r| r["q"].as_f64().unwrap())
        .collect();
    assert!(!without_eq39.is_empty() && without_eq39.len() < 6, "{rows}");
    assert_eq!(failed_q(0.1), without_eq39);
    assert_eq!(failed_q(0.3), without_eq39);
    assert!(failures
        .iter()
        .all(|f| f["error"].as_str().unwrap().contains("Eq 39")));
    // the pairs that did not fail are all there: one boundary point or more at each
    let points = v["points"].as_array().unwrap();
    for tau in [0.1, 0.3] {
        let mut qs: Vec<f64> = points
            .iter()
            .filter(|p| p["tau"].as_f64() == Some(tau))
            .map(|p| p["q"].as_f64().unwrap())
            .collect();
        qs.dedup();
        assert_eq!(qs.len() + without_eq39.len(), 6, "τ = {tau}: {qs:?}");
    }
    assert_eq!(v["files"].as_array().unwrap().len(), 4);
}

/// The start line and the finish line with the work done, each once, standard output clean.
fn assert_progress_lines(o: &Output, label: &str, finish: &str) {
    let err = stderr(o);
    assert!(o.status.success(), "stderr: {err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 2, "stderr: {err}");
    assert_eq!(lines[0], format!("{label}: started"), "stderr: {err}");
    assert!(
        lines[1].starts_with(&format!("{label}: {finish}")),
        "{finish} not in: {err}"
    );
}

/// `simulate`, `chart hopf-type` and `pipe-cycles` say when they start and finish, with the work
/// done: the two runs of a simulation, one row per β of the map, and the accepted continuation
/// steps of the cycle branch (the branch's own count in its JSON).
#[test]
fn long_commands_print_a_start_and_a_finish_line_off_a_terminal() {
    let dir = scratch("progress");
    let o = prv_in(
        &dir,
        &[
            "simulate", "--q", "3", "--beta", "6", "--zeta", "0.39", "--t-end", "50", "--format",
            "json",
        ],
    );
    assert_progress_lines(&o, "simulate", "done, 2 steps in ");

    let o = prv_in(
        &dir,
        &[
            "chart",
            "hopf-type",
            "--q",
            "2:12:5",
            "--beta",
            "0.3:15:4",
            "--format",
            "json",
        ],
    );
    assert_progress_lines(&o, "Hopf-type map", "done, 4 steps in ");

    let o = prv_in(
        &dir,
        &[
            "pipe-cycles",
            "--q",
            "3",
            "--tau",
            "0.25",
            "--zeta",
            "0.39",
            "--phi",
            "48.2",
            "--max-steps",
            "15",
            "--format",
            "json",
        ],
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["diagnostics"]["steps"].as_u64(), Some(15), "{v}");
    assert_progress_lines(
        &o,
        "pipe cycles q = 3, τ = 0.25",
        "done after 15 continuation steps",
    );
}
