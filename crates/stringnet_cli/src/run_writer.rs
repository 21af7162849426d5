//! Writes a finished run's files into a staged folder: the one writer of `stringnet run`,
//! `stringnet resume` and `stringnet sweep --keep`. `--record` chooses how much
//! (`none`: `summary.json`; `summary`: also `net.json` and `events.json`; `full`: also the
//! trajectory, `snapshots.png` and `replay.html`), `--trajectory-format` whether the trajectory is
//! `trajectory.csv` or `trajectory.parquet` (`docs/paper_map.md`, "Outputs and performance
//! (issue 14)"). The trajectory file, the page and the PNG are built on three threads at once;
//! each is a pure function of the run, so the bytes do not depend on the threads.

use crate::figures::snapshots::SnapshotCollector;
use crate::output::Staged;
use anyhow::{Context, Result};
use std::io::{BufWriter, Write as _};
use stringnet_sim::mission::{Mission, Outcome};
use stringnet_sim::recorder::Recorder;

/// How much a run writes.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum RecordLevel {
    /// `summary.json` only (and the one-line result).
    None,
    /// `summary.json`, `events.json` and `net.json`.
    Summary,
    /// Every output: also the trajectory, `snapshots.png` and `replay.html`.
    Full,
}

impl RecordLevel {
    /// The flag's value.
    pub fn as_str(self) -> &'static str {
        match self {
            RecordLevel::None => "none",
            RecordLevel::Summary => "summary",
            RecordLevel::Full => "full",
        }
    }
}

/// The trajectory's file format.
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum TrajectoryFormat {
    /// `trajectory.csv`.
    #[default]
    Csv,
    /// `trajectory.parquet` (zstd-compressed columns).
    Parquet,
}

/// What a run writes: how much, and the trajectory's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputOptions {
    /// How much.
    pub record: RecordLevel,
    /// The trajectory's format (with `record = full`).
    pub trajectory_format: TrajectoryFormat,
}

impl OutputOptions {
    /// Every output, the trajectory as CSV.
    pub const FULL_CSV: OutputOptions =
        OutputOptions { record: RecordLevel::Full, trajectory_format: TrajectoryFormat::Csv };

    /// A recorder for `mission` that samples the trajectory only when it is written.
    pub fn recorder(&self, mission: &Mission) -> Recorder {
        Recorder::new(mission, self.record == RecordLevel::Full)
    }

    /// The collector of `snapshots.png`, only when it is written.
    pub fn snapshots(&self, mission: &Mission) -> Option<SnapshotCollector> {
        (self.record == RecordLevel::Full).then(|| SnapshotCollector::new(mission))
    }
}

/// A run that has ended, with its observers.
pub struct FinishedRun<'a> {
    /// The mission at its end.
    pub mission: &'a Mission,
    /// Why it ended.
    pub outcome: Outcome,
    /// Wall time of the simulation [s].
    pub wall_time_s: f64,
    /// What it recorded.
    pub recorder: Recorder,
    /// The snapshots it collected (`record = full`).
    pub snapshots: Option<&'a SnapshotCollector>,
}

/// Stages the files of `run` that `options` asks for into `staged` (the caller commits).
pub fn write_run_files(staged: &mut Staged, run: FinishedRun<'_>, options: OutputOptions) -> Result<()> {
    let outputs = run.recorder.finish_outputs(run.mission, run.outcome, run.wall_time_s);
    staged.write("summary.json", outputs.summary_json.as_bytes())?;
    if options.record == RecordLevel::None {
        return Ok(());
    }
    staged.write("net.json", outputs.net_json.as_bytes())?;
    staged.write("events.json", outputs.events_json.as_bytes())?;
    if options.record == RecordLevel::Summary {
        return Ok(());
    }
    let trajectory = outputs.trajectory.as_ref().context("the trajectory was not sampled")?;
    let snapshots = run.snapshots.context("the snapshots were not collected")?;
    let trajectory_path = staged.path(match options.trajectory_format {
        TrajectoryFormat::Csv => "trajectory.csv",
        TrajectoryFormat::Parquet => crate::trajectory_parquet::FILE_NAME,
    });
    let (png_path, page_path) = (staged.path("snapshots.png"), staged.path("replay.html"));
    std::thread::scope(|scope| -> Result<()> {
        let trajectory_job = scope.spawn(|| -> Result<()> {
            let file = std::fs::File::create(&trajectory_path)
                .with_context(|| format!("creating {}", trajectory_path.display()))?;
            let out = BufWriter::with_capacity(1 << 20, file);
            match options.trajectory_format {
                TrajectoryFormat::Csv => trajectory
                    .write_csv(out)
                    .with_context(|| format!("writing {}", trajectory_path.display())),
                TrajectoryFormat::Parquet => crate::trajectory_parquet::write_parquet(&trajectory.rows, out),
            }
        });
        let page_job = scope.spawn(|| -> Result<()> {
            let file = std::fs::File::create(&page_path)
                .with_context(|| format!("creating {}", page_path.display()))?;
            let mut out = BufWriter::with_capacity(1 << 16, file);
            crate::replay::write_page_from_outputs(
                &outputs.summary_json,
                &outputs.net_json,
                &outputs.events_json,
                &trajectory.rows,
                &mut out,
            )?;
            out.flush().with_context(|| format!("writing {}", page_path.display()))
        });
        // The PNG needs the mission (not `Sync`: its attacker policy), so it is drawn here.
        let png = snapshots.render(run.mission, &png_path).context("drawing snapshots.png");
        let joined = |r: std::thread::Result<Result<()>>| {
            r.unwrap_or_else(|_| Err(anyhow::anyhow!("a writer thread panicked")))
        };
        joined(trajectory_job.join())?;
        joined(page_job.join())?;
        png
    })
}
