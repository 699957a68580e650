//! The index of a checkpoint: where each point's record lies, 8 bytes a grid point, and the
//! reader of the records in index order.

use super::error::{io_err, CheckpointError};
use super::format::{parse_line, Header, Line, PointRecord, Shard};
use super::reader::{scan, Scanned, Visitor};
use serde::de::DeserializeOwned;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufRead;
use std::path::{Path, PathBuf};

/// without holding them.
#[derive(Debug, Clone, PartialEq)]
pub struct Index {
    /// The header (of the first file; for merged shards with shard 1/1).
    pub header: Header,
    pub(super) files: Vec<PathBuf>,
    /// Per point: 0 when absent, else `(file << 48) | (offset + 1)`.
    pub(super) table: Vec<u64>,
    pub(super) count: usize,
}

/// Bits of a table entry that hold the byte offset (the rest: the file).
pub(super) const OFFSET_BITS: u32 = 48;

impl Index {
    /// An index of no records.
    pub(super) fn empty(header: &Header) -> Index {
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
pub(super) struct Indexer<'a> {
    pub(super) path: &'a str,
    pub(super) file: u64,
    pub(super) table: &'a mut Vec<u64>,
    pub(super) count: &'a mut usize,
    pub(super) expect: Option<&'a Header>,
    /// Merging: the shards seen so far (a repeated one is refused before its points).
    pub(super) shards: Option<&'a mut BTreeMap<usize, String>>,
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
pub(super) fn index_file<T: DeserializeOwned>(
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
    /// Per file: its reader and the byte position the reader is at.
    readers: Vec<Option<(std::io::BufReader<File>, u64)>>,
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

    /// Reads the record of point `i` at `entry`. Consecutive records of one file are read
    /// from its buffer: the reader moves by `seek_relative`, which keeps the buffer when the
    /// target is inside it, so merging many shards reads each file once, in order.
    fn read_at(&mut self, i: usize, entry: u64) -> Result<PointRecord<T>, CheckpointError> {
        let file = (entry >> OFFSET_BITS) as usize;
        let offset = (entry & ((1 << OFFSET_BITS) - 1)) - 1;
        let path = &self.index.files[file];
        if self.readers.len() <= file {
            self.readers.resize_with(file + 1, || None);
        }
        if self.readers[file].is_none() {
            let f = File::open(path).map_err(|e| io_err(path, e))?;
            self.readers[file] = Some((std::io::BufReader::new(f), 0));
        }
        let Some((r, pos)) = self.readers[file].as_mut() else {
            return Err(io_err(path, "reader not open"));
        };
        let step = i64::try_from(offset).unwrap_or(i64::MAX) - i64::try_from(*pos).unwrap_or(0);
        if step != 0 {
            r.seek_relative(step).map_err(|e| io_err(path, e))?;
        }
        self.buf.clear();
        r.read_until(b'\n', &mut self.buf)
            .map_err(|e| io_err(path, e))?;
        *pos = offset + self.buf.len() as u64;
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
