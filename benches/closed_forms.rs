//! Closed-form linear stability: ζ_min (Eq 20) over a 1000 × 1000 (q, β) grid.

use criterion::{criterion_group, criterion_main, Criterion};
use prv::analysis::{zeta_min_map, Axis};
use prv::model::closed_form::vessel_valve::Linearisation;
use prv_model::ValvePoint;
use std::hint::black_box;

fn zeta_min_grid(c: &mut Criterion) {
    let q = Axis::new("q", 0.01, 100.0, 1000, true).unwrap();
    let beta = Axis::new("beta", 0.001, 1000.0, 1000, true).unwrap();
    let mut g = c.benchmark_group("zeta_min_1000x1000");
    g.sample_size(10);
    g.bench_function("parallel_map", |b| {
        b.iter(|| zeta_min_map(black_box(&q), black_box(&beta), 3.0).unwrap())
    });
    let qs = q.values();
    let bs = beta.values();
    g.bench_function("serial_loop", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &bb in &bs {
                for &qq in &qs {
                    acc += Linearisation::new(
                        &ValvePoint::from_vector([0.0, 3.0, black_box(bb), black_box(qq)]).unwrap(),
                    )
                    .unwrap()
                    .zeta_min();
                }
            }
            acc
        })
    });
    g.finish();
}

criterion_group!(benches, zeta_min_grid);
criterion_main!(benches);
