//! Checkpointed `prv safety-map`, `prv sweep` and `prv pipe-chart` runs: killed with SIGKILL and
//! resumed, sharded and merged, stopped by `--max-seconds` — the final files are byte for byte
//! those of one uninterrupted run.
mod common;
use common::Scratch;

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

const PRV: &str = env!("CARGO_BIN_EXE_prv");
const STEM: &str = "safety_map_zeta_0.3";

/// A scratch folder of its own for one test, removed when the test ends.
fn scratch(name: &str) -> Scratch {
    Scratch::new("ckpt-test", name, true)
}

fn map_args(grid: (&str, &str, &str), out: &Path) -> Vec<String> {
    let (q, beta, t) = grid;
    [
        "safety-map",
        "--zeta",
        "0.3",
        "--q",
        q,
        "--beta",
        beta,
        "--t-run",
        t,
        "--format",
        "json",
        "--out",
        out.to_str().unwrap(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn prv(args: &[String]) -> Output {
    Command::new(PRV).args(args).output().unwrap()
}

fn ok(o: &Output) -> serde_json::Value {
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

fn assert_same_files(a: &Path, b: &Path) {
    for ext in ["csv", "json", "png", "svg"] {
        let fa = std::fs::read(a.join(format!("{STEM}.{ext}"))).unwrap();
        let fb = std::fs::read(b.join(format!("{STEM}.{ext}"))).unwrap();
        assert!(!fa.is_empty());
        assert!(fa == fb, "{ext} differs between {a:?} and {b:?}");
    }
}

/// The points of the map's JSON file (stdout has the summary and the file names only).
fn grid_of(dir: &Path) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(dir.join(format!("{STEM}.json"))).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["grid"].as_array().unwrap().clone()
}

/// Complete point records (whole lines) in a checkpoint file: a torn last line does not count.
fn records(dir: &Path, file: &str) -> usize {
    complete_points(&dir.join(file))
}

fn complete_points(path: &Path) -> usize {
    std::fs::read_to_string(path)
        .map(|s| {
            s.split_inclusive('\n')
                .filter(|l| l.ends_with('\n') && l.contains("\"record\":\"point\""))
                .count()
        })
        .unwrap_or(0)
}

#[test]
fn sigkilled_and_resumed_runs_give_the_files_of_an_uninterrupted_run() {
    // 48 points, about 2 s of work on two cores
    let grid = ("1:8:8", "1:12:6", "1000");
    let total = 48;
    let reference = scratch("kill-ref");
    let started = std::time::Instant::now();
    let v = ok(&prv(&map_args(grid, &reference)));
    // kill moments relative to the duration of a whole run, so they land mid-run on any machine
    let whole = started.elapsed().as_millis().max(50) as u64;
    assert_eq!(v["points"], total);
    assert!(v.get("grid").is_none(), "stdout does not hold the points");
    assert_eq!(grid_of(&reference).len(), total);

    let dir = scratch("kill");
    let ckpt = format!("{STEM}.checkpoint.jsonl");
    let mut args = map_args(grid, &dir);
    args.push("--resume".into());
    let seed = kill_and_resume(&args, &dir.join(&ckpt), total, whole);
    let v = ok(&prv(&args));
    assert_eq!(v["points"], total);
    assert_eq!(grid_of(&dir).len(), total);
    assert_eq!(records(&dir, &ckpt), total, "seed {seed}: no point twice");
    assert_same_files(&reference, &dir);
}

/// Runs `args` (with `--resume`) six times, each killed with SIGKILL at a random moment within
/// the duration `whole` (ms) of an uninterrupted run, and tears the checkpoint's last record once
/// as a kill mid-write would; checks that no round loses points and that at least two kills
/// landed mid-run. Returns the random seed (for messages).
fn kill_and_resume(args: &[String], ckpt: &Path, total: usize, whole: u64) -> u64 {
    let count = || complete_points(ckpt);
    let seed = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .subsec_nanos() as u64;
    let mut state = seed | 1;
    let mut rand = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut interrupted = 0;
    for round in 0..6 {
        let before = count();
        let mut child = Command::new(PRV)
            .args(args)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(whole * (5 + rand() % 30) / 100));
        child.kill().unwrap(); // SIGKILL
        let status = child.wait().unwrap();
        let after = count();
        assert!(
            after >= before,
            "seed {seed}: resumed runs never lose points"
        );
        if !status.success() && after < total {
            interrupted += 1;
        }
        if round == 1 {
            // a record torn mid-write, as a kill at the wrong instant leaves it
            use std::io::Write;
            let mut f = std::fs::OpenOptions::new().append(true).open(ckpt).unwrap();
            f.write_all(b"{\"record\":\"point\",\"version\":1,\"index\":4")
                .unwrap();
        }
    }
    assert!(
        interrupted >= 2,
        "seed {seed}: only {interrupted} kills landed mid-run: the test proves nothing"
    );
    seed
}

#[test]
fn a_sigkilled_and_resumed_sweep_gives_the_files_of_an_uninterrupted_run() {
    // 2 x 16 steps, about 1.5 s of work; both branches are chains (each step starts from the
    // end of the previous one), so a resumed branch must continue from the recorded state
    let sweep_args = |out: &Path| -> Vec<String> {
        [
            "sweep", "--zeta", "0.39", "--beta", "6", "--q-min", "6", "--q-max", "9", "--dq",
            "0.2", "--t-run", "400", "--format", "json", "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([out.display().to_string()])
        .collect()
    };
    let stem = "sweep_zeta_0.39_beta_6";
    let reference = scratch("sweep-ref");
    let started = std::time::Instant::now();
    let v = ok(&prv(&sweep_args(&reference)));
    let whole = started.elapsed().as_millis().max(50) as u64;
    assert_eq!(v["up"].as_array().unwrap().len(), 16);
    let dir = scratch("sweep-kill");
    let mut args = sweep_args(&dir);
    args.push("--resume".into());
    let ckpt = dir.join(format!("{stem}.checkpoint.jsonl"));
    let seed = kill_and_resume(&args, &ckpt, 32, whole);
    let v2 = ok(&prv(&args));
    assert_eq!(
        records(&dir, &format!("{stem}.checkpoint.jsonl")),
        32,
        "seed {seed}"
    );
    for ext in ["csv", "json", "png", "svg"] {
        let fa = std::fs::read(reference.join(format!("{stem}.{ext}"))).unwrap();
        let fb = std::fs::read(dir.join(format!("{stem}.{ext}"))).unwrap();
        assert!(!fa.is_empty());
        assert!(fa == fb, "seed {seed}: {ext} differs");
    }
    assert_eq!(v["bistable"], v2["bistable"]);
    // resuming with another option is a one-line error naming it
    let mut other = args.clone();
    other.extend(["--down-from-up".to_string()]);
    let o = prv(&other);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("options.down_start"), "{err}");
}

#[test]
fn shards_merged_and_max_seconds_resumed_equal_the_single_run() {
    let grid = ("1:8:5", "1:12:3", "200");
    let reference = scratch("shard-ref");
    ok(&prv(&map_args(grid, &reference)));
    for n in [1usize, 3, 7] {
        let dirs: Vec<Scratch> = (1..=n)
            .map(|k| scratch(&format!("shard-{n}-{k}")))
            .collect();
        for (k, d) in dirs.iter().enumerate() {
            let mut a = map_args(grid, d);
            a.extend(["--shard".into(), format!("{}/{n}", k + 1)]);
            let v = ok(&prv(&a));
            if n > 1 {
                assert_eq!(v["complete"], true);
                assert_eq!(v["points"], (k..15).step_by(n).count());
            }
        }
        if n == 3 {
            // a sweep's checkpoint in a shard's folder is not one of the map's shards
            let mut s = vec!["sweep".to_string()];
            s.extend(
                [
                    "--zeta", "0.3", "--beta", "6", "--q-min", "6", "--q-max", "6.4", "--t-run",
                    "20",
                ]
                .map(String::from),
            );
            s.extend(["--out".into(), dirs[0].display().to_string()]);
            ok(&prv(&[s, vec!["--format".into(), "json".into()]].concat()));
            // nor is a pipe chart's
            let mut c = vec!["pipe-chart".to_string()];
            c.extend(
                [
                    "--q", "3", "--zeta", "0.39", "--phi", "48.2", "--tau", "0.1:1:3", "--beta",
                    "1:40:3", "--nodes", "12", "--format", "json", "--out",
                ]
                .map(String::from),
            );
            c.push(dirs[1].display().to_string());
            ok(&prv(&c));
        }
        let out = scratch(&format!("merged-{n}"));
        let mut m = vec!["merge".to_string(), "--format".into(), "json".into()];
        m.extend(dirs.iter().map(|d| d.display().to_string()));
        m.extend(["--out".into(), out.display().to_string()]);
        ok(&prv(&m));
        assert_same_files(&reference, &out);
        if n == 3 {
            // a missing shard and a shard of another grid are refused in one line, exit 2
            let o = prv(&m[..m.len() - 3]
                .iter()
                .cloned()
                .chain(["--out".into(), out.display().to_string()])
                .collect::<Vec<_>>());
            assert_eq!(o.status.code(), Some(2));
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(err.contains("shard 3/3 is missing"), "{err}");
            assert_eq!(err.trim_end().lines().count(), 1);
            let odd = scratch("shard-odd");
            let mut a = map_args(("1:8:5", "1:12:3", "150"), &odd);
            a.extend(["--shard".into(), "3/3".into()]);
            ok(&prv(&a));
            let mut m2 = m[..m.len() - 3].to_vec();
            m2.extend([odd.display().to_string(), "--out".into(), "x".into()]);
            let o = prv(&m2);
            assert_eq!(o.status.code(), Some(2));
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(err.contains("options.steady.t_run"), "{err}");
        }
    }
    // --max-seconds 0: nothing computed, a resumable checkpoint and a message saying so
    let dir = scratch("deadline");
    let mut a = map_args(grid, &dir);
    a.extend(["--max-seconds".into(), "0".into()]);
    let v = ok(&prv(&a));
    assert_eq!(v["complete"], false);
    assert_eq!(v["done"], 0);
    assert!(!dir.join(format!("{STEM}.csv")).exists());
    let mut a = map_args(grid, &dir);
    a.push("--resume".into());
    ok(&prv(&a));
    assert_same_files(&reference, &dir);
    // resuming with another grid is a one-line error naming the field
    let mut a = map_args(("1:8:6", "1:12:3", "200"), &dir);
    a.push("--resume".into());
    let o = prv(&a);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("`grid.q.n` is 5 in the file but 6"));
}

#[test]
fn bad_shard_deadline_and_merge_arguments_are_one_line_errors() {
    let dir = scratch("bad-args");
    for (extra, needle) in [
        (vec!["--shard", "4/3"], "--shard"),
        (vec!["--shard", "x"], "--shard"),
        (vec!["--max-seconds", "nan"], "--max-seconds"),
        (vec!["--max-seconds", "-1"], "--max-seconds"),
    ] {
        let mut a = map_args(("1:8:5", "1:12:3", "200"), &dir);
        a.extend(extra.iter().map(|s| s.to_string()));
        let o = prv(&a);
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(needle) && !err.contains("panicked"), "{err}");
    }
    // a folder without checkpoints, and a corrupt checkpoint
    let o = prv(&["merge".into(), dir.display().to_string()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no *.checkpoint.jsonl"));
    std::fs::write(
        dir.join("x.checkpoint.jsonl"),
        "{\"record\":\"point\"}\n{}\n",
    )
    .unwrap();
    let o = prv(&["merge".into(), dir.display().to_string()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("line 1: corrupt record"), "{err}");
}

#[test]
fn a_sigkilled_and_resumed_pipe_chart_gives_the_files_of_an_uninterrupted_run() {
    // 36 x 36 points at 16 Chebyshev intervals, about 1 s of work on two cores
    let chart_args = |out: &Path| -> Vec<String> {
        [
            "pipe-chart",
            "--q",
            "3",
            "--zeta",
            "0.39",
            "--phi",
            "48.2",
            "--tau",
            "0.1:1:36",
            "--beta",
            "1:40:36",
            "--nodes",
            "16",
            "--format",
            "json",
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([out.display().to_string()])
        .collect()
    };
    let stem = "pipe_chart_q_3_zeta_0.39_phi_48.2";
    let total = 36 * 36;
    let reference = scratch("pipe-chart-ref");
    let started = std::time::Instant::now();
    let v = ok(&prv(&chart_args(&reference)));
    let whole = started.elapsed().as_millis().max(50) as u64;
    let counts = v["unstable_root_counts"].as_object().unwrap();
    let counted: u64 = counts.values().map(|c| c.as_u64().unwrap()).sum();
    assert_eq!(counted, total as u64);
    assert!(counts.len() >= 2, "stable and unstable cells: {counts:?}");
    let dir = scratch("pipe-chart-kill");
    let mut args = chart_args(&dir);
    args.push("--resume".into());
    let ckpt = dir.join(format!("{stem}.checkpoint.jsonl"));
    let seed = kill_and_resume(&args, &ckpt, total, whole);
    let v2 = ok(&prv(&args));
    assert_eq!(complete_points(&ckpt), total, "seed {seed}: no point twice");
    for ext in ["csv", "png", "svg"] {
        let fa = std::fs::read(reference.join(format!("{stem}.{ext}"))).unwrap();
        let fb = std::fs::read(dir.join(format!("{stem}.{ext}"))).unwrap();
        assert!(!fa.is_empty());
        assert!(fa == fb, "seed {seed}: {ext} differs");
    }
    assert_eq!(v["unstable_root_counts"], v2["unstable_root_counts"]);
    // resuming with another option is a one-line error naming it
    let mut other = args.clone();
    other.extend(["--max-newton".to_string(), "20".to_string()]);
    let o = prv(&other);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("options.roots.max_newton"), "{err}");
    // --max-seconds 0: nothing computed, a resumable checkpoint, no final files yet
    let stopped = scratch("pipe-chart-deadline");
    let mut a = chart_args(&stopped);
    a.extend(["--max-seconds".into(), "0".into()]);
    let v = ok(&prv(&a));
    assert_eq!(
        (v["complete"].clone(), v["done"].clone()),
        (false.into(), 0.into())
    );
    assert!(!stopped.join(format!("{stem}.csv")).exists());
}

/// `prv pipe-chart` arguments over a 9 × 8 (τ, β) grid into `out`.
fn small_chart_args(out: &Path) -> Vec<String> {
    [
        "pipe-chart",
        "--q",
        "3",
        "--zeta",
        "0.39",
        "--phi",
        "48.2",
        "--tau",
        "0.1:1:9",
        "--beta",
        "1:40:8",
        "--nodes",
        "12",
        "--format",
        "json",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([out.display().to_string()])
    .collect()
}

/// Runs the N shards of `args` (each into its own folder) and merges them into a new folder:
/// the folder and the merge's JSON.
fn shards_then_merge(
    args: &dyn Fn(&Path) -> Vec<String>,
    n: usize,
    tag: &str,
) -> (Scratch, serde_json::Value) {
    let dirs: Vec<Scratch> = (1..=n)
        .map(|k| scratch(&format!("{tag}-{n}-{k}")))
        .collect();
    for (k, d) in dirs.iter().enumerate() {
        let mut a = args(d);
        a.extend(["--shard".into(), format!("{}/{n}", k + 1)]);
        let v = ok(&prv(&a));
        if n > 1 {
            assert_eq!(v["shard"], format!("{}/{n}", k + 1));
        }
    }
    let out = scratch(&format!("{tag}-merged-{n}"));
    let mut m = vec!["merge".to_string(), "--format".into(), "json".into()];
    m.extend(dirs.iter().map(|d| d.display().to_string()));
    m.extend(["--out".into(), out.display().to_string()]);
    let v = ok(&prv(&m));
    (out, v)
}

#[test]
fn sharded_pipe_charts_merge_to_the_files_of_the_single_run() {
    let stem = "pipe_chart_q_3_zeta_0.39_phi_48.2";
    let reference = scratch("chart-shard-ref");
    let v = ok(&prv(&small_chart_args(&reference)));
    for n in [1usize, 3, 7] {
        let (out, merged) = shards_then_merge(&small_chart_args, n, "chart-shard");
        assert_eq!(merged["unstable_root_counts"], v["unstable_root_counts"]);
        for ext in ["csv", "png", "svg"] {
            let fa = std::fs::read(reference.join(format!("{stem}.{ext}"))).unwrap();
            let fb = std::fs::read(out.join(format!("{stem}.{ext}"))).unwrap();
            assert!(!fa.is_empty());
            assert!(fa == fb, "{n} shards: {ext} differs");
        }
    }
    // shards of two commands are refused in one line naming both
    let (chart, map) = (scratch("mixed-chart"), scratch("mixed-map"));
    let mut a = small_chart_args(&chart);
    a.extend(["--shard".into(), "1/2".into()]);
    ok(&prv(&a));
    let mut a = map_args(("1:8:5", "1:12:3", "200"), &map);
    a.extend(["--shard".into(), "2/2".into()]);
    ok(&prv(&a));
    let out = scratch("mixed-out");
    let o = prv(&[
        "merge".into(),
        chart.display().to_string(),
        map.display().to_string(),
        "--out".into(),
        out.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("different commands")
            && err.contains("`pipe-chart`")
            && err.contains("`safety-map`"),
        "{err}"
    );
}

/// `prv sweep` over 7 β values (3, 4.5, …, 12) of 3 flow rates each, into `out`.
fn family_args(out: &Path) -> Vec<String> {
    [
        "sweep", "--zeta", "0.39", "--beta", "3:12:7", "--q-min", "6", "--q-max", "6.4", "--t-run",
        "20", "--format", "json", "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([out.display().to_string()])
    .collect()
}

#[test]
fn sharded_multi_beta_sweeps_merge_to_the_files_of_the_single_run() {
    let betas = ["3", "4.5", "6", "7.5", "9", "10.5", "12"];
    let files = |dir: &Path| -> Vec<Vec<u8>> {
        betas
            .iter()
            .flat_map(|b| {
                ["csv", "json", "png", "svg"].map(|e| format!("sweep_zeta_0.39_beta_{b}.{e}"))
            })
            .map(|f| std::fs::read(dir.join(&f)).unwrap_or_else(|e| panic!("{f}: {e}")))
            .collect()
    };
    let reference = scratch("family-ref");
    let v = ok(&prv(&family_args(&reference)));
    assert_eq!(v["sweeps"].as_array().unwrap().len(), 7);
    let whole = files(&reference);
    assert!(whole.iter().all(|f| !f.is_empty()));
    // one β of the family is the sweep `--beta B` gives on its own
    let single = scratch("family-single");
    let mut a = family_args(&single);
    a[4] = "6".into();
    ok(&prv(&a));
    for e in ["csv", "json", "png", "svg"] {
        let f = format!("sweep_zeta_0.39_beta_6.{e}");
        let (x, y) = (
            std::fs::read(single.join(&f)),
            std::fs::read(reference.join(&f)),
        );
        assert!(
            x.unwrap() == y.unwrap(),
            "{f}: the family's β = 6 differs from --beta 6"
        );
    }
    for n in [1usize, 3, 7] {
        let (out, merged) = shards_then_merge(&family_args, n, "family-shard");
        assert_eq!(
            merged["sweeps"],
            v["sweeps"]
                .clone()
                .as_array()
                .unwrap()
                .iter()
                .map(|s| {
                    let mut s = s.clone();
                    for f in s["files"].as_array_mut().unwrap() {
                        *f = f
                            .as_str()
                            .unwrap()
                            .replace(reference.to_str().unwrap(), out.to_str().unwrap())
                            .into();
                    }
                    s
                })
                .collect::<serde_json::Value>(),
            "{n} shards"
        );
        assert!(
            files(&out) == whole,
            "{n} shards: the files differ from the single run"
        );
    }
    // a single sweep cannot be sharded
    let mut a = family_args(&single);
    a[4] = "6".into();
    a.extend(["--shard".into(), "1/2".into()]);
    let o = prv(&a);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--beta A:B:N"));
}
