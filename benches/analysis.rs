//! Analysis: a bifurcation sweep (Section 4.3) and emergency-opening maps (ΔT = 1000 each).

use criterion::{criterion_group, criterion_main, Criterion};
use prv::analysis::{emergency_map, sweep, Axis, MapOptions, NoProgress, SweepOptions};
use prv_model::ValvePoint;
use std::hint::black_box;

fn analysis(c: &mut Criterion) {
    let mut g = c.benchmark_group("analysis");
    g.sample_size(10);
    // Fig 6a window: β = 12, q from 4.0 to 6.4 (13 steps up, 13 down, in parallel)
    let o = SweepOptions {
        q_min: 4.0,
        q_max: 6.4,
        ..SweepOptions::default()
    };
    g.bench_function("sweep_beta12_q4-6.4", |b| {
        b.iter(|| {
            sweep(
                &ValvePoint::from_vector([0.39, 3.0, black_box(12.0), 1.0]).unwrap(),
                &o,
                &NoProgress,
            )
            .unwrap()
        })
    });
    let q = Axis::new("q", 0.5, 12.0, 8, false).unwrap();
    let beta = Axis::new("beta", 0.1, 15.0, 8, false).unwrap();
    g.bench_function("emergency_map_8x8", |b| {
        b.iter(|| {
            emergency_map(
                &ValvePoint::from_vector([0.39, 3.0, 1.0, 1.0]).unwrap(),
                black_box(&q),
                &beta,
                &MapOptions::default(),
                &NoProgress,
            )
            .unwrap()
        })
    });
    g.finish();
}

/// The 50 × 50 emergency-opening map of `prv safety-map --q 0.5:12:50 --beta 0.1:15:50` at
/// ζ = 0.39 with the map's options (DOP853 at rtol 3e-8, early ends once a period is confirmed
/// or rest is certified).
fn emergency_map_50x50(c: &mut Criterion) {
    let mut g = c.benchmark_group("analysis");
    g.sample_size(10);
    let q = Axis::new("q", 0.5, 12.0, 50, false).unwrap();
    let beta = Axis::new("beta", 0.1, 15.0, 50, false).unwrap();
    g.bench_function("emergency_map_50x50", |b| {
        b.iter(|| {
            emergency_map(
                &ValvePoint::from_vector([0.39, 3.0, 1.0, 1.0]).unwrap(),
                black_box(&q),
                &beta,
                &MapOptions::default(),
                &NoProgress,
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, analysis, emergency_map_50x50);
criterion_main!(benches);
