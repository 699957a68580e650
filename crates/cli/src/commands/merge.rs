//! `prv merge DIR… [--out DIR]`: combines the shard checkpoints of one grid (written by
//! `prv safety-map --shard K/N`) into the files a single run writes.

use super::safety_map::{render_map, write_map};
use super::Context;
use crate::error::CliError;
use prv_analysis::checkpoint::{merge, CheckpointError};
use prv_analysis::{map_from_records, AnalysisError, MapGrid, MapPoint};
use std::path::{Path, PathBuf};

/// Arguments of `prv merge`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Folders (or files) holding the `*.checkpoint.jsonl` files of the shards.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output folder of the merged files.
    #[arg(long, default_value = "out")]
    out: PathBuf,
}

fn checkpoints(dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    if dir.is_file() {
        return Ok(vec![dir.to_path_buf()]);
    }
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| CliError::io(dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.ends_with(".checkpoint.jsonl"))
        })
        .collect();
    found.sort();
    Ok(found)
}

fn bad(reason: String) -> CliError {
    AnalysisError::from(CheckpointError::Incomplete { reason }).into()
}

/// Runs the command.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    let mut files = Vec::new();
    for d in &a.dirs {
        files.extend(checkpoints(d)?);
    }
    if files.is_empty() {
        return Err(bad(
            "no *.checkpoint.jsonl files in the folders given".into()
        ));
    }
    let (header, records) = merge::<MapPoint>(&files).map_err(AnalysisError::from)?;
    if header.command != "safety-map" {
        return Err(bad(format!(
            "checkpoints of `{}` cannot be merged yet",
            header.command
        )));
    }
    let grid: MapGrid = serde_json::from_value(header.grid.clone())
        .map_err(|e| bad(format!("the header's grid is unreadable: {e}")))?;
    let m = map_from_records(&grid, records.into_iter().map(|r| r.result).collect());
    let v = write_map(
        &a.out,
        &header.name,
        &m,
        grid.beta.log,
        None,
        grid.pipe.is_none(),
    )?;
    let title = format!(
        "Emergency-opening map at ζ = {}, δ = {} (merged from {} files)",
        grid.zeta,
        grid.delta,
        files.len()
    );
    Ok(render_map(&v, ctx.format, &title))
}
