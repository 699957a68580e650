//! Manual stepping: a [`Stepper`] driven step by step reproduces the solvers bit for bit.

use prv_integrate::*;
use prv_zoo::{BouncingBall as Ball, HarmonicOscillator as Oscillator};

/// The parts of two trajectories that must agree exactly.
fn assert_identical(a: &Trajectory, b: &Trajectory) {
    assert_eq!(a.times, b.times);
    assert_eq!(a.states, b.states);
    assert_eq!(a.x_final, b.x_final);
    assert_eq!(a.t_final.to_bits(), b.t_final.to_bits());
    assert_eq!(a.mode_final, b.mode_final);
    assert_eq!(a.events, b.events);
    assert_eq!(a.termination, b.termination);
    assert_eq!(a.stats.rhs_evals, b.stats.rhs_evals);
    assert_eq!(a.stats.accepted, b.stats.accepted);
    assert_eq!(a.stats.rejected, b.stats.rejected);
    assert_eq!(a.stats.events, b.stats.events);
    assert_eq!(a.stats.accumulations, b.stats.accumulations);
    assert_eq!(a.dense.is_some(), b.dense.is_some());
}

#[test]
fn manual_stepping_reproduces_solve_ode_bit_for_bit() {
    for method in [Method::Dopri5, Method::Dop853, Method::Rosenbrock23] {
        for storage in [Storage::Dense, Storage::Steps] {
            let opts = SolverOptions {
                storage,
                ..SolverOptions::with(method, 1e-9, 1e-11)
            };
            let (p, x0, span) = ([2.0], [1.0, 0.0], (0.0, 7.5));
            let solved = solve_ode(&Oscillator, &p, &x0, span, &opts).unwrap();
            let mut stepper = Stepper::ode(&Ivp::new(&Oscillator, &p, &x0, span), &opts).unwrap();
            let mut steps = 0usize;
            let mut last_t = stepper.t();
            while stepper.step(&mut NoObserver).unwrap().is_none() {
                assert!(stepper.t() > last_t);
                last_t = stepper.t();
                steps += 1;
            }
            assert_eq!(stepper.termination(), Some(Termination::Completed));
            // a finished stepper stays finished
            assert_eq!(
                stepper.step(&mut NoObserver).unwrap(),
                Some(Termination::Completed)
            );
            let by_hand = stepper.into_trajectory();
            assert_identical(&by_hand, &solved);
            assert_eq!(steps as u64 + 1, solved.stats.accepted);
            let (a, b) = (by_hand.dense, solved.dense);
            if let (Some(a), Some(b)) = (a, b) {
                let (mut ya, mut yb) = ([0.0; 2], [0.0; 2]);
                for k in 0..=100 {
                    let t = 7.5 * k as f64 / 100.0;
                    a.eval(t, &mut ya).unwrap();
                    b.eval(t, &mut yb).unwrap();
                    assert_eq!(ya, yb);
                }
            }
        }
    }
}

#[test]
fn manual_stepping_sees_the_same_steps_as_the_observed_solve() {
    let opts = SolverOptions::with(Method::Dop853, 1e-8, 1e-10);
    let (p, x0, span) = ([1.0], [0.5, 0.5], (0.0, 4.0));
    let mut observed = Vec::new();
    let mut record = |s: &StepView<'_>| {
        let mut mid = [0.0; 2];
        s.eval(0.5 * (s.t0 + s.t1), &mut mid);
        observed.push((s.t0, s.t1, mid));
        Control::Continue
    };
    let solved = solve_ode_observed(&Oscillator, &p, &x0, span, &opts, &mut record).unwrap();
    let mut stepped = Vec::new();
    let mut stepper = Stepper::ode(&Ivp::new(&Oscillator, &p, &x0, span), &opts).unwrap();
    loop {
        let mut record = |s: &StepView<'_>| {
            let mut mid = [0.0; 2];
            s.eval(0.5 * (s.t0 + s.t1), &mut mid);
            stepped.push((s.t0, s.t1, mid));
            Control::Continue
        };
        if stepper.step(&mut record).unwrap().is_some() {
            break;
        }
    }
    assert_eq!(stepped, observed);
    assert_identical(&stepper.into_trajectory(), &solved);
}

#[test]
fn manual_stepping_reproduces_solve_hybrid_with_impacts_and_accumulation() {
    let opts = SolverOptions::with(Method::Dopri5, 1e-10, 1e-12);
    let ev = EventOptions::default();
    let (p, x0, span) = ([9.81, 0.8], [1.0, 0.0], (0.0, 6.0));
    let ivp = Ivp::new(&Ball, &p, &x0, span);
    let solved = solve_hybrid(&ivp, &opts, &ev, &mut NoObserver).unwrap();
    assert!(solved.stats.events > 3);
    let mut stepper = Stepper::hybrid(&ivp, &opts, &ev).unwrap();
    while stepper.step(&mut NoObserver).unwrap().is_none() {}
    assert_eq!(stepper.events().len(), solved.events.len());
    assert_identical(&stepper.into_trajectory(), &solved);
}

#[test]
fn a_stepper_left_early_reports_a_stop_by_the_caller() {
    let opts = SolverOptions::with(Method::Dopri5, 1e-8, 1e-10);
    let (p, x0) = ([1.0], [1.0, 0.0]);
    let mut stepper = Stepper::ode(&Ivp::new(&Oscillator, &p, &x0, (0.0, 10.0)), &opts).unwrap();
    while stepper.t() < 2.0 {
        assert!(stepper.step(&mut NoObserver).unwrap().is_none());
    }
    assert_eq!(stepper.state().len(), 2);
    let tr = stepper.into_trajectory();
    assert_eq!(tr.termination, Termination::ObserverStop);
    assert!(tr.t_final >= 2.0 && tr.t_final < 10.0);
}
