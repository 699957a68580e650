//! Prints both sweeps of a bifurcation diagram at ζ = 0.39, δ = 3 as a table (the numbers quoted
//! in the README and the commit messages):
//! `cargo run --release -p prv-analysis --example sweep_table -- BETA Q_MIN Q_MAX`.

use prv_analysis::*;
use prv_model::ValvePoint;
use std::time::Instant;
fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (beta, qmin, qmax) = (args[0], args[1], args[2]);
    let o = SweepOptions {
        q_min: qmin,
        q_max: qmax,
        ..Default::default()
    };
    let t = Instant::now();
    let s = match sweep(
        &ValvePoint::from_vector([0.39, 3.0, beta, 1.0]).unwrap(),
        &o,
        &NoProgress,
    ) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    eprintln!("time {:?}", t.elapsed());
    println!("hopf {:?}", s.hopf);
    for (u, d) in s.up.iter().zip(&s.down) {
        let f = |p: &SweepPoint| match &p.steady {
            Some(x) => format!(
                "{:>11} {} {:.4} {:.4} imp{:>3} st{:>6} {:?}",
                x.class.name(),
                x.settled as u8,
                x.y1_min,
                x.y1_max,
                x.impacts,
                x.stats.steps,
                x.trend
            ),
            None => format!("ERR {:?}", p.error),
        };
        println!("{:.2} | {} | {}", u.q, f(u), f(d));
    }
    println!(
        "bistable {:?}",
        s.bistable
            .iter()
            .map(|b| (b.q_min, b.q_max))
            .collect::<Vec<_>>()
    );
    println!("grazing {:?} {:?}", s.grazing_up, s.grazing_down);
}
