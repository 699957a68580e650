//! Periodic orbits of DDEs by collocation against an exact periodic orbit with known Floquet
//! multipliers.
//!
//! `w' = i(w(t − τ) − w) + (ρ² − |w|²) w` has the equilibrium w = ρ; in `z = e^{it} w` it reads
//! `z' = i e^{iτ} z(t − τ) + (ρ² − |z|²) z`, with the 2π-periodic orbit `z = ρ e^{it}`. Its
//! monodromy is the time-2π map of the (autonomous) linearisation of the w-equation at w = ρ
//! (the rotation `e^{it}` is the identity after one period), so its Floquet multipliers are
//! `exp(2πλ)` over the characteristic roots λ of
//! `a' = −2ρ² a + b − b(t − τ)`, `b' = a(t − τ) − a` (v = a + ib = w − ρ).

use num_complex::Complex64 as C;
use prv_continuation::delay::roots::{characteristic_roots, LinearDelaySystem, RootOptions};
use prv_continuation::{
    continue_delay_cycles, core::palc::initial_point, CollocationNodes, CycleSettings, Dde,
    DeflatedFloquet, DelayCycleProblem, DelayCycleSettings,
};
use prv_continuation::{Mesh, PeriodicOrbit};
use prv_model::{DelayVectorField, Delays, Parameterised};
use std::f64::consts::PI;

/// The rotating-frame system, p = [ρ, τ].
struct Rotating;
impl Parameterised for Rotating {
    fn parameter_names(&self) -> &[&'static str] {
        &["rho", "tau"]
    }
}
impl Delays for Rotating {
    fn n_delays(&self) -> usize {
        1
    }
    fn delays(&self, p: &[f64], out: &mut [f64]) {
        out[0] = p[1];
    }
}
impl DelayVectorField for Rotating {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, x: &[f64], xd: &[f64], p: &[f64], dx: &mut [f64]) {
        let (s, c) = p[1].sin_cos();
        let g = p[0] * p[0] - x[0] * x[0] - x[1] * x[1];
        dx[0] = -s * xd[0] - c * xd[1] + g * x[0];
        dx[1] = c * xd[0] - s * xd[1] + g * x[1];
    }
    fn delay_jacobians(&self, x: &[f64], _xd: &[f64], p: &[f64], out: &mut [f64]) {
        let (s, c) = p[1].sin_cos();
        let g = p[0] * p[0] - x[0] * x[0] - x[1] * x[1];
        let j = [
            g - 2.0 * x[0] * x[0],
            -2.0 * x[0] * x[1],
            -2.0 * x[0] * x[1],
            g - 2.0 * x[1] * x[1],
            -s,
            -c,
            c,
            -s,
        ];
        out[..8].copy_from_slice(&j);
    }
}

/// The characteristic roots of the w-linearisation at w = ρ.
/// The multipliers `exp(2πλ)` of the roots with `|λ| ≤ lam_max` (inside the trusted region
/// `|λ| ≤ 200/τ` of the root computation).
fn exact_multipliers(rho: f64, tau: f64, lam_max: f64) -> Vec<C> {
    let blocks = vec![-2.0 * rho * rho, 1.0, -1.0, 0.0, 0.0, -1.0, 1.0, 0.0];
    let sys = LinearDelaySystem::new(2, vec![1.0, 1.0], vec![tau], blocks).unwrap();
    let opts = RootOptions {
        nodes: 200,
        ..Default::default()
    };
    let spec = characteristic_roots(&sys, &opts).unwrap();
    let mut out = Vec::new();
    for r in &spec.roots {
        for l in [r.lambda, r.lambda.conj()]
            .into_iter()
            .filter(|l| l.norm() <= lam_max)
        {
            let mu = (l * 2.0 * PI).exp();
            if !out.iter().any(|m: &C| (m - mu).norm() < 1e-12) {
                out.push(mu);
            }
        }
    }
    out
}

/// A perturbed guess: an ellipse of wrong size and period.
fn guess(mesh: Mesh, rho: f64) -> PeriodicOrbit {
    PeriodicOrbit::from_fn(mesh, 2, 6.0, |t, o| {
        let a = 2.0 * PI * t;
        o[0] = 1.05 * rho * a.cos();
        o[1] = 0.97 * rho * a.sin() + 0.02;
    })
}

/// Corrects the guess at fixed parameters; returns the deflated Floquet check of the cycle.
fn solve_deflated(rho: f64, tau: f64, ntst: usize, ncol: usize) -> DeflatedFloquet {
    let p = [rho, tau];
    let g = guess(Mesh::uniform(ntst, ncol).unwrap(), rho);
    let sys = Dde(&Rotating);
    let pr = DelayCycleProblem::new(&sys, &p, 0, &g, None, CollocationNodes::Gauss).unwrap();
    let u0 = pr.pack(&g, rho).unwrap();
    let pt = initial_point(&pr, &u0, &CycleSettings::default().continuation).unwrap();
    pr.deflated_floquet(&pt.u).unwrap()
}

/// Corrects the guess at fixed parameters; returns the problem's orbit and multipliers.
fn solve(rho: f64, tau: f64, ntst: usize, ncol: usize) -> (PeriodicOrbit, Vec<C>, usize) {
    let p = [rho, tau];
    let g = guess(Mesh::uniform(ntst, ncol).unwrap(), rho);
    let sys = Dde(&Rotating);
    let pr = DelayCycleProblem::new(&sys, &p, 0, &g, None, CollocationNodes::Gauss).unwrap();
    let u0 = pr.pack(&g, rho).unwrap();
    let s = CycleSettings::default();
    let pt = initial_point(&pr, &u0, &s.continuation).unwrap();
    let (mu, tr) = pr.multipliers(&pt.u).unwrap();
    (pr.unpack(&pt.u), mu, tr)
}

fn radius_error(orbit: &PeriodicOrbit, rho: f64, samples: usize) -> f64 {
    let mut x = [0.0; 2];
    (0..samples)
        .map(|k| {
            orbit.eval(k as f64 / samples as f64, &mut x);
            ((x[0] * x[0] + x[1] * x[1]).sqrt() - rho).abs()
        })
        .fold(0.0, f64::max)
}

/// Every exact multiplier of modulus > 1e-3 (from |λ| ≤ lam_max) is matched by a computed one,
/// and every computed multiplier of modulus > `spurious_above` by an exact one. (The roots have
/// `Re λ ≈ −log|λ|/τ` for large |λ|, so multipliers of modulus ≈ |λ|^{−2π/τ}: below 4e-5 beyond
/// |λ| = 5 for τ = 1, but 0.16 at |λ| = 12 for τ = 8.)
fn check_multipliers(
    mu: &[C],
    tr: usize,
    (rho, tau, lam_max): (f64, f64, f64),
    tol: f64,
    spurious_above: f64,
) {
    assert!((mu[tr] - 1.0).norm() < tol, "trivial multiplier {}", mu[tr]);
    let exact = exact_multipliers(rho, tau, lam_max);
    let mut compared = 0;
    for e in exact.iter().filter(|e| e.norm() > 1e-3) {
        let near = mu
            .iter()
            .map(|m| (m - e).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            near < tol,
            "exact multiplier {e}: nearest computed at {near:e}"
        );
        compared += 1;
    }
    // and no spurious multiplier of significant size
    for m in mu.iter().filter(|m| m.norm() > spurious_above) {
        let near = exact
            .iter()
            .map(|e| (m - e).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            near < tol,
            "computed multiplier {m} has no exact match ({near:e})"
        );
    }
    assert!(compared >= 3, "only {compared} multipliers compared");
}

#[test]
fn exact_orbit_and_multipliers_with_delay_shorter_than_the_period() {
    let (orbit, mu, tr) = solve(1.0, 1.0, 40, 5);
    assert!(
        (orbit.period - 2.0 * PI).abs() < 1e-10,
        "T = {}",
        orbit.period
    );
    assert!(radius_error(&orbit, 1.0, 2000) < 1e-10);
    check_multipliers(&mu, tr, (1.0, 1.0, 5.0), 1e-8, 1e-3);
}

#[test]
fn exact_orbit_and_multipliers_with_delay_longer_than_the_period() {
    // τ = 8 > T = 2π: the history segment spans more than one period
    let (orbit, mu, tr) = solve(1.0, 8.0, 60, 6);
    assert!(
        (orbit.period - 2.0 * PI).abs() < 1e-10,
        "T = {}",
        orbit.period
    );
    assert!(radius_error(&orbit, 1.0, 2000) < 1e-10);
    check_multipliers(&mu, tr, (1.0, 8.0, 12.0), 1e-8, 0.16);
}

#[test]
fn collocation_error_decreases_at_order_m_plus_one() {
    for ncol in [3, 4] {
        let errs: Vec<f64> = [4, 8, 16]
            .iter()
            .map(|&nt| {
                let (o, _, _) = solve(1.0, 1.0, nt, ncol);
                radius_error(&o, 1.0, 4000).max((o.period - 2.0 * PI).abs())
            })
            .collect();
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(
                order > ncol as f64 + 0.7,
                "m = {ncol}: errors {errs:?}, observed order {order}"
            );
        }
    }
}

#[test]
fn branch_in_rho_stays_on_the_exact_family() {
    let mesh = Mesh::uniform(30, 5).unwrap();
    let g = guess(mesh, 1.0);
    let mut s = CycleSettings::default();
    s.continuation.ds = 0.02;
    s.continuation.ds_max = 0.03;
    s.continuation.max_steps = 40;
    s.continuation.bounds = vec![(0.5, 1.2)];
    let s = DelayCycleSettings {
        cycles: s,
        ..Default::default()
    };
    let b = continue_delay_cycles(&Dde(&Rotating), &g, &[1.0, 1.0], "rho", None, &s).unwrap();
    assert!(b.points.len() > 5);
    let last = b.points.last().unwrap();
    assert!(
        (last.parameter - 1.2).abs() < 1e-9,
        "ended at {}",
        last.parameter
    );
    for p in &b.points {
        assert!((p.period - 2.0 * PI).abs() < 1e-9, "T = {}", p.period);
        assert!(radius_error(&p.orbit, p.parameter, 500) < 1e-9);
        assert!(p.trivial_multiplier_error < 1e-8);
        assert!(p.stable);
    }
    check_multipliers(&last.multipliers, last.trivial, (1.2, 1.0, 5.0), 1e-8, 1e-3);
    assert!(b.special.is_empty(), "{:?}", b.special.len());
}

#[test]
fn trivial_mode_residual_converges_at_the_collocation_order() {
    // ρ = ‖M v − v‖/‖v‖ of v = ẇ from the collocation polynomials: O(h^m) (the derivative of a
    // degree-m interpolant), for τ shorter and longer than the period
    for (tau, ncol) in [(1.0, 3), (1.0, 4), (8.0, 4)] {
        let res: Vec<f64> = [8, 16, 32]
            .iter()
            .map(|&nt| solve_deflated(1.0, tau, nt, ncol).eigen_residual)
            .collect();
        eprintln!("τ = {tau}, m = {ncol}: residuals {res:?}");
        for w in res.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(
                order > ncol as f64 - 0.3,
                "τ = {tau}, m = {ncol}: residuals {res:?}, observed order {order}"
            );
        }
    }
}

#[test]
fn deflated_multipliers_are_the_full_set_without_the_trivial_one() {
    // away from a fold the full eigenvalue set is well-conditioned: the deflated set is the full
    // set less its trivial multiplier, and it matches the exact multipliers
    for (tau, ntst, ncol, lam_max, spurious) in [(1.0, 40, 5, 5.0, 1e-3), (8.0, 60, 6, 12.0, 0.16)]
    {
        let f = solve_deflated(1.0, tau, ntst, ncol);
        assert_eq!(f.multipliers.len() + 1, f.full_multipliers.len());
        assert!(f.trivial_multiplier_error() < 1e-8);
        assert!(f.eigen_residual < 1e-6, "residual {}", f.eigen_residual);
        let mut compared = 0;
        for (k, z) in f.full_multipliers.iter().enumerate() {
            if k == f.trivial || z.norm() < 1e-3 {
                continue;
            }
            let near = f
                .multipliers
                .iter()
                .map(|m| (m - z).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                near < 1e-9,
                "full multiplier {z}: nearest deflated at {near:e}"
            );
            compared += 1;
        }
        assert!(compared >= 3, "only {compared} multipliers compared");
        // the deflated set has no multiplier at 1 (the exact ones have only the trivial one)
        let at_one = f
            .multipliers
            .iter()
            .filter(|m| (*m - 1.0).norm() < 1e-3)
            .count();
        assert_eq!(at_one, 0, "{:?}", &f.multipliers[..4]);
        check_multipliers(
            &[vec![C::new(1.0, 0.0)], f.multipliers.clone()].concat(),
            0,
            (1.0, tau, lam_max),
            1e-8,
            spurious,
        );
    }
}

#[test]
fn the_trivial_mode_residual_without_the_operator_is_the_one_with_it() {
    // M v by one forward substitution (trivial_mode_residual) and by the formed operator
    // (deflated_floquet): the same number up to rounding
    for (tau, ntst, ncol) in [(1.0, 12, 3), (8.0, 16, 4)] {
        let p = [1.0, tau];
        let g = guess(Mesh::uniform(ntst, ncol).unwrap(), 1.0);
        let sys = Dde(&Rotating);
        let pr = DelayCycleProblem::new(&sys, &p, 0, &g, None, CollocationNodes::Gauss).unwrap();
        let u0 = pr.pack(&g, 1.0).unwrap();
        let pt = initial_point(&pr, &u0, &CycleSettings::default().continuation).unwrap();
        let formed = pr.deflated_floquet(&pt.u).unwrap().eigen_residual;
        let applied = pr.trivial_mode_residual(&pt.u).unwrap();
        assert!(
            (formed - applied).abs() <= 1e-9 * formed,
            "τ = {tau}: {formed:e} vs {applied:e}"
        );
    }
}

/// The exact orbit `z = ρ e^{it}` (period 2π) sampled on a uniform mesh.
fn exact_orbit(rho: f64, ntst: usize, ncol: usize, radius: f64) -> PeriodicOrbit {
    PeriodicOrbit::from_fn(Mesh::uniform(ntst, ncol).unwrap(), 2, 2.0 * PI, |t, w| {
        let (s, c) = (2.0 * PI * t).sin_cos();
        w.copy_from_slice(&[radius * rho * c, radius * rho * s]);
    })
}

#[test]
fn the_integrated_trivial_mode_check_converges_and_fails_on_a_wrong_orbit() {
    use prv_continuation::{integrated_trivial_mode_residual, IntegratedCheckOptions};
    let sys = Dde(&Rotating);
    let (rho, tau) = (1.0, 1.0);
    let check = |orbit: &PeriodicOrbit, rtol: f64| {
        let o = IntegratedCheckOptions {
            rtol,
            ..Default::default()
        };
        integrated_trivial_mode_residual(&sys, orbit, &[rho, tau], &o)
            .unwrap()
            .eigen_residual
    };
    // the exact orbit interpolated at degree 4: v = ẇ of the interpolant is off by O(h⁴), and the
    // check falls at that order under mesh refinement (the integration converged)
    let res: Vec<f64> = [8, 16, 32]
        .iter()
        .map(|&n| check(&exact_orbit(rho, n, 4, 1.0), 1e-11))
        .collect();
    eprintln!("integrated check on 8, 16, 32 intervals: {res:?}");
    for w in res.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(order > 3.5, "{res:?}: order {order}");
    }
    // the integration tolerance converges the check: tightening it changes the value by a small
    // fraction once the mesh error dominates
    let fine = exact_orbit(rho, 16, 4, 1.0);
    let (a, b) = (check(&fine, 1e-9), check(&fine, 1e-12));
    assert!((a - b).abs() < 0.05 * b, "rtol 1e-9: {a:e}, 1e-12: {b:e}");
    // the two methods agree on the same orbit (the collocation check of the corrected orbit)
    let (orbit, _, _) = solve(rho, tau, 16, 4);
    let integrated = check(&orbit, 1e-11);
    let collocation = solve_deflated(rho, tau, 16, 4).eigen_residual;
    eprintln!("collocated orbit: integrated {integrated:e}, collocation {collocation:e}");
    assert!(
        integrated < 10.0 * collocation && collocation < 10.0 * integrated,
        "{integrated:e} vs {collocation:e}"
    );
    // a circle of the wrong radius is no orbit: its derivative is not a Floquet mode
    let wrong = check(&exact_orbit(rho, 32, 4, 1.001), 1e-11);
    assert!(wrong > 1e-4 && wrong > 100.0 * res[2], "{wrong:e}");
}
