//! The CLI's errors: each becomes one line on standard error and exit code 2.

use thiserror::Error;

/// Everything a command can fail with.
#[derive(Debug, Error)]
pub enum CliError {
    /// A model or configuration error (names the field).
    #[error("{0}")]
    Model(#[from] prv_model::ModelError),
    /// An analysis error (names the range or parameter).
    #[error("{0}")]
    Analysis(#[from] prv_analysis::AnalysisError),
    /// A continuation failed (Newton, step size, a singular system).
    #[error("{0}")]
    Continuation(#[from] prv_continuation::ContinuationError),
    /// An option out of its range, or two options that contradict each other (names the flags).
    #[error("{0}")]
    Option(String),
    /// A valve file (or the built-in valve) out of range: names the file and the TOML fields.
    #[error("{file}: {message}")]
    Config {
        /// The file, or `the built-in valve`.
        file: String,
        /// What is wrong, with the fields.
        message: String,
    },
    /// An input file or folder could not be read.
    #[error("cannot read {path}: {reason}")]
    Read {
        /// The file or folder.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
    /// Every point of a run failed: the run's files would hold errors only.
    #[error("every one of the {points} points of the {run} failed; the first: {first}")]
    AllFailed {
        /// What ran (`sweep`, `emergency-opening map`, …).
        run: String,
        /// How many points.
        points: usize,
        /// The first point's error.
        first: String,
    },
    /// A file could not be written.
    #[error("cannot write {path}: {reason}")]
    Io {
        /// The file or folder.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
    /// A figure could not be drawn.
    #[error("cannot draw {path}: {reason}")]
    Plot {
        /// The figure file.
        path: String,
        /// What went wrong.
        reason: String,
    },
}

impl CliError {
    /// A read error on `path`.
    pub fn read(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        CliError::Read {
            path: path.display().to_string(),
            reason: e.to_string(),
        }
    }

    /// The error if `failed` of the `points` points of `run` failed and that is all of them
    /// (`first` gives the first error); a run with at least one good point is not an error.
    pub fn unless_some_succeeded(
        run: &str,
        points: usize,
        failed: usize,
        first: impl FnOnce() -> Option<String>,
    ) -> Result<(), Self> {
        if points == 0 || failed < points {
            return Ok(());
        }
        Err(CliError::AllFailed {
            run: run.to_string(),
            points,
            first: first().unwrap_or_else(|| "no message".to_string()),
        })
    }

    /// An I/O error on `path`.
    pub fn io(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        CliError::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        }
    }
}

/// `text` on one line with every number of more than 7 significant digits rounded to 6
/// (`1e308` is printed by Rust as 309 digits).
pub fn one_line(text: &str) -> String {
    let text = text.replace('\n', " ");
    let mut out = String::with_capacity(text.len());
    let chars: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let starts_number = chars[i].is_ascii_digit()
            && (i == 0
                || !(chars[i - 1].is_alphanumeric() || chars[i - 1] == '_' || chars[i - 1] == '.'));
        if !starts_number {
            out.push(chars[i]);
            i += 1;
            continue;
        }
        let mut j = i;
        while j < chars.len()
            && (chars[j].is_ascii_digit()
                || chars[j] == '.'
                || ((chars[j] == 'e' || chars[j] == 'E')
                    && chars
                        .get(j + 1)
                        .is_some_and(|c| c.is_ascii_digit() || *c == '-' || *c == '+'))
                || ((chars[j] == '-' || chars[j] == '+') && matches!(chars[j - 1], 'e' | 'E')))
        {
            j += 1;
        }
        // a trailing full stop ends the sentence, not the number
        while j > i + 1 && chars[j - 1] == '.' {
            j -= 1;
        }
        let token: String = chars[i..j].iter().collect();
        let mantissa = token.split(['e', 'E']).next().unwrap_or("");
        let digits = mantissa
            .trim_start_matches(['0', '.'])
            .chars()
            .filter(char::is_ascii_digit)
            .count();
        match token.parse::<f64>() {
            Ok(x) if digits > 7 => out.push_str(&crate::options::shown(x)),
            _ => out.push_str(&token),
        }
        i = j;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::one_line;

    #[test]
    fn long_numbers_are_rounded_and_the_rest_is_kept() {
        let huge = format!("at q = {}, beta = 6", 1e308);
        assert_eq!(one_line(&huge), "at q = 1e308, beta = 6");
        assert_eq!(
            one_line("ratio 5.47681938984281e-15\nnext line."),
            "ratio 5.47682e-15 next line."
        );
        assert_eq!(
            one_line("sweep_zeta_0.39_beta_6.csv: q = 0.30000000000000004."),
            "sweep_zeta_0.39_beta_6.csv: q = 0.3."
        );
        assert_eq!(
            one_line("shard 2/3, 12 points, v1.2.3"),
            "shard 2/3, 12 points, v1.2.3"
        );
    }
}
