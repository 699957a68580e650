//! The Bautin points of a ζ contour and the branches of impacting (chatter) periodic orbits: the
//! JSON of `prv bautin` and `prv impact-cycles`.

use crate::closed_forms::valve_point;
use crate::errors::{json_text, Failure};
use crate::watch::run_watched;
use prv_analysis::axis::parse_window;
use prv_analysis::hopf_continuation::{bautin_points, contour_start};
use prv_analysis::impacting::{impacting_orbits_watched, ImpactingOptions};
use prv_model::error::{require_non_negative, require_positive};
use prv_model::SeatContact;
use pyo3::prelude::*;

/// Checks a window (a, b) with 0 < a < b, both finite, naming the argument `name`.
fn window(name: &str, w: (f64, f64)) -> Result<(f64, f64), Failure> {
    // `{}` of an f64 is its shortest round-trip text: the window parsed is the one given
    Ok(parse_window(name, &format!("{}:{}", w.0, w.1))?)
}

/// The Bautin (generalised Hopf, l1 = 0) points on the contour ζ_min(q, β) = ζ (Eq 20) within
/// the windows `windows` = (q window, β window), from the contour's first crossing of the q
/// window: the JSON of `prv bautin`. Runs without the GIL.
#[pyfunction]
pub fn bautin_points_json(
    py: Python<'_>,
    zeta: f64,
    delta: f64,
    windows: ((f64, f64), (f64, f64)),
) -> PyResult<String> {
    require_positive("zeta", zeta).map_err(Failure::from)?;
    let qw = window("q_window", windows.0)?;
    let bw = window("beta_window", windows.1)?;
    let start = contour_start(zeta, delta, qw).map_err(Failure::from)?;
    // the contour starts at q = start; β is its unknown (the point's β is not used)
    let point = valve_point(zeta, delta, 1.0, start)?;
    let points = run_watched(py, None, |_| bautin_points(&point, qw, bw))?;
    json_text(&points.map_err(Failure::from)?)
}

/// Where the impacting branches start and run: (q_start, beta_start, q_min, q_max).
pub type ImpactStart = (f64, Option<f64>, f64, f64);

/// The seat and the search: (restitution e, stick velocity, max events per period, doublings).
pub type ImpactSearch = (f64, f64, usize, usize);

/// The branches of impacting periodic orbits at `point` = (ζ, β, δ) by continuation in q of the hybrid
/// BVP (Eqs 11–13 with the impact law of Eqs 22–24), with folds, period doublings, grazing and
/// the bistable ranges: the JSON of `prv impact-cycles`. Ctrl-C stops the continuation at its
/// next step (`KeyboardInterrupt`); `progress(done, total)` gets the steps.
#[pyfunction]
#[pyo3(signature = (point, start, search, max_seconds=None, progress=None))]
pub fn impact_cycles_json(
    py: Python<'_>,
    point: (f64, f64, f64),
    start: ImpactStart,
    search: ImpactSearch,
    max_seconds: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let (zeta, beta, delta) = point;
    require_non_negative("zeta", zeta).map_err(Failure::from)?;
    require_positive("beta", beta).map_err(Failure::from)?;
    if let Some(b) = start.1 {
        require_positive("beta_start", b).map_err(Failure::from)?;
    }
    let seat = SeatContact {
        restitution: search.0,
        stick_velocity: search.1,
    };
    seat.validate().map_err(Failure::from)?;
    require_positive("max_events", search.2 as f64).map_err(Failure::from)?;
    let o = ImpactingOptions {
        seat,
        max_events: search.2,
        q_start: start.0,
        q_range: (start.2, start.3),
        beta_start: start.1,
        doublings: search.3,
        max_seconds,
        ..Default::default()
    };
    // q starts at q_start: the point's q is not used
    let point = valve_point(zeta, delta, beta, start.0)?;
    let report = run_watched(py, progress, |watch| {
        impacting_orbits_watched(&point, &o, watch)
    })?;
    json_text(&report.map_err(Failure::from)?)
}
