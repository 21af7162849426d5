//! Fig. 7 of `figures --all`: the four phases of the default run (gathering, seeking with the
//! hemispherical net, the closed net, the end of herding) drawn by the run's own
//! [`SnapshotCollector`], with the positions it draws from, every second, as CSV.

use super::snapshots::SnapshotCollector;
use crate::InputError;
use crate::commands::run::scenario_from_args;
use crate::progress::Progress;
use anyhow::Result;
use std::fmt::Write as _;
use std::path::Path;
use stringnet_math::Vec3;
use stringnet_sim::mission::Mission;

/// The CSV samples positions this often [s].
const SAMPLE_S: f64 = 1.0;

/// Runs the default scenario, draws Fig. 7 at `png_path` and returns its CSV
/// (`t_s,role,id,x_m,y_m,z_m,net_state`).
pub fn fig7(png_path: &Path) -> Result<String> {
    let scenario = scenario_from_args("default", None)?;
    let t_max_s = scenario.config.time.t_max_s;
    let mut mission =
        Mission::new(scenario).map_err(|e| InputError(format!("scenario cannot be set up: {e}")))?;
    let mut snapshots = SnapshotCollector::new(&mission);
    let mut csv = String::from("t_s,role,id,x_m,y_m,z_m,net_state\n");
    sample_positions(&mut csv, &mission);
    let mut next_sample_s = SAMPLE_S;
    let progress = Progress::bar(t_max_s.ceil() as u64, "Fig. 7: the default run [simulated s]");
    mission.run(|m, report| {
        snapshots.observe(m, report);
        if m.world.t_s + 1e-9 >= next_sample_s || report.finished.is_some() {
            next_sample_s += SAMPLE_S;
            sample_positions(&mut csv, m);
        }
        progress.set_position(m.world.t_s as u64);
    });
    progress.finish();
    snapshots.render(&mission, png_path)?;
    Ok(csv)
}

/// Appends every agent's position at the mission's current time to `csv`.
fn sample_positions(csv: &mut String, m: &Mission) {
    let w = &m.world;
    // The net state of the first team (the paper's single team; Fig. 7 shows the default run).
    let state = w.teams.first().and_then(|t| serde_json::to_value(t.net.state).ok());
    let state = state.as_ref().and_then(|v| v.as_str()).unwrap_or("none");
    let attackers: Vec<Vec3> = w.attackers.iter().map(|a| a.position_m).collect();
    let defenders: Vec<Vec3> = w.defenders.iter().map(|d| d.position_m).collect();
    for (role, positions) in [("attacker", attackers), ("defender", defenders)] {
        for (id, q) in positions.iter().enumerate() {
            let _ = writeln!(csv, "{:.2},{role},{id},{:.3},{:.3},{:.3},{state}", w.t_s, q.x, q.y, q.z);
        }
    }
}
