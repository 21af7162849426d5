//! `stringnet resume CHECKPOINT [--out DIR] [--record LEVEL] [--trajectory-format FORMAT]`:
//! continue a run from the `checkpoint.json` that `stringnet run --checkpoint-at T` wrote. The
//! files it writes are byte-identical to the uninterrupted run's, except `wall_time_s`
//! (`docs/paper_map.md`, "Checkpoints"). It writes what the run recorded or less (`--record`),
//! in either trajectory format (`docs/paper_map.md`, "Outputs and performance (issue 14)").

use super::run::{RunCheckpoint, finish_run};
use crate::InputError;
use crate::run_writer::{OutputOptions, RecordLevel, TrajectoryFormat};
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
    /// How much to write (at most what the checkpointed run recorded) [default: the run's].
    #[arg(long, value_enum)]
    pub record: Option<RecordLevel>,
    /// The trajectory's format [default: the run's].
    #[arg(long, value_enum)]
    pub trajectory_format: Option<TrajectoryFormat>,
}

/// Continues the checkpointed run and writes its outputs.
pub fn run(args: &Args) -> Result<()> {
    let file = args.checkpoint.display();
    let text = std::fs::read_to_string(&args.checkpoint).map_err(|e| InputError(format!("{file}: {e}")))?;
    let mut state: RunCheckpoint =
        serde_json::from_str(&text).map_err(|e| InputError(format!("{file}: not a checkpoint: {e}")))?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-resumed", state.mission.scenario.name)));
    let record = args.record.unwrap_or(state.record);
    if record > state.record {
        return Err(InputError(format!(
            "--record {}: {file} was recorded with --record {}, so it can resume with that or less",
            record.as_str(),
            state.record.as_str()
        ))
        .into());
    }
    let options = OutputOptions {
        record,
        trajectory_format: args.trajectory_format.unwrap_or(state.trajectory_format),
    };
    if record < RecordLevel::Full {
        state.recorder.stop_sampling();
        state.snapshots = None;
    }
    let started = Instant::now();
    let mission = Mission::resume(state.mission).map_err(|e| InputError(format!("{file}: {e}")))?;
    finish_run(mission, state.recorder, state.snapshots, None, &out, started, options)
}
