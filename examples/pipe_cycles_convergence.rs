//! The S-model's convergence to the DDAE at the Fig 10 case (τ = 0.25, ζ = 0.39, φ = 48.2,
//! δ = 3): β_cr, ω and l1 of the first Hopf point in β and, at q = 10, the β of the fold of
//! cycles near it (NTST = 50, NCOL = 4), for S = 10, 100, 1000 and the DDAE, as the markdown
//! table of `docs/pipe_cycles.md`.
//!
//! `cargo run --release --example pipe_cycles_convergence`

use prv_analysis::pipe::PipeCase;
use prv_analysis::pipe_cycles::{convergence_in_stiffness, PipeCycleOptions};

fn main() {
    for q in [3.0, 10.0] {
        let case = PipeCase {
            q,
            zeta: 0.39,
            phi: 48.2,
            delta: 3.0,
        };
        let o = PipeCycleOptions {
            max_steps: 30,
            ..Default::default()
        };
        let rows = convergence_in_stiffness(&case, &o, &[10.0, 100.0, 1000.0])
            .unwrap_or_else(|e| panic!("q = {q}: {e}"));
        let limit = rows.last().expect("the DDAE row").clone();
        println!("\nq = {q}\n");
        println!("| model | β_cr | ω | l1 | fold β | S·Δβ_cr | S·Δω | S·Δl1 | S·Δfold |");
        println!("|---|---|---|---|---|---|---|---|---|");
        for r in &rows {
            let name = r
                .stiffness
                .map_or("DDAE".to_string(), |s| format!("S = {s}"));
            let fold = r.fold_beta.map_or("–".to_string(), |b| format!("{b:.10}"));
            let scaled = |x: f64, y: f64| match r.stiffness {
                Some(s) => format!("{:.4e}", s * (x - y)),
                None => "–".into(),
            };
            let sf = match (r.fold_beta, limit.fold_beta) {
                (Some(a), Some(b)) => scaled(a, b),
                _ => "–".into(),
            };
            println!(
                "| {name} | {:.10} | {:.10} | {:.6e} | {fold} | {} | {} | {} | {sf} |",
                r.beta_cr,
                r.omega,
                r.l1,
                scaled(r.beta_cr, limit.beta_cr),
                scaled(r.omega, limit.omega),
                scaled(r.l1, limit.l1),
            );
        }
    }
}
