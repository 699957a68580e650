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
//! Shard `K/N` owns the points with `index % N == K − 1`; [`merge`] indexes the `N` shard files
//! of one grid as one whole grid, refusing mismatched headers, duplicates and holes.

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

    /// Whether this shard owns the point `index` (never, for an invalid shard: `k` or `n` zero,
    /// or `k > n`).
    pub fn owns(&self, index: usize) -> bool {
        self.valid() && index % self.n == self.k - 1
    }

    /// Whether `1 <= k <= n`.
    pub fn valid(&self) -> bool {
        1 <= self.k && self.k <= self.n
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

/// The most points a checkpoint header may declare: the [`Index`] of a grid takes 8 bytes a
/// point (512 MiB at this bound), so a larger (or garbled) count is refused before allocating.
pub const MAX_POINTS: usize = 1 << 26;

/// What one pass over a checkpoint reports besides the records.
#[derive(Debug, Clone, PartialEq)]
struct Scanned {
    header: Option<Header>,
    valid_len: u64,
    torn: bool,
}

/// Receives the lines of a checkpoint as [`scan`] validates them.
trait Visitor<T> {
    /// The header (line 1).
    fn header(&mut self, header: &Header) -> Result<(), CheckpointError>;
    /// A point record starting at byte `offset` on line `line`, already checked against the
    /// header's version, grid size and shard (duplicates are the visitor's to find).
    fn point(
        &mut self,
        line: usize,
        offset: u64,
        rec: PointRecord<T>,
    ) -> Result<(), CheckpointError>;
}

/// One pass over a checkpoint, line by line (memory: one line, plus what the visitor keeps).
fn scan<T: DeserializeOwned, R: BufRead, V: Visitor<T>>(
    path: &str,
    mut reader: R,
    visitor: &mut V,
) -> Result<Scanned, CheckpointError> {
    let mut out = Scanned {
        header: None,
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
            Line::Header(h) if n == 0 => {
                if !h.shard.valid() {
                    return Err(CheckpointError::Corrupt {
                        path: path.to_string(),
                        line,
                        reason: format!("shard {}/{} is not 1 <= K <= N", h.shard.k, h.shard.n),
                    });
                }
                if h.points > MAX_POINTS {
                    return Err(CheckpointError::Corrupt {
                        path: path.to_string(),
                        line,
                        reason: format!(
                            "a grid of {} points is more than the {MAX_POINTS} a checkpoint holds",
                            h.points
                        ),
                    });
                }
                visitor.header(&h)?;
                out.header = Some(h);
            }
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
                visitor.point(line, begin as u64, p)?;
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

/// A checkpoint as read into memory (small files, tests; the commands use an [`Index`]).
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

struct Collect<'a, T> {
    path: &'a str,
    records: BTreeMap<usize, PointRecord<T>>,
}

impl<T> Visitor<T> for Collect<'_, T> {
    fn header(&mut self, _: &Header) -> Result<(), CheckpointError> {
        Ok(())
    }
    fn point(&mut self, line: usize, _: u64, rec: PointRecord<T>) -> Result<(), CheckpointError> {
        if self.records.contains_key(&rec.index) {
            return Err(CheckpointError::Duplicate {
                path: self.path.to_string(),
                line,
                index: rec.index,
            });
        }
        self.records.insert(rec.index, rec);
        Ok(())
    }
}

/// Parses checkpoint bytes; `path` names the file in errors.
pub fn parse<T: DeserializeOwned>(path: &str, bytes: &[u8]) -> Result<Loaded<T>, CheckpointError> {
    parse_from(path, bytes)
}

/// Parses a checkpoint line by line from a reader, keeping every record.
pub fn parse_from<T: DeserializeOwned, R: BufRead>(
    path: &str,
    reader: R,
) -> Result<Loaded<T>, CheckpointError> {
    let mut c = Collect {
        path,
        records: BTreeMap::new(),
    };
    let s = scan(path, reader, &mut c)?;
    Ok(Loaded {
        header: s.header,
        records: c.records,
        valid_len: s.valid_len,
        torn: s.torn,
    })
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

/// Reads a checkpoint file into memory.
pub fn read<T: DeserializeOwned>(path: &Path) -> Result<Loaded<T>, CheckpointError> {
    let f = File::open(path).map_err(|e| io_err(path, e))?;
    parse_from(&path.display().to_string(), std::io::BufReader::new(f))
}

/// The header of a checkpoint file, from its first line alone (`None` if the file is empty or
/// its header torn).
pub fn read_header(path: &Path) -> Result<Option<Header>, CheckpointError> {
    let f = File::open(path).map_err(|e| io_err(path, e))?;
    let mut line = Vec::new();
    std::io::BufReader::new(f)
        .read_until(b'\n', &mut line)
        .map_err(|e| io_err(path, e))?;
    match line
        .strip_suffix(b"\n")
        .map(parse_line::<serde::de::IgnoredAny>)
    {
        Some(Ok(Line::Header(h))) => Ok(Some(h)),
        Some(Ok(Line::Point(_))) => Err(CheckpointError::MissingHeader {
            path: path.display().to_string(),
        }),
        Some(Err(reason)) => Err(CheckpointError::Corrupt {
            path: path.display().to_string(),
            line: 1,
            reason,
        }),
        None => Ok(None),
    }
}

/// Where each point's record lies in one or more checkpoint files: 8 bytes a grid point, so the
/// records of a whole grid are read back one at a time in index order ([`Index::records`])
/// without holding them.
#[derive(Debug, Clone, PartialEq)]
pub struct Index {
    /// The header (of the first file; for merged shards with shard 1/1).
    pub header: Header,
    files: Vec<PathBuf>,
    /// Per point: 0 when absent, else `(file << 48) | (offset + 1)`.
    table: Vec<u64>,
    count: usize,
}

const OFFSET_BITS: u32 = 48;

impl Index {
    /// An index of no records.
    fn empty(header: &Header) -> Index {
        Index {
            header: header.clone(),
            files: Vec::new(),
            table: Vec::new(),
            count: 0,
        }
    }

    /// Number of points with a record.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Whether no point has a record.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Whether point `index` has a record.
    pub fn contains(&self, index: usize) -> bool {
        self.table.get(index).is_some_and(|&e| e != 0)
    }

    /// The first point of the grid without a record.
    pub fn first_missing(&self) -> Option<usize> {
        if self.count == self.header.points {
            return None;
        }
        let found = self.table.iter().position(|&e| e == 0);
        found.or((self.table.len() < self.header.points).then_some(self.table.len()))
    }

    /// The records in index order, each read from its file when the iterator reaches it.
    pub fn records<T: DeserializeOwned>(&self) -> Records<'_, T> {
        Records {
            index: self,
            next: 0,
            readers: Vec::new(),
            buf: Vec::new(),
            _t: std::marker::PhantomData,
        }
    }
}

/// Indexes the points of one file into `table` (allocated at the grid's size on first use).
struct Indexer<'a> {
    path: &'a str,
    file: u64,
    table: &'a mut Vec<u64>,
    count: &'a mut usize,
    expect: Option<&'a Header>,
    /// Merging: the shards seen so far (a repeated one is refused before its points).
    shards: Option<&'a mut BTreeMap<usize, String>>,
}

impl<T> Visitor<T> for Indexer<'_> {
    fn header(&mut self, h: &Header) -> Result<(), CheckpointError> {
        if let Some(c) = self.expect {
            let whole = Header {
                shard: Shard { k: 1, n: h.shard.n },
                ..h.clone()
            };
            if let Some((field, checkpoint, requested)) = whole.difference(c) {
                return Err(CheckpointError::Mismatch {
                    path: self.path.to_string(),
                    field,
                    checkpoint,
                    requested,
                });
            }
        }
        if let Some(seen) = self.shards.as_mut() {
            if let Some(other) = seen.insert(h.shard.k, self.path.to_string()) {
                return Err(CheckpointError::Incomplete {
                    reason: format!(
                        "shard {}/{} appears twice ({other} and {})",
                        h.shard.k, h.shard.n, self.path
                    ),
                });
            }
        }
        if self.table.len() != h.points {
            *self.table = vec![0; h.points];
        }
        Ok(())
    }
    fn point(
        &mut self,
        line: usize,
        offset: u64,
        rec: PointRecord<T>,
    ) -> Result<(), CheckpointError> {
        if offset >= (1 << OFFSET_BITS) - 1 {
            return Err(io_err(Path::new(self.path), "larger than 256 TiB"));
        }
        let e = &mut self.table[rec.index];
        if *e != 0 {
            return Err(CheckpointError::Duplicate {
                path: self.path.to_string(),
                line,
                index: rec.index,
            });
        }
        *e = (self.file << OFFSET_BITS) | (offset + 1);
        *self.count += 1;
        Ok(())
    }
}

/// Indexes one checkpoint file: its header, valid length and the index of its records (each
/// record parsed as `T` on the way, so a record that does not read is an error here).
fn index_file<T: DeserializeOwned>(
    path: &Path,
) -> Result<(Scanned, Vec<u64>, usize), CheckpointError> {
    let f = File::open(path).map_err(|e| io_err(path, e))?;
    let name = path.display().to_string();
    let (mut table, mut count) = (Vec::new(), 0);
    let mut ix = Indexer {
        path: &name,
        file: 0,
        table: &mut table,
        count: &mut count,
        expect: None,
        shards: None,
    };
    let s = scan::<T, _, _>(&name, std::io::BufReader::new(f), &mut ix)?;
    Ok((s, table, count))
}

/// Reads an indexed checkpoint's records in index order ([`Index::records`]).
pub struct Records<'a, T> {
    index: &'a Index,
    next: usize,
    readers: Vec<Option<std::io::BufReader<File>>>,
    buf: Vec<u8>,
    _t: std::marker::PhantomData<T>,
}

impl<T: DeserializeOwned> Records<'_, T> {
    /// The record of point `i` (an error if it has none).
    pub fn get(&mut self, i: usize) -> Result<PointRecord<T>, CheckpointError> {
        match self.index.table.get(i) {
            Some(&entry) if entry != 0 => self.read_at(i, entry),
            _ => Err(CheckpointError::Incomplete {
                reason: format!("point {i} has no record"),
            }),
        }
    }

    fn read_at(&mut self, i: usize, entry: u64) -> Result<PointRecord<T>, CheckpointError> {
        use std::io::{Seek, SeekFrom};
        let file = (entry >> OFFSET_BITS) as usize;
        let offset = (entry & ((1 << OFFSET_BITS) - 1)) - 1;
        let path = &self.index.files[file];
        if self.readers.len() <= file {
            self.readers.resize_with(file + 1, || None);
        }
        if self.readers[file].is_none() {
            let f = File::open(path).map_err(|e| io_err(path, e))?;
            self.readers[file] = Some(std::io::BufReader::new(f));
        }
        let Some(r) = self.readers[file].as_mut() else {
            return Err(io_err(path, "reader not open"));
        };
        r.seek(SeekFrom::Start(offset))
            .map_err(|e| io_err(path, e))?;
        self.buf.clear();
        r.read_until(b'\n', &mut self.buf)
            .map_err(|e| io_err(path, e))?;
        let corrupt = |reason: String| CheckpointError::Corrupt {
            path: path.display().to_string(),
            line: 0,
            reason: format!(
                "record of point {i} at byte {offset} changed since indexing: {reason}"
            ),
        };
        let text = self
            .buf
            .strip_suffix(b"\n")
            .ok_or_else(|| corrupt("torn".into()))?;
        match parse_line::<T>(text).map_err(corrupt)? {
            Line::Point(p) if p.index == i => Ok(p),
            _ => Err(corrupt("another record".into())),
        }
    }
}

impl<T: DeserializeOwned> Iterator for Records<'_, T> {
    type Item = Result<PointRecord<T>, CheckpointError>;

    fn next(&mut self) -> Option<Self::Item> {
        while self.next < self.index.table.len() {
            let i = self.next;
            self.next += 1;
            let entry = self.index.table[i];
            if entry != 0 {
                return Some(self.read_at(i, entry));
            }
        }
        None
    }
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
    /// against `header`, cuts off a torn last line and returns the index of the points already
    /// done.
    pub fn resume<T: DeserializeOwned>(
        path: &Path,
        header: &Header,
    ) -> Result<(Writer, Index), CheckpointError> {
        if !path.exists() {
            return Ok((Writer::create(path, header)?, Index::empty(header)));
        }
        let (scanned, table, count) = index_file::<T>(path)?;
        let Some(found) = &scanned.header else {
            return Ok((Writer::create(path, header)?, Index::empty(header)));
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
        f.set_len(scanned.valid_len).map_err(|e| io_err(path, e))?;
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
            Index {
                header: header.clone(),
                files: vec![path.to_path_buf()],
                table,
                count,
            },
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
    let (writer, done) = if ctl.resume {
        Writer::resume::<T>(&ctl.path, header)?
    } else {
        (Writer::create(&ctl.path, header)?, Index::empty(header))
    };
    let shard = header.shard;
    let owned = (0..header.points).filter(|&i| shard.owns(i)).count();
    progress.add_total((owned - done.len()) as u64);
    let failure: Mutex<Option<CheckpointError>> = Mutex::new(None);
    let failed = || failure.lock().map(|f| f.is_some()).unwrap_or(true);
    (0..header.points)
        .into_par_iter()
        .filter(|&i| shard.owns(i) && !done.contains(i))
        .for_each(|i| {
            if failed() || ctl.deadline.is_some_and(|d| Instant::now() >= d) {
                return;
            }
            let p = point(i);
            let mut result = compute(&p);
            let check = serde_json::to_string(&result)
                .map_err(|e| e.to_string())
                .and_then(|s| serde_json::from_str::<T>(&s).map_err(|e| e.to_string()));
            if let Err(reason) = check {
                result = unrepresentable(&p, reason);
            }
            let rec = PointRecord {
                version: VERSION,
                index: p.index,
                indices: p.indices,
                params: p.params,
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

/// Runs sequential chains of grid points, each point started from a state carried along its
/// chain (a sweep's branches: each step starts from the end of the previous one), appending
/// each result to the checkpoint as it is done; the chains run in parallel. `chains` lists the
/// point indices of each chain in order (together: the points `0..header.points`, each once);
/// a chain starts from `start(chain)`, point `pos` of it is computed as
/// `compute(point, pos, &state)`, and `carry(state, &result)` is the state after it.
///
/// Resuming reads each chain's prefix already in the checkpoint and folds `carry` over it, so
/// the carried state is the one an uninterrupted run had (results round-trip through JSON
/// exactly) and the resumed points are the same. A result that would not survive the round
/// trip is replaced by `unrepresentable(point, reason)`. The header's shard must be 1/1 (a
/// chain is sequential).
#[allow(clippy::too_many_arguments)]
pub fn run_chains<T, S, P, I, F, C, U>(
    header: &Header,
    ctl: &RunControl,
    chains: &[Vec<usize>],
    point: P,
    start: I,
    compute: F,
    carry: C,
    unrepresentable: U,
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
    let incomplete = |reason: String| CheckpointError::Incomplete { reason };
    if header.shard != Shard::WHOLE {
        return Err(CheckpointError::InvalidShard {
            text: format!("{}/{}", header.shard.k, header.shard.n),
            reason: "chains of points are sequential and not sharded".into(),
        });
    }
    let mut seen = vec![false; header.points];
    for &i in chains.iter().flatten() {
        if i >= header.points || std::mem::replace(&mut seen[i], true) {
            return Err(incomplete(format!(
                "point {i} is outside the grid or in two chains"
            )));
        }
    }
    if seen.iter().any(|s| !s) {
        return Err(incomplete("the chains do not cover the grid".into()));
    }
    drop(seen);
    let (writer, done) = if ctl.resume {
        Writer::resume::<T>(&ctl.path, header)?
    } else {
        (Writer::create(&ctl.path, header)?, Index::empty(header))
    };
    progress.add_total((header.points - done.len()) as u64);
    let failure: Mutex<Option<CheckpointError>> = Mutex::new(None);
    let fail = |e: CheckpointError| {
        if let Ok(mut f) = failure.lock() {
            f.get_or_insert(e);
        }
    };
    chains.par_iter().enumerate().for_each(|(c, chain)| {
        let mut state = start(c);
        let mut reader = done.records::<T>();
        for (pos, &i) in chain.iter().enumerate() {
            if done.contains(i) {
                match reader.get(i) {
                    Ok(rec) => state = carry(state, &rec.result),
                    Err(e) => return fail(e),
                }
                continue;
            }
            let stop = failure.lock().map(|f| f.is_some()).unwrap_or(true)
                || ctl.deadline.is_some_and(|d| Instant::now() >= d);
            if stop {
                return;
            }
            let p = point(i);
            let mut result = compute(&p, pos, &state);
            let check = serde_json::to_string(&result)
                .map_err(|e| e.to_string())
                .and_then(|s| serde_json::from_str::<T>(&s).map_err(|e| e.to_string()));
            if let Err(reason) = check {
                result = unrepresentable(&p, reason);
            }
            state = carry(state, &result);
            let rec = PointRecord {
                version: VERSION,
                index: p.index,
                indices: p.indices,
                params: p.params,
                result,
            };
            if let Err(e) = writer.append(&rec) {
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
    finish::<T>(header, &ctl.path, header.points)
}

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
    if let Some(i) = index.first_missing() {
        return Err(incomplete(format!(
            "{} of {} points are missing (first: point {i}); resume the shard {}/{n}",
            index.header.points - count,
            index.header.points,
            i % n + 1
        )));
    }
    Ok(index)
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

    fn all<T: DeserializeOwned>(ix: &Index) -> Vec<PointRecord<T>> {
        ix.records::<T>().collect::<Result<_, _>>().unwrap()
    }

    #[test]
    fn run_grid_is_resumable_and_merges_shards() {
        let point = |i: usize| GridPoint {
            index: i,
            indices: vec![i],
            params: json!({"x": i}),
        };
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
            let out = run_grid(&h, &ctl, point, f, un, &crate::NoProgress).unwrap();
            let Outcome::Complete(ix) = out else { panic!() };
            let recs = all::<f64>(&ix);
            assert_eq!(recs.len(), (k - 1..10).step_by(3).count());
            assert!(recs.iter().all(|r| r.index % 3 == k - 1));
            assert!(
                recs.windows(2).all(|w| w[0].index < w[1].index),
                "index order"
            );
            paths.push(p);
        }
        let ix = merge::<f64>(&paths).unwrap();
        assert_eq!(ix.header.shard, Shard::WHOLE);
        let recs = all::<f64>(&ix);
        assert_eq!(
            recs.iter().map(|r| r.index).collect::<Vec<_>>(),
            (0..10).collect::<Vec<_>>()
        );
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
        // a record changed after indexing is an error when read, not a wrong record
        let ix = merge::<f64>(&paths).unwrap();
        let text = std::fs::read_to_string(&paths[0]).unwrap();
        std::fs::write(&paths[0], text.replacen("\"index\":0", "\"index\":9", 1)).unwrap();
        assert!(matches!(
            ix.records::<f64>().next(),
            Some(Err(CheckpointError::Corrupt { .. }))
        ));
        // a deadline in the past stops before any point; resuming completes
        let p = tmp("deadline");
        let h = header(10, Shard::WHOLE);
        let mut ctl = RunControl {
            path: p,
            resume: true,
            deadline: Some(Instant::now()),
        };
        let out = run_grid(&h, &ctl, point, f, un, &crate::NoProgress).unwrap();
        assert_eq!(out, Outcome::Stopped { done: 0, owned: 10 });
        ctl.deadline = None;
        let out = run_grid(&h, &ctl, point, f, un, &crate::NoProgress).unwrap();
        assert!(
            matches!(out, Outcome::Complete(ix) if ix.len() == 10 && all::<f64>(&ix).len() == 10)
        );
    }

    /// Found by the `checkpoint_reader` fuzz target
    /// (fuzz/corpus/checkpoint_reader/shard_of_zero.jsonl): a header with shard `1/0` made the
    /// reader and `merge` divide by zero.
    #[test]
    fn a_header_with_an_invalid_shard_is_corrupt_not_a_panic() {
        for (k, n) in [(1, 0), (0, 0), (0, 3), (4, 3)] {
            let h = header(4, Shard { k, n });
            for text in [file_with(&h, &[]), file_with(&h, &[(0, 1.0)])] {
                assert!(
                    matches!(
                        parse::<f64>("f", text.as_bytes()),
                        Err(CheckpointError::Corrupt { line: 1, .. })
                    ),
                    "{k}/{n}"
                );
                let p = tmp(&format!("shard-{k}-{n}"));
                std::fs::write(&p, &text).unwrap();
                assert!(matches!(
                    merge::<f64>(std::slice::from_ref(&p)),
                    Err(CheckpointError::Corrupt { line: 1, .. })
                ));
            }
            assert!(!Shard { k, n }.owns(0));
        }
    }

    #[test]
    fn a_garbled_grid_size_is_refused_before_allocating() {
        let h = header(MAX_POINTS + 1, Shard::WHOLE);
        let text = file_with(&h, &[(0, 1.0)]);
        assert!(matches!(
            parse::<f64>("f", text.as_bytes()),
            Err(CheckpointError::Corrupt { line: 1, .. })
        ));
    }

    #[test]
    fn shard_parser() {
        assert_eq!(Shard::parse("2/7").unwrap(), Shard { k: 2, n: 7 });
        for bad in ["0/3", "4/3", "1/0", "x/2", "3", "", "1/2/3"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }
}
