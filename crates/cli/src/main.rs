//! `prv`: pressure relief valve stability, charts and reports from the command line.
//!
//! Every subcommand prints a table (default), JSON or CSV (`--format`). Errors are one line on
//! standard error and exit code 2.

mod commands;
mod error;
mod options;
mod output;
mod plot;
mod table;

use clap::{Parser, Subcommand};
use output::Format;
use std::process::ExitCode;

/// Nonlinear dynamics and safety of direct spring operated pressure relief valves.
#[derive(Debug, Parser)]
#[command(name = "prv", version, about, long_about = None)]
struct Cli {
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table, global = true)]
    format: Format,
    /// Dimensionless set pressure δ = p_set / p0 [-] (default 3, or the valve file's value).
    #[arg(long, global = true, allow_negative_numbers = true, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    delta: Option<f64>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// The open-valve equilibrium (Eq 15).
    Equilibrium(commands::equilibrium::Args),
    /// Linear stability of the equilibrium (Eqs 17–20).
    Stability(commands::stability::Args),
    /// Stability charts over (q, β): PNG, SVG and CSV files.
    #[command(subcommand)]
    Chart(commands::chart::Kind),
    /// A physical valve (TOML) converted to dimensionless parameters and reference scales.
    Convert(commands::convert::Args),
    /// Hopf points along q with their type (first Lyapunov coefficient) and amplitude.
    Hopf(commands::hopf::HopfArgs),
    /// The critical frequencies ω₁, ω₂ of Eq 39 against q, checked against the Hopf points on
    /// the ζ contour (Fig 7).
    Frequencies(commands::frequencies::Args),
    /// Bautin (generalised Hopf) points on a ζ contour.
    Bautin(commands::hopf::BautinArgs),
    /// The Bautin line in (q, β, ζ): CSV, JSON and a figure.
    BautinLine(commands::hopf::BautinLineArgs),
    /// The limit-cycle branch from the Hopf point by collocation: multipliers, folds, grazing.
    Cycles(commands::cycles::Args),
    /// Impacting (chatter) periodic orbits continued in q: folds, period doublings, grazing,
    /// bistable ranges.
    ImpactCycles(commands::impact_cycles::Args),
    /// Bistable ranges from continuation: their ends (Hopf, fold of cycles, boundary crisis, …)
    /// and the attractors involved.
    Bistability(commands::bistability::Args),
    /// Brute-force bifurcation diagram in q, swept up and down (Section 4.3, Figs 5–6).
    Sweep(commands::sweep::Args),
    /// Emergency-opening map over (q, β): equilibrium / oscillation / chatter / irregular.
    SafetyMap(commands::safety_map::Args),
    /// One simulation from the emergency opening or the equilibrium: time series and class.
    Simulate(commands::simulate::Args),
    /// Safe or unsafe, with the reasons and the margins in SI units.
    Verdict(commands::verdict::Args),
    /// The main job: one self-contained HTML report with every chart, diagram and the verdict.
    Report(commands::report::Args),
    /// The (τ, β) stability chart of the pipe DDAE (Fig 8): unstable-root counts, PNG, SVG, CSV.
    PipeChart(commands::pipe_chart::Args),
    /// The stability boundaries of the pipe DDAE in (q, β) for several delays (Fig 9): Eq 56
    /// against the computed roots, with unstable-root counts; CSV, PNG, SVG.
    PipeBoundaries(commands::pipe_boundaries::Args),
    /// Hopf points in β of the pipe DDAE (or the S-model) with first Lyapunov coefficients.
    PipeHopf(commands::pipe_hopf::Args),
    /// The limit-cycle branch in β of the pipe DDAE (or the S-model): multipliers, folds, grazing.
    PipeCycles(commands::pipe_cycles::Args),
    /// Combines the shard checkpoints of `safety-map --shard K/N` into the files of one run.
    Merge(commands::merge::Args),
}

fn run(cli: Cli) -> Result<String, error::CliError> {
    let ctx = commands::Context {
        format: cli.format,
        delta: cli.delta,
    };
    match cli.command {
        Command::Equilibrium(a) => commands::equilibrium::run(&ctx, a),
        Command::Stability(a) => commands::stability::run(&ctx, a),
        Command::Chart(k) => commands::chart::run(&ctx, k),
        Command::Convert(a) => commands::convert::run(&ctx, a),
        Command::Hopf(a) => commands::hopf::run_hopf(&ctx, a),
        Command::Bautin(a) => commands::hopf::run_bautin(&ctx, a),
        Command::BautinLine(a) => commands::hopf::run_bautin_line(&ctx, a),
        Command::Cycles(a) => commands::cycles::run(&ctx, a),
        Command::ImpactCycles(a) => commands::impact_cycles::run(&ctx, a),
        Command::Bistability(a) => commands::bistability::run(&ctx, a),
        Command::Sweep(a) => commands::sweep::run(&ctx, a),
        Command::SafetyMap(a) => commands::safety_map::run(&ctx, a),
        Command::Simulate(a) => commands::simulate::run(&ctx, a),
        Command::Verdict(a) => commands::verdict::run(&ctx, a),
        Command::Report(a) => commands::report::run(&ctx, a),
        Command::PipeChart(a) => commands::pipe_chart::run(&ctx, a),
        Command::Frequencies(a) => commands::frequencies::run(&ctx, a),
        Command::PipeBoundaries(a) => commands::pipe_boundaries::run(&ctx, a),
        Command::PipeHopf(a) => commands::pipe_hopf::run(&ctx, a),
        Command::Merge(a) => commands::merge::run(&ctx, a),
        Command::PipeCycles(a) => commands::pipe_cycles::run(&ctx, a),
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    ExitCode::from(2)
                } else {
                    ExitCode::SUCCESS
                };
            }
            // One line: the message up to the usage section, joined.
            let text = e.to_string();
            let message: Vec<&str> = text
                .lines()
                .take_while(|l| !l.starts_with("Usage:"))
                .map(|l| l.trim())
                .filter(|l| !l.is_empty() && !l.starts_with("tip:"))
                .collect();
            let message = message.join(" ");
            eprintln!(
                "error: {} (see `prv --help`)",
                error::one_line(message.trim_start_matches("error: "))
            );
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(text) => {
            // a closed pipe (e.g. `| head`) is not an error of the command
            use std::io::Write;
            let mut out = std::io::stdout().lock();
            let _ = out.write_all(text.as_bytes());
            if !text.ends_with('\n') {
                let _ = out.write_all(b"\n");
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {}", error::one_line(&e.to_string()));
            ExitCode::from(2)
        }
    }
}
