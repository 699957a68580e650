//! Every bad input of issue 15's "What was seen" list: exit code 2, one line on standard error
//! naming the flag (or the TOML field and the file), and no file written. Each command runs in a
//! scratch folder of its own with the default `--out`, so that any file it writes is found.
mod common;
use common::Scratch;

use std::path::Path;
use std::process::{Command, Output};

/// A scratch folder of its own for one test, removed when the test ends.
fn scratch(name: &str) -> Scratch {
    Scratch::new("options-test", name, true)
}

/// Runs `prv` in `dir`.
fn prv_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_prv"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the prv binary runs")
}

/// The entries of `dir` other than the inputs `keep`, recursively.
fn written(dir: &Path, keep: &[&str]) -> Vec<String> {
    let mut found = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        if keep.contains(&name.as_str()) {
            continue;
        }
        if e.path().is_dir() {
            let inner = written(&e.path(), keep);
            if inner.is_empty() {
                // an empty folder is no file, but it is still left behind
                found.push(format!("{name}/"));
            }
            found.extend(inner.into_iter().map(|n| format!("{name}/{n}")));
        } else {
            found.push(name);
        }
    }
    found
}

/// The longest run of digits in `text`.
fn longest_digit_run(text: &str) -> usize {
    text.split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0)
}

/// `args` run in a fresh folder (holding `inputs`) exits 2 with one line naming every one of
/// `needles`, no number of more than 12 digits, and writes nothing.
fn refused(name: &str, args: &[&str], inputs: &[(&str, &str)], needles: &[&str]) {
    let dir = scratch(name);
    for (file, text) in inputs {
        std::fs::write(dir.join(file), text).unwrap();
    }
    let o = prv_in(&dir, args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: stderr {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: stderr {err}");
    for needle in needles {
        assert!(err.contains(needle), "{args:?}: `{needle}` not in {err}");
    }
    assert!(longest_digit_run(&err) <= 12, "{args:?}: {err}");
    let keep: Vec<&str> = inputs.iter().map(|(f, _)| *f).collect();
    assert_eq!(written(&dir, &keep), Vec::<String>::new(), "{args:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

const PIPE_CASE: [&str; 6] = ["--q", "3", "--zeta", "0.39", "--phi", "48.2"];

fn with(command: &[&str], base: &[&str], extra: &[&str]) -> Vec<String> {
    command
        .iter()
        .chain(base)
        .chain(extra)
        .map(|s| s.to_string())
        .collect()
}

fn refused_args(name: &str, args: Vec<String>, needles: &[&str]) {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    refused(name, &args, &[], needles);
}

#[test]
fn too_many_spectrum_nodes_are_refused_before_any_allocation() {
    for (cmd, base) in [
        ("pipe-chart", &PIPE_CASE[..]),
        ("pipe-boundaries", &PIPE_CASE[2..]),
        (
            "pipe-hopf",
            &[&PIPE_CASE[..], &["--tau", "0.25"]].concat()[..],
        ),
    ] {
        refused_args(
            cmd,
            with(&[cmd], base, &["--nodes", "100000"]),
            &["--nodes", "400"],
        );
    }
    refused_args(
        "pipe-chart-0",
        with(&["pipe-chart"], &PIPE_CASE, &["--nodes", "0"]),
        &["--nodes"],
    );
}

#[test]
fn run_times_that_would_fail_every_point_are_refused() {
    let sweep = ["sweep", "--zeta", "0.39", "--beta", "6"];
    for t in ["nan", "0"] {
        refused_args(
            "sweep",
            with(&sweep, &[], &["--t-run", t]),
            &["--t-run", "> 0"],
        );
    }
    refused_args(
        "safety-map",
        with(&["safety-map", "--zeta", "0.39"], &[], &["--t-run", "0"]),
        &["--t-run"],
    );
    refused_args(
        "verdict",
        with(&["verdict"], &[], &["--t-run", "0"]),
        &["--t-run"],
    );
    refused_args(
        "simulate",
        with(
            &["simulate", "--q", "3", "--beta", "6", "--zeta", "0.39"],
            &[],
            &["--t-end", "0"],
        ),
        &["--t-end must be > 0, got 0"],
    );
}

#[test]
fn safety_map_pipe_values_are_checked() {
    let map = ["safety-map", "--zeta", "0.39"];
    for (tau, phi, needle) in [
        ("-1", "48.2", "--tau"),
        ("0.25", "0", "--phi"),
        ("0.25", "nan", "--phi"),
    ] {
        refused_args(
            "safety-map-pipe",
            with(&map, &[], &["--tau", tau, "--phi", phi]),
            &[needle],
        );
    }
}

#[test]
fn counts_have_bounds() {
    let simulate = ["simulate", "--q", "3", "--beta", "6", "--zeta", "0.39"];
    for n in ["0", "100000000"] {
        refused_args(
            "samples",
            with(&simulate, &[], &["--samples", n]),
            &["--samples", "1000000"],
        );
    }
    refused_args(
        "max-steps",
        with(
            &["pipe-cycles", "--tau", "0.25"],
            &PIPE_CASE,
            &["--max-steps", "0"],
        ),
        &["--max-steps"],
    );
    refused_args(
        "max-newton",
        with(&["pipe-chart"], &PIPE_CASE, &["--max-newton", "0"]),
        &["--max-newton"],
    );
    refused_args(
        "ntst",
        with(
            &["cycles", "--zeta", "0.39", "--beta", "12"],
            &[],
            &["--ntst", "1"],
        ),
        &["--ntst", "from 4"],
    );
}

#[test]
fn absurd_parameters_are_refused_with_the_valid_range() {
    refused_args(
        "q-huge",
        with(
            &["stability", "--beta", "6", "--zeta", "0.39"],
            &[],
            &["--q", "1e100"],
        ),
        &["--q", "<= 1e6", "1e100"],
    );
    let example = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/valve.toml"
    ))
    .unwrap();
    let heavy = example.replace("mass = 0.1 ", "mass = 1e308 ");
    assert_ne!(heavy, example);
    refused(
        "mass-huge",
        &["verdict", "--config", "heavy.toml"],
        &[("heavy.toml", &heavy)],
        &["heavy.toml", "mass", "β"],
    );
}

#[test]
fn a_valve_without_inflow_writes_none_of_the_paper_charts() {
    let example = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/valve.toml"
    ))
    .unwrap();
    let dry = example.replace("inlet_flow = 8.4e-3", "inlet_flow = 0");
    assert_ne!(dry, example);
    refused(
        "inlet-flow",
        &["chart", "paper", "--config", "dry.toml"],
        &[("dry.toml", &dry)],
        &["dry.toml", "inlet_flow", "q = 0"],
    );
}

#[test]
fn grids_and_lists_are_checked_and_take_negative_values() {
    refused_args(
        "levels",
        with(&["chart", "zeta-min"], &[], &["--levels", "-1"]),
        &["--levels", ">= 0"],
    );
    for cmd in [
        &["chart", "stability", "--zeta", "0.39"][..],
        &["safety-map", "--zeta", "0.39"][..],
    ] {
        refused_args(
            "negative-axis",
            with(cmd, &[], &["--q", "-1:10:5"]),
            &["--q values must be > 0, got -1"],
        );
    }
}

#[test]
fn the_messages_use_the_users_words() {
    refused_args(
        "q-start",
        with(
            &["impact-cycles", "--zeta", "0.39", "--beta", "12"],
            &[],
            &["--q-start", "20"],
        ),
        &["--q-start", "--q-max"],
    );
    refused_args(
        "impact-q-start",
        with(
            &["bistability", "--zeta", "0.39", "--beta", "12"],
            &[],
            &["--impact-q-start", "50"],
        ),
        &["--impact-q-start"],
    );
    refused_args(
        "merge",
        with(&["merge", "/nonexistent"], &[], &[]),
        &["cannot read /nonexistent"],
    );
}

#[test]
fn a_sweep_beta_is_a_positive_number_or_a_bounded_axis() {
    let sweep = ["sweep", "--zeta", "0.39"];
    for (beta, needle) in [
        ("-1", "> 0"),
        ("0:6:3", "> 0"),
        ("1:10:100000", "at most"),
        ("six", "a number B or an axis"),
    ] {
        refused_args(
            "sweep-beta",
            with(&sweep, &["--beta", beta], &[]),
            &["--beta", needle],
        );
    }
}
