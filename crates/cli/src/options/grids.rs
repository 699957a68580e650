//! Clap value parsers for the grid-valued options: an axis `A:B:N` ([`AxisText`]), a list
//! `a,b,c` ([`ListText`]) and a window `A:B` ([`WindowText`]). Each checks the syntax and every
//! value against the quantity's range and gives back the text unchanged (the command parses it
//! into its library type), so that a bad grid stops the command before any work.

use super::values::{flag_name, invalid, shown};
use super::{Real, MAX_AXIS_POINTS};
use clap::builder::TypedValueParser;
use prv_analysis::axis::{parse_list, parse_window, Axis};
use prv_analysis::AnalysisError;
use std::ffi::OsStr;

/// The most values of a list option (`--levels`, the delays of `pipe-boundaries --tau`).
pub const MAX_LIST_VALUES: usize = 100;

/// An axis `A:B:N` of a quantity in the range `values`, with 2 ≤ N ≤ [`MAX_AXIS_POINTS`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisText(pub Real);

/// A comma-separated list of 1 to [`MAX_LIST_VALUES`] values of a quantity in the range given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ListText(pub Real);

/// A number B, or an axis `A:B:N` as [`AxisText`], of a quantity in the range given
/// (`sweep --beta`: one sweep, or one per β).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NumberOrAxisText(pub Real);

/// A window `A:B` with A < B, both in the range given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowText(pub Real);

/// The reason of a library range error, without its `invalid range` prefix.
fn reason(e: AnalysisError) -> String {
    match e {
        AnalysisError::InvalidRange { reason, .. } => reason,
        other => other.to_string(),
    }
}

/// The first value outside `range`, as `flag values must be > 0, got -1`.
fn check_values(flag: &str, range: &Real, values: &[f64]) -> Result<(), String> {
    match values
        .iter()
        .find_map(|&x| range.violation(x).map(|r| (x, r)))
    {
        Some((x, requirement)) => Err(format!("{flag} values {requirement}, got {}", shown(x))),
        None => Ok(()),
    }
}

/// Runs `check` on the text of `value`; its error message becomes the clap error.
fn parse_with(
    cmd: &clap::Command,
    arg: Option<&clap::Arg>,
    value: &OsStr,
    check: impl Fn(&str, &str) -> Result<(), String>,
) -> Result<String, clap::Error> {
    let text = value.to_string_lossy().to_string();
    let flag = flag_name(arg);
    check(&flag, &text).map_err(|m| invalid(cmd, m))?;
    Ok(text)
}

impl TypedValueParser for AxisText {
    type Value = String;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<String, clap::Error> {
        parse_with(cmd, arg, value, |flag, text| {
            let axis =
                Axis::parse(flag, text, false).map_err(|e| format!("{flag}: {}", reason(e)))?;
            if axis.n > MAX_AXIS_POINTS {
                return Err(format!(
                    "{flag} has at most {MAX_AXIS_POINTS} points, got {}",
                    axis.n
                ));
            }
            check_values(flag, &self.0, &[axis.min, axis.max])
        })
    }
}

impl TypedValueParser for ListText {
    type Value = String;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<String, clap::Error> {
        parse_with(cmd, arg, value, |flag, text| {
            let values = parse_list(flag, text).map_err(|e| format!("{flag}: {}", reason(e)))?;
            if values.len() > MAX_LIST_VALUES {
                return Err(format!(
                    "{flag} has at most {MAX_LIST_VALUES} values, got {}",
                    values.len()
                ));
            }
            check_values(flag, &self.0, &values)
        })
    }
}

impl TypedValueParser for WindowText {
    type Value = String;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<String, clap::Error> {
        parse_with(cmd, arg, value, |flag, text| {
            let (a, b) = parse_window(flag, text).map_err(|e| format!("{flag}: {}", reason(e)))?;
            check_values(flag, &self.0, &[a, b])
        })
    }
}

impl TypedValueParser for NumberOrAxisText {
    type Value = String;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<String, clap::Error> {
        if value.to_string_lossy().contains(':') {
            return AxisText(self.0).parse_ref(cmd, arg, value);
        }
        parse_with(cmd, arg, value, |flag, text| {
            let x: f64 = text
                .trim()
                .parse()
                .map_err(|_| format!("{flag} expects a number B or an axis A:B:N, got `{text}`"))?;
            check_values(flag, &self.0, &[x])
        })
    }
}
