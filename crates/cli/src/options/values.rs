//! Typed clap value parsers for one number: a real in a range ([`Real`]) and a count in a range
//! ([`Count`]). Their errors name the flag and show the value as the user typed it (rounded when
//! long).

use clap::builder::TypedValueParser;
use clap::error::ErrorKind;
use std::ffi::OsStr;

/// A finite real number between a lower bound (strict or not) and an upper bound (inclusive),
/// optionally with a smallest size other than 0 (values that go into file names, where
/// `1e-300` would be 300 digits).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Real {
    low: f64,
    low_strict: bool,
    high: f64,
    smallest: f64,
}

impl Real {
    /// `low < x ≤ high`.
    pub const fn above(low: f64, high: f64) -> Self {
        Real {
            low,
            low_strict: true,
            high,
            smallest: 0.0,
        }
    }

    /// `low ≤ x ≤ high`.
    pub const fn at_least(low: f64, high: f64) -> Self {
        Real {
            low,
            low_strict: false,
            high,
            smallest: 0.0,
        }
    }

    /// The same range without the values of size in (0, `smallest`).
    pub const fn with_smallest(self, smallest: f64) -> Self {
        Real { smallest, ..self }
    }

    /// The requirement `x` fails, in words (`must be > 0`), or `None` when it holds.
    pub fn violation(&self, x: f64) -> Option<String> {
        let (op, low, high) = (
            if self.low_strict { ">" } else { ">=" },
            shown(self.low),
            shown(self.high),
        );
        if !x.is_finite() {
            Some(format!("must be a finite number {op} {low} and <= {high}"))
        } else if (self.low_strict && x <= self.low) || x < self.low {
            Some(format!("must be {op} {low}"))
        } else if x > self.high {
            Some(format!("must be <= {high}"))
        } else if x != 0.0 && x.abs() < self.smallest {
            let smallest = shown(self.smallest);
            Some(if self.low_strict {
                format!("must be >= {smallest}")
            } else {
                format!("must be 0 or >= {smallest}")
            })
        } else {
            None
        }
    }
}

impl TypedValueParser for Real {
    type Value = f64;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<f64, clap::Error> {
        let text = value.to_string_lossy();
        let flag = flag_name(arg);
        let x: f64 = text.trim().parse().map_err(|_| {
            invalid(
                cmd,
                format!("{flag} must be a number, got `{}`", typed(&text)),
            )
        })?;
        match self.violation(x) {
            None => Ok(x),
            Some(requirement) => Err(invalid(
                cmd,
                format!("{flag} {requirement}, got {}", typed(&text)),
            )),
        }
    }
}

/// A whole number between two bounds (inclusive).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Count {
    min: usize,
    max: usize,
}

impl Count {
    /// `min ≤ n ≤ max`.
    pub const fn new(min: usize, max: usize) -> Self {
        Count { min, max }
    }
}

impl TypedValueParser for Count {
    type Value = usize;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<usize, clap::Error> {
        let text = value.to_string_lossy();
        let requirement = format!(
            "{} must be a whole number from {} to {}, got {}",
            flag_name(arg),
            self.min,
            self.max,
            typed(&text)
        );
        match text.trim().parse::<usize>() {
            Ok(n) if (self.min..=self.max).contains(&n) => Ok(n),
            _ => Err(invalid(cmd, requirement)),
        }
    }
}

/// `--long-name` of the argument (or `value` for a positional one).
pub(super) fn flag_name(arg: Option<&clap::Arg>) -> String {
    match arg.and_then(|a| a.get_long()) {
        Some(long) => format!("--{long}"),
        None => "value".to_string(),
    }
}

/// A validation error of the command line: clap prints it as one line, exit code 2.
pub(super) fn invalid(cmd: &clap::Command, message: String) -> clap::Error {
    clap::Error::raw(ErrorKind::ValueValidation, format!("{message}\n")).with_cmd(cmd)
}

/// What the user typed, shortened when longer than 24 characters (a number is then rounded to
/// 4 significant digits).
pub(super) fn typed(text: &str) -> String {
    let t = text.trim();
    if t.chars().count() <= 24 {
        return t.to_string();
    }
    match t.parse::<f64>() {
        Ok(x) => shown(x),
        Err(_) => format!("{}…", t.chars().take(24).collect::<String>()),
    }
}

/// A number for a message: at most 6 significant digits, in scientific notation outside
/// [10⁻⁴, 10⁶).
pub fn shown(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let a = x.abs();
    if (1e-4..1e6).contains(&a) {
        let digits = (5 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let s = format!("{x:.5e}");
        let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
        let mantissa = if mantissa.contains('.') {
            mantissa.trim_end_matches('0').trim_end_matches('.')
        } else {
            mantissa
        };
        format!("{mantissa}e{exponent}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_shown_with_at_most_six_digits() {
        assert_eq!(shown(0.39), "0.39");
        assert_eq!(shown(12.0), "12");
        assert_eq!(shown(1.0 / 3.0), "0.333333");
        assert_eq!(shown(123456.7), "123457");
        assert_eq!(shown(f64::MAX), "1.79769e308");
        assert_eq!(shown(-2.5e-7), "-2.5e-7");
        assert_eq!(shown(0.0), "0");
    }

    #[test]
    fn bounds_strict_and_not() {
        let positive = Real::above(0.0, 10.0);
        assert_eq!(positive.violation(0.0).as_deref(), Some("must be > 0"));
        assert_eq!(positive.violation(10.0), None);
        assert_eq!(positive.violation(11.0).as_deref(), Some("must be <= 10"));
        assert!(positive.violation(f64::NAN).unwrap().contains("finite"));
        let non_negative = Real::at_least(0.0, 1.0);
        assert_eq!(non_negative.violation(0.0), None);
        assert_eq!(
            non_negative.violation(-1e-300).as_deref(),
            Some("must be >= 0")
        );
    }
}
