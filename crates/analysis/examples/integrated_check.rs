//! The trivial-mode check of Fig 10's cycles by time integration of the linearised DDAE
//! ([`prv_continuation::integrated_trivial_mode_residual`]) next to the collocation check, for
//! the cycles of the branch at Q (NTST 100, not refined), at the integration tolerance RTOL:
//!
//! ```text
//! RAYON_NUM_THREADS=1 target/release/examples/integrated_check Q RTOL
//! ```

use prv_analysis::pipe::PipeCase;
use prv_analysis::pipe_cycles::{flow_reverses, pipe_cycle_branch, PipeCycleOptions};
use prv_analysis::pipe_flow_reversal::{
    orbit_eigen_residual, refine_flow_reversal_cycle, FlowReversalRefinement, SolvedFlowPipe,
};
use prv_continuation::{integrated_trivial_mode_residual, IntegratedCheckOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (q, rtol, cycles): (f64, f64, Vec<usize>) = match args.as_slice() {
        [_, q, r, ks @ ..] => (
            q.parse()?,
            r.parse()?,
            ks.iter().map(|k| k.parse()).collect::<Result<_, _>>()?,
        ),
        _ => return Err("usage: integrated_check Q RTOL [K …]".into()),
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
        ..Default::default()
    };
    let (_, raw) = pipe_cycle_branch(&case, &o)?;
    let opts = IntegratedCheckOptions {
        rtol,
        ..Default::default()
    };
    let sys = SolvedFlowPipe::default();
    if !cycles.is_empty() {
        return recomputed(&raw, &cycles, &opts);
    }
    let start = std::time::Instant::now();
    for (k, c) in raw.points.iter().enumerate() {
        let mut params = raw.params.clone();
        params[2] = c.parameter;
        let col = orbit_eigen_residual(&c.orbit, c.parameter, &params)?;
        let t0 = std::time::Instant::now();
        let int = integrated_trivial_mode_residual(&sys, &c.orbit, &params, &opts)?;
        println!(
            "cycle {k} β = {:.9} reversal {}: collocation {col:.2e}, integrated {:.2e} ({} steps, {:.1} ms)",
            c.parameter,
            flow_reverses(c, 0.25),
            int.eigen_residual,
            int.steps,
            t0.elapsed().as_secs_f64() * 1e3
        );
    }
    eprintln!("{:.2} s", start.elapsed().as_secs_f64());
    Ok(())
}

/// Cycles `ks` of `raw` recomputed on uniform meshes of degree 4 and 7 and on the aligned mesh,
/// each with both checks and the CPU of its correction.
fn recomputed(
    raw: &prv_continuation::delay::branch::DelayCycleBranch,
    ks: &[usize],
    opts: &IntegratedCheckOptions,
) -> Result<(), Box<dyn std::error::Error>> {
    let sys = SolvedFlowPipe::default();
    for &k in ks {
        let c = &raw.points[k];
        let mut params = raw.params.clone();
        params[2] = c.parameter;
        for (n, m, grading, rounds) in [
            (100, 4, 0, 1),
            (200, 4, 0, 1),
            (100, 7, 0, 1),
            (200, 7, 0, 1),
            (400, 7, 0, 1),
            (200, 7, 3, 3),
        ] {
            let r = FlowReversalRefinement {
                base_ntst: n,
                ncol: m,
                grading,
                rounds,
                ..Default::default()
            };
            let t0 = std::time::Instant::now();
            let f = refine_flow_reversal_cycle(c, &params, &r)?;
            let dt = t0.elapsed().as_secs_f64();
            let int = integrated_trivial_mode_residual(&sys, &f.orbit, &params, opts)?;
            println!(
                "cycle {k} base {n} m {m} grading {grading}: NTST {}, T {:.12}, collocation \
                 {:.2e}, integrated {:.2e} ({} steps), correction {dt:.2} s",
                f.orbit.mesh.ntst, f.orbit.period, f.eigen_residual, int.eigen_residual, int.steps
            );
        }
    }
    Ok(())
}
