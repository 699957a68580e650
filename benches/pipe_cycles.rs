//! Cycle branches of the vessel–valve–pipe system (Fig 10 case q = 3, τ = 0.25, ζ = 0.39,
//! φ = 48.2, δ = 3) in β from the delayed Hopf point, NTST = 50, NCOL = 4: 60 points of the
//! artificial-stiffness model at S = 100 (the DDE-BIFTOOL comparison in BENCHMARKS.md) and of
//! the DDAE, each with Floquet multipliers from the monodromy operator at every point, LPC and
//! grazing detection. The Hopf point is located once, outside the timing.
//!
//! `cargo bench --bench pipe_cycles -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion};
use prv_analysis::pipe::PipeCase;
use prv_analysis::pipe_cycles::{pipe_cycle_branch_from, pipe_hopf_start, PipeCycleOptions};
use std::hint::black_box;

fn options(stiffness: Option<f64>) -> PipeCycleOptions {
    PipeCycleOptions {
        stiffness,
        ntst: 50,
        ncol: 4,
        // 59 steps: 60 points; the step bound keeps the branch before the grazing point
        max_steps: 59,
        ds_max: 0.5,
        ..Default::default()
    }
}

fn bench(c: &mut Criterion) {
    let case = PipeCase {
        q: 3.0,
        zeta: 0.39,
        phi: 48.2,
        delta: 3.0,
    };
    let mut g = c.benchmark_group("pipe_cycles_ntst50_ncol4");
    g.sample_size(10);
    for (name, s) in [("s100_60_points", Some(100.0)), ("ddae_60_points", None)] {
        let o = options(s);
        let start = pipe_hopf_start(&case, &o).unwrap();
        let b = pipe_cycle_branch_from(&case, &o, &start).unwrap();
        assert_eq!(b.points.len(), 60, "{name}: {:?}", b.termination);
        g.bench_function(name, |bch| {
            bch.iter(|| black_box(pipe_cycle_branch_from(&case, &o, &start).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
