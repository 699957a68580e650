//! The delayed pipe model (Section 5): stability boundaries and unstable-root counts from the
//! computed characteristic roots against the closed form (Eqs 39, 56) and against an independent
//! argument-principle count of the closed-form characteristic function; the Hopf points of
//! Fig 10 and the convergence of the artificial-stiffness model to the DDAE.

use num_complex::Complex64;
use prv::analysis::pipe::{
    closed_form_boundaries, pipe_hopf_points, pipe_q_boundaries, pipe_spectrum, PipeCase,
};
use prv::analysis::Axis;
use prv::continuation::delay::hopf::HopfOptions;
use prv::continuation::delay::roots::RootOptions;
use prv_model::valve::point::PipeValues;
use prv_model::{PipePoint, ValvePoint};
use rayon::prelude::*;

const ZETA: f64 = 0.39;
const PHI: f64 = 48.2;
const DELTA: f64 = 3.0;

fn case(q: f64) -> PipeCase {
    PipeCase {
        q,
        zeta: ZETA,
        phi: PHI,
        delta: DELTA,
    }
}

fn opts() -> HopfOptions {
    HopfOptions {
        roots: RootOptions {
            nodes: 24,
            ..RootOptions::default()
        },
        ..HopfOptions::default()
    }
}

fn beta_grid() -> Vec<f64> {
    (0..=40).map(|k| 0.2 * 1.2_f64.powi(k)).collect() // 0.2 … 293
}

#[test]
fn hopf_points_from_the_roots_are_the_closed_form_boundaries() {
    let grid = beta_grid();
    let cases: Vec<(f64, f64)> = [3.0, 5.0, 10.0]
        .iter()
        .flat_map(|&q| (0..10).map(move |k| (q, 0.1 + 0.2 * k as f64)))
        .collect();
    let checked: usize = cases
        .par_iter()
        .map(|&(q, tau)| {
            let c = case(q);
            let om = c.linearisation().unwrap().critical_frequencies().unwrap();
            let closed = closed_form_boundaries(&c, tau).unwrap();
            let hopf = pipe_hopf_points(&c, tau, None, &grid, &opts()).unwrap();
            // every located Hopf point is a closed-form boundary point (β and ω to 1e-8)
            for h in &hopf {
                let ok = (0..2).any(|i| {
                    closed[i].is_some_and(|b| {
                        (h.beta - b).abs() < 1e-8 * b && (h.omega - om[i]).abs() < 1e-8 * om[i]
                    })
                });
                assert!(ok, "q={q} tau={tau}: Hopf {h:?} not in {closed:?} / {om:?}");
            }
            // every closed-form boundary inside the grid is found
            let mut n = 0;
            for b in closed.iter().flatten() {
                if *b > 1.3 * grid[0] && *b < grid[grid.len() - 1] / 1.3 {
                    assert!(
                        hopf.iter().any(|h| (h.beta - b).abs() < 1e-8 * b),
                        "q={q} tau={tau}: boundary {b} missed ({hopf:?})"
                    );
                    n += 1;
                }
            }
            n
        })
        .sum();
    assert!(checked >= 40, "only {checked} boundary points checked");
}

/// The number of zeros of the closed-form `χ(λ) = Δ(λ)/D(λ)` in the rectangle
/// `(0, R] × [−R, R]` by the argument principle (winding of Δ along the boundary, sampled finely
/// enough that each step turns by less than π/4 and moves at most 2e-4 of a side). D has no zeros with Re λ ≥ 0 (|1 − φc| < 1 + φc)
/// and Δ ~ λ³D² there, so for R large this is the number of roots in the right half-plane.
fn argument_principle_count(c: &PipeCase, beta: f64, tau: f64, r: f64) -> usize {
    let lin = c.linearisation().unwrap();
    let f = |l: Complex64| {
        let (a, b, _) = lin.characteristic_parts(l, tau, None);
        a + beta * b
    };
    let corners = [
        Complex64::new(1e-9, -r),
        Complex64::new(r, -r),
        Complex64::new(r, r),
        Complex64::new(1e-9, r),
    ];
    let mut total = 0.0;
    for k in 0..4 {
        let (z0, z1) = (corners[k], corners[(k + 1) % 4]);
        let mut t: f64 = 0.0;
        let mut prev = f(z0);
        let mut h: f64 = 1e-4;
        while t < 1.0 {
            let tn = (t + h).min(1.0);
            let val = f(z0 + (z1 - z0) * tn);
            let d = (val / prev).arg();
            if d.abs() > std::f64::consts::FRAC_PI_4 && h > 1e-12 {
                h *= 0.5;
                continue;
            }
            total += d;
            prev = val;
            t = tn;
            h = (1.5 * h).min(2e-4);
        }
    }
    let n = total / (2.0 * std::f64::consts::PI);
    assert!((n - n.round()).abs() < 1e-6, "winding {n}");
    n.round() as usize
}

#[test]
fn unstable_root_counts_agree_with_the_argument_principle() {
    let cells: Vec<(f64, f64, f64)> = [3.0, 5.0, 10.0]
        .iter()
        .flat_map(|&q| {
            [0.15, 0.5, 1.2].into_iter().flat_map(move |tau| {
                [1.0, 5.0, 9.0, 20.0, 40.0, 80.0]
                    .into_iter()
                    .map(move |b| (q, tau, b))
            })
        })
        .collect();
    let counts: Vec<(usize, usize)> = cells
        .par_iter()
        .map(|&(q, tau, beta)| {
            let c = case(q);
            let s = pipe_spectrum(&c, beta, tau, None, &opts()).unwrap();
            let roots = s.unstable_count.expect("stable neutral chain");
            // every unstable root lies well inside R = 60
            assert!(s
                .roots
                .iter()
                .all(|r| r.lambda.re <= 0.0 || r.lambda.norm() < 30.0));
            let arg = argument_principle_count(&c, beta, tau, 60.0);
            assert_eq!(roots, arg, "q={q} tau={tau} beta={beta}");
            roots
        })
        .collect::<Vec<_>>()
        .into_iter()
        .map(|r| (r, 1))
        .collect();
    // the sample contains stable and unstable cells
    assert!(counts.iter().any(|c| c.0 == 0) && counts.iter().any(|c| c.0 >= 2));
}

#[test]
fn fig10_hopf_points_and_the_convergence_of_the_stiff_model() {
    let tau = 0.25;
    let grid: Vec<f64> = (0..=25).map(|k| 2.0 * 1.1_f64.powi(k)).collect(); // 2 … 21.7
    for (q, expect_super) in [(3.0, true), (10.0, false)] {
        let c = case(q);
        let ddae = pipe_hopf_points(&c, tau, None, &grid, &opts()).unwrap();
        let h = &ddae[0];
        let closed = closed_form_boundaries(&c, tau).unwrap()[0].unwrap();
        assert!((h.beta - closed).abs() < 1e-10 * closed);
        assert_eq!(h.l1 < 0.0, expect_super, "q={q}: DDAE l1 = {}", h.l1);
        let mut err_prev: Option<(f64, f64, f64)> = None;
        for s in [10.0, 100.0, 1000.0, 10000.0] {
            let hs = pipe_hopf_points(&c, tau, Some(s), &grid, &opts()).unwrap();
            let p = &hs[0];
            assert_eq!(p.l1 < 0.0, expect_super, "q={q} S={s}: l1 = {}", p.l1);
            let err = (
                (p.beta - h.beta).abs(),
                (p.omega - h.omega).abs(),
                (p.l1 - h.l1).abs(),
            );
            if let Some(e) = err_prev {
                // first order in 1/S: the error drops by ≈ 10 per decade of S
                for (a, b) in [(e.0, err.0), (e.1, err.1), (e.2, err.2)] {
                    let ratio = a / b;
                    assert!(
                        (8.0..12.5).contains(&ratio),
                        "q={q} S={s}: error ratio {ratio} ({e:?} → {err:?})"
                    );
                }
            }
            err_prev = Some(err);
        }
    }
}

#[test]
fn fig9_boundaries_in_q_beta_shift_up_with_the_delay() {
    // the lower (ω₁) boundary of the S_V∞ domain at q = 2 … 10 for τ = 0.1, 0.5, 1
    let q = Axis::new("q", 2.0, 10.0, 5, false).unwrap();
    let grid = beta_grid();
    let mut previous: Option<Vec<f64>> = None;
    for tau in [0.1, 0.5, 1.0] {
        let rows = pipe_q_boundaries(
            &PipePoint::new(
                ValvePoint::from_vector([ZETA, DELTA, 1.0, 1.0]).unwrap(),
                PipeValues {
                    tau,
                    phi: PHI,
                    stiffness: None,
                },
            )
            .unwrap(),
            &q,
            &grid,
            &opts(),
        )
        .unwrap();
        let mut lower = Vec::new();
        for r in &rows {
            let b1 = r.closed_form[0].expect("an ω₁ boundary");
            let found = r
                .from_roots
                .iter()
                .find(|(b, _, _)| (b - b1).abs() < 1e-8 * b1)
                .unwrap_or_else(|| panic!("q={} tau={tau}: {b1} not in {:?}", r.q, r.from_roots));
            lower.push(found.0);
            // the circled numbers: stable below the lower boundary, and each crossing changes the
            // count by 2 in the direction of its crossing speed
            assert_eq!(r.region_counts[0].1, Some(0), "q={} tau={tau}", r.q);
            assert_eq!(r.region_counts.len(), r.from_roots.len() + 1);
            for (k, h) in r.from_roots.iter().enumerate() {
                let (c0, c1) = (
                    r.region_counts[k].1.unwrap(),
                    r.region_counts[k + 1].1.unwrap(),
                );
                let step = if h.2 > 0.0 { 2 } else { -2 };
                assert_eq!(
                    c1 as i64 - c0 as i64,
                    step,
                    "q={} tau={tau}: {:?}",
                    r.q,
                    r.region_counts
                );
            }
        }
        if let Some(p) = &previous {
            assert!(
                lower.iter().zip(p).all(|(a, b)| a > b),
                "{lower:?} vs {p:?}"
            );
        }
        previous = Some(lower);
    }
}

#[test]
fn tracking_between_sparse_spectra_finds_the_same_hopf_points() {
    let grid = beta_grid();
    for (q, tau) in [(3.0, 0.25), (10.0, 0.25), (5.0, 1.1)] {
        let c = case(q);
        let every = |k: usize| HopfOptions {
            spectrum_every: k,
            ..opts()
        };
        let dense = pipe_hopf_points(&c, tau, None, &grid, &every(1)).unwrap();
        assert!(!dense.is_empty(), "q={q} tau={tau}");
        // the default (a spectrum every 8 points) and spectra only at the two ends
        for k in [HopfOptions::default().spectrum_every, grid.len()] {
            let sparse = pipe_hopf_points(&c, tau, None, &grid, &every(k)).unwrap();
            assert_eq!(dense.len(), sparse.len(), "q={q} tau={tau} every {k}");
            for (d, s) in dense.iter().zip(&sparse) {
                assert!(
                    (d.beta - s.beta).abs() < 1e-10 * d.beta
                        && (d.l1 - s.l1).abs() < 1e-8 * d.l1.abs(),
                    "q={q} tau={tau} every {k}: {d:?} vs {s:?}"
                );
            }
        }
    }
}
