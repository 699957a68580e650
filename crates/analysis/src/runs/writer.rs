//! Writing checkpoints: a new file with its header, or the continuation of an existing one.

use super::error::{io_err, CheckpointError};
use super::format::{tagged, Header, PointRecord};
use super::index::{index_file, Index};
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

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
