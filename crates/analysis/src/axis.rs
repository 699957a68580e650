//! Grid axes: `A:B:N` ranges, linear or logarithmic.

use crate::error::AnalysisError;
use serde::{Deserialize, Serialize};
use std::str::FromStr;

/// N values from `min` to `max` inclusive, evenly spaced on a linear or logarithmic scale.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// First value.
    pub min: f64,
    /// Last value.
    pub max: f64,
    /// Number of values (≥ 2).
    pub n: usize,
    /// Logarithmic spacing (requires min > 0).
    pub log: bool,
}

impl Axis {
    /// A validated axis; `name` is used in errors.
    pub fn new(name: &str, min: f64, max: f64, n: usize, log: bool) -> Result<Self, AnalysisError> {
        let err = |reason: String| AnalysisError::InvalidRange {
            name: name.to_string(),
            reason,
        };
        if !(min.is_finite() && max.is_finite()) {
            return Err(err(format!("bounds must be finite, got {min}:{max}")));
        }
        if !(max - min).is_finite() {
            return Err(err(format!("the span {min}:{max} overflows")));
        }
        if min >= max {
            return Err(err(format!(
                "the lower bound {min} must be below the upper bound {max}"
            )));
        }
        if n < 2 {
            return Err(err(format!("needs at least 2 points, got {n}")));
        }
        if n > 100_000 {
            return Err(err(format!("at most 100000 points per axis, got {n}")));
        }
        if log && min <= 0.0 {
            return Err(err(format!(
                "a logarithmic axis needs a positive lower bound, got {min}"
            )));
        }
        Ok(Axis { min, max, n, log })
    }

    /// Parses `A:B:N` (the CLI syntax) into an axis; `name` is used in errors.
    pub fn parse(name: &str, text: &str, log: bool) -> Result<Self, AnalysisError> {
        let parts: Vec<&str> = text.split(':').collect();
        let err = |reason: String| AnalysisError::InvalidRange {
            name: name.to_string(),
            reason,
        };
        if parts.len() != 3 {
            return Err(err(format!("expected A:B:N, got `{text}`")));
        }
        let num =
            |s: &str| f64::from_str(s.trim()).map_err(|_| err(format!("`{s}` is not a number")));
        let n = usize::from_str(parts[2].trim())
            .map_err(|_| err(format!("`{}` is not a point count", parts[2])))?;
        Axis::new(name, num(parts[0])?, num(parts[1])?, n, log)
    }

    /// The i-th value.
    pub fn value(&self, i: usize) -> f64 {
        let t = i as f64 / (self.n - 1) as f64;
        // the ends exactly, whatever the rounding of exp(ln(·)) on a logarithmic axis
        if i == 0 {
            return self.min;
        }
        if i == self.n - 1 {
            return self.max;
        }
        if self.log {
            (self.min.ln() + t * (self.max.ln() - self.min.ln())).exp()
        } else {
            self.min + t * (self.max - self.min)
        }
    }

    /// All values.
    pub fn values(&self) -> Vec<f64> {
        (0..self.n).map(|i| self.value(i)).collect()
    }
}

/// Parses a window `A:B` with `0 < A < B`, both finite (the CLI's `--q-window` syntax); `name`
/// is used in errors.
pub fn parse_window(name: &str, text: &str) -> Result<(f64, f64), AnalysisError> {
    let err = |reason: String| AnalysisError::InvalidRange {
        name: name.to_string(),
        reason,
    };
    let parts: Vec<&str> = text.split(':').collect();
    if parts.len() != 2 {
        return Err(err(format!("expected A:B, got `{text}`")));
    }
    let num = |s: &str| f64::from_str(s.trim()).map_err(|_| err(format!("`{s}` is not a number")));
    let (a, b) = (num(parts[0])?, num(parts[1])?);
    if !(a.is_finite() && b.is_finite() && 0.0 < a && a < b) {
        return Err(err(format!("needs 0 < A < B, got {a}:{b}")));
    }
    Ok((a, b))
}

/// Parses a comma-separated list of finite numbers (`0.3,0.39`), at least one; `name` is used in
/// errors.
pub fn parse_list(name: &str, text: &str) -> Result<Vec<f64>, AnalysisError> {
    let err = |reason: String| AnalysisError::InvalidRange {
        name: name.to_string(),
        reason,
    };
    text.split(',')
        .map(|s| {
            let v = f64::from_str(s.trim()).map_err(|_| err(format!("`{s}` is not a number")))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(err(format!("`{s}` is not finite")))
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_rejects() {
        let a = Axis::parse("--q", "0.5:10:20", false).unwrap();
        assert_eq!(a.values().len(), 20);
        assert_eq!(a.value(0), 0.5);
        assert_eq!(a.value(19), 10.0);
        let l = Axis::parse("--beta", "0.01:100:5", true).unwrap();
        assert!((l.value(2) - 1.0).abs() < 1e-12);
        for bad in ["1:2", "2:1:5", "a:2:3", "0:1:1", "1:inf:3", "0:1:x"] {
            assert!(Axis::parse("--q", bad, false).is_err(), "{bad}");
        }
        assert!(Axis::parse("--beta", "0:1:4", true).is_err());
    }

    #[test]
    fn windows_and_lists() {
        assert_eq!(parse_window("--w", " 0.5: 2").unwrap(), (0.5, 2.0));
        for bad in ["1", "2:1", "0:1", "1:inf", "1:2:3", "a:2", "-1:2", "1:NaN"] {
            assert!(parse_window("--w", bad).is_err(), "{bad}");
        }
        assert_eq!(
            parse_list("--levels", "0.3, 0.39").unwrap(),
            vec![0.3, 0.39]
        );
        assert_eq!(parse_list("--levels", "-1").unwrap(), vec![-1.0]);
        for bad in ["", "0.3,", "x", "nan", "0.1,inf"] {
            assert!(parse_list("--levels", bad).is_err(), "{bad}");
        }
    }
}
