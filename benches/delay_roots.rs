//! Characteristic roots and delayed Hopf points of the vessel–valve–pipe models
//! (q = 3, ζ = 0.39, φ = 48.2, δ = 3, τ = 0.25).
//!
//! Peer: DDE-BIFTOOL under Octave locates the Hopf point along a 38-point equilibrium branch of
//! the S = 100 model in about 4.5 s on this machine.

use criterion::{criterion_group, criterion_main, Criterion};
use prv::analysis::pipe::{pipe_hopf_points, PipeCase};
use prv::continuation::delay::hopf::HopfOptions;
use prv::continuation::delay::roots::{characteristic_roots, RootOptions};
use std::hint::black_box;

fn case() -> PipeCase {
    PipeCase {
        q: 3.0,
        zeta: 0.39,
        phi: 48.2,
        delta: 3.0,
    }
}

fn roots(c: &mut Criterion) {
    let pc = case();
    let mut g = c.benchmark_group("pipe_roots");
    for nodes in [24, 40] {
        let opts = RootOptions {
            nodes,
            ..RootOptions::default()
        };
        let ddae = pc.linear_system(7.0, 0.25, None).unwrap();
        g.bench_function(format!("ddae_spectrum_N{nodes}"), |b| {
            b.iter(|| characteristic_roots(black_box(&ddae), &opts).unwrap())
        });
        let stiff = pc.linear_system(7.0, 0.25, Some(100.0)).unwrap();
        g.bench_function(format!("stiff_S100_spectrum_N{nodes}"), |b| {
            b.iter(|| characteristic_roots(black_box(&stiff), &opts).unwrap())
        });
    }
    g.finish();
}

fn hopf(c: &mut Criterion) {
    let pc = case();
    // a 38-point equilibrium branch in β across the first Hopf point (β_cr ≈ 7.15)
    let grid: Vec<f64> = (0..38).map(|k| 2.0 + 0.25 * k as f64).collect();
    let opts = HopfOptions {
        roots: RootOptions {
            nodes: 24,
            ..RootOptions::default()
        },
        ..HopfOptions::default()
    };
    let mut g = c.benchmark_group("pipe_hopf_38_point_branch");
    g.sample_size(10);
    // the default: a spectrum every 8 points (count check), Newton tracking in between
    g.bench_function("stiff_S100_with_l1", |b| {
        b.iter(|| pipe_hopf_points(black_box(&pc), 0.25, Some(100.0), &grid, &opts).unwrap())
    });
    g.bench_function("ddae_with_l1", |b| {
        b.iter(|| pipe_hopf_points(black_box(&pc), 0.25, None, &grid, &opts).unwrap())
    });
    // a spectrum at every point
    let dense = HopfOptions {
        spectrum_every: 1,
        ..opts.clone()
    };
    g.bench_function("stiff_S100_with_l1_spectrum_at_every_point", |b| {
        b.iter(|| pipe_hopf_points(black_box(&pc), 0.25, Some(100.0), &grid, &dense).unwrap())
    });
    g.bench_function("ddae_with_l1_spectrum_at_every_point", |b| {
        b.iter(|| pipe_hopf_points(black_box(&pc), 0.25, None, &grid, &dense).unwrap())
    });
    // spectra only at the two ends (with the count check), Newton tracking in between
    let ends = HopfOptions {
        spectrum_every: grid.len(),
        ..opts.clone()
    };
    g.bench_function("stiff_S100_with_l1_spectra_at_ends", |b| {
        b.iter(|| pipe_hopf_points(black_box(&pc), 0.25, Some(100.0), &grid, &ends).unwrap())
    });
    g.bench_function("ddae_with_l1_spectra_at_ends", |b| {
        b.iter(|| pipe_hopf_points(black_box(&pc), 0.25, None, &grid, &ends).unwrap())
    });
    g.finish();
}

criterion_group!(benches, roots, hopf);
criterion_main!(benches);
