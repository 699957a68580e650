//! Checkpoints of grid runs: an append-only JSON-lines file, one record per grid point.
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
//! # Sharding
//!
//! Shard `K/N` owns the points with `index % N == K − 1`; [`merge`] combines the `N` shard files
//! of one grid into the full set of records, refusing mismatched headers, duplicates and holes.

use crate::progress::Progress;
use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;
use thiserror::Error;

/// The `format` field of every header.
pub const FORMAT: &str = "prv-checkpoint";
/// The version of the record format.
pub const VERSION: u32 = 1;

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
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> CheckpointError {
    CheckpointError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// A share of a grid: shard `k` of `n` (1-based) owns the points with `index % n == k − 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, 1 ≤ k ≤ n.
    pub k: usize,
    /// Number of shards.
    pub n: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Shard::WHOLE
    }
}

impl Shard {
    /// The whole grid (shard 1 of 1).
    pub const WHOLE: Shard = Shard { k: 1, n: 1 };

    /// Parses `K/N`.
    pub fn parse(text: &str) -> Result<Shard, CheckpointError> {
        let err = |reason: &str| CheckpointError::InvalidShard {
            text: text.to_string(),
            reason: reason.to_string(),
        };
        let (k, n) = text.split_once('/').ok_or_else(|| err("expected K/N"))?;
        let k: usize = k.trim().parse().map_err(|_| err("K is not a count"))?;
        let n: usize = n.trim().parse().map_err(|_| err("N is not a count"))?;
        if n == 0 || k == 0 || k > n {
            return Err(err("needs 1 <= K <= N"));
        }
        Ok(Shard { k, n })
    }

    /// Whether this shard owns the point `index`.
    pub fn owns(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }
}

/// The first line of a checkpoint: what is computed, over which grid, with which options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`] when written by this version.
    pub version: u32,
    /// The command (e.g. `safety-map`).
    pub command: String,
    /// The stem of the final files.
    pub name: String,
    /// Number of points of the whole grid.
    pub points: usize,
    /// The grid (axes and fixed parameters).
    pub grid: Value,
    /// Every option that changes a result.
    pub options: Value,
    /// The share of the grid in this file.
    pub shard: Shard,
}

impl Header {
    /// A header of this format version.
    pub fn new(
        command: &str,
        name: &str,
        points: usize,
        grid: Value,
        options: Value,
        shard: Shard,
    ) -> Self {
        Header {
            format: FORMAT.to_string(),
            version: VERSION,
            command: command.to_string(),
            name: name.to_string(),
            points,
            grid,
            options,
            shard,
        }
    }

    /// The first field in which `self` (the file) differs from `other` (the request), with both
    /// values as JSON; objects are compared key by key (`grid.q`, `options.steady.t_run`).
    pub fn difference(&self, other: &Header) -> Option<(String, String, String)> {
        let a = serde_json::to_value(self).unwrap_or(Value::Null);
        let b = serde_json::to_value(other).unwrap_or(Value::Null);
        first_difference("", &a, &b)
    }
}

fn first_difference(prefix: &str, a: &Value, b: &Value) -> Option<(String, String, String)> {
    if let (Value::Object(ma), Value::Object(mb)) = (a, b) {
        let keys: std::collections::BTreeSet<&String> = ma.keys().chain(mb.keys()).collect();
        for k in keys {
            let field = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            let (va, vb) = (
                ma.get(k).unwrap_or(&Value::Null),
                mb.get(k).unwrap_or(&Value::Null),
            );
            // into nested objects, so the error names e.g. `options.steady.t_run`
            if va.is_object() && vb.is_object() {
                if let Some(d) = first_difference(&field, va, vb) {
                    return Some(d);
                }
            } else if va != vb {
                return Some((field, va.to_string(), vb.to_string()));
            }
        }
        None
    } else if a != b {
        Some((prefix.to_string(), a.to_string(), b.to_string()))
    } else {
        None
    }
}

/// One grid point's record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointRecord<T> {
    /// Format version.
    pub version: u32,
    /// Index of the point in the grid (row-major in the grid's own order).
    pub index: usize,
    /// Indices along each axis.
    pub indices: Vec<usize>,
    /// The parameters of the point.
    pub params: Value,
    /// The result (which carries the error of a failed point).
    pub result: T,
}

/// A checkpoint as read.
#[derive(Debug, Clone, PartialEq)]
pub struct Loaded<T> {
    /// The header (absent in an empty file or one whose header was torn).
    pub header: Option<Header>,
    /// The points, by index.
    pub records: BTreeMap<usize, PointRecord<T>>,
    /// Byte length of the valid prefix (everything but a torn last line).
    pub valid_len: u64,
    /// Whether a torn last line was discarded.
    pub torn: bool,
}

/// Parses checkpoint bytes; `path` names the file in errors.
pub fn parse<T: DeserializeOwned>(path: &str, bytes: &[u8]) -> Result<Loaded<T>, CheckpointError> {
    parse_from(path, bytes)
}

/// Parses a checkpoint line by line from a reader (memory: the records, not the file).
pub fn parse_from<T: DeserializeOwned, R: BufRead>(
    path: &str,
    mut reader: R,
) -> Result<Loaded<T>, CheckpointError> {
    let mut out = Loaded {
        header: None,
        records: BTreeMap::new(),
        valid_len: 0,
        torn: false,
    };
    let read = |r: &mut R, buf: &mut Vec<u8>| -> Result<bool, CheckpointError> {
        buf.clear();
        r.read_until(b'\n', buf).map_err(|e| CheckpointError::Io {
            path: path.to_string(),
            reason: e.to_string(),
        })?;
        Ok(!buf.is_empty())
    };
    let (mut cur, mut next) = (Vec::new(), Vec::new());
    let mut have = read(&mut reader, &mut cur)?;
    let mut begin = 0usize;
    let mut n = 0usize;
    while have {
        let more = read(&mut reader, &mut next)?;
        let line = n + 1;
        let last = !more;
        let complete = cur.last() == Some(&b'\n');
        let text: &[u8] = if complete {
            &cur[..cur.len() - 1]
        } else {
            &cur
        };
        let parsed = if complete {
            parse_line::<T>(text)
        } else {
            Err("no end of line".to_string())
        };
        let parsed = match parsed {
            Ok(p) => p,
            Err(_) if last => {
                out.torn = true;
                out.valid_len = begin as u64;
                return Ok(out);
            }
            Err(reason) => {
                return Err(CheckpointError::Corrupt {
                    path: path.to_string(),
                    line,
                    reason,
                })
            }
        };
        match parsed {
            Line::Header(h) if n == 0 => out.header = Some(h),
            Line::Header(_) => {
                return Err(CheckpointError::Corrupt {
                    path: path.to_string(),
                    line,
                    reason: "a second header".into(),
                })
            }
            Line::Point(p) => {
                let Some(h) = &out.header else {
                    return Err(CheckpointError::MissingHeader {
                        path: path.to_string(),
                    });
                };
                let foreign = |reason: String| CheckpointError::ForeignPoint {
                    path: path.to_string(),
                    line,
                    index: p.index,
                    reason,
                };
                if p.version != h.version {
                    return Err(CheckpointError::Mismatch {
                        path: path.to_string(),
                        field: format!("version (line {line})"),
                        checkpoint: p.version.to_string(),
                        requested: h.version.to_string(),
                    });
                }
                if p.index >= h.points {
                    return Err(foreign(format!(
                        "is outside the grid of {} points",
                        h.points
                    )));
                }
                if !h.shard.owns(p.index) {
                    return Err(foreign(format!(
                        "does not belong to shard {}/{}",
                        h.shard.k, h.shard.n
                    )));
                }
                if out.records.contains_key(&p.index) {
                    return Err(CheckpointError::Duplicate {
                        path: path.to_string(),
                        line,
                        index: p.index,
                    });
                }
                out.records.insert(p.index, p);
            }
        }
        out.valid_len = (begin + cur.len()) as u64;
        begin += cur.len();
        n += 1;
        std::mem::swap(&mut cur, &mut next);
        have = more;
    }
    Ok(out)
}

enum Line<T> {
    Header(Header),
    Point(PointRecord<T>),
}

fn parse_line<T: DeserializeOwned>(text: &[u8]) -> Result<Line<T>, String> {
    let v: Value = serde_json::from_slice(text).map_err(|e| e.to_string())?;
    match v.get("record").and_then(Value::as_str) {
        Some("header") => {
            let h: Header = serde_json::from_value(v).map_err(|e| e.to_string())?;
            Ok(Line::Header(h))
        }
        Some("point") => Ok(Line::Point(
            serde_json::from_value(v).map_err(|e| e.to_string())?,
        )),
        _ => Err("no `record` kind".into()),
    }
}

/// Reads a checkpoint file.
pub fn read<T: DeserializeOwned>(path: &Path) -> Result<Loaded<T>, CheckpointError> {
    let f = File::open(path).map_err(|e| io_err(path, e))?;
    parse_from(&path.display().to_string(), std::io::BufReader::new(f))
}

fn tagged(kind: &str, v: Value) -> Value {
    let mut m = serde_json::Map::new();
    m.insert("record".into(), Value::String(kind.into()));
    if let Value::Object(o) = v {
        m.extend(o);
    }
    Value::Object(m)
}

/// An open checkpoint: appends one record per call, each with one `write` of a whole line.
#[derive(Debug)]
pub struct Writer {
    path: PathBuf,
    file: Mutex<File>,
}

impl Writer {
    /// Starts a new checkpoint (truncating any file at `path`) with its header line.
    pub fn create(path: &Path, header: &Header) -> Result<Writer, CheckpointError> {
        let mut f = File::create(path).map_err(|e| io_err(path, e))?;
        let v = serde_json::to_value(header).map_err(|e| io_err(path, e))?;
        let mut line = tagged("header", v).to_string();
        line.push('\n');
        f.write_all(line.as_bytes()).map_err(|e| io_err(path, e))?;
        f.sync_data().map_err(|e| io_err(path, e))?;
        Ok(Writer {
            path: path.to_path_buf(),
            file: Mutex::new(f),
        })
    }

    /// Continues the checkpoint at `path` (or starts it if absent or empty): checks the header
    /// against `header`, cuts off a torn last line and returns the points already done.
    pub fn resume<T: DeserializeOwned>(
        path: &Path,
        header: &Header,
    ) -> Result<(Writer, BTreeMap<usize, PointRecord<T>>), CheckpointError> {
        if !path.exists() {
            return Ok((Writer::create(path, header)?, BTreeMap::new()));
        }
        let loaded: Loaded<T> = read(path)?;
        let Some(found) = &loaded.header else {
            return Ok((Writer::create(path, header)?, BTreeMap::new()));
        };
        if let Some((field, checkpoint, requested)) = found.difference(header) {
            return Err(CheckpointError::Mismatch {
                path: path.display().to_string(),
                field,
                checkpoint,
                requested,
            });
        }
        let f = OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| io_err(path, e))?;
        f.set_len(loaded.valid_len).map_err(|e| io_err(path, e))?;
        drop(f);
        let f = OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| io_err(path, e))?;
        Ok((
            Writer {
                path: path.to_path_buf(),
                file: Mutex::new(f),
            },
            loaded.records,
        ))
    }

    /// Appends one record as one line, written with one call and flushed.
    pub fn append<T: Serialize>(&self, rec: &PointRecord<T>) -> Result<(), CheckpointError> {
        let v = serde_json::to_value(rec).map_err(|e| io_err(&self.path, e))?;
        let mut line = tagged("point", v).to_string();
        line.push('\n');
        let mut f = self
            .file
            .lock()
            .map_err(|_| io_err(&self.path, "a writer thread panicked"))?;
        f.write_all(line.as_bytes())
            .and_then(|_| f.flush())
            .map_err(|e| io_err(&self.path, e))
    }
}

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
pub enum Outcome<T> {
    /// Every point of the shard is in the checkpoint; the records as read back from it, by index.
    Complete(Vec<PointRecord<T>>),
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

/// Runs `compute` over the points of `header.shard` not yet in the checkpoint, in parallel,
/// appending each result as it is done; then reads the checkpoint back. A result that would not
/// survive the round trip through JSON (a non-finite number) is replaced by
/// `unrepresentable(point, reason)`, so every written record reads back.
pub fn run_grid<T, F, U>(
    header: &Header,
    points: &[GridPoint],
    ctl: &RunControl,
    compute: F,
    unrepresentable: U,
    progress: &dyn Progress,
) -> Result<Outcome<T>, CheckpointError>
where
    T: Serialize + DeserializeOwned + Send,
    F: Fn(&GridPoint) -> T + Sync,
    U: Fn(&GridPoint, String) -> T + Sync,
{
    let (writer, done) = if ctl.resume {
        Writer::resume::<T>(&ctl.path, header)?
    } else {
        (Writer::create(&ctl.path, header)?, BTreeMap::new())
    };
    let todo: Vec<&GridPoint> = points
        .iter()
        .filter(|p| header.shard.owns(p.index) && !done.contains_key(&p.index))
        .collect();
    let owned = points.iter().filter(|p| header.shard.owns(p.index)).count();
    drop(done);
    progress.add_total(todo.len() as u64);
    let failure: Mutex<Option<CheckpointError>> = Mutex::new(None);
    let failed = || failure.lock().map(|f| f.is_some()).unwrap_or(true);
    let stopped = std::sync::atomic::AtomicBool::new(false);
    todo.par_iter().for_each(|p| {
        if failed() {
            return;
        }
        if ctl.deadline.is_some_and(|d| Instant::now() >= d) {
            stopped.store(true, std::sync::atomic::Ordering::Relaxed);
            return;
        }
        let mut result = compute(p);
        let check = serde_json::to_string(&result)
            .map_err(|e| e.to_string())
            .and_then(|s| serde_json::from_str::<T>(&s).map_err(|e| e.to_string()));
        if let Err(reason) = check {
            result = unrepresentable(p, reason);
        }
        let rec = PointRecord {
            version: VERSION,
            index: p.index,
            indices: p.indices.clone(),
            params: p.params.clone(),
            result,
        };
        if let Err(e) = writer.append(&rec) {
            if let Ok(mut f) = failure.lock() {
                f.get_or_insert(e);
            }
        }
        progress.advance(1);
    });
    if let Some(e) = failure.into_inner().ok().flatten() {
        return Err(e);
    }
    drop(writer);
    let loaded: Loaded<T> = read(&ctl.path)?;
    if loaded.records.len() < owned {
        return Ok(Outcome::Stopped {
            done: loaded.records.len(),
            owned,
        });
    }
    Ok(Outcome::Complete(loaded.records.into_values().collect()))
}

/// Merges the checkpoints of the `N` shards of one grid (or one whole-grid checkpoint): the
/// common header (with shard 1/1) and every point's record, by index.
pub fn merge<T: DeserializeOwned>(
    paths: &[PathBuf],
) -> Result<(Header, Vec<PointRecord<T>>), CheckpointError> {
    let incomplete = |reason: String| CheckpointError::Incomplete { reason };
    let mut common: Option<(Header, String)> = None;
    let mut seen_shards: BTreeMap<usize, String> = BTreeMap::new();
    let mut all: BTreeMap<usize, PointRecord<T>> = BTreeMap::new();
    for path in paths {
        let name = path.display().to_string();
        let loaded: Loaded<T> = read(path)?;
        let h = loaded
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
        let whole = Header {
            shard: Shard { k: 1, n: h.shard.n },
            ..h.clone()
        };
        match &common {
            None => common = Some((whole, name.clone())),
            Some((c, _)) => {
                if let Some((field, checkpoint, requested)) = whole.difference(c) {
                    return Err(CheckpointError::Mismatch {
                        path: name,
                        field,
                        checkpoint,
                        requested,
                    });
                }
            }
        }
        if let Some(other) = seen_shards.insert(h.shard.k, name.clone()) {
            return Err(incomplete(format!(
                "shard {}/{} appears twice ({other} and {name})",
                h.shard.k, h.shard.n
            )));
        }
        for (index, rec) in loaded.records {
            if all.insert(index, rec).is_some() {
                return Err(CheckpointError::Duplicate {
                    path: name,
                    line: 0,
                    index,
                });
            }
        }
    }
    let Some((mut header, _)) = common else {
        return Err(incomplete("no checkpoint files given".into()));
    };
    let n = header.shard.n;
    if let Some(k) = (1..=n).find(|k| !seen_shards.contains_key(k)) {
        return Err(incomplete(format!("shard {k}/{n} is missing")));
    }
    if let Some(i) = (0..header.points).find(|i| !all.contains_key(i)) {
        return Err(incomplete(format!(
            "{} of {} points are missing (first: point {i}); resume the shard {}/{n}",
            header.points - all.len(),
            header.points,
            i % n + 1
        )));
    }
    header.shard = Shard::WHOLE;
    Ok((header, all.into_values().collect()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn header(points: usize, shard: Shard) -> Header {
        Header::new(
            "test",
            "t",
            points,
            json!({"q": {"min": 1.0, "max": 2.0, "n": 2}}),
            json!({"t_run": 10.0}),
            shard,
        )
    }

    fn file_with(h: &Header, records: &[(usize, f64)]) -> String {
        let mut s = tagged("header", serde_json::to_value(h).unwrap()).to_string() + "\n";
        for &(i, x) in records {
            let r = PointRecord {
                version: VERSION,
                index: i,
                indices: vec![i],
                params: json!({"q": i}),
                result: x,
            };
            s += &(tagged("point", serde_json::to_value(&r).unwrap()).to_string() + "\n");
        }
        s
    }

    #[test]
    fn reads_records_and_discards_a_torn_last_line() {
        let h = header(4, Shard::WHOLE);
        let full = file_with(&h, &[(0, 0.5), (2, 1.0 / 3.0), (1, -2.0)]);
        let l: Loaded<f64> = parse("f", full.as_bytes()).unwrap();
        assert_eq!(l.header.as_ref(), Some(&h));
        assert_eq!(l.records.keys().copied().collect::<Vec<_>>(), vec![0, 1, 2]);
        assert_eq!(l.records[&2].result, 1.0 / 3.0, "exact round trip");
        assert!(!l.torn);
        assert_eq!(l.valid_len, full.len() as u64);
        // cut anywhere inside the last record: it is discarded, the rest kept
        let last_start = full[..full.len() - 1].rfind('\n').unwrap() + 1;
        for cut in last_start + 1..full.len() {
            let l: Loaded<f64> = parse("f", &full.as_bytes()[..cut]).unwrap();
            assert!(l.torn, "cut at {cut}");
            assert_eq!(l.records.len(), 2);
            assert_eq!(l.valid_len, last_start as u64);
        }
        // a torn header: nothing valid
        let l: Loaded<f64> = parse("f", &full.as_bytes()[..10]).unwrap();
        assert!(l.header.is_none() && l.torn && l.valid_len == 0);
    }

    #[test]
    fn rejects_duplicates_corruption_and_foreign_points() {
        let h = header(4, Shard::WHOLE);
        let dup = file_with(&h, &[(0, 0.5), (0, 0.5), (1, 1.0)]);
        assert!(matches!(
            parse::<f64>("f", dup.as_bytes()),
            Err(CheckpointError::Duplicate {
                index: 0,
                line: 3,
                ..
            })
        ));
        let mut bad = file_with(&h, &[(0, 0.5)]);
        bad += "{not json\n";
        bad += file_with(&h, &[(1, 1.0)]).lines().nth(1).unwrap();
        bad += "\n";
        assert!(matches!(
            parse::<f64>("f", bad.as_bytes()),
            Err(CheckpointError::Corrupt { line: 3, .. })
        ));
        let out = file_with(&h, &[(7, 0.5)]);
        assert!(matches!(
            parse::<f64>("f", out.as_bytes()),
            Err(CheckpointError::ForeignPoint { index: 7, .. })
        ));
        let s = file_with(&header(4, Shard { k: 2, n: 3 }), &[(1, 0.5), (2, 0.5)]);
        assert!(matches!(
            parse::<f64>("f", s.as_bytes()),
            Err(CheckpointError::ForeignPoint { index: 2, .. })
        ));
        let headless = file_with(&h, &[(0, 0.5)]);
        let headless = headless.split_once('\n').unwrap().1;
        assert!(matches!(
            parse::<f64>("f", headless.as_bytes()),
            Err(CheckpointError::MissingHeader { .. })
        ));
    }

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("prv-ckpt-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d.join("c.jsonl")
    }

    #[test]
    fn resume_checks_the_header_and_cuts_a_torn_line() {
        let p = tmp("resume");
        let h = header(4, Shard::WHOLE);
        let mut text = file_with(&h, &[(0, 0.5), (1, 1.5)]);
        text += "{\"record\":\"point\",\"ver";
        std::fs::write(&p, &text).unwrap();
        // a different grid, option or version is a typed error naming the field
        let mut other = h.clone();
        other.grid = json!({"q": {"min": 1.0, "max": 3.0, "n": 2}});
        match Writer::resume::<f64>(&p, &other) {
            Err(CheckpointError::Mismatch { field, .. }) => assert_eq!(field, "grid.q.max"),
            e => panic!("{e:?}"),
        }
        let mut other = h.clone();
        other.options = json!({"t_run": 20.0});
        match Writer::resume::<f64>(&p, &other) {
            Err(CheckpointError::Mismatch { field, .. }) => assert_eq!(field, "options.t_run"),
            e => panic!("{e:?}"),
        }
        let mut other = h.clone();
        other.version = VERSION + 1;
        match Writer::resume::<f64>(&p, &other) {
            Err(CheckpointError::Mismatch { field, .. }) => assert_eq!(field, "version"),
            e => panic!("{e:?}"),
        }
        let (w, done) = Writer::resume::<f64>(&p, &h).unwrap();
        assert_eq!(done.len(), 2);
        w.append(&PointRecord {
            version: VERSION,
            index: 3,
            indices: vec![3],
            params: json!({}),
            result: 2.5,
        })
        .unwrap();
        drop(w);
        let l: Loaded<f64> = read(&p).unwrap();
        assert!(!l.torn);
        assert_eq!(l.records.keys().copied().collect::<Vec<_>>(), vec![0, 1, 3]);
    }

    #[test]
    fn run_grid_is_resumable_and_merges_shards() {
        let points: Vec<GridPoint> = (0..10)
            .map(|i| GridPoint {
                index: i,
                indices: vec![i],
                params: json!({"x": i}),
            })
            .collect();
        let f = |p: &GridPoint| {
            if p.index == 4 {
                f64::NAN
            } else {
                p.index as f64 * 0.1
            }
        };
        let un = |_: &GridPoint, _: String| -1.0;
        let mut paths = Vec::new();
        for k in 1..=3 {
            let p = tmp(&format!("shard{k}"));
            let h = header(10, Shard { k, n: 3 });
            let ctl = RunControl {
                path: p.clone(),
                resume: false,
                deadline: None,
            };
            let out = run_grid(&h, &points, &ctl, f, un, &crate::NoProgress).unwrap();
            let Outcome::Complete(recs) = out else {
                panic!()
            };
            assert!(recs.iter().all(|r| r.index % 3 == k - 1));
            paths.push(p);
        }
        let (h, recs) = merge::<f64>(&paths).unwrap();
        assert_eq!(h.shard, Shard::WHOLE);
        assert_eq!(recs.len(), 10);
        assert_eq!(recs[4].result, -1.0, "NaN is replaced, not written");
        assert_eq!(recs[7].result, 7.0 * 0.1);
        // a missing shard, a repeated shard, a mismatched grid
        assert!(matches!(
            merge::<f64>(&paths[..2]),
            Err(CheckpointError::Incomplete { .. })
        ));
        let rep = vec![paths[0].clone(), paths[0].clone(), paths[1].clone()];
        assert!(matches!(
            merge::<f64>(&rep),
            Err(CheckpointError::Incomplete { .. })
        ));
        let odd = tmp("odd");
        let mut h2 = header(10, Shard { k: 3, n: 3 });
        h2.options = json!({"t_run": 11.0});
        std::fs::write(&odd, file_with(&h2, &[])).unwrap();
        match merge::<f64>(&[paths[0].clone(), paths[1].clone(), odd]) {
            Err(CheckpointError::Mismatch { field, .. }) => assert_eq!(field, "options.t_run"),
            e => panic!("{e:?}"),
        }
        // a deadline in the past stops before any point; resuming completes
        let p = tmp("deadline");
        let h = header(10, Shard::WHOLE);
        let mut ctl = RunControl {
            path: p,
            resume: true,
            deadline: Some(Instant::now()),
        };
        let out = run_grid(&h, &points, &ctl, f, un, &crate::NoProgress).unwrap();
        assert_eq!(out, Outcome::Stopped { done: 0, owned: 10 });
        ctl.deadline = None;
        let out = run_grid(&h, &points, &ctl, f, un, &crate::NoProgress).unwrap();
        assert!(matches!(out, Outcome::Complete(r) if r.len() == 10));
    }

    #[test]
    fn shard_parser() {
        assert_eq!(Shard::parse("2/7").unwrap(), Shard { k: 2, n: 7 });
        for bad in ["0/3", "4/3", "1/0", "x/2", "3", "", "1/2/3"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }
}
