//! The Fig 10 cycles on which the valve flow reverses (q = 10, τ = 0.25, ζ = 0.39, φ = 48.2,
//! δ = 3), cycle K of the report's branch (NTST 100): corrected at fixed β with Eq 37 in solved
//! form on uniform meshes and on break-aligned ones
//! ([`prv_analysis::pipe_flow_reversal::refine_flow_reversal_cycle`]), with the period, the
//! largest f and the trivial-mode eigen-residual of each:
//!
//! ```text
//! RAYON_NUM_THREADS=1 target/release/examples/flow_reversal_mesh K [K …]
//! ```
//!
//! With the single argument `all`: every flow-reversal cycle of the branch with the default
//! [`FlowReversalRefinement`] (its residual, intervals and CPU-independent size), in parallel;
//! `all-2`: the same with the correction on the uniform base mesh first and two aligned rounds;
//! `moving-all`: the uniform start and one correction with the zeros as unknowns
//! ([`FlowReversalRefinement::zeros_as_unknowns`]). With `moving K [K …]`: cycle K with the zeros
//! as unknowns on several meshes; `moving-one K [K …]`: on the default mesh only, with its CPU;
//! `moving-branch [FROM [TO]]`: every flow-reversal cycle in turn, each from its neighbours
//! ([`FlowReversalSequence`]), printed as it ends; `stability-branch [FROM [TO]]`: the same with
//! the dominant multipliers of each ([`FlowReversalRefinement::stability`]); with the
//! environment variable `REVERSED` set, from the last cycle (grazing) back.

use prv_analysis::pipe::PipeCase;
use prv_analysis::pipe_cycles::{flow_reverses, pipe_cycle_branch, PipeCycleOptions};
use prv_analysis::pipe_flow_reversal::{
    refine_flow_reversal_cycle, FlowReversalRefinement, FlowReversalSequence,
};
use prv_continuation::PeriodicOrbit;

/// User + system CPU seconds of this process so far (`/proc/self/stat`, 100 ticks a second;
/// 0 where it cannot be read).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // the fields after the command name in parentheses: utime and stime are the 12th and 13th
    let after = stat.rsplit(')').next().unwrap_or("");
    let fields: Vec<f64> = after
        .split_whitespace()
        .skip(11)
        .take(2)
        .filter_map(|f| f.parse().ok())
        .collect();
    fields.iter().sum::<f64>() / 100.0
}

/// max over 20 000 phases of component i.
fn largest(o: &PeriodicOrbit, i: usize) -> f64 {
    let mut w = [0.0; 4];
    (0..20_000)
        .map(|k| {
            o.eval(k as f64 / 20_000.0, &mut w);
            w[i]
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let case = PipeCase {
        q: 10.0,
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
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args == ["all"] {
        return every_flow_reversal_cycle(&raw, &FlowReversalRefinement::default());
    }
    if args == ["moving-all"] {
        return every_flow_reversal_cycle(&raw, &moving(200, 7, 3.0, 0.0));
    }
    if let Some(mode @ ("moving-branch" | "stability-branch")) = args.first().map(String::as_str) {
        let bound = |i: usize, default: usize| args.get(i).map_or(Ok(default), |a| a.parse());
        let mut refinement = moving(200, 7, 3.0, 0.0);
        if mode == "stability-branch" {
            refinement.stability = Some(prv_continuation::SubspaceIteration::default());
        }
        let reversed = std::env::var_os("REVERSED").is_some();
        let ks = bound(1, 0)?..bound(2, raw.points.len())?;
        return moving_branch(&raw, &refinement, ks, reversed);
    }
    if args.first().map(String::as_str) == Some("moving-one") {
        return moving_default(&raw, &args[1..]);
    }
    if args.first().map(String::as_str) == Some("moving") {
        return moving_meshes(&raw, &args[1..]);
    }
    if args == ["all-2"] {
        // the correction on the uniform base mesh first, then two aligned rounds
        let r = FlowReversalRefinement {
            uniform_start: true,
            rounds: 2,
            ..Default::default()
        };
        return every_flow_reversal_cycle(&raw, &r);
    }
    for k in args {
        let c = &raw.points[k.parse::<usize>()?];
        let mut params = raw.params.clone();
        params[2] = c.parameter;
        println!("cycle {k}: β = {}", c.parameter);
        // (base NTST, NCOL, copy periods, grading, rounds, copy decay, uniform start; grading 0:
        // the uniform mesh)
        for (n, m, copies, grading, rounds, decay, uniform) in [
            (200, 4, 0.0, 0, 1, 0.0, false),
            (200, 7, 0.0, 0, 1, 0.0, false),
            (400, 7, 0.0, 0, 1, 0.0, false),
            (200, 7, 1.0, 3, 3, 0.0, false),
            (100, 7, 3.0, 3, 3, 0.0, false),
            (200, 7, 3.0, 3, 3, 0.0, false),
            (200, 7, 3.0, 3, 1, 0.0, true),
            (200, 7, 3.0, 3, 2, 0.0, true),
            (200, 7, 3.0, 3, 1, 1e-2, true),
            (200, 7, 3.0, 3, 1, 1e-1, true),
            (100, 7, 3.0, 3, 1, 1e-2, true),
        ] {
            let r = FlowReversalRefinement {
                base_ntst: n,
                ncol: m,
                copy_periods: copies,
                grading,
                rounds,
                copy_decay: decay,
                uniform_start: uniform,
                ..Default::default()
            };
            let start = std::time::Instant::now();
            match refine_flow_reversal_cycle(c, &params, &r) {
                Ok(f) => println!(
                    "  base {n} m {m} copies {copies} grading {grading} rounds {rounds} decay \
                     {decay} uniform start {uniform}: NTST {}, T {:.12}, max f {:.10}, residual \
                     {:.2e}, {:.2} s, zeros {:?}",
                    f.orbit.mesh.ntst,
                    f.orbit.period,
                    largest(&f.orbit, 3),
                    f.eigen_residual,
                    start.elapsed().as_secs_f64(),
                    f.zeros
                ),
                Err(e) => println!("  base {n} m {m} copies {copies}: {e}"),
            }
        }
    }
    Ok(())
}

/// The uniform start and one correction with the zeros as unknowns: base mesh `n`, degree `m`,
/// copies for `copies` periods while the reflection product stays at least `decay`.
fn moving(n: usize, m: usize, copies: f64, decay: f64) -> FlowReversalRefinement {
    FlowReversalRefinement {
        base_ntst: n,
        ncol: m,
        copy_periods: copies,
        copy_decay: decay,
        uniform_start: true,
        zeros_as_unknowns: true,
        ..Default::default()
    }
}

/// Every flow-reversal cycle of `raw` in turn with the zeros as unknowns
/// ([`FlowReversalSequence`]: each from its neighbour's aligned cycle, the Jacobian kept):
/// intervals, ρ, CPU, Jacobians and steps of each as it ends, then the count verified to 1e-6
/// (`moving-branch [FROM [TO]]`: the cycles FROM ≤ k < TO).
fn moving_branch(
    raw: &prv_continuation::delay::branch::DelayCycleBranch,
    refinement: &FlowReversalRefinement,
    ks: std::ops::Range<usize>,
    reversed: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut sequence = FlowReversalSequence::new(&raw.params, refinement);
    let mut jacobians_all = 0;
    let (mut verified, mut count) = (0, 0);
    let all = cpu_seconds();
    let mut order: Vec<(usize, &prv_continuation::CyclePoint)> =
        raw.points.iter().enumerate().collect();
    if reversed {
        order.reverse();
    }
    for (k, c) in order {
        if !ks.contains(&k) || !flow_reverses(c, 0.25) {
            continue;
        }
        count += 1;
        let start = cpu_seconds();
        match sequence.refine(c) {
            Ok(f) => {
                verified += usize::from(f.eigen_residual <= 1e-6);
                let (jacobians, steps) = f.correction.as_ref().map_or((0, vec![]), |a| {
                    (
                        a.jacobians,
                        a.steps.iter().map(|s| format!("{s:.1e}")).collect(),
                    )
                });
                jacobians_all += jacobians;
                let dominant = f.multipliers.as_ref().map_or(String::new(), |m| {
                    format!(
                        ", dominant multipliers {:?} (residuals {:?}, {} iterations)",
                        m.multipliers.iter().take(3).collect::<Vec<_>>(),
                        m.residuals
                            .iter()
                            .take(3)
                            .map(|r| format!("{r:.1e}"))
                            .collect::<Vec<_>>(),
                        m.iterations
                    )
                });
                println!(
                    "cycle {k} β = {}: NTST {}, T {:.12}, residual {:.2e}, {:.2} s CPU, {} \
                     Jacobians, steps [{}]{dominant}",
                    c.parameter,
                    f.orbit.mesh.ntst,
                    f.orbit.period,
                    f.eigen_residual,
                    cpu_seconds() - start,
                    jacobians,
                    steps.join(" ")
                );
            }
            Err(e) => println!("cycle {k}: {e}"),
        }
    }
    println!(
        "{verified} of {count} flow-reversal cycles verified, {:.2} s CPU, {jacobians_all} \
         Jacobians",
        cpu_seconds() - all
    );
    Ok(())
}

/// The cycles `ks` of `raw` with the zeros as unknowns on the default mesh (base 200, degree 7,
/// copies for 3 periods), each by itself from the uniform start: intervals, ρ, CPU, one line
/// per cycle as it ends (`moving-one K [K …]`).
fn moving_default(
    raw: &prv_continuation::delay::branch::DelayCycleBranch,
    ks: &[String],
) -> Result<(), Box<dyn std::error::Error>> {
    for k in ks {
        let c = &raw.points[k.parse::<usize>()?];
        let mut params = raw.params.clone();
        params[2] = c.parameter;
        let start = cpu_seconds();
        match refine_flow_reversal_cycle(c, &params, &moving(200, 7, 3.0, 0.0)) {
            Ok(f) => println!(
                "cycle {k} β = {}: NTST {}, T {:.12}, residual {:.2e}, {:.2} s CPU",
                c.parameter,
                f.orbit.mesh.ntst,
                f.orbit.period,
                f.eigen_residual,
                cpu_seconds() - start
            ),
            Err(e) => println!("cycle {k}: {e}"),
        }
    }
    Ok(())
}

/// The cycles `ks` of `raw` with the zeros as unknowns on several meshes: intervals, ρ, CPU.
fn moving_meshes(
    raw: &prv_continuation::delay::branch::DelayCycleBranch,
    ks: &[String],
) -> Result<(), Box<dyn std::error::Error>> {
    for k in ks {
        let c = &raw.points[k.parse::<usize>()?];
        let mut params = raw.params.clone();
        params[2] = c.parameter;
        println!("cycle {k}: β = {}", c.parameter);
        for (n, m, copies, decay) in [
            (200, 7, 3.0, 0.0),
            (100, 7, 3.0, 0.0),
            (200, 7, 3.0, 1e-2),
            (100, 7, 3.0, 1e-2),
            (200, 5, 3.0, 0.0),
            (400, 4, 3.0, 0.0),
        ] {
            let start = std::time::Instant::now();
            match refine_flow_reversal_cycle(c, &params, &moving(n, m, copies, decay)) {
                Ok(f) => println!(
                    "  base {n} m {m} copies {copies} decay {decay}: NTST {}, T {:.12}, max f \
                     {:.10}, residual {:.2e}, {:.2} s, zeros {:?}",
                    f.orbit.mesh.ntst,
                    f.orbit.period,
                    largest(&f.orbit, 3),
                    f.eigen_residual,
                    start.elapsed().as_secs_f64(),
                    f.zeros
                ),
                Err(e) => println!("  base {n} m {m} copies {copies} decay {decay}: {e}"),
            }
        }
    }
    Ok(())
}

/// The refinement `refinement` of every flow-reversal cycle of `raw`: one line each, then the count
/// verified to 1e-6.
fn every_flow_reversal_cycle(
    raw: &prv_continuation::delay::branch::DelayCycleBranch,
    refinement: &FlowReversalRefinement,
) -> Result<(), Box<dyn std::error::Error>> {
    use rayon::prelude::*;
    let ks: Vec<usize> = (0..raw.points.len())
        .filter(|&k| flow_reverses(&raw.points[k], 0.25))
        .collect();
    let rows: Vec<(usize, f64, String)> = ks
        .par_iter()
        .map(|&k| {
            let c = &raw.points[k];
            let mut params = raw.params.clone();
            params[2] = c.parameter;
            match refine_flow_reversal_cycle(c, &params, refinement) {
                Ok(f) => (k, f.eigen_residual, format!("NTST {}", f.orbit.mesh.ntst)),
                Err(e) => (k, f64::INFINITY, e.to_string()),
            }
        })
        .collect();
    for (k, rho, what) in &rows {
        println!(
            "cycle {k} β = {}: residual {rho:.2e}, {what}",
            raw.points[*k].parameter
        );
    }
    let verified = rows.iter().filter(|r| r.1 <= 1e-6).count();
    println!("{verified} of {} flow-reversal cycles verified", rows.len());
    Ok(())
}
