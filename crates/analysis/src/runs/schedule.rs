//! The schedulers of checkpointed grid runs: independent points in parallel ([`run_grid`]) and
//! sequential chains of points ([`run_chains`]), each resumable, shardable and stopped by a
//! deadline.

use super::error::CheckpointError;
use super::format::{Header, PointRecord, VERSION};
use super::index::{index_file, Index};
use super::writer::Writer;
use crate::progress::Progress;
use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// How a checkpointed grid run is driven.
#[derive(Debug, Clone)]
pub struct RunControl {
    /// The checkpoint file.
    pub path: PathBuf,
    /// Continue an existing checkpoint instead of starting afresh.
    pub resume: bool,
    /// Stop starting new points after this instant (the points under way finish and are
    /// recorded; the checkpoint stays resumable).
    pub deadline: Option<Instant>,
}

/// The end of a checkpointed run.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Every point of the shard is in the checkpoint: its index, to read the records back in
    /// index order.
    Complete(Box<Index>),
    /// The deadline stopped the run.
    Stopped {
        /// Points of the shard in the checkpoint.
        done: usize,
        /// Points of the shard.
        owned: usize,
    },
}

/// A grid point to compute: index, indices along the axes and parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct GridPoint {
    /// Index in the grid.
    pub index: usize,
    /// Indices along each axis.
    pub indices: Vec<usize>,
    /// The parameters (recorded as given).
    pub params: Value,
}

/// The checkpoint of a run: continued (`ctl.resume`, with the index of the points already
/// done) or started afresh.
fn open<T: DeserializeOwned>(
    header: &Header,
    ctl: &RunControl,
) -> Result<(Writer, Index), CheckpointError> {
    if ctl.resume {
        Writer::resume::<T>(&ctl.path, header)
    } else {
        Ok((Writer::create(&ctl.path, header)?, Index::empty(header)))
    }
}

/// `result`, or `unrepresentable(point, reason)` if it would not survive the round trip
/// through JSON (a non-finite number), so that every written record reads back.
fn representable<T, U>(result: T, point: &GridPoint, unrepresentable: &U) -> T
where
    T: Serialize + DeserializeOwned,
    U: Fn(&GridPoint, String) -> T,
{
    let check = serde_json::to_string(&result)
        .map_err(|e| e.to_string())
        .and_then(|s| serde_json::from_str::<T>(&s).map_err(|e| e.to_string()));
    match check {
        Ok(_) => result,
        Err(reason) => unrepresentable(point, reason),
    }
}

/// The record of a computed point.
fn record<T>(p: GridPoint, result: T) -> PointRecord<T> {
    PointRecord {
        version: VERSION,
        index: p.index,
        indices: p.indices,
        params: p.params,
        result,
    }
}

/// Runs `compute` over the points `0..header.points` of `header.shard` not yet in the
/// checkpoint, in parallel, appending each result as it is done (`point(index)` makes a point
/// when it is started, so nothing per point is held but the 8-byte index of the points already
/// done); then indexes the checkpoint. A result that would not survive the round trip through
/// JSON (a non-finite number) is replaced by `unrepresentable(point, reason)`, so every written
/// record reads back.
pub fn run_grid<T, P, F, U>(
    header: &Header,
    ctl: &RunControl,
    point: P,
    compute: F,
    unrepresentable: U,
    progress: &dyn Progress,
) -> Result<Outcome, CheckpointError>
where
    T: Serialize + DeserializeOwned + Send,
    P: Fn(usize) -> GridPoint + Sync,
    F: Fn(&GridPoint) -> T + Sync,
    U: Fn(&GridPoint, String) -> T + Sync,
{
    let (writer, done) = open::<T>(header, ctl)?;
    let owned = (0..header.points).filter(|&i| header.owns(i)).count();
    progress.add_total((owned - done.len()) as u64);
    let failure: Mutex<Option<CheckpointError>> = Mutex::new(None);
    let failed = || failure.lock().map(|f| f.is_some()).unwrap_or(true);
    (0..header.points)
        .into_par_iter()
        .filter(|&i| header.owns(i) && !done.contains(i))
        .for_each(|i| {
            if failed() || ctl.deadline.is_some_and(|d| Instant::now() >= d) {
                return;
            }
            let p = point(i);
            let result = representable(compute(&p), &p, &unrepresentable);
            if let Err(e) = writer.append(&record(p, result)) {
                if let Ok(mut f) = failure.lock() {
                    f.get_or_insert(e);
                }
            }
            progress.advance(1);
        });
    if let Some(e) = failure.into_inner().ok().flatten() {
        return Err(e);
    }
    drop(done);
    drop(writer);
    finish::<T>(header, &ctl.path, owned)
}

/// Indexes the checkpoint of a run that owns `owned` points: complete, or stopped short.
fn finish<T: DeserializeOwned>(
    header: &Header,
    path: &Path,
    owned: usize,
) -> Result<Outcome, CheckpointError> {
    let (_, table, count) = index_file::<T>(path)?;
    if count < owned {
        return Ok(Outcome::Stopped { done: count, owned });
    }
    Ok(Outcome::Complete(Box::new(Index {
        header: header.clone(),
        files: vec![path.to_path_buf()],
        table,
        count,
    })))
}

/// The chains of a [`run_chains`] run and what is done along them: `chains` lists the point
/// indices of each chain in order (together: the points `0..header.points`, each once); a chain
/// starts from `start(chain)`, point `pos` of it is computed as `compute(point, pos, &state)`,
/// `carry(state, &result)` is the state after it, and a result that would not survive the round
/// trip through JSON is replaced by `unrepresentable(point, reason)`.
#[derive(Debug, Clone)]
pub struct Chains<'a, P, I, F, C, U> {
    /// The point indices of each chain, in order.
    pub chains: &'a [Vec<usize>],
    /// Makes the grid point of an index when it is started.
    pub point: P,
    /// The state a chain starts from.
    pub start: I,
    /// Computes a point from the state before it.
    pub compute: F,
    /// The state after a point.
    pub carry: C,
    /// The result recorded in place of one that does not round-trip.
    pub unrepresentable: U,
}

/// Checks that `chains` hold every point of a grid of `points` exactly once.
fn check_cover(chains: &[Vec<usize>], points: usize) -> Result<(), CheckpointError> {
    let incomplete = |reason: String| CheckpointError::Incomplete { reason };
    let mut seen = vec![false; points];
    for &i in chains.iter().flatten() {
        if i >= points || std::mem::replace(&mut seen[i], true) {
            return Err(incomplete(format!(
                "point {i} is outside the grid or in two chains"
            )));
        }
    }
    if seen.iter().any(|s| !s) {
        return Err(incomplete("the chains do not cover the grid".into()));
    }
    Ok(())
}

/// The chains of the header's shard, with their numbers: a chain is owned by one shard as a
/// whole (an error if its points are split between shards).
fn chains_of_shard<'c>(
    header: &Header,
    chains: &'c [Vec<usize>],
) -> Result<Vec<(usize, &'c Vec<usize>)>, CheckpointError> {
    let mut owned = Vec::new();
    for (c, chain) in chains.iter().enumerate() {
        let mine = chain.iter().filter(|&&i| header.owns(i)).count();
        if mine != 0 && mine != chain.len() {
            return Err(CheckpointError::InvalidShard {
                text: format!("{}/{}", header.shard.k, header.shard.n),
                reason: format!("chain {c} is split between shards (a chain is sequential)"),
            });
        }
        if mine != 0 {
            owned.push((c, chain));
        }
    }
    Ok(owned)
}

/// Runs sequential chains of grid points, each point started from a state carried along its
/// chain (a sweep's branches: each step starts from the end of the previous one), appending
/// each result to the checkpoint as it is done; the chains run in parallel (see [`Chains`]).
///
/// Resuming reads each chain's prefix already in the checkpoint and folds `carry` over it, so
/// the carried state is the one an uninterrupted run had (results round-trip through JSON
/// exactly) and the resumed points are the same. Only the chains of the header's shard run;
/// each chain must lie in one shard's points (a sweep family shares out whole β values with
/// [`Header::in_blocks`]).
pub fn run_chains<T, S, P, I, F, C, U>(
    header: &Header,
    ctl: &RunControl,
    run: Chains<'_, P, I, F, C, U>,
    progress: &dyn Progress,
) -> Result<Outcome, CheckpointError>
where
    T: Serialize + DeserializeOwned + Send,
    S: Send,
    P: Fn(usize) -> GridPoint + Sync,
    I: Fn(usize) -> S + Sync,
    F: Fn(&GridPoint, usize, &S) -> T + Sync,
    C: Fn(S, &T) -> S + Sync,
    U: Fn(&GridPoint, String) -> T + Sync,
{
    check_cover(run.chains, header.points)?;
    let owned_chains = chains_of_shard(header, run.chains)?;
    let owned: usize = owned_chains.iter().map(|(_, c)| c.len()).sum();
    let (writer, done) = open::<T>(header, ctl)?;
    progress.add_total((owned - done.len()) as u64);
    let failure: Mutex<Option<CheckpointError>> = Mutex::new(None);
    let fail = |e: CheckpointError| {
        if let Ok(mut f) = failure.lock() {
            f.get_or_insert(e);
        }
    };
    owned_chains.par_iter().for_each(|&(c, chain)| {
        let mut state = (run.start)(c);
        let mut reader = done.records::<T>();
        for (pos, &i) in chain.iter().enumerate() {
            if done.contains(i) {
                match reader.get(i) {
                    Ok(rec) => state = (run.carry)(state, &rec.result),
                    Err(e) => return fail(e),
                }
                continue;
            }
            let stop = failure.lock().map(|f| f.is_some()).unwrap_or(true)
                || ctl.deadline.is_some_and(|d| Instant::now() >= d);
            if stop {
                return;
            }
            let p = (run.point)(i);
            let result = representable((run.compute)(&p, pos, &state), &p, &run.unrepresentable);
            state = (run.carry)(state, &result);
            if let Err(e) = writer.append(&record(p, result)) {
                return fail(e);
            }
            progress.advance(1);
        }
    });
    if let Some(e) = failure.into_inner().ok().flatten() {
        return Err(e);
    }
    drop(done);
    drop(writer);
    finish::<T>(header, &ctl.path, owned)
}
