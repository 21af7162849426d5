//! `stringnet run [SCENARIO] [--out DIR] [--seed S] [--checkpoint-at T] [--record LEVEL]
//! [--trajectory-format FORMAT]`: simulate a herding scenario through the four phases and write
//! `summary.json`, `trajectory.csv` (or `trajectory.parquet`), `net.json`, `events.json`,
//! `snapshots.png`, `replay.html` (less with `--record summary|none`) and, with
//! `--checkpoint-at`, `checkpoint.json` (see `docs/paper_map.md`, "What a run writes" and
//! "Outputs and performance (issue 14)"). All files are staged and moved into place together.

use crate::InputError;
use crate::figures::snapshots::SnapshotCollector;
use crate::output::{Staged, print_stdout};
use crate::run_writer::{FinishedRun, OutputOptions, RecordLevel, TrajectoryFormat, write_run_files};
use anyhow::Result;
use std::path::PathBuf;
use std::time::Instant;
use stringnet_sim::checkpoint::Checkpoint;
use stringnet_sim::mission::{Mission, Outcome};
use stringnet_sim::outcome::Fate;
use stringnet_sim::recorder::Recorder;
use stringnet_sim::scenario::{BUNDLED, Scenario, load_scenario};

/// Arguments of `stringnet run`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A bundled scenario's name or a TOML file's path.
    #[arg(default_value = "default", long_help = scenario_help())]
    pub scenario: String,
    /// Output directory [default: runs/<scenario name>/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overrides the scenario's seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Also write `checkpoint.json`: the whole state at the first step at or after this time [s]
    /// (continue it with `stringnet resume`).
    #[arg(long, value_name = "T_S")]
    pub checkpoint_at: Option<f64>,
    /// How much to write: `none` (summary.json), `summary` (also events.json, net.json) or
    /// `full` (also the trajectory, snapshots.png, replay.html).
    #[arg(long, value_enum, default_value_t = RecordLevel::Full)]
    pub record: RecordLevel,
    /// The trajectory's format: `csv` (trajectory.csv) or `parquet` (trajectory.parquet).
    #[arg(long, value_enum, default_value_t = TrajectoryFormat::Csv)]
    pub trajectory_format: TrajectoryFormat,
}

/// Loads the scenario named by `args` and applies the seed override.
pub fn scenario_from_args(name_or_path: &str, seed: Option<u64>) -> Result<Scenario> {
    let mut scenario = load_scenario(name_or_path).map_err(|e| {
        let hint = if name_or_path.ends_with(".toml") || std::path::Path::new(name_or_path).exists() {
            String::new()
        } else {
            format!(
                " (bundled scenarios: {})",
                BUNDLED.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
            )
        };
        InputError(format!("{e}{hint}"))
    })?;
    if let Some(seed) = seed {
        scenario.config.seed = seed;
    }
    Ok(scenario)
}

/// What `--checkpoint-at` writes as `checkpoint.json`: the mission's checkpoint and everything
/// the run's observers have recorded so far.
#[derive(Debug, serde::Serialize, serde::Deserialize)]
pub struct RunCheckpoint {
    /// The mission.
    pub mission: Checkpoint,
    /// The recorder of `summary.json`, `trajectory.csv`, `net.json`, `events.json`.
    pub recorder: Recorder,
    /// The collector of `snapshots.png` (absent when the run does not write it).
    #[serde(default)]
    pub snapshots: Option<SnapshotCollector>,
    /// How much the run records (a resumed run can write this or less).
    #[serde(default = "full")]
    pub record: RecordLevel,
    /// The run's trajectory format (a resumed run's default).
    #[serde(default)]
    pub trajectory_format: TrajectoryFormat,
}

fn full() -> RecordLevel {
    RecordLevel::Full
}

/// Runs the scenario and writes its outputs.
pub fn run(args: &Args) -> Result<()> {
    let scenario = scenario_from_args(&args.scenario, args.seed)?;
    if let Some(t) = args.checkpoint_at
        && !(t.is_finite() && t >= 0.0)
    {
        return Err(InputError(format!("--checkpoint-at: {t} is not a time ≥ 0 s")).into());
    }
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("runs").join(stringnet_sim::scenario::folder_name(&scenario.config.name))
    });
    let started = Instant::now();
    let mission =
        Mission::new(scenario).map_err(|e| InputError(format!("scenario cannot be set up: {e}")))?;
    let options = OutputOptions { record: args.record, trajectory_format: args.trajectory_format };
    let recorder = options.recorder(&mission);
    let snapshots = options.snapshots(&mission);
    finish_run(mission, recorder, snapshots, args.checkpoint_at, &out, started, options)
}

/// Runs `mission` to its end with its observers, takes the checkpoint at `checkpoint_at_s` (the
/// first step at or after it), and writes the files `options` asks for into `out` at once.
pub fn finish_run(
    mut mission: Mission,
    mut recorder: Recorder,
    mut snapshots: Option<SnapshotCollector>,
    checkpoint_at_s: Option<f64>,
    out: &std::path::Path,
    started: Instant,
    options: OutputOptions,
) -> Result<()> {
    crate::output::refuse_unusable_out(out)?;
    let half_step_s = 0.5 * mission.scenario.config.time.dt_s;
    let mut checkpoint: Option<String> = None;
    let progress = crate::progress::Progress::bar(mission.scenario.config.time.t_max_s as u64, "simulated s");
    let outcome = mission.run(|m, report| {
        recorder.observe(m, report);
        if let Some(snapshots) = snapshots.as_mut() {
            snapshots.observe(m, report);
        }
        progress.set_position(m.world.t_s as u64);
        if let Some(t) = checkpoint_at_s
            && checkpoint.is_none()
            && m.world.t_s >= t - half_step_s
            && report.finished.is_none()
        {
            let state = RunCheckpoint {
                mission: m.checkpoint(),
                recorder: recorder.clone(),
                snapshots: snapshots.clone(),
                record: options.record,
                trajectory_format: options.trajectory_format,
            };
            checkpoint = Some(serde_json::to_string(&state).unwrap_or_default());
        }
    });
    progress.finish();
    let wall_time_s = started.elapsed().as_secs_f64();
    let mut staged = Staged::new(out)?;
    if let Some(text) = &checkpoint {
        anyhow::ensure!(!text.is_empty(), "the checkpoint could not be serialised");
        staged.write("checkpoint.json", text.as_bytes())?;
    }
    let run =
        FinishedRun { mission: &mission, outcome, wall_time_s, recorder, snapshots: snapshots.as_ref() };
    write_run_files(&mut staged, run, options)?;
    let dir = staged.commit()?;

    print_stdout(&result_line(&mission, outcome, wall_time_s))?;
    if let (Some(t), None) = (checkpoint_at_s, &checkpoint) {
        print_stdout(&format!("no checkpoint: the run ended before t = {t} s"))?;
    }
    print_stdout(&format!("wrote {}", dir.display()))
}

/// The one-line result: outcome, time, the fates that are not `herded` (and which free attackers
/// a closed net holds, which are beyond the sensing zone and which are in a cluster no team
/// takes), Condition 1 violations, warnings, contacts, the closest approach to `P`, and, when they
/// apply, the `gathering_infeasible` flag and the defenders lost.
pub fn result_line(mission: &Mission, outcome: Outcome, wall_time_s: f64) -> String {
    let w = &mission.world;
    let fates_of = |fate: Fate| -> Vec<String> {
        w.fates.iter().filter(|f| f.fate == fate).map(|f| f.id.to_string()).collect()
    };
    let listed = |what: &str, ids: Vec<usize>| match ids.len() {
        0 => String::new(),
        n => format!("; {n} {what}: {}", ids.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")),
    };
    let mut not_herded = Vec::new();
    for fate in [Fate::Breached, Fate::Free] {
        let ids = fates_of(fate);
        let detail = if fate == Fate::Free {
            listed("in a closed net", w.free_in_closed_net())
                + &listed("beyond the sensing zone", w.free_out_of_sight())
                + &listed("in a cluster no team takes", w.free_untaken())
        } else {
            String::new()
        };
        if !ids.is_empty() {
            not_herded.push(format!("{} {} ({}{detail})", ids.len(), fate.as_str(), ids.join(", ")));
        }
    }
    let fates =
        if not_herded.is_empty() { String::from("every attacker herded") } else { not_herded.join(", ") };
    let flags =
        if w.gathering_infeasible { "; gathering infeasible (no centre gave the lead ΔT_g)" } else { "" };
    format!(
        "{}: {} at t = {:.1} s ({} steps, {:.2} s wall, {:.0}x real time); {}; {}; {}; {}; closest approach to P {:.1} m{flags}{}",
        mission.scenario.config.name,
        outcome.as_str(),
        w.t_s,
        w.steps,
        wall_time_s,
        w.t_s / wall_time_s.max(1e-9),
        fates,
        counted(w.metrics.edge_violations, "edge violation"),
        counted(w.metrics.warnings, "warning"),
        counted(w.metrics.net_contacts, "net contact"),
        w.metrics.min_attacker_gap_to_p_m,
        listed("defenders lost", w.defence.lost_defenders()),
    )
}

/// The long help of the scenario argument, naming every bundled scenario.
fn scenario_help() -> String {
    let names: Vec<&str> = BUNDLED.iter().map(|(name, _)| *name).collect();
    format!("A bundled scenario's name ({}) or a TOML file's path", names.join(", "))
}

/// `n` and `what`, plural unless `n` is 1 ("0 warnings", "1 warning").
fn counted(n: u64, what: &str) -> String {
    if n == 1 { format!("1 {what}") } else { format!("{n} {what}s") }
}

#[cfg(test)]
mod tests {
    #[test]
    fn counts_are_singular_only_for_one() {
        assert_eq!(super::counted(0, "warning"), "0 warnings");
        assert_eq!(super::counted(1, "warning"), "1 warning");
        assert_eq!(super::counted(2, "edge violation"), "2 edge violations");
    }
}
