//! Periodic orbits by collocation against closed forms (Hopf normal form circles, Liouville's
//! formula), a literature value (Van der Pol period) and an independent monodromy integration.

use num_complex::Complex64;
use prv_continuation::core::palc::ContinuationProblem;
use prv_continuation::{
    continue_cycles, continue_equilibria, cycles_from_hopf, ContinuationSettings, CycleCollocation,
    CycleProblem, CycleSettings, CycleSpecialKind, Mesh, PeriodicOrbit,
};
use prv_model::{Parameterised, ValvePoint, VectorField, VesselValve};
use prv_zoo::{Bautin, HopfNormalFormField, VanDerPol};
use std::f64::consts::PI;

const OMEGA: f64 = 1.3;
const B: f64 = 0.4;

fn circle(mesh: Mesh, r: f64, period: f64) -> PeriodicOrbit {
    PeriodicOrbit::from_fn(mesh, 2, period, |t, x| {
        // a slightly wrong guess: radius and phase off
        let th = 2.0 * PI * t + 0.3;
        x[0] = 1.02 * r * th.cos();
        x[1] = 1.02 * r * th.sin();
    })
}

/// max over mesh points of | |x| − r |.
fn mesh_radius_error(o: &PeriodicOrbit, r: f64) -> f64 {
    let m = o.mesh.ncol;
    (0..=o.mesh.ntst)
        .map(|j| {
            let x = o.point(j * m);
            ((x[0] * x[0] + x[1] * x[1]).sqrt() - r).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn hopf_normal_form_circles_radius_period_and_multiplier() {
    let mesh = Mesh::uniform(20, 4).unwrap();
    let p = [0.5, OMEGA, -1.0, B];
    let settings = CycleSettings {
        continuation: ContinuationSettings {
            ds: 0.05,
            ds_max: 0.1,
            max_steps: 100,
            bounds: vec![(0.05, 1.5)],
            newton_tol: 1e-12,
            ..CycleSettings::default().continuation
        },
        ..Default::default()
    };
    let guess = circle(mesh, 0.5f64.sqrt(), 2.0 * PI / OMEGA);
    let br = continue_cycles(&HopfNormalFormField, &guess, &p, "alpha", None, &settings).unwrap();
    assert!(br.points.len() > 10);
    assert!((br.points.last().unwrap().parameter - 1.5).abs() < 1e-12);
    for pt in &br.points {
        let a = pt.parameter;
        let r = a.sqrt();
        let t = 2.0 * PI / (OMEGA + B * a);
        // the radius everywhere on the orbit (not only at mesh points)
        let mut x = [0.0; 2];
        let mut err = 0.0_f64;
        for k in 0..400 {
            pt.orbit.eval(k as f64 / 400.0, &mut x);
            err = err.max(((x[0] * x[0] + x[1] * x[1]).sqrt() - r).abs());
        }
        // between mesh points the error is O(h^{m+1}), at mesh points O(h^{2m})
        assert!(err < 2e-8, "α = {a}: radius error {err:e}");
        let em = mesh_radius_error(&pt.orbit, r);
        assert!(em < 1e-10, "α = {a}: radius error at mesh points {em:e}");
        assert!(
            (pt.period - t).abs() < 1e-10,
            "α = {a}: period {} vs {t}",
            pt.period
        );
        // non-trivial multiplier exp(−2αT)
        let mu = pt.multipliers[1 - pt.trivial];
        let exact = (-2.0 * a * t).exp();
        assert!(
            (mu - Complex64::new(exact, 0.0)).norm() < 1e-9 * exact.max(1e-3),
            "α = {a}: μ = {mu} vs {exact}"
        );
        assert!(pt.trivial_multiplier_error < 1e-9);
        assert!(pt.stable);
    }
    assert_eq!(br.of_kind(CycleSpecialKind::Fold).count(), 0);
}

/// The error at mesh points under refinement falls like h^{2m}.
#[test]
fn superconvergence_at_mesh_points() {
    let p = [0.8, OMEGA, -1.0, B];
    let r = 0.8f64.sqrt();
    let t_exact = 2.0 * PI / (OMEGA + B * 0.8);
    for m in [2usize, 3] {
        let mut errs = Vec::new();
        for ntst in [4usize, 8, 16] {
            let mesh = Mesh::uniform(ntst, m).unwrap();
            let s = CycleSettings {
                continuation: ContinuationSettings {
                    max_steps: 0,
                    newton_tol: 1e-13,
                    max_newton: 20,
                    ..CycleSettings::default().continuation
                },
                ..Default::default()
            };
            let br = continue_cycles(
                &HopfNormalFormField,
                &circle(mesh, r, 2.0 * PI / OMEGA),
                &p,
                "alpha",
                None,
                &s,
            )
            .unwrap();
            let o = &br.points[0].orbit;
            errs.push(mesh_radius_error(o, r).max((o.period - t_exact).abs()));
        }
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(
                (order - 2.0 * m as f64).abs() < 0.6,
                "NCOL = {m}: errors {errs:?}, order {order}"
            );
        }
    }
}

#[test]
fn branch_switching_at_hopf_points_of_both_kinds() {
    for sigma in [-1.0, 1.0] {
        // equilibria from α = −0.5 to 0.5 (x = 0), Hopf point at α = 0
        let p = [-0.5 * sigma, OMEGA, sigma, B];
        let eq = continue_equilibria(
            &HopfNormalFormField,
            &[0.0, 0.0],
            &p,
            "alpha",
            &ContinuationSettings {
                ds: 0.05 * sigma,
                max_steps: 100,
                bounds: vec![(-0.6, 0.6)],
                ..Default::default()
            },
        )
        .unwrap();
        let h = eq.hopf_points().next().unwrap();
        assert!(h.point.parameter.abs() < 1e-10);
        let s = CycleSettings {
            continuation: ContinuationSettings {
                ds: 0.02,
                ds_max: 0.05,
                max_steps: 200,
                bounds: vec![(-0.3, 0.3)],
                newton_tol: 1e-12,
                ..CycleSettings::default().continuation
            },
            hopf_amplitude: Some(0.05),
            ..Default::default()
        };
        let br = cycles_from_hopf(
            &HopfNormalFormField,
            &eq,
            h,
            Mesh::uniform(20, 4).unwrap(),
            None,
            &s,
        )
        .unwrap();
        let last = br.points.last().unwrap();
        // the cycle exists on the side −σ (α > 0 supercritical, α < 0 subcritical)
        assert!(
            (last.parameter + 0.3 * sigma).abs() < 1e-12,
            "σ = {sigma}: ended at {}",
            last.parameter
        );
        for pt in &br.points {
            let r = (-pt.parameter * sigma).sqrt();
            let e = mesh_radius_error(&pt.orbit, r);
            assert!(e < 1e-10, "σ = {sigma}, α = {}: {e:e}", pt.parameter);
            assert_eq!(pt.stable, sigma < 0.0);
            assert_eq!(pt.unstable, usize::from(sigma > 0.0));
        }
    }
}

/// RK4 for the orbit and its variational equation over one period: the monodromy matrix.
fn rk4_monodromy(x0: &[f64], mu: f64, period: f64, steps: usize) -> [f64; 4] {
    let f = |s: &[f64; 6]| -> [f64; 6] {
        let (x, y) = (s[0], s[1]);
        let j = [0.0, 1.0, -2.0 * mu * x * y - 1.0, mu * (1.0 - x * x)];
        // Φ' = J Φ, Φ = [[s2, s3], [s4, s5]]
        [
            y,
            mu * (1.0 - x * x) * y - x,
            j[0] * s[2] + j[1] * s[4],
            j[0] * s[3] + j[1] * s[5],
            j[2] * s[2] + j[3] * s[4],
            j[2] * s[3] + j[3] * s[5],
        ]
    };
    let mut s = [x0[0], x0[1], 1.0, 0.0, 0.0, 1.0];
    let h = period / steps as f64;
    let add = |a: &[f64; 6], b: &[f64; 6], c: f64| -> [f64; 6] {
        let mut o = *a;
        for i in 0..6 {
            o[i] += c * b[i];
        }
        o
    };
    for _ in 0..steps {
        let k1 = f(&s);
        let k2 = f(&add(&s, &k1, h / 2.0));
        let k3 = f(&add(&s, &k2, h / 2.0));
        let k4 = f(&add(&s, &k3, h));
        for i in 0..6 {
            s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    [s[2], s[3], s[4], s[5]]
}

#[test]
fn van_der_pol_period_and_multiplier() {
    // from the near-circle at μ = 0.1 to μ = 1, landing on the bound
    let mesh = Mesh::uniform(40, 4).unwrap();
    let guess = PeriodicOrbit::from_fn(mesh, 2, 2.0 * PI, |t, x| {
        x[0] = 2.0 * (2.0 * PI * t).cos();
        x[1] = -2.0 * (2.0 * PI * t).sin();
    });
    let s = CycleSettings {
        continuation: ContinuationSettings {
            ds: 0.05,
            ds_max: 0.2,
            max_steps: 200,
            bounds: vec![(0.0, 1.0)],
            newton_tol: 1e-12,
            ..CycleSettings::default().continuation
        },
        ..Default::default()
    };
    let br = continue_cycles(&VanDerPol, &guess, &[0.1], "mu", None, &s).unwrap();
    let last = br.points.last().unwrap();
    assert!((last.parameter - 1.0).abs() < 1e-12);
    assert!(
        (last.period - 6.663_286_859_323_13).abs() < 1e-8,
        "period {}",
        last.period
    );
    assert!(br.mesh_adaptations > 0);
    // non-trivial multiplier against an RK4 monodromy integration
    let mono = rk4_monodromy(last.orbit.point(0), 1.0, last.period, 40000);
    let tr = mono[0] + mono[3];
    let det = mono[0] * mono[3] - mono[1] * mono[2];
    let disc = (tr * tr / 4.0 - det).sqrt();
    let (l1, l2) = (tr / 2.0 + disc, tr / 2.0 - disc);
    assert!((l1 - 1.0).abs() < 1e-8, "RK4 trivial multiplier {l1}");
    let mu = last.multipliers[1 - last.trivial];
    assert!(mu.im == 0.0 && (mu.re - l2).abs() < 1e-6, "{mu} vs {l2}");
    assert!(last.stable && last.trivial_multiplier_error < 1e-8);
}

/// A chord solve with the factors of the last condensed solve gives bit for bit the condensed
/// solve at the same point and border for another right-hand side (the general kernels and the
/// copies with constant sizes), and declines at another point or border.
#[test]
fn chord_solve_reuses_the_last_condensation_bit_for_bit() {
    let vdp_orbit = PeriodicOrbit::from_fn(Mesh::uniform(4, 3).unwrap(), 2, 6.0, |t, x| {
        x[0] = 2.0 * (2.0 * PI * t).cos() + 0.1 * (4.0 * PI * t).sin();
        x[1] = -1.8 * (2.0 * PI * t).sin();
    });
    let vdp = CycleProblem::new(&VanDerPol, &[0.7], 0, &vdp_orbit, None).unwrap();
    check_chord_solve(&vdp, &vdp.pack(&vdp_orbit, 0.7).unwrap());
    let valve = VesselValve::default();
    let point = ValvePoint::from_vector([0.39, 3.0, 6.0, 8.0]).unwrap();
    let params = VesselValve::parameters(&point);
    let orbit = PeriodicOrbit::from_fn(Mesh::uniform(5, 4).unwrap(), 3, 3.5, |t, x| {
        x[0] = 2.0 + 0.6 * (2.0 * PI * t).cos();
        x[1] = 0.3 * (2.0 * PI * t).sin();
        x[2] = 1.0 + 0.2 * (2.0 * PI * t + 0.4).cos();
    });
    let q = valve.parameter_index("q").unwrap();
    let pr = CycleProblem::new(&valve, &params, q, &orbit, None).unwrap();
    check_chord_solve(&pr, &pr.pack(&orbit, params[q]).unwrap());
}

/// A problem re-anchored with `into_reference` (which hands its condensation workspace on when
/// the mesh has the same sizes) solves bit for bit as one built afresh with `with_reference`,
/// and its inherited factors are not taken for its own (no chord step before a condensation);
/// on a mesh of other sizes it builds its own workspace.
#[test]
fn a_re_anchored_problem_solves_as_a_new_one_bit_for_bit() {
    let valve = VesselValve::default();
    let point = ValvePoint::from_vector([0.39, 3.0, 6.0, 8.0]).unwrap();
    let params = VesselValve::parameters(&point);
    let q = valve.parameter_index("q").unwrap();
    let orbit_on = |mesh: Mesh, shift: f64| {
        PeriodicOrbit::from_fn(mesh, 3, 3.5, move |t, x| {
            x[0] = 2.0 + 0.6 * (2.0 * PI * t + shift).cos();
            x[1] = 0.3 * (2.0 * PI * t + shift).sin();
            x[2] = 1.0 + 0.2 * (2.0 * PI * t + 0.4).cos();
        })
    };
    let first = orbit_on(Mesh::uniform(5, 4).unwrap(), 0.0);
    let pr = CycleProblem::new(&valve, &params, q, &first, None).unwrap();
    let u = pr.pack(&first, params[q]).unwrap();
    let nu = u.len();
    let border: Vec<f64> = (0..nu).map(|i| 0.1 + (i as f64 * 0.37).sin()).collect();
    let rhs: Vec<f64> = (0..nu).map(|i| (i as f64 * 1.3).cos()).collect();
    pr.solve_bordered(&u, &border, &rhs).unwrap().unwrap();
    assert!(pr.solve_bordered_again(&u, &border, &rhs).is_some());
    for (reference, same_sizes) in [
        (orbit_on(Mesh::uniform(5, 4).unwrap(), 0.3), true),
        (orbit_on(Mesh::uniform(7, 4).unwrap(), 0.3), false),
    ] {
        let pr = CycleProblem::new(&valve, &params, q, &first, None).unwrap();
        pr.solve_bordered(&u, &border, &rhs).unwrap().unwrap();
        let fresh = pr.with_reference(&reference).unwrap();
        let moved = pr.into_reference(&reference).unwrap();
        if same_sizes {
            // the factors handed on are those of (u, border) for the old phase condition
            assert!(moved.solve_bordered_again(&u, &border, &rhs).is_none());
        }
        let v = moved.pack(&reference, params[q]).unwrap();
        let nv = v.len();
        assert_eq!(nv == nu, same_sizes);
        let border: Vec<f64> = (0..nv).map(|i| 0.1 + (i as f64 * 0.37).sin()).collect();
        let rhs: Vec<f64> = (0..nv).map(|i| (i as f64 * 1.3).cos()).collect();
        let a = fresh.solve_bordered(&v, &border, &rhs).unwrap().unwrap();
        let b = moved.solve_bordered(&v, &border, &rhs).unwrap().unwrap();
        assert!(a.iter().all(|x| x.is_finite()));
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.to_bits(), y.to_bits(), "{x} vs {y}");
        }
        // the multipliers from the moved workspace's condensation are the fresh ones too
        let (ma, _) = fresh.multipliers(&v).unwrap();
        let (mb, _) = moved.multipliers(&v).unwrap();
        assert_eq!(ma, mb);
    }
}

/// [`chord_solve_reuses_the_last_condensation_bit_for_bit`] for the problem `pr` at u.
fn check_chord_solve<M: VectorField>(pr: &CycleProblem<'_, M>, u: &[f64]) {
    let nu = u.len();
    let border: Vec<f64> = (0..nu).map(|i| 0.1 + (i as f64 * 0.37).sin()).collect();
    let rhs1: Vec<f64> = (0..nu).map(|i| (i as f64 * 1.3).cos()).collect();
    let rhs2: Vec<f64> = (0..nu).map(|i| (i as f64 * 0.7).sin() - 0.1).collect();
    let first = pr.solve_bordered(u, &border, &rhs1).unwrap().unwrap();
    let chord = pr.solve_bordered_again(u, &border, &rhs2).unwrap().unwrap();
    let full = pr.solve_bordered(u, &border, &rhs2).unwrap().unwrap();
    assert!(first.iter().zip(&full).any(|(a, b)| a != b));
    for (c, f) in chord.iter().zip(&full) {
        assert_eq!(c.to_bits(), f.to_bits(), "{c} vs {f}");
    }
    let mut v = u.to_vec();
    v[0] += 1e-9;
    assert!(pr.solve_bordered_again(&v, &border, &rhs2).is_none());
    let mut other = border.clone();
    other[1] += 1e-9;
    assert!(pr.solve_bordered_again(u, &other, &rhs2).is_none());
}

/// The condensed bordered solve agrees with a dense LU of the assembled Jacobian, and the
/// assembled Jacobian agrees with central differences of the residual.
#[test]
fn condensed_solve_matches_dense_solve() {
    let mesh = Mesh::uniform(3, 3).unwrap();
    let orbit = PeriodicOrbit::from_fn(mesh, 2, 6.0, |t, x| {
        x[0] = 2.0 * (2.0 * PI * t).cos() + 0.1 * (4.0 * PI * t).sin();
        x[1] = -1.8 * (2.0 * PI * t).sin();
    });
    let pr = CycleProblem::new(&VanDerPol, &[0.7], 0, &orbit, None).unwrap();
    let u = pr.pack(&orbit, 0.7).unwrap();
    check_condensed_against_dense(&pr, &u);
}

/// The same for a 3-dimensional system at NCOL 4 (the vessel–valve system off its seat), whose
/// assembly, residual and block eliminations run in the copies with constant sizes (12 × 18
/// interval blocks, 6 × 12 chain blocks).
#[test]
fn condensed_solve_matches_dense_solve_in_three_dimensions_at_ncol_4() {
    let valve = VesselValve::default();
    let point = ValvePoint::from_vector([0.39, 3.0, 6.0, 8.0]).unwrap();
    let params = VesselValve::parameters(&point);
    let mesh = Mesh::uniform(5, 4).unwrap();
    let orbit = PeriodicOrbit::from_fn(mesh, 3, 3.5, |t, x| {
        x[0] = 2.0 + 0.6 * (2.0 * PI * t).cos() + 0.05 * (4.0 * PI * t).sin();
        x[1] = 0.3 * (2.0 * PI * t).sin();
        x[2] = 1.0 + 0.2 * (2.0 * PI * t + 0.4).cos();
    });
    let q = valve.parameter_index("q").unwrap();
    let pr = CycleProblem::new(&valve, &params, q, &orbit, None).unwrap();
    let u = pr.pack(&orbit, params[q]).unwrap();
    check_condensed_against_dense(&pr, &u);
}

/// The dense Jacobian of `pr` at u against central differences of its residual, and the
/// condensed bordered solve against a dense LU of the bordered Jacobian.
fn check_condensed_against_dense<M: VectorField>(pr: &CycleProblem<'_, M>, u: &[f64]) {
    let u = u.to_vec();
    let nu = u.len();
    let m = nu - 1;
    let mut jac = vec![0.0; m * nu];
    pr.jacobian(&u, &mut jac).unwrap();
    let mut gp = vec![0.0; m];
    let mut gm = vec![0.0; m];
    for c in 0..nu {
        let h = 1e-6;
        let mut v = u.clone();
        v[c] += h;
        pr.residual(&v, &mut gp).unwrap();
        v[c] -= 2.0 * h;
        pr.residual(&v, &mut gm).unwrap();
        for r in 0..m {
            let fd = (gp[r] - gm[r]) / (2.0 * h);
            assert!(
                (fd - jac[r * nu + c]).abs() < 1e-6 * (1.0 + fd.abs()),
                "J[{r}][{c}] = {} vs {fd}",
                jac[r * nu + c]
            );
        }
    }
    let border: Vec<f64> = (0..nu).map(|i| 0.1 + (i as f64 * 0.37).sin()).collect();
    let rhs: Vec<f64> = (0..nu).map(|i| (i as f64 * 1.3).cos()).collect();
    let mut a = jac.clone();
    a.extend_from_slice(&border);
    let dense = prv_continuation::core::linalg::solve(&a, &rhs, nu, "test").unwrap();
    let cond = pr.solve_bordered(&u, &border, &rhs).unwrap().unwrap();
    let scale = dense.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
    for (d, c) in dense.iter().zip(&cond) {
        assert!((d - c).abs() < 1e-10 * scale, "{d} vs {c}");
    }
}

/// A stable circle `r = 1` (ω = 1, T = 2π) carrying a two-dimensional normal bundle `(u, v)`.
/// With `twist = true` the bundle turns by half a revolution per period,
/// `(u, v)' = [(a+b)/2 I + (a−b)/2 [[x, y], [y, −x]] + ½J](u, v)`, so in the frame rotating by θ/2
/// it is `diag(a, b)` and the multipliers are `1, e^{−2T}, −e^{aT}, −e^{bT}`: a period doubling at
/// a = 0. With `twist = false`, `(u, v)' = (a I + γ J)(u, v)`: multipliers `e^{(a ± iγ)T}`, a
/// Neimark–Sacker point at a = 0. Parameters `[a, b, gamma]`.
struct Bundle {
    twist: bool,
}

impl Parameterised for Bundle {
    fn parameter_names(&self) -> &[&'static str] {
        &["a", "b", "gamma"]
    }
}

impl VectorField for Bundle {
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&self, z: &[f64], p: &[f64], dz: &mut [f64]) {
        let (x, y, u, v) = (z[0], z[1], z[2], z[3]);
        let r2 = x * x + y * y;
        dz[0] = -y + x * (1.0 - r2);
        dz[1] = x + y * (1.0 - r2);
        if self.twist {
            let (s, d) = ((p[0] + p[1]) / 2.0, (p[0] - p[1]) / 2.0);
            dz[2] = s * u + d * (x * u + y * v) - 0.5 * v;
            dz[3] = s * v + d * (y * u - x * v) + 0.5 * u;
        } else {
            dz[2] = p[0] * u - p[2] * v;
            dz[3] = p[2] * u + p[0] * v;
        }
    }
    fn jacobian(&self, z: &[f64], p: &[f64], j: &mut [f64]) {
        let (x, y, u, v) = (z[0], z[1], z[2], z[3]);
        let r2 = x * x + y * y;
        j.iter_mut().for_each(|e| *e = 0.0);
        j[0] = 1.0 - r2 - 2.0 * x * x;
        j[1] = -1.0 - 2.0 * x * y;
        j[4] = 1.0 - 2.0 * x * y;
        j[5] = 1.0 - r2 - 2.0 * y * y;
        if self.twist {
            let (s, d) = ((p[0] + p[1]) / 2.0, (p[0] - p[1]) / 2.0);
            j[8..12].copy_from_slice(&[d * u, d * v, s + d * x, d * y - 0.5]);
            j[12..16].copy_from_slice(&[-d * v, d * u, d * y + 0.5, s - d * x]);
        } else {
            j[10] = p[0];
            j[11] = -p[2];
            j[14] = p[2];
            j[15] = p[0];
        }
    }
}

fn bundle_branch(twist: bool) -> prv_continuation::CycleBranch {
    let mesh = Mesh::uniform(30, 4).unwrap();
    let guess = PeriodicOrbit::from_fn(mesh, 4, 2.0 * PI, |t, z| {
        z[0] = (2.0 * PI * t).cos();
        z[1] = (2.0 * PI * t).sin();
        z[2] = 0.0;
        z[3] = 0.0;
    });
    let s = CycleSettings {
        continuation: ContinuationSettings {
            ds: 0.05,
            ds_max: 0.1,
            max_steps: 50,
            bounds: vec![(-0.3, 0.3)],
            ..CycleSettings::default().continuation
        },
        ..Default::default()
    };
    continue_cycles(
        &Bundle { twist },
        &guess,
        &[-0.3, -1.0, 0.37],
        "a",
        None,
        &s,
    )
    .unwrap()
}

#[test]
fn period_doubling_located_with_closed_form_multipliers() {
    let br = bundle_branch(true);
    let t = 2.0 * PI;
    for pt in &br.points {
        let a = pt.parameter;
        let exact = [1.0, (-2.0 * t).exp(), -(a * t).exp(), -(-t).exp()];
        for e in exact {
            let d = pt
                .multipliers
                .iter()
                .map(|z| (z - e).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                d < 1e-9 * e.abs().max(1.0),
                "a = {a}: {e} not in {:?}",
                pt.multipliers
            );
        }
        assert_eq!(pt.stable, a < -1e-6, "a = {a}");
    }
    let pd: Vec<_> = br.of_kind(CycleSpecialKind::PeriodDoubling).collect();
    assert_eq!(pd.len(), 1);
    assert!(
        pd[0].point.parameter.abs() < 1e-9,
        "{}",
        pd[0].point.parameter
    );
    assert_eq!(br.special.len(), 1, "only the PD point");
}

#[test]
fn neimark_sacker_located_with_closed_form_multipliers() {
    let br = bundle_branch(false);
    let t = 2.0 * PI;
    for pt in &br.points {
        let a = pt.parameter;
        let lam = (Complex64::new(a, 0.37) * t).exp();
        let d = pt
            .multipliers
            .iter()
            .map(|z| (z - lam).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            d < 1e-9 * lam.norm(),
            "a = {a}: {lam} not in {:?}",
            pt.multipliers
        );
    }
    let ns: Vec<_> = br.of_kind(CycleSpecialKind::NeimarkSacker).collect();
    assert_eq!(ns.len(), 1);
    assert!(
        ns[0].point.parameter.abs() < 1e-9,
        "{}",
        ns[0].point.parameter
    );
    assert_eq!(br.special.len(), 1);
}

fn van_der_pol_at(mu: f64, ntst: usize, adapt: bool) -> prv_continuation::CyclePoint {
    let mesh = Mesh::uniform(ntst, 4).unwrap();
    let guess = PeriodicOrbit::from_fn(mesh, 2, 2.0 * PI, |t, x| {
        x[0] = 2.0 * (2.0 * PI * t).cos();
        x[1] = -2.0 * (2.0 * PI * t).sin();
    });
    let s = CycleSettings {
        continuation: ContinuationSettings {
            ds: 0.05,
            ds_max: 0.3,
            max_steps: 400,
            bounds: vec![(0.0, mu)],
            newton_tol: 1e-11,
            ..CycleSettings::default().continuation
        },
        adapt_mesh: adapt,
        ..Default::default()
    };
    let br = continue_cycles(&VanDerPol, &guess, &[0.1], "mu", None, &s).unwrap();
    let last = br.points.last().unwrap().clone();
    assert!((last.parameter - mu).abs() < 1e-12);
    last
}

/// On the relaxation oscillation of Van der Pol at μ = 5 the equidistributed mesh is an order of
/// magnitude more accurate than the uniform one with the same NTST, and the mesh error estimate
/// says so.
#[test]
fn mesh_adaptation_on_a_relaxation_oscillation() {
    let reference = van_der_pol_at(5.0, 160, true);
    // literature: T(μ = 5) = 11.6123 (e.g. Grasman, *Asymptotic methods for relaxation
    // oscillations*, table of Van der Pol periods)
    assert!(
        (reference.period - 11.6123).abs() < 2e-4,
        "{}",
        reference.period
    );
    let adapted = van_der_pol_at(5.0, 25, true);
    let uniform = van_der_pol_at(5.0, 25, false);
    let ea = (adapted.period - reference.period).abs();
    let eu = (uniform.period - reference.period).abs();
    eprintln!(
        "μ = 5, NTST = 25: period error adapted {ea:e}, uniform {eu:e}; mesh error {:e} vs {:e}",
        adapted.mesh_error, uniform.mesh_error
    );
    assert!(ea < eu / 10.0, "adapted {ea:e}, uniform {eu:e}");
    assert!(adapted.mesh_error < uniform.mesh_error / 10.0);
    let h: Vec<f64> = adapted
        .orbit
        .mesh
        .t
        .windows(2)
        .map(|w| w[1] - w[0])
        .collect();
    let (hmin, hmax) = h
        .iter()
        .fold((1.0_f64, 0.0_f64), |(a, b), x| (a.min(*x), b.max(*x)));
    assert!(hmax / hmin > 3.0, "mesh not graded: {hmin} … {hmax}");
}

#[test]
fn fold_of_cycles_of_the_bautin_normal_form() {
    let (omega, b, d): (f64, f64, f64) = (1.0, 0.3, -0.2);
    let beta1: f64 = -0.15;
    let r_out = ((1.0 + (1.0 + 4.0 * beta1).sqrt()) / 2.0).sqrt();
    let mesh = Mesh::uniform(20, 4).unwrap();
    let s = CycleSettings {
        continuation: ContinuationSettings {
            ds: -0.02,
            ds_max: 0.05,
            max_steps: 300,
            bounds: vec![(-0.3, beta1)],
            newton_tol: 1e-12,
            ..CycleSettings::default().continuation
        },
        ..Default::default()
    };
    let p = [beta1, omega, 1.0, b, -1.0, d];
    let br = continue_cycles(
        &Bautin,
        &circle(mesh, r_out, 2.0 * PI / omega),
        &p,
        "beta1",
        None,
        &s,
    )
    .unwrap();
    let folds: Vec<_> = br.of_kind(CycleSpecialKind::Fold).collect();
    assert_eq!(folds.len(), 1);
    let f = &folds[0].point;
    assert!(
        (f.parameter + 0.25).abs() < 1e-9,
        "LPC at β₁ = {}",
        f.parameter
    );
    assert!(mesh_radius_error(&f.orbit, 0.5f64.sqrt()) < 1e-9);
    let t_fold = 2.0 * PI / (omega + b * 0.5 + d * 0.25);
    assert!((f.period - t_fold).abs() < 1e-9, "{} vs {t_fold}", f.period);
    // the branch comes back on the inner cycle to the bound
    let last = br.points.last().unwrap();
    assert!((last.parameter - beta1).abs() < 1e-12);
    let r_in = ((1.0 - (1.0 + 4.0 * beta1).sqrt()) / 2.0).sqrt();
    assert!(mesh_radius_error(&last.orbit, r_in) < 1e-10);
    for (i, pt) in br.points.iter().enumerate() {
        let x = pt.orbit.point(0);
        let r2 = x[0] * x[0] + x[1] * x[1];
        let mu = (2.0 * r2 * (1.0 - 2.0 * r2) * pt.period).exp();
        let got = pt.multipliers[1 - pt.trivial];
        assert!(
            (got.re - mu).abs() < 1e-8 * mu.max(1.0),
            "β₁ = {}: {got} vs {mu}",
            pt.parameter
        );
        if (r2 - 0.5).abs() > 1e-3 {
            assert_eq!(pt.stable, i <= folds[0].after, "β₁ = {}", pt.parameter);
        }
    }
}
