//! What can go wrong with a checkpoint file or a grid run.

use std::path::Path;
use thiserror::Error;

/// What can go wrong with a checkpoint file.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum CheckpointError {
    /// The file could not be read or written.
    #[error("checkpoint {path}: {reason}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
    /// A line other than the last one is not a valid record.
    #[error("checkpoint {path}, line {line}: corrupt record: {reason}")]
    Corrupt {
        /// The file.
        path: String,
        /// The line (1-based).
        line: usize,
        /// The parser's reason.
        reason: String,
    },
    /// The file has points but no header line first.
    #[error("checkpoint {path}: the first line is not a header")]
    MissingHeader {
        /// The file.
        path: String,
    },
    /// The header differs from the requested run (or from another shard).
    #[error(
        "checkpoint {path} does not match: `{field}` is {checkpoint} in the file but {requested} here"
    )]
    Mismatch {
        /// The file.
        path: String,
        /// The differing header field (e.g. `version`, `grid.q`, `options.t_run`).
        field: String,
        /// Its value in the file (JSON).
        checkpoint: String,
        /// Its value in the run or the first shard (JSON).
        requested: String,
    },
    /// The same grid point appears twice.
    #[error("checkpoint {path}, line {line}: duplicate record of point {index}")]
    Duplicate {
        /// The file.
        path: String,
        /// The line (1-based).
        line: usize,
        /// The point index.
        index: usize,
    },
    /// A record's index is outside the grid or not owned by the file's shard.
    #[error("checkpoint {path}, line {line}: point {index} {reason}")]
    ForeignPoint {
        /// The file.
        path: String,
        /// The line (1-based).
        line: usize,
        /// The point index.
        index: usize,
        /// Why it does not belong.
        reason: String,
    },
    /// A malformed `--shard K/N`.
    #[error("invalid `--shard` `{text}`: {reason}")]
    InvalidShard {
        /// The text given.
        text: String,
        /// What is wrong.
        reason: String,
    },
    /// Merging: the shards do not make a whole grid.
    #[error("cannot merge: {reason}")]
    Incomplete {
        /// Which shard or points are missing or repeated.
        reason: String,
    },
    /// Merging: every shard is there but some have points missing (a task stopped, killed or
    /// cancelled before the end of its shard).
    #[error(
        "cannot merge: {missing} of {points} points are missing ({}); first missing points: {}; \
         rerun those shards with --resume",
        gaps(shards),
        list(first)
    )]
    MissingPoints {
        /// Points missing in all.
        missing: usize,
        /// Points of the grid.
        points: usize,
        /// The shards with missing points, in order.
        shards: Vec<ShardGap>,
        /// The first missing point indices (at most [`FIRST_MISSING`]), in index order.
        first: Vec<usize>,
    },
}

/// How many missing point indices a [`CheckpointError::MissingPoints`] names.
pub const FIRST_MISSING: usize = 12;

/// One shard's missing points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShardGap {
    /// The shard `k/n`.
    pub k: usize,
    /// Number of shards.
    pub n: usize,
    /// Its points missing from its checkpoint.
    pub missing: usize,
    /// Its points.
    pub owned: usize,
}

fn gaps(shards: &[ShardGap]) -> String {
    shards
        .iter()
        .map(|g| format!("shard {}/{}: {} of {}", g.k, g.n, g.missing, g.owned))
        .collect::<Vec<_>>()
        .join(", ")
}

fn list(first: &[usize]) -> String {
    first
        .iter()
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

pub(super) fn io_err(path: &Path, e: impl std::fmt::Display) -> CheckpointError {
    CheckpointError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}
