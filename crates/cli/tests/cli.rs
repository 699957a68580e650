//! The `prv` command as a user runs it: outputs, files and one-line errors with exit code 2.

mod common;
use common::Scratch;
use prv_model::ValvePoint;
use std::process::{Command, Output};

fn prv(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_prv"))
        .args(args)
        .output()
        .expect("the prv binary runs")
}

/// A scratch folder of its own for one test, removed when the test ends.
fn scratch(name: &str) -> Scratch {
    Scratch::new("cli-test", name, false)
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
        "--q",
    );
    assert_one_line_error(
        &prv(&["stability", "--q", "1", "--beta", "nan", "--zeta", "0.3"]),
        "--beta",
    );
    assert_one_line_error(&prv(&["stability", "--q", "1", "--beta", "1"]), "--zeta");
    assert_one_line_error(
        &prv(&["equilibrium", "--q", "2", "--delta", "0"]),
        "--delta",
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

fn json_of(o: &Output) -> serde_json::Value {
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("valid JSON on stdout")
}

fn non_empty(path: &str) {
    let len = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
    assert!(len > 200, "{path} is missing or empty ({len} bytes)");
}

#[test]
fn sweep_json_has_the_documented_shape_and_finds_the_beta_12_bistability() {
    // a short window around the Fig 6a bistable range (ΔT = 1000 per step)
    let dir = scratch("sweep");
    let o = prv(&[
        "sweep",
        "--zeta",
        "0.39",
        "--beta",
        "12",
        "--q-min",
        "4.2",
        "--q-max",
        "6.2",
        "--out",
        dir.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let v = json_of(&o);
    for side in ["up", "down"] {
        let pts = v[side].as_array().unwrap();
        assert_eq!(pts.len(), 11);
        for p in pts {
            for k in ["q", "y1_min", "y1_max", "impacts"] {
                assert!(p[k].is_number(), "{side}: {k} in {p}");
            }
        }
    }
    let b = v["bistable"].as_array().unwrap();
    assert_eq!(b.len(), 1, "{b:?}");
    let (lo, hi) = (
        b[0]["q_min"].as_f64().unwrap(),
        b[0]["q_max"].as_f64().unwrap(),
    );
    let hopf = v["hopf"][0]["q"].as_f64().unwrap();
    assert!(
        (lo - hopf).abs() <= 0.2 + 1e-9 && hi > lo,
        "{lo} {hi} {hopf}"
    );
    for f in v["files"].as_array().unwrap() {
        non_empty(f.as_str().unwrap());
    }
}

#[test]
fn safety_map_writes_a_classified_grid() {
    let dir = scratch("map");
    let o = prv(&[
        "safety-map",
        "--zeta",
        "0.39",
        "--q",
        "2:7:3",
        "--beta",
        "0.4:12:3",
        "--log-beta",
        "--out",
        dir.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let v = json_of(&o);
    assert_eq!(v["points"], 9);
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(v["files"][1].as_str().unwrap()).unwrap())
            .unwrap();
    let g = file["grid"].as_array().unwrap();
    assert_eq!(g.len(), 9);
    assert_eq!(file["summary"], v["summary"]);
    for p in g {
        let c = p["class"].as_str().unwrap();
        assert!(["equilibrium", "oscillation", "chatter", "irregular"].contains(&c));
        // safe on the map means a linearly stable equilibrium that the opening reaches
        assert_eq!(
            p["safe"].as_bool().unwrap(),
            c == "equilibrium" && p["linearly_stable"].as_bool().unwrap()
        );
    }
    for f in v["files"].as_array().unwrap() {
        non_empty(f.as_str().unwrap());
    }
}

#[test]
fn verdict_of_the_example_valve_in_si_units() {
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/valve.toml");
    let o = prv(&[
        "verdict", "--config", example, "--t-run", "400", "--format", "json",
    ]);
    let v = json_of(&o);
    let si = &v["si"];
    let (z, zm) = (
        si["damping_ratio"].as_f64().unwrap(),
        si["minimal_damping_ratio"].as_f64().unwrap(),
    );
    let (c, cm) = (
        si["damping_n_s_per_m"].as_f64().unwrap(),
        si["minimal_damping_n_s_per_m"].as_f64().unwrap(),
    );
    // c = 2 m ω_n ζ is linear in ζ
    assert!((cm / c - zm / z).abs() < 1e-12, "{cm} {c} {zm} {z}");
    assert_eq!(
        v["safe"].as_bool(),
        Some(v["reasons"].as_array().unwrap().is_empty())
    );
    if !v["linearly_stable"].as_bool().unwrap() {
        assert!(v["reasons"]
            .as_array()
            .unwrap()
            .iter()
            .any(|r| r == "unstable"));
        assert!(zm > z);
    }
    // the volumes that stabilise it bracket the unstable range of β
    let big = si["stable_vessel_volume_at_least_m3"].as_f64().unwrap();
    let small = si["stable_vessel_volume_at_most_m3"].as_f64().unwrap();
    assert!(small < big);
    // the pipe lengths [m] that make it linearly stable at its flow rate: the valve's own 0.5 m
    // pipe lies in a stable range exactly when its roots say it is stable
    let p = &v["pipe_lengths"];
    assert_eq!(p["length_m"].as_f64(), Some(0.5));
    let ranges = p["stable_length_ranges_m"].as_array().unwrap();
    assert!(!ranges.is_empty(), "{p}");
    let inside = ranges
        .iter()
        .any(|r| r["from"].as_f64().unwrap() < 0.5 && r["to"].as_f64().unwrap() > 0.5);
    assert_eq!(Some(inside), p["stable_at_length"].as_bool());
    let critical = p["critical_lengths"].as_array().unwrap();
    assert!(critical.iter().all(
        |c| c["length_m"].as_f64().unwrap() > 0.0 && c["frequency_hz"].as_f64().unwrap() > 0.0
    ));
}

#[test]
fn report_of_the_example_config_is_in_si_units_and_a_missing_pipe_field_is_named() {
    let dir = scratch("report-config");
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/valve.toml");
    let o = prv(&[
        "report",
        "--config",
        example,
        "--out",
        dir.to_str().unwrap(),
        "--t-run",
        "300",
        "--map-points",
        "4",
        "--no-paper-cases",
        "--no-pipe",
        "--format",
        "json",
    ]);
    let v = json_of(&o);
    let html = std::fs::read_to_string(v["report"].as_str().unwrap()).unwrap();
    assert!(html.contains("examples/valve.toml"));
    for unit in ["N·s/m", "m³", "m³/s", " m &lt; l &lt; ", "Hz"] {
        assert!(html.contains(unit), "the verdict table has no {unit}");
    }
    assert!(v["verdict"]["pipe_lengths"]["stable_length_ranges_m"].is_array());
    // a missing field of the [pipe] table is named
    let bad = dir.join("no_sound_speed.toml");
    let text = std::fs::read_to_string(example)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("sound_speed"))
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&bad, text).unwrap();
    let o = prv(&[
        "report",
        "--config",
        bad.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "sound_speed");
}

/// Every data file of a report folder (CSV and JSON), by name, with the folder's path taken out
/// of its text (the JSON records where its files are).
fn report_data(dir: &std::path::Path) -> Vec<(String, String)> {
    let prefix = dir.display().to_string();
    let mut files: Vec<(String, String)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv" || x == "json"))
        .map(|p| {
            let text = std::fs::read_to_string(&p)
                .unwrap()
                .replace(&prefix, "<OUT>");
            (p.file_name().unwrap().to_string_lossy().into_owned(), text)
        })
        .collect();
    files.sort();
    files
}

#[test]
fn report_sections_side_by_side_give_the_files_of_the_sequential_run() {
    // side by side, Fig 10's branches run on thread pools of their own and the other sections
    // share rayon's global pool; one after another everything runs on the global pool
    let run = |name: &str, extra: &[&str]| {
        let dir = scratch(name);
        let mut args = vec![
            "report",
            "--out",
            dir.to_str().unwrap(),
            "--t-run",
            "100",
            "--map-points",
            "3",
            "--no-paper-figures",
            "--format",
            "json",
        ];
        args.extend_from_slice(extra);
        let o = prv(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        (dir, String::from_utf8(o.stdout).unwrap())
    };
    let (side, side_out) = run("report-side-by-side", &[]);
    let (seq, seq_out) = run("report-sequential", &["--sequential"]);
    let (a, b) = (report_data(&side), report_data(&seq));
    assert!(a.iter().any(|(n, _)| n.starts_with("fig10_pipe_cycles_q_")));
    assert_eq!(a.len(), b.len());
    for ((na, ta), (nb, tb)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        assert!(ta == tb, "{na} differs between the two runs");
    }
    let unprefixed =
        |out: &str, dir: &std::path::Path| out.replace(&dir.display().to_string(), "<OUT>");
    assert_eq!(unprefixed(&side_out, &side), unprefixed(&seq_out, &seq));
}

#[test]
fn report_is_one_self_contained_page_with_every_figure() {
    let dir = scratch("report");
    // short runs and a coarse map keep the test fast; the physics is the same code path
    let o = prv(&[
        "report",
        "--out",
        dir.to_str().unwrap(),
        "--t-run",
        "300",
        "--map-points",
        "4",
        "--no-paper-cases",
        "--format",
        "json",
    ]);
    let v = json_of(&o);
    let page = v["report"].as_str().unwrap();
    let html = std::fs::read_to_string(page).unwrap();
    let n = v["figures"].as_u64().unwrap() as usize;
    assert!(n >= 4);
    assert_eq!(html.matches("<figure").count(), n);
    assert_eq!(
        html.matches("<svg").count(),
        n,
        "every figure is inline SVG"
    );
    assert!(html.contains("id=\"verdict-table\""));
    // no network: no scripts, no remote resources
    assert!(
        !html.contains("<script") && !html.contains("src=\"http") && !html.contains("href=\"http")
    );
    for stem in ["zeta_min", "sweep_valve", "safety_map"] {
        for ext in ["png", "svg", "csv"] {
            non_empty(dir.join(format!("{stem}.{ext}")).to_str().unwrap());
        }
    }
    // every figure has its id, and the paper's figures link their data
    for id in [
        "fig2a",
        "fig2b",
        "fig3",
        "fig4",
        "fig7",
        "fig8",
        "fig9",
        "map-emergency",
        "map-emergency-pipe",
    ] {
        assert!(
            html.contains(&format!("<figure id=\"{id}\"")),
            "no figure {id}"
        );
    }
    for f in [
        "fig2a_hopf_surface.csv",
        "hopf_type.csv",
        "fig7_frequencies.json",
        "fig8_pipe_chart_q_3.csv",
        "fig8_pipe_chart_q_10.csv",
        "fig9_pipe_boundaries_regions.csv",
    ] {
        assert!(html.contains(&format!("href=\"{f}\"")), "no link to {f}");
        non_empty(dir.join(f).to_str().unwrap());
    }
    // numbers in file names are rounded to 4 significant digits
    assert!(dir.join("stability_zeta_0.3905.svg").exists());
    // the report's Fig 7 agrees with Eq 39 at the Hopf points to 1e-9
    let rows: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fig7_frequencies.json")).unwrap())
            .unwrap();
    for r in rows.as_array().unwrap() {
        assert!(r["max_difference"].as_f64().unwrap() < 1e-9, "{r}");
    }
    // a config with a missing field names it
    let bad = dir.join("bad.toml");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/valve.toml"
    ))
    .unwrap()
    .lines()
    .filter(|l| !l.starts_with("bulk_modulus"))
    .collect::<Vec<_>>()
    .join("\n");
    std::fs::write(&bad, text).unwrap();
    let o = prv(&[
        "report",
        "--config",
        bad.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "bulk_modulus");
}

#[test]
fn simulate_summarises_the_ode_and_the_pipe_ddae() {
    let dir = scratch("simulate");
    let d = dir.to_str().unwrap();
    // β = 3, q = 5: the emergency opening of the vessel–valve model ends in period-1 chatter
    let v = json_of(&prv(&[
        "simulate", "--q", "5", "--beta", "3", "--zeta", "0.39", "--t-end", "600", "--out", d,
        "--format", "json",
    ]));
    assert_eq!(v["class"], "chatter");
    assert_eq!(v["impacts"], 1);
    assert!(v["period"].as_f64().unwrap() > 0.0);
    for f in v["files"].as_array().unwrap() {
        non_empty(f.as_str().unwrap());
    }
    let csv = std::fs::read_to_string(v["files"][0].as_str().unwrap()).unwrap();
    assert_eq!(csv.lines().count(), 20001);
    // the same valve with the downstream pipe of Section 5 (τ = 0.25, φ = 48.2) opens into the
    // equilibrium: the pipe damps the valve
    let v = json_of(&prv(&[
        "simulate", "--q", "5", "--beta", "3", "--zeta", "0.39", "--tau", "0.25", "--phi", "48.2",
        "--t-end", "600", "--out", d, "--format", "json",
    ]));
    assert_eq!(v["class"], "equilibrium");
    assert_eq!(v["impacts"], 0);
    let o = prv(&[
        "simulate", "--q", "5", "--beta", "3", "--zeta", "0.39", "--tau", "0.25",
    ]);
    assert_one_line_error(&o, "--phi");
}

#[test]
fn hopf_and_bautin_commands_agree_with_the_closed_forms() {
    let o = prv(&["hopf", "--zeta", "0.39", "--beta", "6", "--format", "json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let h = &v.as_array().unwrap()[0];
    // the Hopf point lies on the closed-form boundary β₂(q) = 6 of ζ = 0.39
    let q = h["q"].as_f64().unwrap();
    let (_, hi) = prv_model::closed_form::vessel_valve::beta_boundaries(
        &ValvePoint::from_vector([0.39, 3.0, 1.0, q]).unwrap(),
    )
    .unwrap()
    .unwrap();
    assert!((hi - 6.0).abs() < 1e-8, "q = {q}, β₂ = {hi}");
    assert_eq!(h["kind"], "supercritical");
    let o = prv(&["bautin", "--zeta", "0.39", "--format", "json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let b = &v.as_array().unwrap()[0];
    let (q, beta) = (b["q"].as_f64().unwrap(), b["beta"].as_f64().unwrap());
    // the paper reads β ≈ 9.7, q ≈ 5.4 off its Fig 4; the point lies on the ζ = 0.39 contour
    assert!(
        (q - 5.4).abs() < 0.2 && (beta - 9.7).abs() < 0.2,
        "{q} {beta}"
    );
    let z = prv_model::closed_form::vessel_valve::zeta_min(
        &ValvePoint::from_vector([0.0, 3.0, beta, q]).unwrap(),
    )
    .unwrap();
    assert!((z - 0.39).abs() < 1e-8);
    assert_one_line_error(
        &prv(&["bautin", "--zeta", "0.39", "--q-window", "5:1"]),
        "--q-window",
    );
    assert_one_line_error(&prv(&["hopf", "--zeta", "0.39", "--beta", "-2"]), "--beta");
}

#[test]
fn hopf_type_chart_marks_the_paper_cases() {
    let dir = scratch("hopf-type");
    let o = prv(&[
        "chart",
        "hopf-type",
        "--q",
        "4:9:11",
        "--beta",
        "5:13:9",
        "--out",
        dir.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.join("hopf_type.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 11 * 9);
    // (q, β) = (4.5, 12) near the subcritical case of Fig 6a; (8, 6) near the supercritical one of Fig 6b
    let kind_at = |q: f64, b: f64| {
        csv.lines().skip(1).find_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let (qq, bb): (f64, f64) = (f[0].parse().unwrap(), f[1].parse().unwrap());
            ((qq - q).abs() < 1e-9 && (bb - b).abs() < 1e-9).then(|| f[5].to_string())
        })
    };
    assert_eq!(kind_at(4.5, 12.0).as_deref(), Some("subcritical"));
    assert_eq!(kind_at(8.0, 6.0).as_deref(), Some("supercritical"));
    assert!(dir.join("hopf_type.png").exists() && dir.join("hopf_type.svg").exists());
}

/// The pipe case of the paper's Fig 10 at q = 3.
const FIG10_Q3: &[&str] = &[
    "--q", "3", "--tau", "0.25", "--zeta", "0.39", "--phi", "48.2",
];

#[test]
fn pipe_hopf_lists_the_fig10_hopf_point() {
    let o = prv(&[&["pipe-hopf"], FIG10_Q3, &["--format", "json"]].concat());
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
    // a spectrum at every grid point finds the same points
    let dense = prv(&[
        &["pipe-hopf"],
        FIG10_Q3,
        &["--spectrum-every", "1", "--format", "json"],
    ]
    .concat());
    assert!(dense.status.success());
    let d: serde_json::Value = serde_json::from_slice(&dense.stdout).unwrap();
    let d = d.as_array().unwrap();
    assert_eq!(d.len(), list.len());
    for (a, b) in d.iter().zip(list) {
        let (x, y) = (a["beta"].as_f64().unwrap(), b["beta"].as_f64().unwrap());
        assert!((x - y).abs() < 1e-10 * x, "{x} vs {y}");
    }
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
fn pipe_chart_without_real_crossing_frequencies_still_counts_the_roots() {
    // ζ = 1.2, δ = 9, q = 8: (2 − 2ζ² + δ/y1*)² < 2δ/y1* + 3, so Eq 39 has no real frequency
    // and no boundary of Eq 56 exists; the chart still counts the roots (no unstable root at
    // the four points, also by the argument principle of benches/peers/audit) and writes its
    // files, with `omegas` null (it used to end with exit code 2 after writing the CSV)
    let dir = scratch("pipe-chart-no-eq39");
    let chart = |extra: &[&str]| {
        let mut args = vec![
            "--delta",
            "9",
            "pipe-chart",
            "--q",
            "8",
            "--zeta",
            "1.2",
            "--phi",
            "60",
            "--tau",
            "0.2:0.9:2",
            "--beta",
            "0.5:15:2",
            "--out",
            dir.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        prv(&args)
    };
    let o = chart(&["--format", "json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["omegas"].is_null(), "{}", v["omegas"]);
    assert_eq!(v["unstable_root_counts"], serde_json::json!({"0": 4}));
    let files = v["files"].as_array().unwrap();
    assert_eq!(files.len(), 3);
    for f in files {
        assert!(std::path::Path::new(f.as_str().unwrap()).exists(), "{f}");
    }
    let table = chart(&["--resume"]);
    assert!(
        table.status.success(),
        "{}",
        String::from_utf8_lossy(&table.stderr)
    );
    assert!(String::from_utf8_lossy(&table.stdout).contains("Eq 39 has no real frequency"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pipe_boundaries_with_no_boundary_in_the_beta_window_end_and_write_their_files() {
    // at τ = 0.25, q = 3 and 3.5 the boundaries of Eq 56 lie near β = 7 and 60: none in
    // [0.2, 5], so the figure has no point (it used to hang in the axis ticks of an infinite
    // window); the one region is stable, as benches/peers/audit's argument principle finds
    let dir = scratch("pipe-boundaries-empty");
    let o = prv(&[
        "pipe-boundaries",
        "--zeta",
        "0.39",
        "--phi",
        "48.2",
        "--tau",
        "0.25",
        "--q",
        "3:3.5:2",
        "--beta",
        "0.2:5:8",
        "--format",
        "json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["points"].as_array().map(Vec::len), Some(0));
    assert_eq!(v["delays"][0]["max_unstable_roots"], 0);
    for f in v["files"].as_array().unwrap() {
        assert!(std::path::Path::new(f.as_str().unwrap()).exists(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pipe_chart_records_failed_points_and_draws_them_grey() {
    // one Newton step per root: the roots of the unstable cells (and of some stable ones) do not
    // converge, so those cells fail; a stable cell whose candidates all lie in the open left
    // half-plane is still counted
    let dir = scratch("pipe-chart-failed");
    let args = |extra: &[&str]| {
        let mut a = vec![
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
        ];
        a.extend_from_slice(extra);
        prv(&a)
    };
    let o = args(&["--max-newton", "1"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let counts = v["unstable_root_counts"].as_object().unwrap();
    let failed = counts["failed"].as_u64().unwrap();
    assert!(failed > 0 && counts.contains_key("0"), "{counts:?}");
    let total: u64 = counts.values().map(|c| c.as_u64().unwrap()).sum();
    assert_eq!(total, 36, "failed points are in the chart, not dropped");
    let stem = dir
        .join("pipe_chart_q_3_zeta_0.39_phi_48.2")
        .display()
        .to_string();
    let csv = std::fs::read_to_string(format!("{stem}.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().filter(|l| l.contains(",failed,")).collect();
    assert_eq!(rows.len() as u64, failed);
    assert!(
        rows.iter()
            .all(|r| r.contains(",delay.newton_failed,Newton did not converge")),
        "{rows:?}"
    );
    // the checkpoint has the kind and the message of each failure
    let ckpt = std::fs::read_to_string(format!("{stem}.checkpoint.jsonl")).unwrap();
    assert_eq!(
        ckpt.matches("\"kind\":\"delay.newton_failed\"").count() as u64,
        failed,
        "{ckpt}"
    );
    let svg = std::fs::read_to_string(format!("{stem}.svg")).unwrap();
    assert!(svg.contains("failed (error in the CSV)") && svg.contains("#A0A0A0"));
    // the default: nothing fails, no grey cell, no legend entry
    let o = args(&[]);
    assert!(o.status.success());
    let svg = std::fs::read_to_string(format!("{stem}.svg")).unwrap();
    assert!(!svg.contains("failed (error") && !svg.contains("#A0A0A0"));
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
    let o = prv(&[&["pipe-hopf"], FIG10_Q3, &["--spectrum-every", "0"]].concat());
    assert_one_line_error(&o, "--spectrum-every");
}

#[test]
fn cycles_command_reports_the_fold_of_fig_6b() {
    let dir = scratch("cycles");
    let o = prv(&[
        "cycles",
        "--zeta",
        "0.39",
        "--beta",
        "6",
        "--out",
        dir.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // the branch starts at the closed-form Hopf point: β₂(q_cr) = 6 on the ζ = 0.39 contour
    let q_cr = v["hopf"]["q"].as_f64().unwrap();
    let (_, hi) = prv_model::closed_form::vessel_valve::beta_boundaries(
        &ValvePoint::from_vector([0.39, 3.0, 1.0, q_cr]).unwrap(),
    )
    .unwrap()
    .unwrap();
    assert!((hi - 6.0).abs() < 1e-8);
    // one fold of cycles below the Hopf point (the bistable range of Fig 6b), then grazing
    let folds = v["folds"].as_array().unwrap();
    assert_eq!(folds.len(), 1);
    let q_fold = folds[0]["q"].as_f64().unwrap();
    assert!(q_fold < q_cr && q_cr - q_fold < 0.5, "{q_fold} {q_cr}");
    assert!(!v["grazing"].as_array().unwrap().is_empty());
    let p0 = &v["points"][0];
    assert!(
        p0["multipliers"].as_array().unwrap().len() == 3 && p0["period"].as_f64().unwrap() > 0.0
    );
    assert!(
        dir.join("cycles_zeta_0.39_beta_6.png").exists()
            && dir.join("cycles_zeta_0.39_beta_6.svg").exists()
    );
}

#[test]
fn impact_cycles_json_reports_the_period_one_family_at_beta_12() {
    let o = prv(&[
        "impact-cycles",
        "--zeta",
        "0.39",
        "--beta",
        "12",
        "--beta-start",
        "6",
        "--q-min",
        "2.5",
        "--q-max",
        "5.5",
        "--doublings",
        "0",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let fam = &v["families"][0];
    assert_eq!(fam["impacts"].as_u64(), Some(1));
    let kinds: Vec<&str> = fam["special"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["kind"].as_str().unwrap())
        .collect();
    assert!(kinds.contains(&"grazing") && kinds.contains(&"period_doubling"));
    assert!(fam["points"][0]["impact_velocities"][0].as_f64().unwrap() < 0.0);
    assert_eq!(fam["seated"], false);
    assert_eq!(fam["points"][0]["seated_duration"].as_f64(), Some(0.0));
    assert!(v["bistable"].as_array().unwrap().is_empty());
    let bad = prv(&["impact-cycles", "--zeta", "0.39", "--beta", "-1"]);
    assert_one_line_error(&bad, "beta");
}

/// `prv impact-cycles` with the default start: at β = 12 (the paper's case) it finds a periodic
/// impacting start by a scan of q (the opening at q = 5 is chaotic) and lists stable physical
/// orbits; at β = 0.41, where the valve never impacts, it says so in one line and exits 0.
#[test]
fn impact_cycles_defaults_find_a_start_or_say_there_is_none() {
    let o = prv(&[
        "impact-cycles",
        "--zeta",
        "0.39",
        "--beta",
        "12",
        "--max-seconds",
        "20",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let q0 = v["start_q"].as_f64().unwrap();
    assert!(q0 != 5.0, "{q0}");
    let pts = v["families"][0]["points"].as_array().unwrap();
    assert!(pts
        .iter()
        .any(|p| p["stable"] == true && p["physical"] == true && p["impacts"] == 1));
    let o = prv(&["impact-cycles", "--zeta", "0.39", "--beta", "0.41"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(text.lines().count(), 1, "{text}");
    assert!(text.starts_with("no impacting orbit found for ζ = 0.39, β = 0.41"));
}

/// `prv impact-cycles` with a plastic seat at β = 12 for q in [0.3, 0.7]: a short run with a
/// seated family (used by the seated-family and the `--max-seconds` tests).
const PLASTIC_SEAT_IMPACT_CYCLES: [&str; 19] = [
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

#[test]
fn impact_cycles_plastic_seat_reports_a_seated_family() {
    let o = prv(&PLASTIC_SEAT_IMPACT_CYCLES);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["restitution"].as_f64(), Some(0.0));
    let fam = &v["families"][0];
    assert_eq!(fam["seated"], true);
    assert_eq!(fam["impacts"].as_u64(), Some(1));
    let pts = fam["points"].as_array().unwrap();
    assert!(pts.len() > 5);
    for p in pts {
        assert_eq!(p["seated"], true);
        assert!(p["seated_duration"].as_f64().unwrap() > 0.0);
        assert!(p["impact_velocities"][0].as_f64().unwrap() < 0.0);
        assert_eq!(p["stable"], true);
    }
    let bad = prv(&[
        "impact-cycles",
        "--zeta",
        "0.39",
        "--beta",
        "12",
        "--restitution",
        "1.5",
    ]);
    assert_one_line_error(&bad, "restitution");
    let bad = prv(&[
        "impact-cycles",
        "--zeta",
        "0.39",
        "--beta",
        "12",
        "--stick-velocity",
        "-1",
    ]);
    assert_one_line_error(&bad, "--stick-velocity");
}

#[test]
fn bistability_json_and_csv_report_the_beta_12_range_from_hopf_to_crisis() {
    let o = prv(&[
        "bistability",
        "--zeta",
        "0.39",
        "--beta",
        "12",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let r = &v["ranges"][0];
    assert_eq!(r["lower"].as_str(), Some("hopf"));
    assert_eq!(r["upper"].as_str(), Some("boundary_crisis"));
    let (lo, hi) = (r["q_min"].as_f64().unwrap(), r["q_max"].as_f64().unwrap());
    assert!(
        (lo - 4.5244).abs() < 1e-4 && hi > 5.8 && hi < 6.0,
        "{lo} {hi}"
    );
    let kinds: Vec<&str> = r["attractors"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["kind"].as_str().unwrap())
        .collect();
    assert_eq!(kinds, ["stable_equilibrium", "impacting_attractor"]);
    let c = prv(&[
        "bistability",
        "--zeta",
        "0.39",
        "--beta",
        "12",
        "--format",
        "csv",
    ]);
    assert!(c.status.success());
    let text = String::from_utf8(c.stdout).unwrap();
    assert!(
        text.lines().count() == 2 && text.contains("boundary_crisis"),
        "{text}"
    );
    let bad = prv(&["bistability", "--zeta", "0.39", "--beta", "0"]);
    assert_one_line_error(&bad, "beta");
}

#[test]
fn pipe_cycles_reports_the_fold_near_the_subcritical_hopf_point() {
    let dir = scratch("pipe-cycles");
    let o = prv(&[
        "pipe-cycles",
        "--q",
        "10",
        "--tau",
        "0.25",
        "--zeta",
        "0.39",
        "--phi",
        "48.2",
        "--max-steps",
        "40",
        "--format",
        "json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((v["hopf"]["beta"].as_f64().unwrap() - 7.800_618_122_9).abs() < 1e-8);
    assert_eq!(v["hopf"]["kind"], "subcritical");
    let fold = v["folds"][0]["beta"].as_f64().unwrap();
    assert!(fold < 7.8006 && fold > 7.79, "{fold}");
    let p = &v["points"][3];
    for k in [
        "beta",
        "period",
        "y1_min",
        "y1_max",
        "trivial_multiplier_error",
    ] {
        assert!(p[k].as_f64().unwrap().is_finite(), "{k}");
    }
    assert!(p["stable"].is_boolean() && p["multipliers"].is_array());
    for ext in ["json", "png", "svg"] {
        assert!(dir
            .join(format!("pipe_cycles_q_10_tau_0.25.{ext}"))
            .exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pipe_cycles_rejects_a_negative_stiffness_in_one_line() {
    let o = prv(&[&["pipe-cycles"], FIG10_Q3, &["--stiffness", "-5"]].concat());
    assert_one_line_error(&o, "stiffness");
}

#[test]
fn pipe_boundaries_writes_its_files_and_agrees_with_the_roots() {
    let dir = scratch("pipe-boundaries");
    let o = prv(&[
        "pipe-boundaries",
        "--zeta",
        "0.39",
        "--phi",
        "48.2",
        "--tau",
        "0,0.25",
        "--q",
        "3:10:3",
        "--beta",
        "0.2:100:40",
        "--format",
        "json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let files = v["files"].as_array().unwrap();
    assert_eq!(files.len(), 4);
    for f in files {
        assert!(std::path::Path::new(f.as_str().unwrap()).exists(), "{f}");
    }
    assert!(v["max_relative_difference"].as_f64().unwrap() < 1e-8);
    assert_eq!(v["unmatched"].as_u64(), Some(0));
    let delays = v["delays"].as_array().unwrap();
    assert_eq!(delays.len(), 2);
    for p in v["points"].as_array().unwrap() {
        assert_ne!(p["count_below"], p["count_above"], "{p}");
    }
    let csv = std::fs::read_to_string(files[0].as_str().unwrap()).unwrap();
    assert!(csv.starts_with("tau,q,branch,omega,beta_eq56,beta_from_roots"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pipe_boundaries_rejects_bad_input_in_one_line() {
    for (args, needle) in [
        (vec!["--tau", "0.1,-1"], "tau"),
        (vec!["--tau", "0.1,x"], "--tau"),
        (vec!["--q", "0:10:5"], "q"),
        (vec!["--beta", "5:1:10"], "--beta"),
        (vec!["--nodes", "1"], "nodes"),
    ] {
        let mut all = vec!["pipe-boundaries", "--zeta", "0.39", "--phi", "48.2"];
        all.extend(args);
        assert_one_line_error(&prv(&all), needle);
    }
    let o = prv(&["pipe-boundaries", "--zeta", "0.39", "--phi", "-1"]);
    assert_one_line_error(&o, "phi");
}

/// `--delta` with a valve is applied to the valve itself: `convert` shows the set pressure δ p0,
/// and every part of `verdict` (the point, ζ_min, the SI margins) is at that δ.
#[test]
fn delta_with_a_valve_is_applied_to_everything() {
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/valve.toml");
    let c = json_of(&prv(&[
        "--delta", "5", "convert", "--config", example, "--format", "json",
    ]));
    assert_eq!(c["dimensionless"]["delta"].as_f64(), Some(5.0));
    let p0 = 1.0e5; // the example's ambient pressure
    assert!((c["valve"]["set_pressure_pa"].as_f64().unwrap() - 5.0 * p0).abs() < 1e-6);
    assert!(c["meaning"]["zeta"]
        .as_str()
        .unwrap()
        .contains("damping ratio"));
    let v = json_of(&prv(&[
        "--delta", "5", "verdict", "--config", example, "--t-run", "300", "--format", "json",
    ]));
    assert_eq!(v["dimensionless"]["delta"].as_f64(), Some(5.0));
    assert_eq!(v["zeta_min"], v["si"]["minimal_damping_ratio"]);
    let d = &v["assessment"]["definitions"][1];
    assert_eq!(
        (d["key"].as_str(), d["value"].as_f64()),
        (Some("delta"), Some(5.0))
    );
}

/// `prv verdict --format json` prints what the library gives with its default options
/// (`prv_analysis::valve_verdict`, whose verdict is `prv_analysis::verdict` at the valve's point),
/// for the built-in valve and for examples/valve.toml: the CLI only parses, calls and prints.
#[test]
fn verdict_json_is_the_library_verdict_with_default_options() {
    use prv_analysis::{valve_verdict, NoProgress, VerdictOptions};
    use prv_model::PhysicalValve;
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/valve.toml");
    let cases = [
        (None, PhysicalValve::example()),
        (
            Some(example),
            PhysicalValve::from_file(std::path::Path::new(example)).unwrap(),
        ),
    ];
    for (config, valve) in cases {
        let mut args = vec!["verdict", "--format", "json"];
        args.extend(config.map(|c| ["--config", c]).into_iter().flatten());
        let cli = json_of(&prv(&args));
        // the valves' restitution is the default one, so their options are the defaults
        let opts = VerdictOptions::default();
        assert_eq!(VerdictOptions::for_valve(&valve), opts);
        let r = valve_verdict(&valve, &opts, &NoProgress).unwrap();
        let lib = serde_json::to_value(&r).unwrap();
        let v = &lib["verdict"];
        for key in ["safe", "reasons", "linearly_stable", "zeta_min"] {
            assert_eq!(cli[key], v[key], "{key}");
        }
        for key in ["zeta", "delta", "beta", "q"] {
            assert_eq!(cli["dimensionless"][key], v[key], "{key}");
        }
        for key in ["settled", "y1_min", "y1_max", "impacts", "period"] {
            assert_eq!(cli["emergency_opening"][key], v["emergency"][key], "{key}");
        }
        assert_eq!(cli["si"]["minimal_damping_ratio"], lib["si"]["zeta_min"]);
        assert_eq!(
            cli["si"]["stable_vessel_volume_at_least_m3"],
            lib["si"]["volume_stable_above"]
        );
        assert_eq!(
            cli["large_vessel_check"]["beta"],
            lib["large_vessel"]["beta"]
        );
        assert_eq!(
            cli["pipe_lengths"]["searched_to_m"],
            lib["pipe"]["searched_to"]
        );
    }
}

// `--max-seconds` on the continuation commands: the continuation observer stops the branch, the
// command still succeeds with valid JSON that says it was stopped, with fewer points than the
// full run.

#[test]
fn cycles_max_seconds_returns_the_branch_so_far() {
    let dir = scratch("budget-cycles");
    let dir = dir.to_string_lossy();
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
    let args = PLASTIC_SEAT_IMPACT_CYCLES;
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
