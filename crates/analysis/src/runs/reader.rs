//! Reading checkpoints: one validating pass over the lines, and the whole-file readers built on
//! it ([`parse`], [`read`], [`read_header`]).

use super::error::{io_err, CheckpointError};
use super::format::{parse_line, Header, Line, PointRecord, MAX_POINTS};
use serde::de::DeserializeOwned;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufRead;
use std::path::Path;

/// What one pass over a checkpoint reports besides the records.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Scanned {
    pub(super) header: Option<Header>,
    pub(super) valid_len: u64,
    pub(super) torn: bool,
}

/// Receives the lines of a checkpoint as [`scan`] validates them.
pub(super) trait Visitor<T> {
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

/// Checks a header line: a valid shard and a grid small enough to index.
fn check_header(path: &str, line: usize, h: &Header) -> Result<(), CheckpointError> {
    let corrupt = |reason: String| CheckpointError::Corrupt {
        path: path.to_string(),
        line,
        reason,
    };
    if !h.shard.valid() {
        return Err(corrupt(format!(
            "shard {}/{} is not 1 <= K <= N",
            h.shard.k, h.shard.n
        )));
    }
    if h.block == 0 {
        return Err(corrupt("a block of 0 points".into()));
    }
    if h.points > MAX_POINTS {
        return Err(corrupt(format!(
            "a grid of {} points is more than the {MAX_POINTS} a checkpoint holds",
            h.points
        )));
    }
    Ok(())
}

/// Checks a point line against the header: its version, and an index inside the grid and
/// owned by the header's shard.
fn check_point<T>(
    path: &str,
    line: usize,
    h: &Header,
    p: &PointRecord<T>,
) -> Result<(), CheckpointError> {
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
    if !h.owns(p.index) {
        return Err(foreign(format!(
            "does not belong to shard {}/{}",
            h.shard.k, h.shard.n
        )));
    }
    Ok(())
}

/// Reads the next line (with its `\n`, if any) into `buf`; false at the end of the file.
fn read_line<R: BufRead>(
    path: &str,
    r: &mut R,
    buf: &mut Vec<u8>,
) -> Result<bool, CheckpointError> {
    buf.clear();
    r.read_until(b'\n', buf).map_err(|e| CheckpointError::Io {
        path: path.to_string(),
        reason: e.to_string(),
    })?;
    Ok(!buf.is_empty())
}

/// One pass over a checkpoint, line by line (memory: one line, plus what the visitor keeps).
pub(super) fn scan<T: DeserializeOwned, R: BufRead, V: Visitor<T>>(
    path: &str,
    mut reader: R,
    visitor: &mut V,
) -> Result<Scanned, CheckpointError> {
    let mut out = Scanned {
        header: None,
        valid_len: 0,
        torn: false,
    };
    let (mut cur, mut next) = (Vec::new(), Vec::new());
    let mut have = read_line(path, &mut reader, &mut cur)?;
    let mut begin = 0usize;
    let mut n = 0usize;
    while have {
        let more = read_line(path, &mut reader, &mut next)?;
        let line = n + 1;
        let parsed = match cur.strip_suffix(b"\n") {
            Some(text) => parse_line::<T>(text),
            None => Err("no end of line".to_string()),
        };
        let parsed = match parsed {
            Ok(p) => p,
            // the last line, torn by a kill mid-write
            Err(_) if !more => {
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
                check_header(path, line, &h)?;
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
                check_point(path, line, h, &p)?;
                visitor.point(line, begin as u64, p)?;
            }
        }
        begin += cur.len();
        out.valid_len = begin as u64;
        n += 1;
        std::mem::swap(&mut cur, &mut next);
        have = more;
    }
    Ok(out)
}

/// A checkpoint as read into memory (small files, tests; the commands use an
/// [`Index`](super::Index)).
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
