//! A family of bifurcation sweeps, one per β of an axis (`prv sweep --beta A:B:N`), as one
//! checkpointed run that shards by β.
//!
//! Every β is the sweep of [`mod@crate::sweep`] (same steps, same start states, same assembly), so
//! the sweep of one β of a family is the sweep `sweep_checkpointed` gives at that β. Its `2n`
//! points (n flow rates, up and down) are the block `b` of the checkpoint: point `k` of the up
//! branch of β index `b` is index `2 n b + k`, point `k` of its down branch (from q_max down)
//! is `2 n b + n + k`. The header shares the points out in blocks of `2n`
//! ([`Header::in_blocks`]), so shard `K/N` owns the β values with `b % N == K − 1`, each
//! branch stays a chain inside one shard, and `runs::merge` of the shards gives the family.

use crate::axis::Axis;
use crate::error::AnalysisError;
use crate::progress::Progress;
use crate::runs::{
    run_chains, Chains, GridPoint, Header, Index, Outcome, Records, RunControl, Shard,
};
use crate::safety::steady_json;
use crate::sweep::{assemble, carry, grid, perturbed, plan, step, Plan};
use crate::sweep::{DownStart, Sweep, SweepOptions, SweepPoint};
use prv_model::valve::ValveParameter;
use prv_model::{ValvePoint, VesselValve};
use serde::{Deserialize, Serialize};

/// The grid of a family of sweeps, as recorded in its checkpoint header.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SweepFamilyGrid {
    /// Damping ratio.
    pub zeta: f64,
    /// Set pressure.
    pub delta: f64,
    /// The β axis: one sweep per value.
    pub beta: Axis,
    /// Lowest flow rate of every sweep.
    pub q_min: f64,
    /// Highest flow rate.
    pub q_max: f64,
    /// Flow-rate step.
    pub dq: f64,
    /// Flow rates per branch.
    pub n: usize,
}

/// What the header's options hold beyond the steady-state options: every option that changes
/// a step or the assembly of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct FamilyOptions {
    perturbation: f64,
    down_start: DownStart,
    agree_rtol: f64,
    agree_atol: f64,
}

/// The checkpoint header of a family of sweeps at the point's ζ and δ over the β axis
/// (command `sweep`), shared out by β.
pub fn sweep_family_header(
    point: &ValvePoint,
    beta: &Axis,
    o: &SweepOptions,
    name: &str,
    shard: Shard,
) -> Header {
    let n = grid(o).map_or(0, |q| q.len());
    let g = SweepFamilyGrid {
        zeta: point.zeta(),
        delta: point.delta(),
        beta: *beta,
        q_min: o.q_min,
        q_max: o.q_max,
        dq: o.dq,
        n,
    };
    let f = FamilyOptions {
        perturbation: o.perturbation,
        down_start: o.down_start,
        agree_rtol: o.agree_rtol,
        agree_atol: o.agree_atol,
    };
    let mut options = serde_json::to_value(f).unwrap_or(serde_json::Value::Null);
    if let serde_json::Value::Object(m) = &mut options {
        m.insert("steady".into(), steady_json(&o.steady));
    }
    Header::new(
        "sweep",
        name,
        beta.n * 2 * n,
        serde_json::to_value(g).unwrap_or(serde_json::Value::Null),
        options,
        shard,
    )
    .in_blocks((2 * n).max(1))
}

/// The plan of each β's sweep.
fn plans(point: &ValvePoint, beta: &Axis, o: &SweepOptions) -> Result<Vec<Plan>, AnalysisError> {
    beta.values()
        .into_iter()
        .map(|b| plan(&point.with(ValveParameter::Beta, b)?, o))
        .collect()
}

/// The family of sweeps as a checkpointed run: the sweeps of the β values of `shard`, each
/// step appended to the checkpoint `ctl.path` as it is done, each branch resumed from the
/// state its recorded prefix ends in (see the module documentation for the indices). A
/// complete whole family is read back with [`family_sweeps`].
pub fn sweep_family_checkpointed(
    point: &ValvePoint,
    beta: &Axis,
    o: &SweepOptions,
    name: &str,
    shard: Shard,
    ctl: &RunControl,
    progress: &dyn Progress,
) -> Result<Outcome, AnalysisError> {
    let plans = plans(point, beta, o)?;
    let header = sweep_family_header(point, beta, o, name, shard);
    let n = plans[0].qs.len();
    let per_beta = match o.down_start {
        DownStart::Emergency => 2,
        DownStart::UpSweepEnd => 1,
    };
    let chains: Vec<Vec<usize>> = (0..beta.n)
        .flat_map(|b| {
            let base = 2 * n * b;
            match o.down_start {
                DownStart::Emergency => vec![
                    (base..base + n).collect(),
                    (base + n..base + 2 * n).collect(),
                ],
                DownStart::UpSweepEnd => vec![(base..base + 2 * n).collect()],
            }
        })
        .collect();
    // (β index, q) of a point
    let at = |g: usize| {
        let (b, i) = (g / (2 * n), g % (2 * n));
        let q = if i < n {
            plans[b].qs[i]
        } else {
            plans[b].qs[2 * n - 1 - i]
        };
        (b, i, q)
    };
    let point_of = |g: usize| {
        let (b, i, q) = at(g);
        GridPoint {
            index: g,
            indices: vec![b, i / n, i % n],
            params: serde_json::json!({"beta": beta.value(b), "q": q,
                "branch": if i < n { "up" } else { "down" }}),
        }
    };
    let delta = point.delta();
    let start = |c: usize| {
        if c % per_beta == 0 {
            plans[c / per_beta].up_start
        } else {
            VesselValve::emergency_opening(delta)
        }
    };
    let compute = |g: &GridPoint, pos: usize, x: &[f64; 3]| {
        let x0 = if pos == 0 {
            *x
        } else {
            perturbed(*x, o.perturbation)
        };
        let (b, _, q) = at(g.index);
        step(&plans[b], q, x0, o)
    };
    let unrepresentable = |g: &GridPoint, reason: String| SweepPoint {
        q: at(g.index).2,
        steady: None,
        error: Some(format!("non-finite result: {reason}")),
    };
    let run = Chains {
        chains: &chains,
        point: point_of,
        start,
        compute,
        carry,
        unrepresentable,
    };
    Ok(run_chains(&header, ctl, run, progress)?)
}

/// The sweeps of a complete family (a run's or merged shards'), one per β in order, each
/// assembled from its `2n` records when the iterator reaches it.
pub fn family_sweeps(index: &Index) -> Result<FamilySweeps<'_>, AnalysisError> {
    let bad = |e: serde_json::Error| AnalysisError::InvalidRange {
        name: "checkpoint header".into(),
        reason: e.to_string(),
    };
    let h = &index.header;
    let grid: SweepFamilyGrid = serde_json::from_value(h.grid.clone()).map_err(bad)?;
    let f: FamilyOptions = serde_json::from_value(h.options.clone()).map_err(bad)?;
    let options = SweepOptions {
        q_min: grid.q_min,
        q_max: grid.q_max,
        dq: grid.dq,
        perturbation: f.perturbation,
        down_start: f.down_start,
        agree_rtol: f.agree_rtol,
        agree_atol: f.agree_atol,
        ..SweepOptions::default()
    };
    let point = ValvePoint::from_vector([grid.zeta, grid.delta, grid.beta.min, grid.q_min])?;
    Ok(FamilySweeps {
        records: index.records(),
        grid,
        options,
        point,
        next: 0,
    })
}

/// The sweeps of a family in β order ([`family_sweeps`]).
pub struct FamilySweeps<'a> {
    records: Records<'a, SweepPoint>,
    grid: SweepFamilyGrid,
    options: SweepOptions,
    point: ValvePoint,
    next: usize,
}

impl FamilySweeps<'_> {
    /// The grid of the family.
    pub fn grid(&self) -> &SweepFamilyGrid {
        &self.grid
    }

    fn sweep(&mut self, b: usize) -> Result<Sweep, AnalysisError> {
        let at_beta = self
            .point
            .with(ValveParameter::Beta, self.grid.beta.value(b))?;
        let p = plan(&at_beta, &self.options)?;
        let n = p.qs.len();
        let mut up = Vec::with_capacity(n);
        for g in 2 * n * b..2 * n * (b + 1) {
            up.push(self.records.get(g)?.result);
        }
        let down = up.split_off(n);
        assemble(p, &self.options, up, down)
    }
}

impl Iterator for FamilySweeps<'_> {
    type Item = Result<Sweep, AnalysisError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.next >= self.grid.beta.n {
            return None;
        }
        self.next += 1;
        Some(self.sweep(self.next - 1))
    }
}
