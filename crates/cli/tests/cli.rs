//! The `prv` command as a user runs it: outputs, files and one-line errors with exit code 2.

use std::path::PathBuf;
use std::process::{Command, Output};

fn prv(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_prv"))
        .args(args)
        .output()
        .expect("the prv binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("prv-cli-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn assert_one_line_error(o: &Output, needle: &str) {
    assert_eq!(
        o.status.code(),
        Some(2),
        "stdout: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "stderr: {err}");
    assert!(err.contains(needle), "stderr: {err}");
    assert!(!err.contains("panicked"), "stderr: {err}");
}

#[test]
fn equilibrium_json_matches_eq15() {
    let o = prv(&["equilibrium", "--q", "5", "--format", "json"]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let (y1, y3) = (v["y1"].as_f64().unwrap(), v["y3"].as_f64().unwrap());
    assert!((y1 * y1 * (y1 + 3.0) - 25.0).abs() < 1e-12 && (y3 - y1 - 3.0).abs() < 1e-15);
    assert_eq!(v["y2"].as_f64(), Some(0.0));
}

#[test]
fn stability_json_has_the_documented_fields() {
    let o = prv(&[
        "stability",
        "--q",
        "5",
        "--beta",
        "12",
        "--zeta",
        "0.39",
        "--format",
        "json",
    ]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["eigenvalues"].as_array().unwrap().len(), 3);
    for k in ["h2", "zeta_min", "omega"] {
        assert!(v[k].as_f64().unwrap().is_finite(), "{k}");
    }
    // at β = 12, q = 5 the minimal damping is below 0.39: stable
    assert_eq!(
        v["stable"].as_bool(),
        Some(v["zeta_min"].as_f64().unwrap() < 0.39)
    );
    let csv = prv(&[
        "stability",
        "--q",
        "5",
        "--beta",
        "12",
        "--zeta",
        "0.39",
        "--format",
        "csv",
    ]);
    let text = String::from_utf8_lossy(&csv.stdout);
    assert!(
        text.lines().next().unwrap().contains("eigenvalues[0].re") && text.lines().count() == 2,
        "{text}"
    );
}

#[test]
fn bad_input_is_one_line_and_exit_code_2() {
    assert_one_line_error(
        &prv(&["stability", "--q", "-1", "--beta", "1", "--zeta", "0.3"]),
        "`q`",
    );
    assert_one_line_error(
        &prv(&["stability", "--q", "1", "--beta", "nan", "--zeta", "0.3"]),
        "`beta`",
    );
    assert_one_line_error(&prv(&["stability", "--q", "1", "--beta", "1"]), "--zeta");
    assert_one_line_error(
        &prv(&["equilibrium", "--q", "2", "--delta", "0"]),
        "`delta`",
    );
    assert_one_line_error(
        &prv(&["chart", "stability", "--zeta", "0.3", "--q", "5:1:10"]),
        "--q",
    );
    let dir = scratch("toml");
    std::fs::create_dir_all(&dir).unwrap();
    let broken = dir.join("broken.toml");
    std::fs::write(&broken, "mass = 0.1\nstiffness = [\n").unwrap();
    assert_one_line_error(
        &prv(&["convert", "--config", broken.to_str().unwrap()]),
        "broken.toml",
    );
    let invalid = dir.join("invalid.toml");
    let example = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/valve.toml"
    ))
    .unwrap();
    std::fs::write(&invalid, example.replace("mass = 0.1 ", "mass = -0.1 ")).unwrap();
    assert_one_line_error(
        &prv(&["convert", "--config", invalid.to_str().unwrap()]),
        "`mass`",
    );
    assert_one_line_error(
        &prv(&[
            "convert",
            "--config",
            dir.join("missing.toml").to_str().unwrap(),
        ]),
        "missing.toml",
    );
}

#[test]
fn convert_reads_the_example_file() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/valve.toml");
    let o = prv(&["convert", "--config", path, "--format", "json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((v["dimensionless"]["delta"].as_f64().unwrap() - 3.0).abs() < 1e-12);
    assert!(v["dimensionless"]["tau"].as_f64().unwrap() > 0.0);
    assert!(v["scales"]["omega_n_rad_per_s"].as_f64().unwrap() > 0.0);
}

#[test]
fn charts_write_csv_png_and_svg() {
    let dir = scratch("charts");
    let out = dir.to_str().unwrap();
    let o = prv(&[
        "chart",
        "stability",
        "--zeta",
        "0.2",
        "--q",
        "0.5:20:30",
        "--beta",
        "0.001:1000:25",
        "--log-beta",
        "--out",
        out,
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for f in v["files"].as_array().unwrap() {
        let meta = std::fs::metadata(f.as_str().unwrap()).unwrap();
        assert!(meta.len() > 1000, "{f}");
    }
    let csv = std::fs::read_to_string(dir.join("stability_zeta_0.2.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 30 * 25);
    let png = std::fs::read(dir.join("stability_zeta_0.2.png")).unwrap();
    assert_eq!(&png[..4], b"\x89PNG");
    let o = prv(&[
        "chart",
        "zeta-min",
        "--q",
        "0.5:20:20",
        "--beta",
        "0.1:15:20",
        "--out",
        out,
    ]);
    assert!(o.status.success());
    assert!(dir.join("zeta_min.svg").exists());
}

#[test]
fn pipe_hopf_lists_the_fig10_hopf_point() {
    let o = prv(&[
        "pipe-hopf",
        "--q",
        "3",
        "--tau",
        "0.25",
        "--zeta",
        "0.39",
        "--phi",
        "48.2",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let list = v.as_array().unwrap();
    let first = &list[0];
    for k in ["beta", "omega", "l1"] {
        assert!(first[k].as_f64().unwrap().is_finite(), "{k}");
    }
    // Eq 56 at ω₁ (checked against the closed form in tests/pipe_delay_stability.rs)
    assert!((first["beta"].as_f64().unwrap() - 7.151_227_597_286).abs() < 1e-9);
    assert_eq!(first["kind"], "supercritical");
}

#[test]
fn pipe_chart_writes_its_files_and_counts() {
    let dir = scratch("pipe-chart");
    let o = prv(&[
        "pipe-chart",
        "--q",
        "3",
        "--zeta",
        "0.39",
        "--phi",
        "48.2",
        "--tau",
        "0.1:1:6",
        "--beta",
        "1:40:6",
        "--format",
        "json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for f in v["files"].as_array().unwrap() {
        assert!(std::path::Path::new(f.as_str().unwrap()).exists(), "{f}");
    }
    let counts = v["unstable_root_counts"].as_object().unwrap();
    let total: u64 = counts.values().map(|c| c.as_u64().unwrap()).sum();
    assert_eq!(total, 36);
    assert!(
        counts.contains_key("0") && counts.contains_key("2"),
        "{counts:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pipe_hopf_rejects_a_zero_delay_in_one_line() {
    let o = prv(&[
        "pipe-hopf",
        "--q",
        "3",
        "--tau",
        "0",
        "--zeta",
        "0.39",
        "--phi",
        "48.2",
    ]);
    assert_one_line_error(&o, "tau");
}
