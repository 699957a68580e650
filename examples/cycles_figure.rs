//! Cycle branches of the valve at ζ = 0.39, δ = 3 for β = 12, 6 and 0.40785 (NTST = 50, NCOL = 4):
//! y1 min/max against q (stable solid, unstable dashed; ○ fold of cycles, □ grazing, △ Hopf),
//! written as SVG to `docs/figures/`, with the CPU time per branch (median of 5 runs).
//!
//! `cargo run --release --example cycles_figure`

use prv_analysis::cycles::{valve_cycles, CyclesOptions, CyclesReport};
use std::fmt::Write;

/// CPU time of this thread in seconds (`/proc/thread-self/schedstat`, first field, ns).
fn cpu_time() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

fn svg(r: &CyclesReport, title: &str) -> String {
    let (w, h, ml, mr, mt, mb) = (640.0, 420.0, 60.0, 20.0, 40.0, 50.0);
    let qs = r.points.iter().map(|p| p.q);
    let (q0, q1) = qs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
        (a.min(q), b.max(q))
    });
    let (y0, y1) = r
        .points
        .iter()
        .fold((0.0_f64, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.y1_min), b.max(p.y1_max))
        });
    let (q0, q1) = (q0 - 0.02 * (q1 - q0), q1 + 0.02 * (q1 - q0));
    let (y0, y1) = (y0 - 0.05 * (y1 - y0), y1 + 0.05 * (y1 - y0));
    let sx = |q: f64| ml + (q - q0) / (q1 - q0) * (w - ml - mr);
    let sy = |y: f64| h - mb - (y - y0) / (y1 - y0) * (h - mt - mb);
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">
<rect width="100%" height="100%" fill="white"/>
<text x="{}" y="22" text-anchor="middle" font-size="14">{title}</text>
<rect x="{ml}" y="{mt}" width="{}" height="{}" fill="none" stroke="black"/>
"#,
        w / 2.0,
        w - ml - mr,
        h - mt - mb
    );
    for k in 0..=5 {
        let q = q0 + (q1 - q0) * k as f64 / 5.0;
        let y = y0 + (y1 - y0) * k as f64 / 5.0;
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{q:.2}</text><text x="{:.1}" y="{:.1}" text-anchor="end">{y:.2}</text>"#,
            sx(q),
            h - mb + 16.0,
            ml - 6.0,
            sy(y) + 4.0
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">q</text><text x="16" y="{:.1}" transform="rotate(-90 16 {:.1})" text-anchor="middle">y1 min / max</text>"#,
        (ml + w - mr) / 2.0,
        h - 12.0,
        (mt + h - mb) / 2.0,
        (mt + h - mb) / 2.0
    );
    // the seat y1 = 0
    let _ = writeln!(
        s,
        r##"<line x1="{ml}" x2="{}" y1="{:.1}" y2="{:.1}" stroke="#999" stroke-width="0.8"/>"##,
        w - mr,
        sy(0.0),
        sy(0.0)
    );
    for pair in r.points.windows(2) {
        let dash = if pair[0].stable && pair[1].stable {
            ""
        } else {
            r#" stroke-dasharray="5,4""#
        };
        for (a, b) in [
            (pair[0].y1_min, pair[1].y1_min),
            (pair[0].y1_max, pair[1].y1_max),
        ] {
            let _ = writeln!(
                s,
                r##"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="#1f4e9c" stroke-width="1.6"{dash}/>"##,
                sx(pair[0].q),
                sy(a),
                sx(pair[1].q),
                sy(b)
            );
        }
    }
    for f in &r.folds {
        for y in [f.y1_min, f.y1_max] {
            let _ = writeln!(
                s,
                r##"<circle cx="{:.2}" cy="{:.2}" r="5" fill="none" stroke="#c0392b" stroke-width="1.5"/>"##,
                sx(f.q),
                sy(y)
            );
        }
    }
    for g in &r.grazing {
        let _ = writeln!(
            s,
            r##"<rect x="{:.2}" y="{:.2}" width="9" height="9" fill="none" stroke="#27ae60" stroke-width="1.5"/>"##,
            sx(g.q) - 4.5,
            sy(0.0) - 4.5
        );
    }
    if let Some(p) = r.points.first() {
        let (x, y) = (sx(r.hopf.q), sy(0.5 * (p.y1_min + p.y1_max)));
        let _ = writeln!(
            s,
            r##"<path d="M {:.2} {:.2} L {:.2} {:.2} L {:.2} {:.2} Z" fill="none" stroke="black"/>"##,
            x,
            y - 6.0,
            x - 5.0,
            y + 4.0,
            x + 5.0,
            y + 4.0
        );
    }
    s.push_str("</svg>\n");
    s
}

fn main() {
    for (beta, near, name) in [
        (12.0, 4.52, "12"),
        (6.0, 8.11, "6"),
        (0.40785, 5.0, "0.40785"),
    ] {
        let o = CyclesOptions {
            beta,
            hopf_near: Some(near),
            ..Default::default()
        };
        let mut times = Vec::new();
        let mut report = None;
        for _ in 0..5 {
            let t0 = cpu_time();
            let r = valve_cycles(&o).expect("cycle branch");
            times.push(cpu_time() - t0);
            report = Some(r);
        }
        times.sort_by(f64::total_cmp);
        let r = report.expect("ran");
        let title = format!("valve cycles, ζ = 0.39, δ = 3, β = {name} (NTST 50, NCOL 4)");
        let path = format!("docs/figures/cycles_beta{name}.svg");
        std::fs::write(&path, svg(&r, &title)).expect("write figure");
        println!(
            "β = {name}: Hopf q = {:.10} (l1 = {:.3e}); {} points; folds {:?}; grazing {:?}; CPU {:.4} s (median of 5, min {:.4} s); {}",
            r.hopf.q,
            r.hopf.l1,
            r.points.len(),
            r.folds.iter().map(|f| f.q).collect::<Vec<_>>(),
            r.grazing.iter().map(|g| g.q).collect::<Vec<_>>(),
            times[2],
            times[0],
            path
        );
    }
}
