//! Flat memory: a 200 × 200 `prv safety-map` peaks within 10 % of a 20 × 20 one, and `prv merge`
//! of 64 shards of a 400 × 400 map within 10 % of a merge of 4 shards of it (the acceptance
//! bounds). Peak resident memory of each child run from `wait4`'s rusage; tiny simulation times
//! keep the 40 000-point run to seconds (the points are computed, classified, checkpointed and
//! written to the CSV, JSON, PNG and SVG files as in any run); the merges read synthetic
//! checkpoints (real headers, made-up points) and write the same four files.
#![cfg(target_os = "linux")]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

const PRV: &str = env!("CARGO_BIN_EXE_prv");

/// Peak resident set of one `prv` run with `args`, in KiB (it must succeed).
fn peak_kib_of(args: &[String]) -> i64 {
    // reaped by wait4 below (for its rusage), not by `Child::wait`
    #[allow(clippy::zombie_processes)]
    let child = Command::new(PRV)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: `usage` is plain data filled by the kernel; `pid` is our child, not yet waited.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    assert_eq!(r, pid, "wait4");
    assert!(
        libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
        "prv {args:?} failed"
    );
    usage.ru_maxrss
}

/// Peak resident set of one `prv safety-map` run over an n × n grid, in KiB.
fn peak_kib(n: usize) -> i64 {
    let root = tempfile::tempdir().unwrap();
    let out: PathBuf = root.path().join(format!("map-{n}"));
    let args: Vec<String> = [
        "safety-map",
        "--zeta",
        "0.3",
        "--q",
        &format!("0.5:12:{n}"),
        "--beta",
        &format!("0.1:15:{n}"),
        "--t-run",
        "1",
        "--format",
        "json",
        "--out",
        out.to_str().unwrap(),
    ]
    .map(String::from)
    .to_vec();
    let peak = peak_kib_of(&args);
    let csv = std::fs::read_to_string(out.join("safety_map_zeta_0.3.csv")).unwrap();
    assert_eq!(csv.lines().count(), n * n + 1, "every point in the CSV");
    let _ = std::fs::remove_dir_all(&out);
    peak
}

#[test]
fn a_200_by_200_map_peaks_within_ten_percent_of_a_20_by_20_one() {
    let small = peak_kib(20);
    let large = peak_kib(200);
    let ratio = large as f64 / small as f64;
    eprintln!("peak RSS: 20 x 20 {small} KiB, 200 x 200 {large} KiB, ratio {ratio:.3}");
    assert!(
        ratio <= 1.10,
        "peak RSS {large} KiB (200 x 200) vs {small} KiB (20 x 20): ratio {ratio:.3}"
    );
}

const CLASSES: [&str; 4] = ["equilibrium", "oscillation", "chatter", "irregular"];

/// The header line of a 400 × 400 map's checkpoint, from a run stopped before its first point.
fn atlas_header(dir: &Path) -> String {
    let args: Vec<String> = [
        "safety-map",
        "--zeta",
        "0.3",
        "--q",
        "0.5:12:400",
        "--beta",
        "0.1:15:400",
        "--log-beta",
        "--max-seconds",
        "0",
        "--format",
        "json",
        "--out",
        dir.to_str().unwrap(),
    ]
    .map(String::from)
    .to_vec();
    peak_kib_of(&args);
    let text = std::fs::read_to_string(dir.join("safety_map_zeta_0.3.checkpoint.jsonl")).unwrap();
    text.lines().next().unwrap().to_string()
}

/// Writes the N shard checkpoints of a 400 × 400 map with made-up points (a class per point,
/// no steady state), each in its own folder `dir/shard-K`, each in index order.
fn synthetic_shards(dir: &Path, header: &str, n: usize) -> Vec<String> {
    let (nq, nb) = (400usize, 400usize);
    let whole = "\"shard\":{\"k\":1,\"n\":1}";
    assert!(header.contains(whole));
    let mut dirs = Vec::new();
    for k in 1..=n {
        let d = dir.join(format!("shard-{k}"));
        std::fs::create_dir_all(&d).unwrap();
        let path = d.join(format!(
            "safety_map_zeta_0.3.shard-{k}-of-{n}.checkpoint.jsonl"
        ));
        let mut f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
        let h = header.replace(whole, &format!("\"shard\":{{\"k\":{k},\"n\":{n}}}"));
        writeln!(f, "{h}").unwrap();
        for index in (k - 1..nq * nb).step_by(n) {
            let (i, j) = (index % nq, index / nq);
            let q = 0.5 + 11.5 * i as f64 / (nq - 1) as f64;
            let beta = 0.1 * 150f64.powf(j as f64 / (nb - 1) as f64);
            let class = CLASSES[(i / 40 + j / 40) % 4];
            let safe = class == "equilibrium";
            writeln!(
                f,
                "{{\"index\":{index},\"indices\":[{i},{j}],\"params\":{{\"beta\":{beta:?},\"q\":{q:?}}},\
                 \"record\":\"point\",\"result\":{{\"beta\":{beta:?},\"class\":\"{class}\",\"error\":null,\
                 \"linearly_stable\":{safe},\"q\":{q:?},\"safe\":{safe},\"steady\":null}},\"version\":1}}"
            )
            .unwrap();
        }
        f.flush().unwrap();
        dirs.push(d.display().to_string());
    }
    dirs
}

/// Peak resident set (KiB) and wall time (s) of `prv merge` of the N synthetic shards.
fn merge_peak(root: &Path, header: &str, n: usize) -> (i64, f64, PathBuf) {
    let dir = root.join(format!("shards-{n}"));
    let out = root.join(format!("merged-{n}"));
    let mut args = vec!["merge".to_string()];
    args.extend(synthetic_shards(&dir, header, n));
    args.extend(["--format", "json", "--out", out.to_str().unwrap()].map(String::from));
    let started = Instant::now();
    let peak = peak_kib_of(&args);
    (peak, started.elapsed().as_secs_f64(), out)
}

#[test]
fn a_merge_of_64_shards_of_a_400_by_400_map_peaks_within_ten_percent_of_4_shards() {
    let scratch = tempfile::tempdir().unwrap();
    let root = scratch.path();
    let header = atlas_header(&root.join("header"));
    let (four, t4, out4) = merge_peak(root, &header, 4);
    let (many, t64, out64) = merge_peak(root, &header, 64);
    let ratio = many as f64 / four as f64;
    eprintln!(
        "prv merge of a 400 x 400 map: 4 shards {four} KiB in {t4:.2} s, \
         64 shards {many} KiB in {t64:.2} s, ratio {ratio:.3}"
    );
    // the same files, every point in them
    for ext in ["csv", "json", "png", "svg"] {
        let name = format!("safety_map_zeta_0.3.{ext}");
        let a = std::fs::read(out4.join(&name)).unwrap();
        assert!(a == std::fs::read(out64.join(&name)).unwrap(), "{ext}");
    }
    let csv = std::fs::read_to_string(out4.join("safety_map_zeta_0.3.csv")).unwrap();
    assert_eq!(csv.lines().count(), 400 * 400 + 1);
    assert!(
        ratio <= 1.10,
        "peak RSS {many} KiB (64 shards) vs {four} KiB (4 shards): ratio {ratio:.3}"
    );
}
