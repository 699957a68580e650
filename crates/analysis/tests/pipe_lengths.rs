//! The pipe lengths of a physical valve's verdict: the critical delays of Eq 56 (closed form, at
//! the frequencies of Eq 39) against the unstable-root counts of the computed DDAE spectrum just
//! inside and outside every boundary, and the conversion to metres.

use prv_analysis::pipe::{critical_delays, pipe_spectrum, PipeCase};
use prv_analysis::{pipe_length_margins, PipeLengths};
use prv_continuation::delay::hopf::HopfOptions;
use prv_model::closed_form::pipe::PipeLinearisation;
use prv_model::valve::point::PipeValues;
use prv_model::PipePoint;
use prv_model::ValvePoint;
use prv_model::{Dimensionless, PhysicalValve};

const TAU_MAX: f64 = 4.0;

fn margins(valve: &PhysicalValve) -> PipeLengths {
    pipe_length_margins(valve, TAU_MAX, &HopfOptions::default())
        .unwrap()
        .unwrap()
}

/// Unstable roots of `valve` with its pipe length replaced by `l` [m].
fn count_at_length(valve: &PhysicalValve, case: &PipeCase, beta: f64, l: f64) -> Option<usize> {
    let sc = valve.scales().unwrap();
    let a = valve.pipe.unwrap().sound_speed;
    let tau = 2.0 * l * sc.omega_n / a;
    pipe_spectrum(case, beta, tau, None, &HopfOptions::default())
        .unwrap()
        .unstable_count
}

fn case_of(valve: &PhysicalValve) -> (PipeCase, f64) {
    let d = valve.dimensionless().unwrap();
    (
        PipeCase {
            q: d.q,
            zeta: d.zeta,
            phi: d.phi.unwrap(),
            delta: d.delta,
        },
        d.beta,
    )
}

fn check_boundaries(valve: &PhysicalValve) -> PipeLengths {
    let m = margins(valve);
    let (case, beta) = case_of(valve);
    assert!(!m.critical_lengths.is_empty(), "{m:?}");
    // every critical delay lies on Eq 56's boundary at the valve's β
    let lin = PipeLinearisation::new(
        &PipePoint::new(
            ValvePoint::from_vector([case.zeta, case.delta, 1.0, case.q]).unwrap(),
            PipeValues {
                tau: 0.0,
                phi: case.phi,
                stiffness: None,
            },
        )
        .unwrap(),
    )
    .unwrap();
    for c in &m.delays.as_ref().unwrap().critical {
        let b = lin.beta_critical(c.tau, c.omega).unwrap();
        assert!(
            (b - beta).abs() < 1e-9 * beta,
            "tau {}: beta_cr {b} vs {beta}",
            c.tau
        );
    }
    // the root count changes by a pair across every critical length, and only there: counts
    // just inside and just outside each boundary, and at five points inside every interval
    for &(l, _) in &m.critical_lengths {
        let below = count_at_length(valve, &case, beta, l * (1.0 - 1e-4)).unwrap();
        let above = count_at_length(valve, &case, beta, l * (1.0 + 1e-4)).unwrap();
        assert_eq!(below.abs_diff(above), 2, "at l = {l} m: {below} -> {above}");
    }
    let sc = valve.scales().unwrap();
    let a = valve.pipe.unwrap().sound_speed;
    // the removable points of Eq 56 (common zeros of its numerator and denominator, where the
    // equation a sin θ + b cos θ + k = 0 holds for every β) are not crossings
    let mut removable = 0;
    for om in lin.critical_frequencies().unwrap() {
        let w2m1 = om * om - 1.0;
        let (s, c) = (lin.s, lin.c);
        let t0 = 2.0 * (-(s - c * w2m1) / (2.0 * case.zeta * om * c)).atan();
        let mut theta = t0.rem_euclid(2.0 * std::f64::consts::PI);
        while theta <= om * TAU_MAX {
            let l = theta / om * a / (2.0 * sc.omega_n);
            let below = count_at_length(valve, &case, beta, l * (1.0 - 1e-4));
            let above = count_at_length(valve, &case, beta, l * (1.0 + 1e-4));
            assert_eq!(below, above, "removable point l = {l} m");
            removable += 1;
            theta += 2.0 * std::f64::consts::PI;
        }
    }
    assert!(removable > 0);
    for iv in &m.delays.as_ref().unwrap().intervals {
        for k in 1..=5 {
            let tau = iv.tau_min + (iv.tau_max - iv.tau_min) * k as f64 / 6.0;
            let l = tau * a / (2.0 * sc.omega_n);
            assert_eq!(
                count_at_length(valve, &case, beta, l),
                iv.unstable_count,
                "inside [{}, {}]",
                iv.tau_min,
                iv.tau_max
            );
        }
    }
    // stable ranges in metres: stable just inside both ends, unstable just outside inner ends
    for &(la, lb) in &m.stable_ranges {
        assert!(lb > la);
        for l in [la + 1e-4 * (lb - la), lb - 1e-4 * (lb - la)] {
            assert_eq!(count_at_length(valve, &case, beta, l), Some(0), "l = {l}");
        }
        if la > 0.0 {
            assert_ne!(
                count_at_length(valve, &case, beta, la * (1.0 - 1e-4)),
                Some(0)
            );
        }
        if lb < m.searched_to {
            assert_ne!(
                count_at_length(valve, &case, beta, lb * (1.0 + 1e-4)),
                Some(0)
            );
        }
    }
    // the valve's own length is classified consistently with the ranges
    let inside = m
        .stable_ranges
        .iter()
        .any(|&(la, lb)| m.length > la && m.length < lb);
    assert_eq!(inside, m.stable_at_length, "{m:?}");
    // l = τ a / (2 ω_n), the inverse of the conversion the valve itself uses
    let d = valve.dimensionless().unwrap();
    let back = valve
        .with_dimensionless(&Dimensionless {
            tau: Some(m.delays.as_ref().unwrap().critical[0].tau),
            ..d
        })
        .unwrap();
    let l0 = m.critical_lengths[0].0;
    assert!((back.pipe.unwrap().length - l0).abs() < 1e-12 * l0);
    m
}

#[test]
fn example_valve_pipe_lengths_against_root_counts() {
    let valve = PhysicalValve::example();
    let m = check_boundaries(&valve);
    eprintln!(
        "critical lengths {:?}\nstable ranges {:?} (searched to {} m)\nown {} m stable {}",
        m.critical_lengths, m.stable_ranges, m.searched_to, m.length, m.stable_at_length
    );
}

#[test]
fn a_valve_stable_at_short_pipes_loses_stability_at_a_critical_length() {
    // a larger vessel (β below the lower boundary at τ = 0: stable without a pipe): stable for
    // short pipes, and the first stable range starts at l = 0
    let valve = PhysicalValve::example();
    let d = valve.dimensionless().unwrap();
    let lin = prv_model::closed_form::vessel_valve::beta_boundaries(
        &ValvePoint::from_vector([d.zeta, d.delta, 1.0, d.q]).unwrap(),
    )
    .unwrap()
    .unwrap();
    let big = valve
        .with_dimensionless(&Dimensionless {
            beta: 0.5 * lin.0,
            ..d
        })
        .unwrap();
    let m = check_boundaries(&big);
    assert_eq!(m.stable_ranges.first().map(|r| r.0), Some(0.0), "{m:?}");
    eprintln!("{:?} {:?}", m.critical_lengths, m.stable_ranges);
}

#[test]
fn no_pipe_no_lengths_and_bad_search_range_is_an_error() {
    let mut valve = PhysicalValve::example();
    let (case, beta) = case_of(&valve);
    assert!(critical_delays(&case, beta, 0.0).is_err());
    assert!(critical_delays(&case, beta, f64::NAN).is_err());
    valve.pipe = None;
    assert!(
        pipe_length_margins(&valve, TAU_MAX, &HopfOptions::default())
            .unwrap()
            .is_none()
    );
}
