//! Cycle branches of the vessel–valve model at ζ = 0.39, δ = 3 from the Hopf point to q = 12 with
//! NTST = 50, NCOL = 4 (the discretisation of an AUTO-07p run with IAD = 3): equilibrium branch,
//! Hopf point, then the cycle branch with Floquet multipliers, LPC and grazing detection.

use criterion::{criterion_group, criterion_main, Criterion};
use prv_continuation::{
    continue_equilibria, cycles_from_hopf, ContinuationSettings, CycleBranch, CycleSettings, Mesh,
};
use prv_model::closed_form::vessel_valve::equilibrium;
use prv_model::ValvePoint;
use prv_model::VesselValve;
use std::hint::black_box;

fn y1(x: &[f64]) -> f64 {
    x[0]
}

fn run(beta: f64, q_hopf: f64) -> CycleBranch {
    let v = VesselValve::default();
    let e = equilibrium(&ValvePoint::from_vector([0.0, 3.0, beta, 1.0]).unwrap()).unwrap();
    let p = VesselValve::parameters(&ValvePoint::from_vector([0.39, 3.0, beta, 1.0]).unwrap());
    let eq = continue_equilibria(
        &v,
        &[e.y1, 0.0, e.y3],
        &p,
        "q",
        &ContinuationSettings {
            ds: 0.05,
            ds_max: 0.5,
            max_steps: 2000,
            bounds: vec![(0.5, 20.0)],
            ..Default::default()
        },
    )
    .unwrap();
    let h = eq
        .hopf_points()
        .min_by(|a, b| {
            (a.point.parameter - q_hopf)
                .abs()
                .total_cmp(&(b.point.parameter - q_hopf).abs())
        })
        .unwrap();
    let s = CycleSettings {
        continuation: ContinuationSettings {
            ds: 0.01,
            ds_max: 0.2,
            max_steps: 600,
            bounds: vec![(0.1, 12.0)],
            ..CycleSettings::default().continuation
        },
        ..Default::default()
    };
    cycles_from_hopf(&v, &eq, h, Mesh::uniform(50, 4).unwrap(), Some(&y1), &s).unwrap()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("valve_cycles_ntst50_ncol4");
    g.sample_size(10);
    g.bench_function("beta12_hopf_to_q12", |b| {
        b.iter(|| black_box(run(12.0, 4.52)))
    });
    g.bench_function("beta6_hopf_to_q12", |b| {
        b.iter(|| black_box(run(6.0, 8.11)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
