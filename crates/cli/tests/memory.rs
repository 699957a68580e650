//! Flat memory: a 200 × 200 `prv safety-map` peaks within 10 % of a 20 × 20 one (the
//! acceptance bound). Peak resident memory of each child run from `wait4`'s rusage; tiny
//! simulation times keep the 40 000-point run to seconds (the points are computed, classified,
//! checkpointed and written to the CSV, JSON, PNG and SVG files as in any run).
#![cfg(target_os = "linux")]

use std::path::PathBuf;
use std::process::{Command, Stdio};

const PRV: &str = env!("CARGO_BIN_EXE_prv");

/// Peak resident set of one `prv safety-map` run over an n × n grid, in KiB.
fn peak_kib(n: usize) -> i64 {
    let out: PathBuf =
        std::env::temp_dir().join(format!("prv-memory-test-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    // reaped by wait4 below (for its rusage), not by `Child::wait`
    #[allow(clippy::zombie_processes)]
    let child = Command::new(PRV)
        .args([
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
        ])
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
        "the {n} x {n} run failed"
    );
    let csv = std::fs::read_to_string(out.join("safety_map_zeta_0.3.csv")).unwrap();
    assert_eq!(csv.lines().count(), n * n + 1, "every point in the CSV");
    let _ = std::fs::remove_dir_all(&out);
    usage.ru_maxrss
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
