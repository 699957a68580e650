//! Merging the checkpoints of the shards of one grid into one index.

use super::error::{io_err, CheckpointError, ShardGap, FIRST_MISSING};
use super::format::{Header, Shard, FORMAT, VERSION};
use super::index::{Index, Indexer, OFFSET_BITS};
use super::reader::scan;
use serde::de::DeserializeOwned;
use std::collections::BTreeMap;
use std::fs::File;
use std::path::PathBuf;

/// Merges the checkpoints of the `N` shards of one grid (or one whole-grid checkpoint) into one
/// index: the common header (with shard 1/1) and where every point's record is, each record
/// parsed as `T` on the way. Refuses mismatched headers and versions, duplicates and holes.
pub fn merge<T: DeserializeOwned>(paths: &[PathBuf]) -> Result<Index, CheckpointError> {
    let incomplete = |reason: String| CheckpointError::Incomplete { reason };
    if paths.len() >= 1 << (64 - OFFSET_BITS) {
        return Err(incomplete(format!("{} files are too many", paths.len())));
    }
    let mut common: Option<Header> = None;
    let mut seen_shards: BTreeMap<usize, String> = BTreeMap::new();
    let (mut table, mut count) = (Vec::new(), 0usize);
    for (file, path) in paths.iter().enumerate() {
        let name = path.display().to_string();
        let f = File::open(path).map_err(|e| io_err(path, e))?;
        let mut ix = Indexer {
            path: &name,
            file: file as u64,
            table: &mut table,
            count: &mut count,
            expect: common.as_ref(),
            shards: Some(&mut seen_shards),
        };
        let s = scan::<T, _, _>(&name, std::io::BufReader::new(f), &mut ix)?;
        let h = s
            .header
            .ok_or_else(|| CheckpointError::MissingHeader { path: name.clone() })?;
        if h.format != FORMAT || h.version != VERSION {
            return Err(CheckpointError::Mismatch {
                path: name,
                field: "version".into(),
                checkpoint: format!("{} {}", h.format, h.version),
                requested: format!("{FORMAT} {VERSION}"),
            });
        }
        if common.is_none() {
            common = Some(Header {
                shard: Shard { k: 1, n: h.shard.n },
                ..h
            });
        }
    }
    let Some(mut header) = common else {
        return Err(incomplete("no checkpoint files given".into()));
    };
    let n = header.shard.n;
    if let Some(k) = (1..=n).find(|k| !seen_shards.contains_key(k)) {
        return Err(incomplete(format!("shard {k}/{n} is missing")));
    }
    header.shard = Shard::WHOLE;
    let index = Index {
        header,
        files: paths.to_vec(),
        table,
        count,
    };
    if index.count < index.header.points {
        return Err(missing_points(&index, n));
    }
    Ok(index)
}

/// The error naming the missing points of a merged index: per shard and the first indices
/// (one pass over the table; memory: a counter per shard).
fn missing_points(index: &Index, n: usize) -> CheckpointError {
    let h = &index.header;
    let (mut missing, mut owned) = (vec![0usize; n + 1], vec![0usize; n + 1]);
    let mut first = Vec::new();
    for i in 0..h.points {
        let k = (i / h.block.max(1)) % n + 1;
        owned[k] += 1;
        if !index.contains(i) {
            missing[k] += 1;
            if first.len() < FIRST_MISSING {
                first.push(i);
            }
        }
    }
    let shards = (1..=n)
        .filter(|&k| missing[k] > 0)
        .map(|k| ShardGap {
            k,
            n,
            missing: missing[k],
            owned: owned[k],
        })
        .collect();
    CheckpointError::MissingPoints {
        missing: missing.iter().sum(),
        points: h.points,
        shards,
        first,
    }
}
