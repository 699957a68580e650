//! A periodic-orbit branch as a diagram draws it: (q, min y1, max y1, stable) in continuation
//! order, with a legend label. Built from a continuation result (smooth cycles from collocation,
//! or impacting orbits); the analysis only draws it and never fabricates one.

use serde::Serialize;

/// A point of a periodic-orbit branch from continuation, in the diagram's coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CycleSeriesPoint {
    /// Flow rate.
    pub q: f64,
    /// Smallest lift on the orbit.
    pub y1_min: f64,
    /// Largest lift on the orbit.
    pub y1_max: f64,
    /// Orbital stability (drawn solid when stable, dashed when not).
    pub stable: bool,
}

/// A periodic-orbit branch (smooth cycles from collocation, or impacting orbits), supplied by a
/// continuation engine; the analysis only draws it and never fabricates one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleSeries {
    /// Legend label.
    pub label: String,
    /// The branch points in continuation order.
    pub points: Vec<CycleSeriesPoint>,
}
