//! What the checkpointed commands (`safety-map`, `sweep`, `pipe-chart`, `merge`) share: the
//! `--resume` / `--max-seconds` / `--shard` arguments, the names of their checkpoint files, the
//! library's run options made from them, and the replies of a run that did not write its final
//! files (stopped by the deadline, or one shard of several done).

use crate::error::CliError;
use crate::options;
use crate::output::{object, render, Format};
use prv_analysis::runs::{RunControl, Shard};
use prv_analysis::AnalysisError;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How every checkpoint file's name ends.
pub const CHECKPOINT_SUFFIX: &str = ".checkpoint.jsonl";

/// `--resume` and `--max-seconds`, flattened into each checkpointed command.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// Continue the checkpoint in the output folder (`NAME.checkpoint.jsonl`): points already
    /// there are skipped (a sweep's branches continue from where they stopped); its grid and
    /// options must match. Without it a new checkpoint starts.
    #[arg(long)]
    pub resume: bool,
    /// Start no new point after this many seconds; the checkpoint stays resumable.
    #[arg(long, value_parser = options::SECONDS, allow_hyphen_values = true)]
    pub max_seconds: Option<f64>,
}

impl RunArgs {
    /// The library's run options for the checkpoint `path`; `--max-seconds` must be finite and
    /// ≥ 0.
    pub fn control(&self, path: PathBuf) -> Result<RunControl, CliError> {
        Ok(RunControl {
            path,
            resume: self.resume,
            deadline: deadline(self.max_seconds)?,
        })
    }
}

/// `--shard K/N`, flattened into the commands whose grid can be split over several runs.
#[derive(Debug, Clone, clap::Args)]
pub struct ShardArgs {
    /// Compute only shard K of N (the points with index mod N = K−1) into
    /// `NAME.shard-K-of-N.checkpoint.jsonl`; `prv merge` combines the shards.
    #[arg(long, value_name = "K/N", allow_hyphen_values = true)]
    pub shard: Option<String>,
}

impl ShardArgs {
    /// The shard (the whole grid without `--shard`).
    pub fn shard(&self) -> Result<Shard, CliError> {
        match &self.shard {
            Some(s) => Ok(Shard::parse(s).map_err(AnalysisError::from)?),
            None => Ok(Shard::WHOLE),
        }
    }
}

/// The instant `--max-seconds` ends at (none without it); the value must be finite and ≥ 0.
pub fn deadline(max_seconds: Option<f64>) -> Result<Option<Instant>, CliError> {
    match max_seconds {
        Some(s) if s.is_finite() && s >= 0.0 => {
            Ok(Some(Instant::now() + Duration::from_secs_f64(s.min(1e9))))
        }
        Some(s) => Err(AnalysisError::InvalidOption {
            name: "--max-seconds".into(),
            value: s,
            requirement: "must be finite and >= 0".into(),
        }
        .into()),
        None => Ok(None),
    }
}

/// The checkpoint file of a run (`NAME.checkpoint.jsonl`, or per shard).
pub fn checkpoint_path(dir: &Path, name: &str, shard: Shard) -> PathBuf {
    if shard.n == 1 {
        dir.join(format!("{name}{CHECKPOINT_SUFFIX}"))
    } else {
        dir.join(format!(
            "{name}.shard-{}-of-{}{CHECKPOINT_SUFFIX}",
            shard.k, shard.n
        ))
    }
}

/// The checkpoints in `dir` (or `dir` itself, if it is a file), sorted by name.
pub fn checkpoint_files(dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    if dir.is_file() {
        return Ok(vec![dir.to_path_buf()]);
    }
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| CliError::read(dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.ends_with(CHECKPOINT_SUFFIX))
        })
        .collect();
    found.sort();
    Ok(found)
}

/// A reply as its page (`--format table`) or as JSON or CSV.
fn reply(v: &serde_json::Value, format: Format, title: &str) -> String {
    match format {
        Format::Table => crate::table::commands::maps::run_reply_page(title.into(), v).render(),
        _ => render(v, format, title),
    }
}

/// The reply of a run stopped by `--max-seconds`: `done` of `owned` points are in the
/// checkpoint, and a rerun with `--resume` continues it.
pub fn stopped_reply(format: Format, done: usize, owned: usize, checkpoint: &Path) -> String {
    let v = object([
        ("complete", json!(false)),
        ("done", json!(done)),
        ("points", json!(owned)),
        ("checkpoint", json!(checkpoint.display().to_string())),
    ]);
    reply(
        &v,
        format,
        "Stopped by --max-seconds; rerun with --resume to continue",
    )
}

/// The reply of a run of one shard of several, complete: `prv merge` combines the shards.
pub fn shard_done_reply(format: Format, shard: Shard, points: usize, checkpoint: &Path) -> String {
    let v = object([
        ("complete", json!(true)),
        ("shard", json!(format!("{}/{}", shard.k, shard.n))),
        ("points", json!(points)),
        ("checkpoint", json!(checkpoint.display().to_string())),
    ]);
    reply(
        &v,
        format,
        "Shard done; combine the shards with `prv merge`",
    )
}
