//! Emergency-opening maps: the steady state reached from the emergency opening `(0, 0, δ)` (the
//! closed valve with the vessel at the set pressure, Section 4.3) over a (q, β) grid at fixed ζ,
//! classified by the rule of [`crate::steady`].
//!
//! A grid point is *safe on the map* when the equilibrium is linearly stable (Eq 19) and the
//! emergency opening reaches it. (Bistability needs the sweep too: see [`crate::verdict()`].)

use crate::axis::Axis;
use crate::error::AnalysisError;
use crate::progress::Progress;
use crate::runs::{run_grid, GridPoint, Header, Index, Outcome, RunControl, Shard};
use crate::steady::{
    pipe_emergency_history, steady_state, steady_state_pipe, SteadyClass, SteadyOptions,
    SteadyState,
};
use prv_model::closed_form::vessel_valve::linear_stability;
use prv_model::valve::point::PipeValues;
use prv_model::valve::ValveParameter;
use prv_model::{PipePoint, ValvePoint, VesselValve, VesselValvePipe};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The downstream pipe of Section 5: delay τ and pipe parameter φ (Eq 38).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PipeParameters {
    /// Delay τ = 2 l ω_n / a.
    pub tau: f64,
    /// Pipe parameter φ.
    pub phi: f64,
}

/// Options of an emergency-opening map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapOptions {
    /// Run and classification options (ΔT = 1000, half discarded; by default
    /// [`SteadyOptions::emergency_map`]: DOP853 at rtol 3e-8 with the early ends of a run once a
    /// period is confirmed or rest is certified; the pipe DDAE's runs cover their windows).
    pub steady: SteadyOptions,
    /// With a pipe: the DDAE (Eqs 34–37) from the valve closed at the set pressure with the pipe
    /// at rest ([`crate::steady::pipe_emergency_history`]); without: the vessel–valve ODE.
    pub pipe: Option<PipeParameters>,
}

impl Default for MapOptions {
    fn default() -> Self {
        MapOptions {
            steady: SteadyOptions::emergency_map(),
            pipe: None,
        }
    }
}

/// One grid point of the map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapPoint {
    /// Flow rate.
    pub q: f64,
    /// Stiffness.
    pub beta: f64,
    /// The class of the steady state (absent if the simulation failed).
    pub class: Option<SteadyClass>,
    /// Linear stability of the equilibrium (Eq 19); `None` with a pipe (its closed-form
    /// stability test is not part of this crate yet: the map then reports only what the
    /// simulation shows).
    pub linearly_stable: Option<bool>,
    /// The emergency opening reaches the equilibrium, and it is linearly stable (where known).
    pub safe: bool,
    /// The steady state.
    pub steady: Option<SteadyState>,
    /// The failure, if any.
    pub error: Option<String>,
}

/// An emergency-opening map; `points[j * q.len() + i]` is `(q[i], beta[j])`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EmergencyMap {
    /// Damping ratio.
    pub zeta: f64,
    /// Set pressure.
    pub delta: f64,
    /// q values.
    pub q: Vec<f64>,
    /// β values.
    pub beta: Vec<f64>,
    /// Points, row by row in β.
    pub points: Vec<MapPoint>,
    /// The pipe, if the map is of the vessel–valve–pipe DDAE.
    pub pipe: Option<PipeParameters>,
}

/// Counts per class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct MapSummary {
    /// Points reaching the equilibrium.
    pub equilibrium: usize,
    /// Points ending in an impact-free oscillation.
    pub oscillation: usize,
    /// Points ending in periodic chatter.
    pub chatter: usize,
    /// Points without a period found.
    pub irregular: usize,
    /// Failed simulations.
    pub failed: usize,
    /// Safe points.
    pub safe: usize,
    /// Of the classified points, those whose class was decided by the trend of the returns (a
    /// decay towards the equilibrium, or a transient still drifting at the end of the run)
    /// rather than by a settled state: a count across the classes, not a class of its own.
    pub unsettled: usize,
}

impl EmergencyMap {
    /// The point at `(q[i], beta[j])`.
    pub fn at(&self, i: usize, j: usize) -> &MapPoint {
        &self.points[j * self.q.len() + i]
    }

    /// Counts per class.
    pub fn summary(&self) -> MapSummary {
        let mut s = MapSummary::default();
        for p in &self.points {
            s.add(p);
        }
        s
    }
}

impl MapSummary {
    /// Counts one more point (maps read back point by point are counted this way).
    pub fn add(&mut self, p: &MapPoint) {
        match p.class {
            Some(SteadyClass::Equilibrium) => self.equilibrium += 1,
            Some(SteadyClass::Oscillation) => self.oscillation += 1,
            Some(SteadyClass::Chatter) => self.chatter += 1,
            Some(SteadyClass::Irregular) => self.irregular += 1,
            None => self.failed += 1,
        }
        if p.safe {
            self.safe += 1;
        }
        if p.steady.as_ref().is_some_and(|st| !st.settled) {
            self.unsettled += 1;
        }
    }
}

/// The steady state from the emergency opening at one point (with the pipe of `opts`, if any).
pub fn emergency_point(point: &ValvePoint, opts: &MapOptions) -> Result<MapPoint, AnalysisError> {
    let (delta, beta, q) = (point.delta(), point.beta(), point.q());
    let p = VesselValve::parameters(point);
    let model = opts.steady.model()?;
    let (lin, run) = match opts.pipe {
        None => (
            Some(linear_stability(point)?.stable),
            steady_state(
                &model,
                &p,
                VesselValve::emergency_opening(delta),
                &opts.steady,
            ),
        ),
        Some(pp) => {
            let pm = VesselValvePipe { seat: model.seat };
            let pipe = PipeValues {
                tau: pp.tau,
                phi: pp.phi,
                stiffness: None,
            };
            let pv = VesselValvePipe::parameters(&PipePoint::new(*point, pipe)?)?;
            let h = pipe_emergency_history(delta);
            (None, steady_state_pipe(&pm, &pv, &h, &opts.steady))
        }
    };
    Ok(match run {
        Ok(s) => MapPoint {
            q,
            beta,
            class: Some(s.class),
            linearly_stable: lin,
            safe: lin != Some(false) && s.class == SteadyClass::Equilibrium,
            steady: Some(s),
            error: None,
        },
        Err(e) => MapPoint {
            q,
            beta,
            class: None,
            linearly_stable: lin,
            safe: false,
            steady: None,
            error: Some(e.to_string()),
        },
    })
}

/// The point at the grid's first corner (q.min, β.min): checks ζ, δ and the grid's lower ends.
fn validate_grid(
    zeta: f64,
    delta: f64,
    q: &Axis,
    beta: &Axis,
) -> Result<ValvePoint, AnalysisError> {
    if !(q.min > 0.0) {
        return Err(AnalysisError::InvalidRange {
            name: "--q".into(),
            reason: format!("flow rates must be > 0, got {}", q.min),
        });
    }
    Ok(ValvePoint::from_vector([zeta, delta, beta.min, q.min])?)
}

/// The point of the grid cell (q, β), from the point of the grid's corner.
fn at_cell(corner: &ValvePoint, q: f64, beta: f64) -> Result<ValvePoint, AnalysisError> {
    Ok(corner
        .with(ValveParameter::Q, q)?
        .with(ValveParameter::Beta, beta)?)
}

/// The grid of a map, as recorded in its checkpoint header.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MapGrid {
    /// Damping ratio.
    pub zeta: f64,
    /// Set pressure.
    pub delta: f64,
    /// Flow-rate axis (index `i`).
    pub q: Axis,
    /// Stiffness axis (index `j`); point index `j * q.n + i`.
    pub beta: Axis,
    /// The pipe, if any.
    pub pipe: Option<PipeParameters>,
}

/// The end of a checkpointed map run.
#[derive(Debug, Clone, PartialEq)]
pub enum MapRun {
    /// The whole map is in the checkpoint: its index, to read the points back in grid order
    /// (records of [`MapPoint`]).
    Complete(Box<Index>),
    /// A shard `K/N` (N > 1) is complete in its checkpoint; `prv merge` assembles the map.
    ShardDone {
        /// Points of the shard.
        points: usize,
    },
    /// The deadline stopped the run; the checkpoint is resumable.
    Stopped {
        /// Points of the shard in the checkpoint.
        done: usize,
        /// Points of the shard.
        owned: usize,
    },
}

/// Every steady-state option, as recorded in checkpoint headers (`reset_break_levels` and
/// `pi_beta` only when set: the headers of runs without them keep their keys).
pub(crate) fn steady_json(o: &SteadyOptions) -> serde_json::Value {
    let mut v = steady_json_common(o);
    if let Some(map) = v.as_object_mut() {
        if let Some(levels) = o.reset_break_levels {
            map.insert("reset_break_levels".into(), levels.into());
        }
        if let Some(beta) = o.pi_beta {
            map.insert("pi_beta".into(), beta.into());
        }
    }
    v
}

fn steady_json_common(o: &SteadyOptions) -> serde_json::Value {
    serde_json::json!({
        "t_run": o.t_run,
        "discard_fraction": o.discard_fraction,
        "max_extensions": o.max_extensions,
        "method": format!("{:?}", o.method),
        "rtol": o.rtol,
        "atol": o.atol,
        "rest_tol": o.rest_tol,
        "period_rtol": o.period_rtol,
        "period_atol": o.period_atol,
        "max_period": o.max_period,
        "trend_residual": o.trend_residual,
        "max_extrema": o.max_extrema,
        "max_steps": o.max_steps,
        "restitution": o.restitution,
        "confirm_window": o.confirm_window,
        "confirm_from": o.confirm_from,
        "rest_certificate": o.rest_certificate,
    })
}

/// The checkpoint header of a map: the grid and every option that changes a point.
pub fn map_header(grid: &MapGrid, opts: &MapOptions, name: &str, shard: Shard) -> Header {
    Header::new(
        "safety-map",
        name,
        grid.q.n * grid.beta.n,
        serde_json::to_value(grid).unwrap_or(serde_json::Value::Null),
        serde_json::json!({
            "steady": steady_json(&opts.steady),
            "pipe": opts.pipe,
        }),
        shard,
    )
}

/// The emergency-opening map as a checkpointed run: each point is appended to the checkpoint
/// `ctl.path` as it is done (a failed point with its error), points already there are skipped
/// when resuming, and the map is read back from the file, so an interrupted-and-resumed run
/// gives the same map as an uninterrupted one. Only the points of `shard` are computed.
pub fn emergency_map_checkpointed(
    grid: &MapGrid,
    opts: &MapOptions,
    name: &str,
    shard: Shard,
    ctl: &RunControl,
    progress: &dyn Progress,
) -> Result<MapRun, AnalysisError> {
    let corner = validate_grid(grid.zeta, grid.delta, &grid.q, &grid.beta)?;
    let header = map_header(grid, opts, name, shard);
    let (qs, bs) = (grid.q.values(), grid.beta.values());
    let point = |index: usize| {
        let (i, j) = (index % qs.len(), index / qs.len());
        GridPoint {
            index,
            indices: vec![i, j],
            params: serde_json::json!({"q": qs[i], "beta": bs[j]}),
        }
    };
    let failed = |p: &GridPoint, reason: String| MapPoint {
        q: qs[p.indices[0]],
        beta: bs[p.indices[1]],
        class: None,
        linearly_stable: None,
        safe: false,
        steady: None,
        error: Some(reason),
    };
    let compute = |p: &GridPoint| {
        let (q, beta) = (qs[p.indices[0]], bs[p.indices[1]]);
        at_cell(&corner, q, beta)
            .and_then(|cell| emergency_point(&cell, opts))
            .unwrap_or_else(|e| failed(p, e.to_string()))
    };
    let unrepresentable =
        |p: &GridPoint, reason: String| failed(p, format!("non-finite result: {reason}"));
    match run_grid(&header, ctl, point, compute, unrepresentable, progress)? {
        Outcome::Stopped { done, owned } => Ok(MapRun::Stopped { done, owned }),
        Outcome::Complete(index) if shard.n == 1 => Ok(MapRun::Complete(index)),
        Outcome::Complete(index) => Ok(MapRun::ShardDone {
            points: index.len(),
        }),
    }
}

/// The emergency-opening map over the (q, β) grid at the point's ζ and δ (its q and β are those
/// of the grid), in parallel (rayon), one progress unit per point.
pub fn emergency_map(
    point: &ValvePoint,
    q: &Axis,
    beta: &Axis,
    opts: &MapOptions,
    progress: &dyn Progress,
) -> Result<EmergencyMap, AnalysisError> {
    validate_grid(point.zeta(), point.delta(), q, beta)?;
    emergency_map_at(point, &q.values(), &beta.values(), opts, progress)
}

/// [`emergency_map`] over the grid of the given flow rates and stiffnesses (any order and
/// spacing; each > 0), `points[j * q.len() + i]` at `(q[i], beta[j])`. Ends with
/// [`AnalysisError::Interrupted`] once `progress` asks to stop.
pub fn emergency_map_at(
    point: &ValvePoint,
    q: &[f64],
    beta: &[f64],
    opts: &MapOptions,
    progress: &dyn Progress,
) -> Result<EmergencyMap, AnalysisError> {
    let (zeta, delta) = (point.zeta(), point.delta());
    for (name, values) in [("q", q), ("beta", beta)] {
        if values.is_empty() {
            return Err(AnalysisError::InvalidRange {
                name: name.into(),
                reason: "needs at least one value".into(),
            });
        }
        if let Some(v) = values.iter().find(|v| !(**v > 0.0) || !v.is_finite()) {
            return Err(AnalysisError::InvalidRange {
                name: name.into(),
                reason: format!("values must be finite and > 0, got {v}"),
            });
        }
    }
    let corner = ValvePoint::from_vector([zeta, delta, beta[0], q[0]])?;
    progress.add_total((q.len() * beta.len()) as u64);
    let cells: Vec<(f64, f64)> = beta
        .iter()
        .flat_map(|&b| q.iter().map(move |&qq| (qq, b)))
        .collect();
    let points: Result<Vec<MapPoint>, AnalysisError> = cells
        .par_iter()
        .map(|&(qq, b)| {
            if progress.stop_requested() {
                return Err(AnalysisError::Interrupted);
            }
            let r = at_cell(&corner, qq, b).and_then(|cell| emergency_point(&cell, opts));
            progress.advance(1);
            r
        })
        .collect();
    Ok(EmergencyMap {
        zeta,
        delta,
        q: q.to_vec(),
        beta: beta.to_vec(),
        points: points?,
        pipe: opts.pipe,
    })
}
