//! Break-aligned collocation ([`correct_with_moving_breaks`]) on a DDE with a known periodic
//! orbit whose solution has kinks at unknown times.
//!
//! `x' = g x − ω y`, `y' = g y + ω x` (`g = 1 − x² − y²`) has the limit cycle
//! `x = cos ω(t − t0)`, and `z' = −z + x|x|(t) − x|x|(t − τ)` is driven along it by a forcing
//! that is C¹ (as the valve flow of Eq 37 in its argument) with a jump of its second derivative
//! at the zeros of x and at their delay copies, so the third derivative of z jumps there. The
//! periodic z is known in closed form (`x|x| = ±(1 + cos 4πs)/2` on each piece of constant
//! sign, and `∫ e^{s} cos 4πs ds = e^{s}(cos 4πs + 4π sin 4πs)/(1 + 16π²)`). The zeros of x depend
//! on the phase the collocation settles on, so they are unknowns; the mesh keeps a boundary at
//! each zero and at each copy.

use prv_continuation::{
    correct_with_moving_breaks, correct_with_moving_breaks_reusing, AlignedOrbit, BreakJacobian,
    BreakNewtonOptions, CollocationNodes, ContinuationError, Dde, DelayCycleProblem, Mesh,
    MovingBreaks, PeriodicOrbit,
};
use prv_model::{DelayVectorField, Delays, Parameterised};
use std::f64::consts::PI;

/// ω = 2π (period 1) and τ.
const P: [f64; 2] = [2.0 * PI, 0.3];
/// The start orbit's phase shift: its zeros off the uniform boundaries.
const SHIFT: f64 = 0.013;

struct Kinked;
impl Parameterised for Kinked {
    fn parameter_names(&self) -> &[&'static str] {
        &["omega", "tau"]
    }
}
impl Delays for Kinked {
    fn n_delays(&self) -> usize {
        1
    }
    fn delays(&self, p: &[f64], out: &mut [f64]) {
        out[0] = p[1];
    }
}
impl DelayVectorField for Kinked {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&self, w: &[f64], wd: &[f64], p: &[f64], dw: &mut [f64]) {
        let g = 1.0 - w[0] * w[0] - w[1] * w[1];
        dw[0] = g * w[0] - p[0] * w[1];
        dw[1] = g * w[1] + p[0] * w[0];
        dw[2] = -w[2] + w[0] * w[0].abs() - wd[0] * wd[0].abs();
    }
    fn delay_jacobians(&self, w: &[f64], wd: &[f64], p: &[f64], out: &mut [f64]) {
        let g = 1.0 - w[0] * w[0] - w[1] * w[1];
        let xy = -2.0 * w[0] * w[1];
        out.iter_mut().for_each(|o| *o = 0.0);
        out[..9].copy_from_slice(&[
            g - 2.0 * w[0] * w[0],
            xy - p[0],
            0.0,
            xy + p[0],
            g - 2.0 * w[1] * w[1],
            0.0,
            2.0 * w[0].abs(),
            0.0,
            -1.0,
        ]);
        out[9 + 6] = -2.0 * wd[0].abs();
    }
}

/// The periodic solution of `P' = −P + h(t)`, `h = cos 2πt |cos 2πt|`:
/// `∫_{t−1}^{t} e^{s−t} h(s) ds / (1 − e^{−1})` on the pieces between the zeros `1/4 + k/2` of the
/// cosine, where `h = ±(1 + cos 4πs)/2`.
fn forced_by_cos_abs_cos(t: f64) -> f64 {
    let anti = |s: f64| {
        let w = 4.0 * PI;
        0.5 * (s - t).exp() * (1.0 + ((w * s).cos() + w * (w * s).sin()) / (1.0 + w * w))
    };
    let (a, b) = (t - 1.0, t);
    let mut cuts = vec![a];
    let first = ((a - 0.25) * 2.0).ceil() as i64;
    cuts.extend(
        (first..)
            .map(|k| 0.25 + k as f64 * 0.5)
            .take_while(|&c| c < b),
    );
    cuts.push(b);
    let integral: f64 = cuts
        .windows(2)
        .map(|p| {
            let sign = (2.0 * PI * 0.5 * (p[0] + p[1])).cos().signum();
            sign * (anti(p[1]) - anti(p[0]))
        })
        .sum();
    integral / (1.0 - (-1.0_f64).exp())
}

/// The start: the limit cycle shifted by SHIFT, z = 0.
fn start(mesh: Mesh) -> PeriodicOrbit {
    PeriodicOrbit::from_fn(mesh, 3, 1.0, |t, w| {
        let a = 2.0 * PI * (t - SHIFT);
        w.copy_from_slice(&[a.cos(), a.sin(), 0.0]);
    })
}

/// The uniform mesh of `n` intervals with the boundary nearest each break moved onto it
/// (breaks: the zeros z and their copies z + τ/T), the same boundaries for every z near the
/// start's.
fn following_mesh(n: usize, m: usize, z: &[f64], period: f64) -> Result<Mesh, ContinuationError> {
    let breaks: Vec<f64> = z
        .iter()
        .flat_map(|&b| [b, b + P[1] / period])
        .map(|b| b.rem_euclid(1.0))
        .collect();
    let mut t: Vec<f64> = (0..=n).map(|j| j as f64 / n as f64).collect();
    for b in breaks {
        let j = ((b * n as f64).round() as usize).clamp(1, n - 1);
        t[j] = b;
    }
    t.sort_by(f64::total_cmp);
    Mesh::new(t, m)
}

/// The orbit corrected with the zeros of x as unknowns on `following_mesh(n, m)`.
fn aligned(n: usize, m: usize) -> AlignedOrbit {
    aligned_at(n, m, &P, &BreakNewtonOptions::default(), &mut None)
}

/// The orbit corrected with the zeros of x as unknowns on `following_mesh(n, m)` at the
/// parameters `p` (the period 2π/ω), with the Newton options `o`, the chord iterations started
/// from `jacobian` ([`correct_with_moving_breaks_reusing`]).
fn aligned_at(
    n: usize,
    m: usize,
    p: &[f64],
    o: &BreakNewtonOptions,
    jacobian: &mut Option<BreakJacobian>,
) -> AlignedOrbit {
    let condition = |o: &PeriodicOrbit, t: f64| {
        let mut w = [0.0; 3];
        o.eval(t, &mut w);
        w[0]
    };
    let mesh = |z: &[f64], period: f64| following_mesh(n, m, z, period);
    let breaks = MovingBreaks {
        zeros: vec![0.25 + SHIFT, 0.75 + SHIFT],
        condition: &condition,
        mesh: &mesh,
    };
    let o0 = start(Mesh::uniform(n, m).unwrap());
    correct_with_moving_breaks_reusing(&Dde(&Kinked), p, 0, &o0, &breaks, o, jacobian).unwrap()
}

/// The orbit corrected on the uniform mesh (the breaks off the mesh), by the same Newton
/// corrector with no zeros followed.
fn uniform(n: usize, m: usize) -> PeriodicOrbit {
    let condition = |_: &PeriodicOrbit, _: f64| 0.0;
    let mesh = |_: &[f64], _: f64| Mesh::uniform(n, m);
    let breaks = MovingBreaks {
        zeros: vec![],
        condition: &condition,
        mesh: &mesh,
    };
    let o = start(Mesh::uniform(n, m).unwrap());
    correct_with_moving_breaks(
        &Dde(&Kinked),
        &P,
        0,
        &o,
        &breaks,
        &BreakNewtonOptions::default(),
    )
    .unwrap()
    .orbit
}

/// max |z − z_exact| over 2 000 phases, with the orbit's own phase t0 (x = cos 2π(t − t0)) from
/// its first zero.
fn z_error(o: &PeriodicOrbit, t0: f64) -> f64 {
    let mut w = [0.0; 3];
    (0..2000)
        .map(|i| {
            let t = i as f64 / 2000.0;
            o.eval(t, &mut w);
            let exact = forced_by_cos_abs_cos(t - t0) - forced_by_cos_abs_cos(t - t0 - P[1]);
            (w[2] - exact).abs()
        })
        .fold(0.0, f64::max)
}

/// The first zero of x on the orbit by bisection (for the uniform orbit's phase).
fn first_zero(o: &PeriodicOrbit) -> f64 {
    let x = |t: f64| {
        let mut w = [0.0; 3];
        o.eval(t, &mut w);
        w[0]
    };
    let (mut a, mut b) = (0.1, 0.4);
    for _ in 0..60 {
        let c = 0.5 * (a + b);
        if x(a) * x(c) <= 0.0 {
            b = c;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}

fn eigen_residual(o: &PeriodicOrbit) -> f64 {
    let pr =
        DelayCycleProblem::new(&Dde(&Kinked), &P, 0, o, None, CollocationNodes::Radau).unwrap();
    pr.trivial_mode_residual(&pr.pack(o, P[0]).unwrap())
        .unwrap()
}

#[test]
fn the_zeros_become_mesh_points_and_the_orbit_converges_at_the_collocation_order() {
    let m = 4;
    let mut errors = Vec::new();
    for n in [24, 48] {
        let a = aligned(n, m);
        // the equations at the solution: x(t_b) = 0, the zeros half a period apart, T = 2π/ω
        assert!(a.condition_residual < 1e-12, "{}", a.condition_residual);
        assert!(a.iterations <= 8, "{} iterations", a.iterations);
        assert!(
            ((a.zeros[1] - a.zeros[0]) - 0.5).abs() < 1e-9,
            "{:?}",
            a.zeros
        );
        assert!((a.orbit.period - 1.0).abs() < 1e-9, "{}", a.orbit.period);
        for b in a.zeros.iter().flat_map(|&z| [z, z + P[1] / a.orbit.period]) {
            let b = b.rem_euclid(1.0);
            assert!(
                a.orbit.mesh.t.iter().any(|&t| (t - b).abs() < 1e-15),
                "break {b} not a mesh point: {:?}",
                a.orbit.mesh.t
            );
        }
        let t0 = a.zeros[0] - 0.25;
        let u = uniform(n, m);
        errors.push((
            z_error(&a.orbit, t0),
            z_error(&u, first_zero(&u) - 0.25),
            eigen_residual(&a.orbit),
            eigen_residual(&u),
        ));
    }
    let order = |coarse: f64, fine: f64| (coarse / fine).log2();
    let (c, f) = (errors[0], errors[1]);
    println!(
        "z error aligned {:.2e} {:.2e}, uniform {:.2e} {:.2e}",
        c.0, f.0, c.1, f.1
    );
    println!(
        "rho aligned {:.2e} {:.2e}, uniform {:.2e} {:.2e}",
        c.2, f.2, c.3, f.3
    );
    // aligned: the collocation order (m = 4: values O(h^4) or better, the derivative's
    // residual O(h^m)); uniform: limited by the kinks between mesh points
    assert!(order(c.0, f.0) > 3.5, "aligned z order {}", order(c.0, f.0));
    assert!(order(c.2, f.2) > 3.5, "aligned ρ order {}", order(c.2, f.2));
    assert!(order(c.3, f.3) < 2.5, "uniform ρ order {}", order(c.3, f.3));
    assert!(f.0 < 1e-2 * f.1, "aligned {} vs uniform {}", f.0, f.1);
    assert!(f.2 < 1e-2 * f.3, "aligned {} vs uniform {}", f.2, f.3);
}

/// The largest difference of the values of two orbits on the same mesh.
fn value_difference(a: &PeriodicOrbit, b: &PeriodicOrbit) -> f64 {
    assert_eq!(a.values.len(), b.values.len());
    a.values
        .iter()
        .zip(&b.values)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn the_chord_iterations_and_a_kept_jacobian_reach_the_orbit_of_newtons_method() {
    let (n, m) = (24, 4);
    let newton = BreakNewtonOptions {
        chord_contraction: 0.0,
        ..Default::default()
    };
    let exact = aligned_at(n, m, &P, &newton, &mut None);
    // Newton's method: a Jacobian every iteration
    assert_eq!(exact.jacobians, exact.iterations, "{:?}", exact.steps);
    let mut kept = None;
    let chord = aligned_at(n, m, &P, &BreakNewtonOptions::default(), &mut kept);
    println!(
        "Newton: {} Jacobians, steps {:?}; chord: {} Jacobians, steps {:?}",
        exact.jacobians, exact.steps, chord.jacobians, chord.steps
    );
    assert!(chord.jacobians < exact.jacobians, "{:?}", chord.steps);
    assert!(kept.is_some(), "the last Jacobian is kept");
    // the same solution of the same equations, to the step tolerance
    assert!((chord.orbit.period - exact.orbit.period).abs() < 1e-10);
    for (a, b) in chord.zeros.iter().zip(&exact.zeros) {
        assert!(
            (a - b).abs() < 1e-10,
            "{:?} vs {:?}",
            chord.zeros,
            exact.zeros
        );
    }
    assert!(value_difference(&chord.orbit, &exact.orbit) < 1e-9);
    // a nearby orbit (ω 0.1 % larger, the period 2π/ω) from the kept Jacobian: the orbit of a
    // fresh Newton correction there, with fewer Jacobians
    let near = [P[0] * 1.001, P[1]];
    let fresh = aligned_at(n, m, &near, &newton, &mut None);
    let reused = aligned_at(n, m, &near, &BreakNewtonOptions::default(), &mut kept);
    println!(
        "near: fresh {} Jacobians, kept {} Jacobians, steps {:?}",
        fresh.jacobians, reused.jacobians, reused.steps
    );
    assert!(reused.jacobians < fresh.jacobians, "{:?}", reused.steps);
    assert!(
        (reused.orbit.period - 1.0 / 1.001).abs() < 1e-9,
        "{}",
        reused.orbit.period
    );
    assert!((reused.orbit.period - fresh.orbit.period).abs() < 1e-10);
    assert!(value_difference(&reused.orbit, &fresh.orbit) < 1e-9);
}
