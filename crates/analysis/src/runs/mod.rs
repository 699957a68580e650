//! Checkpointed grid runs: an append-only JSON-lines file, one record per grid point.
//!
//! # Format (version [`VERSION`])
//!
//! The first line is the header, `{"record":"header", "format":"prv-checkpoint", "version":1,
//! "command":…, "name":…, "points":…, "grid":{…}, "options":{…}, "shard":{"k":1,"n":1}}`; every
//! further line is one grid point, `{"record":"point", "version":1, "index":…, "indices":[i, j],
//! "params":{…}, "result":{…}}`, where the result carries the point's error when it failed.
//! Each line is written with one `write` call and ends with `\n`; nothing in the file depends on
//! timing or thread scheduling except the order of the point lines, and every reader orders the
//! points by index.
//!
//! # Reading
//!
//! A last line without its `\n`, or a last line that does not parse, is a record torn by a kill
//! mid-write: it is discarded (and cut off before appending on resume). Any other unreadable
//! line, a duplicate index, an index outside the grid or the shard, or a header that differs from
//! the requested run is a typed [`CheckpointError`] naming what is wrong.
//!
//! Runs and merges do not hold the records: one pass builds an [`Index`] of byte offsets (8 bytes
//! a grid point) and [`Index::records`] reads the records back one at a time in index order, so
//! the final files of any grid are written in flat memory. [`parse`] and [`read`] load a whole
//! (small) checkpoint into memory.
//!
//! # Runs
//!
//! [`run_grid`] computes independent points in parallel; [`run_chains`] computes sequential
//! chains of points, each started from a state carried along its chain (a sweep's branches),
//! and on resume rebuilds that state from the chain's recorded prefix.
//!
//! # Sharding
//!
//! Shard `K/N` owns the points with `index % N == K − 1`, or, with a header's `block` of B
//! points (a family of sweeps, one β a block), the points with `(index / B) % N == K − 1`;
//! [`merge()`] indexes the `N` shard files of one grid as one whole grid, refusing mismatched
//! headers, duplicates and holes, and naming the missing points.
//!
//! # Modules
//!
//! [`format`](mod@format) (header, records, shards), [`reader`] (the validating pass and
//! whole-file readers), [`index`] (record offsets and the in-order record reader), [`writer`],
//! [`schedule`] (the run schedulers: resume, shards, deadline) and [`merge`](mod@merge).

pub mod error;
pub mod format;
pub mod index;
pub mod merge;
pub mod reader;
pub mod schedule;
pub mod writer;

pub use error::{CheckpointError, ShardGap, FIRST_MISSING};
pub use format::{Header, PointRecord, Shard, FORMAT, MAX_POINTS, VERSION};
pub use index::{Index, Records};
pub use merge::merge;
pub use reader::{parse, parse_from, read, read_header, Loaded};
pub use schedule::{run_chains, run_grid, Chains, GridPoint, Outcome, RunControl};
pub use writer::Writer;

#[cfg(test)]
mod tests;
