//! `prv merge DIR… [--out DIR]`: combines the shard checkpoints of one grid (written by
//! `prv safety-map --shard K/N`) into the files a single run writes.

use super::run_args::checkpoints_of;
use super::safety_map::write_map_indexed;
use super::Context;
use crate::error::CliError;
use crate::output::render;
use prv_analysis::runs::{merge, CheckpointError};
use prv_analysis::{AnalysisError, MapGrid, MapPoint};
use std::path::PathBuf;

/// Arguments of `prv merge`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Folders (or files) holding the `*.checkpoint.jsonl` files of the shards (in a folder, the
    /// checkpoints of other commands are skipped).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output folder of the merged files.
    #[arg(long, default_value = "out")]
    out: PathBuf,
}

fn bad(reason: String) -> CliError {
    AnalysisError::from(CheckpointError::Incomplete { reason }).into()
}

/// Runs the command.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    let mut files = Vec::new();
    for d in &a.dirs {
        files.extend(checkpoints_of("safety-map", d)?);
    }
    if files.is_empty() {
        return Err(bad(
            "no *.checkpoint.jsonl files in the folders given".into()
        ));
    }
    let index = merge::<MapPoint>(&files).map_err(AnalysisError::from)?;
    let header = &index.header;
    if header.command != "safety-map" {
        return Err(bad(format!(
            "checkpoints of `{}` cannot be merged yet",
            header.command
        )));
    }
    let grid: MapGrid = serde_json::from_value(header.grid.clone())
        .map_err(|e| bad(format!("the header's grid is unreadable: {e}")))?;
    let v = write_map_indexed(&a.out, &grid, &index)?;
    let title = format!(
        "Emergency-opening map at ζ = {}, δ = {} (merged from {} files)",
        grid.zeta,
        grid.delta,
        files.len()
    );
    if ctx.format == crate::output::Format::Table {
        return Ok(crate::table::commands::maps::safety_map_page(title, &v).render());
    }
    Ok(render(&v, ctx.format, &title))
}
