//! `stringnet resume CHECKPOINT [--out DIR]`: continue a run from the `checkpoint.json` that
//! `stringnet run --checkpoint-at T` wrote. The files it writes are byte-identical to the
//! uninterrupted run's, except `wall_time_s` (`docs/paper_map.md`, "Checkpoints").

use super::run::{RunCheckpoint, finish_run};
use crate::InputError;
use anyhow::Result;
use std::path::PathBuf;
use std::time::Instant;
use stringnet_sim::mission::Mission;

/// Arguments of `stringnet resume`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The `checkpoint.json` to continue.
    pub checkpoint: PathBuf,
    /// Output directory [default: runs/<scenario name>-resumed/].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Continues the checkpointed run and writes its outputs.
pub fn run(args: &Args) -> Result<()> {
    let file = args.checkpoint.display();
    let text = std::fs::read_to_string(&args.checkpoint).map_err(|e| InputError(format!("{file}: {e}")))?;
    let state: RunCheckpoint =
        serde_json::from_str(&text).map_err(|e| InputError(format!("{file}: not a checkpoint: {e}")))?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-resumed", state.mission.scenario.name)));
    let started = Instant::now();
    let mission = Mission::resume(state.mission).map_err(|e| InputError(format!("{file}: {e}")))?;
    finish_run(mission, state.recorder, state.snapshots, None, &out, started)
}
