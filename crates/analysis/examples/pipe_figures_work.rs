//! The work of the report's pipe stability figures alone (BENCHMARKS.md, "Figs 8 and 9
//! cheaper"): `cargo run --release -p prv-analysis --example pipe_figures_work -- WHAT` with
//! WHAT one of `fig8-every` (a spectrum at every cell of the three Fig 8 panels), `fig8-filled`
//! (filled between the closed-form boundaries, as the report does) or `fig9` (the Fig 9
//! boundaries and region counts); prints the unstable-root counts of each panel and the number
//! of spectra. Time it with `RAYON_NUM_THREADS=1 /usr/bin/time -f "user %U"`.

use prv_analysis::pipe::{pipe_chart, PipeCase, PipeChartGrid, PipeChartPoint};
use prv_analysis::pipe_boundaries::pipe_boundaries_in_q;
use prv_analysis::pipe_chart_regions::pipe_chart_by_regions;
use prv_analysis::{Axis, GridSpan, PaperFigurePlan};
use prv_continuation::delay::hopf::HopfOptions;
use prv_continuation::delay::roots::RootOptions;
use prv_model::valve::point::PipeValues;
use prv_model::{PipePoint, ValvePoint};
use std::collections::BTreeMap;

const DELTA: f64 = 3.0;

fn axis(span: &GridSpan, log: bool) -> Axis {
    Axis::new("axis", span.min, span.max, span.points, log).expect("plan axis")
}

fn histogram(points: &[PipeChartPoint]) -> BTreeMap<String, usize> {
    let mut h = BTreeMap::new();
    for p in points {
        *h.entry(format!("{:?}", p.roots)).or_default() += 1;
    }
    h
}

fn main() {
    let what = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "fig8-filled".into());
    let plan = PaperFigurePlan::default();
    let roots = RootOptions {
        nodes: plan.spectrum_nodes,
        ..RootOptions::default()
    };
    match what.as_str() {
        "fig8-every" | "fig8-filled" => {
            for &q in &plan.fig8_q_values {
                let grid = PipeChartGrid {
                    case: PipeCase {
                        q,
                        zeta: plan.zeta,
                        phi: plan.phi,
                        delta: DELTA,
                    },
                    tau: axis(&plan.fig8_tau, false),
                    beta: axis(&plan.fig8_beta, false),
                };
                let (points, spectra) = if what == "fig8-every" {
                    let p = pipe_chart(&grid, &roots).expect("chart");
                    let n = p.len();
                    (p, n)
                } else {
                    let f = pipe_chart_by_regions(&grid, &roots).expect("chart");
                    (f.points, f.spectra)
                };
                println!("q = {q}: {spectra} spectra, {:?}", histogram(&points));
            }
        }
        "fig9" => {
            let point = PipePoint::new(
                ValvePoint::from_vector([plan.zeta, DELTA, plan.fig9_beta.min, plan.fig9_q.min])
                    .expect("valve point"),
                PipeValues {
                    tau: 0.0,
                    phi: plan.phi,
                    stiffness: None,
                },
            )
            .expect("pipe point");
            let opts = HopfOptions {
                roots,
                ..HopfOptions::default()
            };
            let (q, beta) = (axis(&plan.fig9_q, false), axis(&plan.fig9_beta, true));
            let r = pipe_boundaries_in_q(&point, &plan.fig9_taus, &q, &beta, &opts)
                .expect("boundaries");
            for d in &r.delays {
                println!(
                    "tau = {}: {} boundary points, {} regions",
                    d.tau,
                    d.points.len(),
                    d.regions.len()
                );
            }
        }
        other => {
            eprintln!("unknown figure {other}: fig8-every, fig8-filled or fig9");
            std::process::exit(2);
        }
    }
}
