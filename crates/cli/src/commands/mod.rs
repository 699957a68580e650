//! The subcommands: each parses its arguments, calls the library and returns the rendered output.

pub mod bistability;
pub mod chart;
pub mod convert;
pub mod cycles;
pub mod equilibrium;
pub mod frequencies;
pub mod hopf;
pub mod impact_cycles;
pub mod merge;
pub mod pipe_boundaries;
pub mod pipe_chart;
pub mod pipe_cycles;
pub mod pipe_hopf;
pub mod report;
pub mod report_paper;
pub mod run_args;
pub mod safety_map;
pub mod simulate;
pub mod stability;
pub mod sweep;
pub mod verdict;

use crate::error::CliError;
use crate::output::Format;
use prv_model::PhysicalValve;
use std::path::{Path, PathBuf};

/// Options shared by all subcommands.
pub struct Context {
    /// Output format.
    pub format: Format,
    /// `--delta`, if given.
    pub delta: Option<f64>,
}

impl Context {
    /// δ: `--delta` if given, else the valve's, else 3 (the paper's case).
    pub fn delta(&self, valve: Option<&PhysicalValve>) -> Result<f64, CliError> {
        match (self.delta, valve) {
            (Some(d), _) => Ok(prv_model::error::require_positive("delta", d)?),
            (None, Some(v)) => Ok(v.dimensionless()?.delta),
            (None, None) => Ok(3.0),
        }
    }

    /// The valve of `--config` (or the built-in one) with `--delta`, if given, applied to it:
    /// its set pressure becomes δ p0 (or its precompression δ z_ref), so that every part of a
    /// command that takes a valve uses one δ.
    pub fn valve(&self, config: Option<&Path>) -> Result<PhysicalValve, CliError> {
        let valve = load_valve(config)?;
        match self.delta {
            None => Ok(valve),
            Some(delta) => {
                let delta = prv_model::error::require_positive("delta", delta)?;
                let d = valve.dimensionless()?;
                Ok(valve.with_dimensionless(&prv_model::Dimensionless { delta, ..d })?)
            }
        }
    }
}

/// Loads `--config`, or the built-in default valve when absent, and checks it
/// ([`crate::options::check_valve`]): an error names the file and the TOML field.
pub fn load_valve(config: Option<&Path>) -> Result<PhysicalValve, CliError> {
    let valve = match config {
        Some(p) => PhysicalValve::from_file(p).map_err(|e| match e {
            // a parse error already names the file
            prv_model::ModelError::Config(_) => CliError::Model(e),
            other => CliError::Config {
                file: p.display().to_string(),
                message: other.to_string(),
            },
        })?,
        None => PhysicalValve::example(),
    };
    crate::options::check_valve(&valve, config)?;
    Ok(valve)
}

/// Creates the output folder.
pub fn ensure_dir(dir: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|e| CliError::io(dir, e))
}

/// `dir/name.ext`.
pub fn file(dir: &Path, name: &str, ext: &str) -> PathBuf {
    dir.join(format!("{name}.{ext}"))
}

/// The terminal's bars: one place to draw them, so bars of work running side by side (the
/// report's sections) stack instead of overwriting each other.
static BARS: std::sync::LazyLock<indicatif::MultiProgress> = std::sync::LazyLock::new(|| {
    indicatif::MultiProgress::with_draw_target(indicatif::ProgressDrawTarget::stderr())
});

/// Progress of a long computation on standard error, driven by the analysis through
/// [`prv_analysis::Progress`]: on a terminal a bar with the ETA, cleared when dropped; otherwise
/// one line when work is first announced (`label: started`) and one when the bar is
/// dropped with all announced work done (`label: done, N steps in T s`). Standard output stays
/// clean.
pub struct Bar {
    bar: indicatif::ProgressBar,
    label: String,
    lines: bool,
    started: std::sync::Once,
    clock: std::time::Instant,
}

impl Bar {
    /// A bar with a message and no work announced yet.
    pub fn new(message: &str) -> Self {
        use std::io::IsTerminal;
        Bar::with_lines(message, !std::io::stderr().is_terminal())
    }

    /// A bar that never prints the start and finish lines (its owner prints its own).
    fn terminal_only(message: &str) -> Self {
        Bar::with_lines(message, false)
    }

    /// A bar; `lines`: print the start and finish lines (off a terminal).
    fn with_lines(message: &str, lines: bool) -> Self {
        let pb = BARS.add(indicatif::ProgressBar::new(0));
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg:<28} [{bar:40}] {pos}/{len} [{elapsed_precise}, eta {eta}]",
        ) {
            pb.set_style(style.progress_chars("=> "));
        }
        pb.set_message(message.to_string());
        Bar {
            bar: pb,
            label: message.to_string(),
            lines,
            started: std::sync::Once::new(),
            clock: std::time::Instant::now(),
        }
    }
}

impl prv_analysis::Progress for Bar {
    fn add_total(&self, n: u64) {
        self.bar.inc_length(n);
        if self.lines {
            self.started
                .call_once(|| eprintln!("{}: started", self.label));
        }
    }
    fn advance(&self, n: u64) {
        self.bar.inc(n);
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        let (done, total) = (self.bar.position(), self.bar.length().unwrap_or(0));
        if self.lines && self.started.is_completed() && total > 0 && done >= total {
            eprintln!(
                "{}: done, {total} steps in {:.1} s",
                self.label,
                self.clock.elapsed().as_secs_f64()
            );
        }
        self.bar.finish_and_clear();
        BARS.remove(&self.bar);
    }
}

/// Progress of a continuation command (`prv cycles`, `prv impact-cycles`) on standard error,
/// driven by the continuation observer through [`prv_analysis::Progress`]: a [`Bar`] of accepted
/// steps on a terminal; otherwise one line when the command starts and one when it ends.
pub struct StepProgress {
    bar: Bar,
    label: String,
    terminal: bool,
    steps: std::sync::atomic::AtomicU64,
}

impl StepProgress {
    /// Starts the progress of the computation called `label`.
    pub fn start(label: &str) -> Self {
        use std::io::IsTerminal;
        let terminal = std::io::stderr().is_terminal();
        if !terminal {
            eprintln!("{label}: started");
        }
        StepProgress {
            bar: Bar::terminal_only(label),
            label: label.to_string(),
            terminal,
            steps: std::sync::atomic::AtomicU64::new(0),
        }
    }

    /// Ends it: clears the bar, or prints the steps taken and whether `--max-seconds` stopped
    /// the run.
    pub fn finish(self, stopped: bool) {
        if !self.terminal {
            let steps = self.steps.load(std::sync::atomic::Ordering::Relaxed);
            let end = if stopped {
                "stopped by --max-seconds"
            } else {
                "done"
            };
            eprintln!("{}: {end} after {steps} continuation steps", self.label);
        }
    }
}

impl prv_analysis::Progress for StepProgress {
    fn add_total(&self, n: u64) {
        self.bar.add_total(n);
    }
    fn advance(&self, n: u64) {
        self.steps
            .fetch_add(n, std::sync::atomic::Ordering::Relaxed);
        self.bar.advance(n);
    }
}

/// Writes `value` as pretty JSON to `path`.
pub fn write_json(path: &Path, value: &serde_json::Value) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| CliError::io(path, e))?;
    std::fs::write(path, text).map_err(|e| CliError::io(path, e))
}
