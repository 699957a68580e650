//! # prv-analysis
//!
//! Valve answers composed from the model's closed forms and (as they land) the integrators and
//! continuation engines: the stability charts and minimal-damping maps of the paper's Figs 2–3,
//! and later the bifurcation diagrams, emergency-opening maps and safety verdicts.

pub mod axis;
pub mod charts;
pub mod error;
pub mod pipe;

pub use axis::Axis;
pub use charts::{stability_boundary, stability_map, zeta_min_map, BoundaryPoint, Map2D};
pub use error::AnalysisError;
