//! Criterion benchmarks of the continuation engine on the vessel–valve system (ζ = 0.39, δ = 3):
//! the Hopf-type map of Fig 4 on a 200 × 200 mesh (rayon), one Hopf-curve continuation in (q, β)
//! with Bautin location, and one equilibrium continuation in q with Hopf location and l1.
//!
//! `cargo bench --bench continuation -- --warm-up-time 1 --measurement-time 3`

use prv::analysis::hopf_continuation as hopf;
use prv_model::ValvePoint;

use criterion::{criterion_group, criterion_main, Criterion};
use prv_continuation::{continue_equilibria, continue_hopf_curve, ContinuationSettings};
use prv_model::closed_form::vessel_valve::{beta_boundaries, equilibrium};
use prv_model::VesselValve;
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("continuation");
    g.sample_size(10);
    g.bench_function("hopf_type_map_200x200", |b| {
        b.iter(|| {
            black_box(hopf::hopf_type_map(
                (0.5, 30.0),
                (0.05, 30.0),
                200,
                200,
                3.0,
            ))
        })
    });
    let valve = VesselValve::default();
    let (lo, _) = beta_boundaries(&ValvePoint::from_vector([0.39, 3.0, 1.0, 5.0]).unwrap())
        .unwrap()
        .unwrap();
    let e = equilibrium(&ValvePoint::from_vector([0.0, 3.0, 1.0, 5.0]).unwrap()).unwrap();
    let p = VesselValve::parameters(&ValvePoint::from_vector([0.39, 3.0, lo, 5.0]).unwrap());
    let settings = ContinuationSettings {
        ds: 0.05,
        ds_max: 5.0,
        max_steps: 3000,
        bounds: vec![(0.5, 400.0), (0.05, 40.0)],
        ..Default::default()
    };
    g.bench_function("hopf_curve_q_beta_with_gh", |b| {
        b.iter(|| {
            let curve =
                continue_hopf_curve(&valve, &[e.y1, e.y2, e.y3], &p, ["q", "beta"], &settings)
                    .unwrap();
            assert_eq!(curve.bautin_points().count(), 1);
            black_box(curve)
        })
    });
    let pe = VesselValve::parameters(&ValvePoint::from_vector([0.39, 3.0, 12.0, 1.0]).unwrap());
    let e1 = equilibrium(&ValvePoint::from_vector([0.0, 3.0, 1.0, 1.0]).unwrap()).unwrap();
    let s1 = ContinuationSettings {
        ds: 0.05,
        ds_max: 0.5,
        max_steps: 2000,
        bounds: vec![(0.5, 20.0)],
        ..Default::default()
    };
    g.bench_function("equilibria_in_q_with_hopf_and_l1", |b| {
        b.iter(|| {
            let br = continue_equilibria(&valve, &[e1.y1, e1.y2, e1.y3], &pe, "q", &s1).unwrap();
            black_box(br)
        })
    });
    g.finish();
}

criterion_group!(continuation, benches);
criterion_main!(continuation);
