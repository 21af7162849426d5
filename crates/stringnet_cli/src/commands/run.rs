//! `stringnet run [SCENARIO] [--out DIR] [--seed S]`: simulate a herding scenario through the four
//! phases and write `summary.json`, `trajectory.csv`, `net.json`, `events.json` and
//! `snapshots.png` (SPEC "What a run writes"). All files are staged and moved into place together.

use crate::InputError;
use crate::figures::snapshots::SnapshotCollector;
use crate::output::{Staged, print_stdout};
use anyhow::{Context, Result};
use std::path::PathBuf;
use std::time::Instant;
use stringnet_sim::mission::Mission;
use stringnet_sim::recorder::Recorder;
use stringnet_sim::scenario::{BUNDLED, Scenario, load_scenario};

/// Arguments of `stringnet run`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A bundled scenario's name (default, straight-to-goal, from-above, from-below, head-on,
    /// close-start, twelve-vs-four) or a TOML file's path.
    #[arg(default_value = "default")]
    pub scenario: String,
    /// Output directory [default: runs/<scenario name>/].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overrides the scenario's seed.
    #[arg(long)]
    pub seed: Option<u64>,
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

/// Runs the scenario and writes its outputs.
pub fn run(args: &Args) -> Result<()> {
    let scenario = scenario_from_args(&args.scenario, args.seed)?;
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("runs").join(&scenario.config.name));
    let started = Instant::now();
    let mut mission =
        Mission::new(scenario).map_err(|e| InputError(format!("scenario cannot be set up: {e}")))?;
    let mut recorder = Recorder::new(&mission, true);
    let mut snapshots = SnapshotCollector::new(&mission);
    let progress = crate::progress::Progress::bar(mission.scenario.config.time.t_max_s as u64, "simulated s");
    let outcome = mission.run(|m, report| {
        recorder.observe(m, report);
        snapshots.observe(m, report);
        progress.set_position(m.world.t_s as u64);
    });
    progress.finish();
    let wall_time_s = started.elapsed().as_secs_f64();
    let files = recorder.finish(&mission, outcome, wall_time_s);

    let mut staged = Staged::new(&out)?;
    staged.write("summary.json", files.summary_json.as_bytes())?;
    staged.write("trajectory.csv", files.trajectory_csv.as_bytes())?;
    staged.write("net.json", files.net_json.as_bytes())?;
    staged.write("events.json", files.events_json.as_bytes())?;
    let png = staged.path("snapshots.png");
    snapshots.render(&mission, &png).context("drawing snapshots.png")?;
    crate::replay::write_beside(&staged.path("replay.html"))?;
    let dir = staged.commit()?;

    let w = &mission.world;
    print_stdout(&format!(
        "{}: {} at t = {:.1} s ({} steps, {:.2} s wall, {:.0}x real time); {} net contacts; closest approach to P {:.1} m",
        mission.scenario.config.name,
        outcome.as_str(),
        w.t_s,
        w.steps,
        wall_time_s,
        w.t_s / wall_time_s.max(1e-9),
        w.metrics.net_contacts,
        w.metrics.min_attacker_distance_to_p_m,
    ))?;
    print_stdout(&format!("wrote {}", dir.display()))
}
