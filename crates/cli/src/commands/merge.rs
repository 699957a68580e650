//! `prv merge DIR… [--out DIR]`: combines the shard checkpoints of one grid (written by
//! `prv safety-map --shard K/N`, `prv pipe-chart --shard K/N` or `prv sweep --beta A:B:N
//! --shard K/N`) into the files a single run writes. The command is the one named in the
//! checkpoints' headers; checkpoints of different commands are refused.

use super::pipe_chart::write_chart_indexed;
use super::run_args::checkpoint_files;
use super::safety_map::write_map_indexed;
use super::sweep::write_family_indexed;
use super::Context;
use crate::error::CliError;
use crate::output::{object, render};
use prv_analysis::pipe::{PipeChartGrid, PipeChartPoint};
use prv_analysis::runs::{merge, read_header, CheckpointError, Index};
use prv_analysis::{AnalysisError, MapGrid, MapPoint, SweepPoint};
use serde::de::DeserializeOwned;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Arguments of `prv merge`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Folders (or files) holding the `*.checkpoint.jsonl` files of the shards. In a folder
    /// that holds shards, whole-grid checkpoints (of other runs) are skipped; files given by
    /// name are always merged.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output folder of the merged files.
    #[arg(long, default_value = "out")]
    out: PathBuf,
}

fn bad(reason: String) -> CliError {
    AnalysisError::from(CheckpointError::Incomplete { reason }).into()
}

/// A checkpoint found for the merge: its file, whether it was named on the command line, and
/// its header's command and shard count (none if the header does not read: the merge then
/// reports the file's error).
struct Found {
    path: PathBuf,
    named: bool,
    header: Option<(String, usize)>,
}

/// The checkpoints to merge from the folders and files given: every checkpoint, except that
/// whole-grid checkpoints found in folders are skipped when shards are present (another run's
/// files in a shard's folder).
fn files_to_merge(dirs: &[PathBuf]) -> Result<Vec<Found>, CliError> {
    let mut found = Vec::new();
    for d in dirs {
        let named = d.is_file();
        for path in checkpoint_files(d)? {
            let header = match read_header(&path) {
                Ok(Some(h)) => Some((h.command, h.shard.n)),
                _ => None,
            };
            found.push(Found {
                path,
                named,
                header,
            });
        }
    }
    let sharded = found
        .iter()
        .any(|f| f.header.as_ref().is_some_and(|h| h.1 > 1));
    found.retain(|f| f.named || !sharded || f.header.as_ref().is_none_or(|h| h.1 > 1));
    Ok(found)
}

/// The one command of the checkpoints (an error naming two files of different commands).
fn command_of(found: &[Found]) -> Result<String, CliError> {
    let mut first: Option<(&str, &Path)> = None;
    for f in found {
        let Some((command, _)) = &f.header else {
            continue;
        };
        match first {
            None => first = Some((command, &f.path)),
            Some((c, p)) if c != command => {
                return Err(bad(format!(
                    "checkpoints of different commands: `{c}` ({}) and `{command}` ({})",
                    p.display(),
                    f.path.display()
                )))
            }
            Some(_) => {}
        }
    }
    // no readable header: the merge itself names the unreadable file
    Ok(first.map_or_else(String::new, |(c, _)| c.to_string()))
}

/// The header's grid as the command's grid type.
fn grid_of<G: DeserializeOwned>(index: &Index) -> Result<G, CliError> {
    serde_json::from_value(index.header.grid.clone())
        .map_err(|e| bad(format!("the header's grid is unreadable: {e}")))
}

fn merged<T: DeserializeOwned>(files: &[PathBuf]) -> Result<Index, CliError> {
    Ok(merge::<T>(files).map_err(AnalysisError::from)?)
}

/// Runs the command.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    let found = files_to_merge(&a.dirs)?;
    if found.is_empty() {
        return Err(bad(
            "no *.checkpoint.jsonl files in the folders given".into()
        ));
    }
    let command = command_of(&found)?;
    let files: Vec<PathBuf> = found.into_iter().map(|f| f.path).collect();
    let (v, title): (Value, String) = match command.as_str() {
        "pipe-chart" => {
            let index = merged::<PipeChartPoint>(&files)?;
            let grid: PipeChartGrid = grid_of(&index)?;
            let files_v = write_chart_indexed(&a.out, &grid, &index)?;
            let v = object([
                ("chart", json!(index.header.name)),
                ("case", json!(grid.case)),
                ("points", json!(index.len())),
                (
                    "unstable_root_counts",
                    files_v["unstable_root_counts"].clone(),
                ),
                ("files", files_v["files"].clone()),
            ]);
            (v, "Pipe stability chart".to_string())
        }
        "sweep" => {
            let index = merged::<SweepPoint>(&files)?;
            if !index.header.grid["beta"].is_object() {
                return Err(bad(
                    "a single sweep (`--beta B`) is not sharded; its run writes its files".into(),
                ));
            }
            let v = write_family_indexed(&a.out, &index)?;
            (v, "Sweeps, one per β".to_string())
        }
        "safety-map" | "" => {
            let index = merged::<MapPoint>(&files)?;
            let grid: MapGrid = grid_of(&index)?;
            let v = write_map_indexed(&a.out, &grid, &index)?;
            let title = format!(
                "Emergency-opening map at ζ = {}, δ = {}",
                grid.zeta, grid.delta
            );
            (v, title)
        }
        other => return Err(bad(format!("checkpoints of `{other}` cannot be merged"))),
    };
    let title = format!("{title} (merged from {} files)", files.len());
    if ctx.format == crate::output::Format::Table && matches!(command.as_str(), "safety-map" | "") {
        return Ok(crate::table::commands::maps::safety_map_page(title, &v).render());
    }
    Ok(render(&v, ctx.format, &title))
}
