//! The caller's stop request ([`Progress::stop_requested`]): the maps end with
//! `AnalysisError::Interrupted`, the watched continuations stop with `termination:
//! "interrupted"`; and the map over given values is the map over the axis' values.

use prv_analysis::cycles::{valve_cycles, valve_cycles_watched, CyclesOptions};
use prv_analysis::{
    emergency_map, emergency_map_at, AnalysisError, Axis, MapOptions, Progress, SteadyOptions,
};
use prv_model::ValvePoint;
use std::sync::atomic::{AtomicU64, Ordering};

/// Asks to stop once `after` units of work are done.
struct StopAfter {
    after: u64,
    done: AtomicU64,
}

impl Progress for StopAfter {
    fn advance(&self, n: u64) {
        self.done.fetch_add(n, Ordering::Relaxed);
    }
    fn stop_requested(&self) -> bool {
        self.done.load(Ordering::Relaxed) >= self.after
    }
}

fn short_runs() -> MapOptions {
    MapOptions {
        steady: SteadyOptions {
            t_run: 100.0,
            ..SteadyOptions::emergency_map()
        },
        pipe: None,
    }
}

#[test]
fn a_map_asked_to_stop_ends_interrupted_before_its_end() {
    let point = ValvePoint::from_vector([0.39, 3.0, 1.0, 1.0]).unwrap();
    let q: Vec<f64> = (1..=8).map(|i| i as f64).collect();
    let beta = [1.0, 5.0];
    let stop = StopAfter {
        after: 2,
        done: AtomicU64::new(0),
    };
    let r = emergency_map_at(&point, &q, &beta, &short_runs(), &stop);
    assert_eq!(r, Err(AnalysisError::Interrupted));
    assert!(
        stop.done.load(Ordering::Relaxed) < 16,
        "stopped before the 16 points"
    );
}

#[test]
fn the_map_over_given_values_is_the_map_over_the_axis() {
    let point = ValvePoint::from_vector([0.39, 3.0, 1.0, 1.0]).unwrap();
    let q = Axis::new("--q", 1.0, 6.0, 3, false).unwrap();
    let beta = Axis::new("--beta", 1.0, 10.0, 2, true).unwrap();
    let none = prv_analysis::NoProgress;
    let by_axis = emergency_map(&point, &q, &beta, &short_runs(), &none).unwrap();
    let by_values =
        emergency_map_at(&point, &q.values(), &beta.values(), &short_runs(), &none).unwrap();
    assert_eq!(by_axis, by_values);
    let bad = emergency_map_at(&point, &[1.0, -2.0], &[1.0], &short_runs(), &none);
    assert!(matches!(bad, Err(AnalysisError::InvalidRange { name, .. }) if name == "q"));
}

#[test]
fn a_cycle_branch_asked_to_stop_ends_interrupted_and_shorter() {
    let o = CyclesOptions::default();
    let whole = valve_cycles(&o).unwrap();
    let stop = StopAfter {
        after: 3,
        done: AtomicU64::new(0),
    };
    let cut = valve_cycles_watched(&o, &stop).unwrap();
    assert_eq!(cut.termination, Some("interrupted"));
    assert_eq!(whole.termination, None);
    assert!(cut.points.len() < whole.points.len());
}
