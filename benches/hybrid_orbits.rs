//! One branch of impacting (chatter) orbits of the vessel–valve model: the period-1 family at
//! ζ = 0.39, β = 6, δ = 3 continued from q = 5 up to q = 6.5 (multi-segment BVP, RK4 with 1000
//! steps per segment, saltation monodromy, fold/PD/grazing detection; the PD point at
//! q = 6.1709 is located on the way). The start orbit is simulated once, outside the timing.

use criterion::{criterion_group, criterion_main, Criterion};
use prv_continuation::{
    continue_hybrid_orbits, ContinuationSettings, HybridOrbit, HybridOrbitOptions,
};
use prv_integrate::{
    solve_hybrid, EventKind, EventOptions, Ivp, Method, NoObserver, SolverOptions,
};
use prv_model::ValvePoint;
use prv_model::VesselValve;
use std::hint::black_box;

fn start(p: &[f64; 4]) -> HybridOrbit {
    let tr = solve_hybrid(
        &Ivp::new(
            &VesselValve::default(),
            p,
            &VesselValve::emergency_opening(3.0),
            (0.0, 150.0),
        ),
        &SolverOptions::with(Method::Dop853, 1e-11, 1e-12),
        &EventOptions::default(),
        &mut NoObserver,
    )
    .unwrap();
    let imp: Vec<_> = tr
        .events
        .into_iter()
        .filter(|e| e.kind == EventKind::Crossing)
        .collect();
    HybridOrbit::from_events(&imp[imp.len() - 2..]).unwrap()
}

fn bench(c: &mut Criterion) {
    let p = VesselValve::parameters(&ValvePoint::from_vector([0.39, 3.0, 6.0, 5.0]).unwrap());
    let orbit = start(&p);
    let s = ContinuationSettings {
        ds: 0.05,
        ds_max: 0.1,
        max_steps: 200,
        newton_tol: 1e-9,
        bounds: vec![(4.0, 6.5)],
        ..Default::default()
    };
    let opts = HybridOrbitOptions {
        steps: 1000,
        ..Default::default()
    };
    c.bench_function("impacting branch beta=6 q 5->6.5", |b| {
        b.iter(|| {
            let br = continue_hybrid_orbits(&VesselValve::default(), &p, &orbit, "q", &s, &opts)
                .unwrap();
            black_box(br.points.len())
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
