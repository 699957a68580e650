//! The checkpoint format: the header, the point records and the shards of a grid (see the
//! module [`super`] for the line layout).

use super::error::CheckpointError;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// The `format` field of every header.
pub const FORMAT: &str = "prv-checkpoint";
/// The version of the record format.
pub const VERSION: u32 = 1;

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
    /// Points are shared out in blocks of this many consecutive indices (block `b` is owned by
    /// the shard with `b % n == k − 1`; a family of sweeps: one β's points). 1 (the default,
    /// not written) shares out single points.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub block: usize,
}

fn one() -> usize {
    1
}

fn is_one(b: &usize) -> bool {
    *b == 1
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
            block: 1,
        }
    }

    /// The same header with points shared out in blocks of `block` consecutive indices.
    pub fn in_blocks(self, block: usize) -> Self {
        Header { block, ..self }
    }

    /// Whether this file's shard owns the point `index` (never for an invalid shard or a zero
    /// block).
    pub fn owns(&self, index: usize) -> bool {
        self.block > 0 && self.shard.owns(index / self.block)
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

/// The most points a checkpoint header may declare: the [`Index`](super::Index) of a grid takes
/// 8 bytes a point (512 MiB at this bound), so a larger (or garbled) count is refused before
/// allocating.
pub const MAX_POINTS: usize = 1 << 26;

/// One line of a checkpoint.
pub(super) enum Line<T> {
    /// The header line.
    Header(Header),
    /// A point line.
    Point(PointRecord<T>),
}

/// Parses one line (without its `\n`) as a header or a point record.
pub(super) fn parse_line<T: DeserializeOwned>(text: &[u8]) -> Result<Line<T>, String> {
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

/// `v`'s fields after a `record` field naming the line's kind (`header` or `point`).
pub(super) fn tagged(kind: &str, v: Value) -> Value {
    let mut m = serde_json::Map::new();
    m.insert("record".into(), Value::String(kind.into()));
    if let Value::Object(o) = v {
        m.extend(o);
    }
    Value::Object(m)
}
