//! `demcal`: one binary for every part of the calibration loop.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod cmd;
mod table;
mod text;

/// demcal — calibrate DEM material parameters with designed experiments.
#[derive(Debug, Parser)]
#[command(name = "demcal", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Build an experimental design (Box–Behnken, central composite, factorial) or check a run table.
    Design(cmd::design::DesignArgs),
    /// Fit a response-surface model to a run table and print the ANOVA as Design-Expert does.
    Fit(cmd::fit::FitArgs),
    /// Find factor settings that hit measured targets (Derringer–Suich desirability).
    Optimize(cmd::optimize::OptimizeArgs),
    /// Time the DEM engine on the peer benchmark (poured pile in a lifted cylinder).
    Bench(cmd::bench::BenchArgs),
    /// Run a DEM scenario file (TOML or JSON) and write VTK snapshots and CSV time series.
    Run(cmd::run::RunArgs),
    /// Run a calibration trial (repose, slide, field) and measure it automatically.
    Trial(cmd::trial::TrialArgs),
    /// Run a worker: claim runs from a server, run them on this machine and upload the results.
    Worker(cmd::worker::WorkerArgs),
    /// The paper's whole calibration (or yours): campaigns, local workers, fits, optimum, verification, field check, report.
    Calibrate(cmd::calibrate::CalibrateArgs),
    /// Run the server: campaigns over HTTP, the SQLite job queue, analysis.
    Server(cmd::server::ServerArgs),
    /// Create bearer tokens in the server's database.
    Token(cmd::token::TokenArgs),
    /// Submit and follow campaigns on a running server.
    Campaign(cmd::campaign::CampaignArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Design(args) => cmd::design::run(args),
        Command::Fit(args) => cmd::fit::run(args),
        Command::Optimize(args) => cmd::optimize::run(args),
        Command::Bench(args) => cmd::bench::run(args),
        Command::Run(args) => cmd::run::run(args),
        Command::Trial(args) => cmd::trial::run(args),
        Command::Worker(args) => cmd::worker::run(args),
        Command::Calibrate(args) => cmd::calibrate::run(args),
        Command::Server(args) => cmd::server::run(args),
        Command::Token(args) => cmd::token::run(args),
        Command::Campaign(args) => cmd::campaign::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
