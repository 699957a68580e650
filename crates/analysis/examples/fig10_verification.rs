//! One Fig 10 branch with the report's verification options (NTST 100, tolerance 1e-6, folds
//! relocated up to 400 intervals), with `ROUNDS` refinement rounds of the failing cycles (the
//! first raising the degree to 7; 0: the cycles are checked, not refined), for CPU measurements:
//!
//! ```text
//! RAYON_NUM_THREADS=1 /usr/bin/time -f "%U s" \
//!     target/release/examples/fig10_verification Q ROUNDS
//! ```

use prv_analysis::pipe::PipeCase;
use prv_analysis::pipe_cycles::{pipe_cycles, PipeCycleOptions, REFINED_DEGREE};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (q, rounds): (f64, usize) = match args.as_slice() {
        [_, q, r] => (q.parse()?, r.parse()?),
        _ => return Err("usage: fig10_verification Q ROUNDS".into()),
    };
    let case = PipeCase {
        q,
        zeta: 0.39,
        phi: 48.2,
        delta: 3.0,
    };
    let o = PipeCycleOptions {
        tau: 0.25,
        ntst: 100,
        refinement: Some(prv_continuation::MeshRefinement {
            tolerance: 1e-6,
            max_rounds: rounds,
            fold_max_ntst: 400,
            raise_degree: (rounds > 0).then_some(REFINED_DEGREE),
            ..Default::default()
        }),
        ..Default::default()
    };
    let r = pipe_cycles(&case, &o)?;
    let d = &r.diagnostics;
    println!(
        "q {q}, {rounds} rounds: {} points, {} unverified ({} with flow reversal), {} refined \
         (NTST ≤ {}, NCOL ≤ {}), folds {:?}",
        r.points.len(),
        d.unverified_points,
        d.unverified_points - d.unverified_smooth_points,
        d.refined_points,
        d.max_ntst,
        d.max_ncol,
        r.folds.iter().map(|f| f.beta).collect::<Vec<_>>()
    );
    Ok(())
}
