//! The default table output of the headline commands with the paper's values (issue 15):
//! each page is at most 60 lines, has no flattened JSON key (`name[0].field`), no number with
//! more than 7 significant digits, and names every special point of the command's own JSON
//! output (checked against that JSON, not only against a file); and the exact text is held by
//! golden files in `tests/golden/`.
//!
//! Regenerate the golden files after an intended change of the output with
//! `PRV_BLESS=1 cargo test --release -p prv-cli --test golden` and review the diff.
mod common;
use common::Scratch;

use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

fn prv(args: &[String]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_prv"))
        .args(args)
        .output()
        .expect("the prv binary runs")
}

/// A scratch folder of its own for one test, removed when the test ends.
fn scratch(name: &str) -> Scratch {
    Scratch::new("golden", name, false)
}

fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(|s| s.to_string()).collect()
}

fn stdout_of(o: &Output) -> String {
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout.clone()).expect("UTF-8 on stdout")
}

/// The table (default format) and the JSON of one command, run side by side.
fn table_and_json(args: &[&str]) -> (String, Value) {
    let table_args = strings(args);
    let mut json_args = strings(&["--format", "json"]);
    json_args.extend(strings(args));
    let (table, json) = std::thread::scope(|s| {
        let t = s.spawn(|| prv(&table_args));
        let j = prv(&json_args);
        (t.join().expect("the table run"), j)
    });
    let v = serde_json::from_str(&stdout_of(&json)).expect("valid JSON on stdout");
    (stdout_of(&table), v)
}

/// The numbers written in `text` (sign, digits, fraction, exponent), as written.
fn number_tokens(text: &str) -> Vec<String> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if !starts {
            i += 1;
            continue;
        }
        let from = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
        let mut j = i;
        while j < b.len() && (b[j].is_ascii_digit() || b[j] == b'.') {
            j += 1;
        }
        if j + 1 < b.len()
            && b[j] == b'e'
            && (b[j + 1].is_ascii_digit()
                || (b[j + 1] == b'-' && j + 2 < b.len() && b[j + 2].is_ascii_digit()))
        {
            j += 2;
            while j < b.len() && b[j].is_ascii_digit() {
                j += 1;
            }
        }
        out.push(text[from..j].trim_end_matches('.').to_string());
        i = j;
    }
    out
}

/// Significant digits of a written number (`0.0012346` → 5, `3.2959e-4` → 5, `12` → 2).
fn significant_digits(token: &str) -> usize {
    let mantissa = token
        .trim_start_matches('-')
        .split('e')
        .next()
        .unwrap_or("");
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    let digits = digits.trim_start_matches('0');
    if mantissa.contains('.') {
        digits.len()
    } else {
        digits.trim_end_matches('0').len().max(1)
    }
}

/// A flattened JSON key: `name[0]` or `name.field` where `field` is not a file extension.
fn flattened_keys(text: &str) -> Vec<String> {
    const EXTENSIONS: [&str; 7] = ["csv", "json", "png", "svg", "html", "jsonl", "toml"];
    text.split(|c: char| c.is_whitespace() || c == ',' || c == '(' || c == ')')
        .filter(|w| {
            let indexed = w.contains("[0]") || w.contains("].");
            let dotted = w.split_once('.').is_some_and(|(a, b)| {
                a.chars().next().is_some_and(|c| c.is_ascii_lowercase())
                    && a.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                    && b.chars().next().is_some_and(|c| c.is_ascii_lowercase())
                    && b.chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.')
                    && !b.ends_with('.')
                    && !EXTENSIONS.iter().any(|e| w.ends_with(&format!(".{e}")))
            });
            indexed || dotted
        })
        .map(str::to_string)
        .collect()
}

/// The three acceptance properties of a page against its command's JSON: at most 60 lines, no
/// flattened key, no number with more than 7 significant digits, and each special point
/// `(kind, value)` named: some number in the text within 1e-4 relative of the value and the
/// kind's word in the text.
fn assert_designed(name: &str, text: &str, specials: &[(&str, f64)]) {
    assert_designed_to(name, text, specials, 1e-4);
}

/// [`assert_designed`] with the special points' values found to `rel` relative (5e-4 for a page
/// that prints 4 significant digits).
fn assert_designed_to(name: &str, text: &str, specials: &[(&str, f64)], rel: f64) {
    let lines = text.lines().count();
    assert!(lines <= 60, "{name}: {lines} lines\n{text}");
    let flat = flattened_keys(text);
    assert!(flat.is_empty(), "{name}: flattened keys {flat:?}\n{text}");
    let tokens = number_tokens(text);
    for t in &tokens {
        assert!(
            significant_digits(t) <= 7,
            "{name}: {t} has more than 7 significant digits\n{text}"
        );
    }
    let values: Vec<f64> = tokens.iter().filter_map(|t| t.parse().ok()).collect();
    assert!(!specials.is_empty(), "{name}: no special point to look for");
    for &(kind, x) in specials {
        let named = values
            .iter()
            .any(|v| (v - x).abs() <= rel * x.abs().max(1e-12));
        assert!(named, "{name}: {kind} at {x} not in the table\n{text}");
        assert!(
            text.contains(kind),
            "{name}: the word `{kind}` is missing\n{text}"
        );
    }
}

/// `text` with the scratch folder written as `<OUT>`, compared with `tests/golden/NAME.txt`
/// (written instead when `PRV_BLESS` is set).
fn assert_golden(name: &str, text: &str, out: &Path) {
    let normal = text.replace(&out.display().to_string(), "<OUT>");
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("{name}.txt"));
    if std::env::var_os("PRV_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &normal).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (regenerate with PRV_BLESS=1 cargo test --release -p prv-cli --test golden)",
            path.display()
        )
    });
    assert_eq!(
        normal,
        expected,
        "{name}: the table differs from {} (PRV_BLESS=1 regenerates it)",
        path.display()
    );
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().filter_map(Value::as_f64).collect())
        .unwrap_or_default()
}

fn at(v: &Value, key: &str) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().filter_map(|x| x[key].as_f64()).collect())
        .unwrap_or_default()
}

#[test]
fn cycles_page() {
    let out = scratch("cycles");
    let o = out.display().to_string();
    let args = ["cycles", "--zeta", "0.39", "--beta", "12", "--out", &o];
    let text = stdout_of(&prv(&strings(&args)));
    // the table run wrote the JSON that --format json prints
    let json_file = out.join("cycles_zeta_0.39_beta_12.json");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&json_file).unwrap()).unwrap();
    let mut specials = vec![("Hopf", v["hopf"]["q"].as_f64().unwrap())];
    specials.extend(at(&v["folds"], "q").into_iter().map(|q| ("fold", q)));
    specials.extend(at(&v["grazing"], "q").into_iter().map(|q| ("grazing", q)));
    assert!(specials.len() >= 2, "the paper's case has a grazing point");
    assert_designed("cycles", &text, &specials);
    assert!(text.contains(&json_file.display().to_string()));
    assert_golden("cycles", &text, &out);
}

#[test]
fn hopf_and_bautin_line_pages() {
    let (text, v) = table_and_json(&["hopf", "--zeta", "0.39", "--beta", "12"]);
    let specials: Vec<(&str, f64)> = at(&v, "q").into_iter().map(|q| ("Hopf", q)).collect();
    assert_designed("hopf", &text, &specials);
    assert!(text.contains("subcritical"));
    assert_golden("hopf", &text, Path::new("<none>"));
    let out = scratch("bautin-line");
    let o = out.display().to_string();
    let (text, v) = table_and_json(&[
        "bautin-line",
        "--zeta-min",
        "0.3",
        "--zeta-max",
        "0.5",
        "--out",
        &o,
    ]);
    let points = v.as_array().unwrap();
    let ends = [&points[0], &points[points.len() - 1]];
    let specials: Vec<(&str, f64)> = ends
        .iter()
        .flat_map(|p| {
            [
                ("ζ", p["zeta"].as_f64().unwrap()),
                ("β", p["beta"].as_f64().unwrap()),
            ]
        })
        .collect();
    assert_designed("bautin-line", &text, &specials);
    assert!(text.contains(&format!("{} points →", points.len())));
    assert_golden("bautin_line", &text, &out);
}

#[test]
fn sweep_page() {
    let out = scratch("sweep");
    let o = out.display().to_string();
    let args = [
        "sweep", "--zeta", "0.39", "--beta", "12", "--q-min", "4", "--q-max", "6.4", "--out", &o,
    ];
    let text = stdout_of(&prv(&strings(&args)));
    let v: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("sweep_zeta_0.39_beta_12.json")).unwrap(),
    )
    .unwrap();
    let mut specials: Vec<(&str, f64)> = at(&v["hopf"], "q")
        .into_iter()
        .map(|q| ("Hopf", q))
        .collect();
    for b in v["bistable"].as_array().unwrap() {
        specials.push(("bistable", b["q_min"].as_f64().unwrap()));
        specials.push(("bistable", b["q_max"].as_f64().unwrap()));
    }
    for key in ["grazing_up", "grazing_down"] {
        if let Some(q) = v[key]["q"].as_f64() {
            specials.push(("grazing", q));
        }
    }
    assert_designed("sweep", &text, &specials);
    assert_golden("sweep", &text, &out);
}

#[test]
fn bistability_page() {
    let (text, v) = table_and_json(&["bistability", "--zeta", "0.39", "--beta", "12"]);
    let mut specials: Vec<(&str, f64)> = numbers(&v["hopf_q"])
        .into_iter()
        .map(|q| ("Hopf", q))
        .collect();
    specials.extend(
        numbers(&v["folds_of_cycles"])
            .into_iter()
            .map(|q| ("fold", q)),
    );
    specials.extend(
        numbers(&v["grazing_of_cycles"])
            .into_iter()
            .map(|q| ("grazing", q)),
    );
    specials.extend(at(&v["crises"], "q").into_iter().map(|q| ("crisis", q)));
    for r in v["ranges"].as_array().unwrap() {
        specials.push(("Bistable", r["q_min"].as_f64().unwrap()));
        specials.push(("Bistable", r["q_max"].as_f64().unwrap()));
    }
    assert_designed("bistability", &text, &specials);
    assert_golden("bistability", &text, Path::new("<none>"));
}

#[test]
fn impact_cycles_page() {
    let (text, v) = table_and_json(&[
        "impact-cycles",
        "--zeta",
        "0.39",
        "--beta",
        "6",
        "--doublings",
        "0",
    ]);
    let mut specials: Vec<(&str, f64)> = numbers(&v["hopf_q"])
        .into_iter()
        .map(|q| ("Hopf", q))
        .collect();
    for f in v["families"].as_array().unwrap() {
        for s in f["special"].as_array().unwrap() {
            let kind = match s["kind"].as_str().unwrap() {
                "period_doubling" => "period doubling",
                "zero_impact_velocity" => "zero impact velocity",
                other => other,
            };
            specials.push((kind, s["q"].as_f64().unwrap()));
        }
    }
    for b in v["bistable"].as_array().unwrap() {
        specials.push(("bistable", b["q_min"].as_f64().unwrap()));
        specials.push(("bistable", b["q_max"].as_f64().unwrap()));
    }
    assert_designed("impact-cycles", &text, &specials);
    assert_golden("impact_cycles", &text, Path::new("<none>"));
}

#[test]
fn verdict_page() {
    let (text, v) = table_and_json(&["verdict", "--t-run", "300"]);
    let si = &v["si"];
    let mut specials = vec![
        ("ζ_min", v["zeta_min"].as_f64().unwrap()),
        ("damping", si["minimal_damping_n_s_per_m"].as_f64().unwrap()),
        (
            "vessel volume",
            si["stable_vessel_volume_at_least_m3"].as_f64().unwrap(),
        ),
    ];
    for r in v["pipe_lengths"]["stable_length_ranges_m"]
        .as_array()
        .unwrap()
    {
        specials.push(("pipe length", r["from"].as_f64().unwrap()));
        specials.push(("pipe length", r["to"].as_f64().unwrap()));
    }
    for key in ["q_min", "q_max"] {
        for q in at(&v["bistable_ranges"], key) {
            specials.push(("attractor", q));
        }
    }
    assert_designed_to("verdict", &text, &specials, 5e-4);
    assert!(text.starts_with("Verdict: "), "{text}");
    assert_golden("verdict", &text, Path::new("<none>"));
}

#[test]
fn report_page() {
    let out = scratch("report");
    let o = out.display().to_string();
    let text = stdout_of(&prv(&strings(&[
        "report",
        "--out",
        &o,
        "--t-run",
        "300",
        "--map-points",
        "4",
    ])));
    // the table run wrote what --format json prints beside the page
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let mut specials: Vec<(&str, f64)> = Vec::new();
    for c in v["paper_cases"].as_array().unwrap() {
        specials.push(("β", c["beta"].as_f64().unwrap()));
        specials.extend(numbers(&c["hopf_q"]).into_iter().map(|q| ("Hopf", q)));
        for r in c["bistable_from_continuation"].as_array().unwrap() {
            specials.push(("continuation", r["q_min"].as_f64().unwrap()));
            specials.push(("continuation", r["q_max"].as_f64().unwrap()));
        }
        for r in c["bistable"].as_array().unwrap() {
            specials.push(("sweeps", r["q_min"].as_f64().unwrap()));
            specials.push(("sweeps", r["q_max"].as_f64().unwrap()));
        }
        if let Some(g) = c["grazing_up"].as_f64() {
            specials.push(("grazing", g));
        }
    }
    for c in v["fig10_cases"].as_array().unwrap() {
        specials.push(("Hopf", c["hopf_beta"].as_f64().unwrap()));
        specials.extend(numbers(&c["folds"]).into_iter().map(|b| ("folds", b)));
        specials.extend(numbers(&c["grazing"]).into_iter().map(|b| ("grazing", b)));
    }
    assert_designed("report", &text, &specials);
    assert!(text.contains(&out.join("report.html").display().to_string()));
    assert_golden("report", &text, &out);
}

#[test]
fn the_checks_themselves() {
    assert_eq!(
        number_tokens("q = 4.5244, l1 = 3.2959e-4; -0.5 and x_2 100."),
        ["4.5244", "3.2959e-4", "-0.5", "100"]
    );
    assert_eq!(significant_digits("0.0012346"), 5);
    assert_eq!(significant_digits("3.2959e-4"), 5);
    assert_eq!(significant_digits("12"), 2);
    assert_eq!(significant_digits("4.524446629445667"), 16);
    assert_eq!(
        flattened_keys("families[0].points q [-] cycles.json y1.max e.g."),
        ["families[0].points", "y1.max"]
    );
}

#[test]
fn empty_results_are_one_line_and_csv_keeps_its_header() {
    let o = prv(&strings(&["hopf", "--zeta", "0.1", "--beta", "6"]));
    assert_eq!(
        stdout_of(&o),
        "no Hopf point for q in [0.1, 20] at ζ = 0.1, β = 6, δ = 3\n"
    );
    let o = prv(&strings(&[
        "--format", "csv", "hopf", "--zeta", "0.1", "--beta", "6",
    ]));
    assert_eq!(stdout_of(&o), "amplitude_coefficient,kind,l1,omega,q\n");
    // the header is that of a non-empty result
    let o = prv(&strings(&[
        "--format", "csv", "hopf", "--zeta", "0.39", "--beta", "12",
    ]));
    let text = stdout_of(&o);
    assert_eq!(
        text.lines().next(),
        Some("amplitude_coefficient,kind,l1,omega,q")
    );
}
