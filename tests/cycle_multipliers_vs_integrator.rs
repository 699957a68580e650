//! Floquet multipliers of the collocation engine against a second method: the monodromy matrix
//! from integrating the variational equations with prv-integrate's DOP853 at tight tolerance,
//! along the valve's cycle branch of Fig 6b (ζ = 0.39, β = 6, δ = 3), on both sides of its fold.

use nalgebra::Matrix3;
use num_complex::Complex64;
use prv::continuation::cycles::branch::{cycles_from_hopf, CycleSettings};
use prv::continuation::Mesh;
use prv::continuation::{continue_equilibria, ContinuationSettings};
use prv::integrate::{solve_ode, Method, SolverOptions};
use prv::model::closed_form::vessel_valve::equilibrium;
use prv::model::{Parameterised, VectorField, VesselValve};
use prv_model::ValvePoint;

/// The valve with its variational equation Φ' = J(x) Φ appended (3 + 9 states).
struct Variational(VesselValve);

impl Parameterised for Variational {
    fn parameter_names(&self) -> &[&'static str] {
        self.0.parameter_names()
    }
}

impl VectorField for Variational {
    fn dim(&self) -> usize {
        12
    }
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) {
        self.0.rhs(&x[..3], p, &mut dx[..3]);
        let mut j = [0.0; 9];
        self.0.jacobian(&x[..3], p, &mut j);
        for r in 0..3 {
            for c in 0..3 {
                dx[3 + 3 * r + c] = (0..3).map(|k| j[3 * r + k] * x[3 + 3 * k + c]).sum();
            }
        }
    }
}

fn sorted(mut v: Vec<Complex64>) -> Vec<Complex64> {
    v.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(b.im.total_cmp(&a.im)));
    v
}

#[test]
fn collocation_multipliers_match_the_integrated_monodromy() {
    let valve = VesselValve::default();
    let (zeta, delta, beta) = (0.39, 3.0, 6.0);
    let q0 = 7.0;
    let e = equilibrium(&ValvePoint::from_vector([zeta, delta, beta, q0]).unwrap()).unwrap();
    let p = VesselValve::parameters(&ValvePoint::from_vector([zeta, delta, beta, q0]).unwrap());
    let eq = continue_equilibria(
        &valve,
        &[e.y1, 0.0, e.y3],
        &p,
        "q",
        &ContinuationSettings {
            ds: 0.05,
            ds_max: 0.05,
            max_steps: 500,
            bounds: vec![(q0, 9.0)],
            ..Default::default()
        },
    )
    .unwrap();
    let hopf = eq.hopf_points().next().expect("a Hopf point in [7, 9]");
    let settings = CycleSettings {
        continuation: ContinuationSettings {
            ds: 0.01,
            ds_max: 0.1,
            max_steps: 400,
            bounds: vec![(7.5, 8.6)],
            ..CycleSettings::default().continuation
        },
        ..Default::default()
    };
    let br = cycles_from_hopf(
        &valve,
        &eq,
        hopf,
        Mesh::uniform(100, 4).unwrap(),
        None,
        &settings,
    )
    .unwrap();
    let (mut stable_checked, mut unstable_checked) = (0, 0);
    for c in br.points.iter().step_by(7) {
        let mut pp = p;
        pp[VesselValve::Q] = c.parameter;
        let x0 = c.orbit.point(0);
        let s0 = [
            x0[0], x0[1], x0[2], 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0,
        ];
        let opts = SolverOptions::with(Method::Dop853, 1e-13, 1e-14);
        let traj = solve_ode(&Variational(valve), &pp, &s0, (0.0, c.period), &opts).unwrap();
        let end = traj.at(c.period).unwrap();
        // the orbit closes (a check of the collocation orbit itself)
        let gap = (0..3).map(|i| (end[i] - x0[i]).abs()).fold(0.0, f64::max);
        assert!(gap < 1e-6, "q = {}: orbit gap {gap:e}", c.parameter);
        let m = Matrix3::from_fn(|r, k| end[3 + 3 * r + k]);
        let integrated = sorted(
            m.complex_eigenvalues()
                .iter()
                .map(|z| Complex64::new(z.re, z.im))
                .collect(),
        );
        let collocated = sorted(c.multipliers.clone());
        for (a, b) in integrated.iter().zip(&collocated) {
            assert!(
                (a - b).norm() < 1e-6,
                "q = {}: {integrated:?} vs {collocated:?}",
                c.parameter
            );
        }
        if c.stable {
            stable_checked += 1;
        } else {
            unstable_checked += 1;
        }
    }
    assert!(
        stable_checked > 0 && unstable_checked > 0,
        "{stable_checked} stable, {unstable_checked} unstable"
    );
}
