//! The `stringnet` command-line tool: plan, simulate and analyse 3D-StringNet herding.
//!
//! Every subcommand is a `commands::<name>::run(&Args)` that tests call headless. Bad input is an
//! [`InputError`]: one line on stderr naming the argument or field, exit status 2, nothing written.

mod commands;
mod figures;
mod input_error;
mod output;
mod progress;
mod replay;
mod run_writer;
mod trajectory_parquet;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

pub use input_error::InputError;

/// Plan, simulate and analyse 3D-StringNet herding (Zhang, Chipade, Panagou, ACC 2021).
#[derive(Debug, Parser)]
#[command(name = "stringnet", version, about)]
struct Cli {
    /// Print nothing but errors (no progress, no result lines).
    #[arg(long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Simulate a herding scenario (the embedded default one when none is given).
    Run(commands::run::Args),
    /// A sphere, hemisphere or plane formation of N defenders with its StringNet.
    Formation(commands::formation::Args),
    /// The minimum number of defenders for a swarm radius and an edge-length limit (Algorithm 1).
    MinDefenders(commands::min_defenders::Args),
    /// Regenerate the stored table R_rel(N) = R_max / ρ_sn.
    Table(commands::table::Args),
    /// The paper's figures as PNG with their CSV data (Figs. 3, 4, 5; with --all also 6, 7).
    Figures(commands::figures::Args),
    /// Dominance regions: where the defenders are guaranteed to gather in time (paper §V).
    Dominance(commands::dominance::Args),
    /// Rebuild a run folder's self-contained 3D replay page (replay.html).
    Replay(commands::replay::Args),
    /// A Monte Carlo sweep: many episodes with drawn starts, sharded and resumable.
    Sweep(commands::sweep::Args),
    /// Join the finished shards of one sweep into the table an unsharded sweep writes.
    Merge(commands::merge::Args),
    /// Continue a run from the checkpoint.json that `run --checkpoint-at` wrote.
    Resume(commands::resume::Args),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return input_error::report_clap(&e),
    };
    progress::set_quiet(cli.quiet);
    let result = match &cli.command {
        Command::Run(a) => commands::run::run(a),
        Command::Formation(a) => commands::formation::run(a),
        Command::MinDefenders(a) => commands::min_defenders::run(a),
        Command::Table(a) => commands::table::run(a),
        Command::Figures(a) => commands::figures::run(a),
        Command::Dominance(a) => commands::dominance::run(a),
        Command::Replay(a) => commands::replay::run(a),
        Command::Sweep(a) => commands::sweep::run(a),
        Command::Merge(a) => commands::merge::run(a),
        Command::Resume(a) => commands::resume::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => input_error::report(&e),
    }
}
