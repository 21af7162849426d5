//! Reads a run folder (`summary.json`, `trajectory.csv`, `net.json`, `events.json`, as described in
//! `docs/paper_map.md` "What a run writes") into the [`ReplayData`] the page draws. Every value
//! on the page comes from these files; a missing or malformed one is an [`InputError`] naming the
//! file and the field.

use super::json_field::{Field, each, indices, optional, point, required};
use crate::InputError;
use anyhow::Result;
use serde::Serialize;
use serde_json::Value;
use std::path::Path;
use stringnet_sim::fixed_decimal::quantise;
use stringnet_sim::trajectory::{STATE_PLACES, TIME_PLACES, TrajectoryRow};

/// Display positions are rounded to this resolution [m] (the data files keep full precision).
pub const DISPLAY_RESOLUTION_M: f64 = 0.1;

/// The page keeps at most this many position numbers (frames × agents × 3), which holds the
/// default run's page under 5 MB; longer or larger runs show every k-th sample
/// (`docs/paper_map.md`, "Replay, figures, progress").
pub const MAX_DISPLAY_NUMBERS: usize = 450_000;

/// A sphere (`P` or `S`).
#[derive(Debug, Clone, Serialize)]
pub struct Sphere {
    /// Centre [m; world].
    pub centre_m: [f64; 3],
    /// Radius [m].
    pub radius_m: f64,
}

/// One attached-net interval of `net.json`.
#[derive(Debug, Clone, Serialize)]
pub struct NetSpan {
    /// Start [s].
    pub t_from: f64,
    /// End [s].
    pub t_to: f64,
    /// The team's id (0 when the file has none).
    pub team: usize,
    /// `none`, `open` or `closed`.
    pub state: String,
    /// Edges by defender id.
    pub edges: Vec<[usize; 2]>,
    /// Faces by defender id.
    pub faces: Vec<[usize; 3]>,
    /// Attackers this closed net holds (empty when the file has none).
    pub attackers: Vec<usize>,
}

/// A timeline mark from `events.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Mark {
    /// Time [s].
    pub t_s: f64,
    /// The event's kind (`phase_changed`, `contact`, `warning`, …), with `net_attached` split
    /// into `net_open` and `net_closed`.
    pub kind: String,
    /// A one-line description.
    pub label: String,
}

/// What happened to one attacker.
#[derive(Debug, Clone, Serialize)]
pub struct Fate {
    /// Attacker id.
    pub id: usize,
    /// `herded`, `breached`, `free` (from `summary.json`), or where it ended when the summary
    /// has no fates (`ends in S`, `ends in P`, `ends outside P and S`).
    pub fate: String,
    /// When the fate was decided [s], if recorded.
    pub t_s: Option<f64>,
}

/// Everything the page shows, serialised into it as JSON.
#[derive(Debug, Clone, Serialize)]
pub struct ReplayData {
    /// The scenario's name.
    pub name: String,
    /// The run's outcome.
    pub outcome: String,
    /// The scenario's seed.
    pub seed: u64,
    /// The protected area `P`.
    pub protected: Sphere,
    /// The safe area `S`.
    pub safe: Sphere,
    /// Number of attackers.
    pub n_attackers: usize,
    /// Number of defenders.
    pub n_defenders: usize,
    /// Each defender's team id.
    pub defender_team: Vec<usize>,
    /// Phase names indexed by `team_phase`.
    pub phase_names: Vec<String>,
    /// Display frame times [s].
    pub times_s: Vec<f64>,
    /// Every k-th trajectory sample is a display frame.
    pub frame_stride: usize,
    /// Attacker positions, frame-major (`[frame][attacker][xyz]` flattened), in units of
    /// [`DISPLAY_RESOLUTION_M`].
    pub attackers_dm: Vec<i32>,
    /// Defender positions, laid out like `attackers_dm`.
    pub defenders_dm: Vec<i32>,
    /// Per display frame, per team: the index into `phase_names` of the team's phase.
    pub team_phase: Vec<Vec<usize>>,
    /// The nets over time.
    pub nets: Vec<NetSpan>,
    /// Timeline marks.
    pub marks: Vec<Mark>,
    /// Each attacker's fate at the end.
    pub fates: Vec<Fate>,
    /// Whether the fates are `summary.json`'s (else they are where each attacker ended).
    pub fates_recorded: bool,
}

/// Reads and parses a JSON file of the run folder.
fn read_json(dir: &Path, name: &str) -> Result<Value> {
    let path = dir.join(name);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| InputError(format!("{}: cannot read: {e}", path.display())))?;
    Ok(serde_json::from_str(&text).map_err(|e| InputError(format!("{}: not JSON: {e}", path.display())))?)
}

/// Where the page's positions come from: `trajectory.csv`'s text, or the rows themselves (a run's
/// in-memory trajectory, or `trajectory.parquet` read back), read at the CSV's precision.
enum TrajectorySource<'a> {
    /// The text of `trajectory.csv`.
    Csv(&'a str),
    /// The rows, rounded as `trajectory.csv` writes them.
    Rows(&'a [TrajectoryRow]),
}

/// Reads the run folder `dir` into the page's data (its trajectory from `trajectory.csv`, else
/// from `trajectory.parquet`).
pub fn read_run(dir: &Path) -> Result<ReplayData> {
    let summary = read_json(dir, "summary.json")?;
    let net = read_json(dir, "net.json")?;
    let events = read_json(dir, "events.json")?;
    let csv_path = dir.join("trajectory.csv");
    let parquet_path = dir.join(crate::trajectory_parquet::FILE_NAME);
    if !csv_path.exists() && parquet_path.exists() {
        let rows = crate::trajectory_parquet::read_parquet(&parquet_path)?;
        return assemble(&summary, &net, &events, TrajectorySource::Rows(&rows));
    }
    let csv = std::fs::read_to_string(&csv_path)
        .map_err(|e| InputError(format!("{}: cannot read: {e}", csv_path.display())))?;
    assemble(&summary, &net, &events, TrajectorySource::Csv(&csv))
}

/// The page's data from a finished run's outputs in memory (what `stringnet run` writes), without
/// reading them back from disk.
pub fn from_outputs(
    summary_json: &str,
    net_json: &str,
    events_json: &str,
    rows: &[TrajectoryRow],
) -> Result<ReplayData> {
    let parse = |name: &str, text: &str| -> Result<Value> {
        Ok(serde_json::from_str(text).map_err(|e| InputError(format!("{name}: not JSON: {e}")))?)
    };
    assemble(
        &parse("summary.json", summary_json)?,
        &parse("net.json", net_json)?,
        &parse("events.json", events_json)?,
        TrajectorySource::Rows(rows),
    )
}

/// The page's data from the parsed JSON files and the trajectory.
fn assemble(
    summary: &Value,
    net: &Value,
    events: &Value,
    trajectory: TrajectorySource<'_>,
) -> Result<ReplayData> {
    let s = Field::root("summary.json", summary);
    let name = required(&s, "scenario_name", |f| f.str().map(str::to_owned))?;
    let outcome = required(&s, "outcome", |f| f.str().map(str::to_owned))?;
    let seed = required(&s, "seed", |f| f.usize())? as u64;
    let n_attackers = required(&s, "n_attackers", Field::usize)?;
    let n_defenders = required(&s, "n_defenders", Field::usize)?;
    let sphere = |f: &Field<'_>| {
        Ok(Sphere {
            centre_m: required(f, "centre_m", point)?,
            radius_m: required(f, "radius_m", Field::f64)?,
        })
    };
    let (protected, safe) = required(&s, "scenario", |sc| {
        Ok((required(sc, "protected_area", sphere)?, required(sc, "safe_area", sphere)?))
    })?;

    let nets = each(&Field::root("net.json", net), net_span)?;
    let defender_team = defender_teams(&s, &nets, n_defenders)?;
    let trajectory = match trajectory {
        TrajectorySource::Csv(csv) => {
            frames(csv_rows(csv)?.into_iter().map(Ok), n_attackers, n_defenders, &defender_team)
        }
        TrajectorySource::Rows(rows) => {
            // The rows of one sample share their time: it is rounded once per sample.
            let mut time = (f64::NAN, f64::NAN);
            let views = rows.iter().enumerate().map(|(i, r)| {
                if r.t_s.to_bits() != time.0.to_bits() {
                    time = (r.t_s, quantise::<TIME_PLACES>(r.t_s));
                }
                Ok(row_view(i + 2, r, time.1))
            });
            frames(views, n_attackers, n_defenders, &defender_team)
        }
    }?;
    let marks = each(&Field::root("events.json", events), mark)?;
    let recorded = optional(&s, "attackers", |f| each(f, fate))?;
    let fates_recorded = recorded.is_some();
    let fates =
        recorded.unwrap_or_else(|| fates_from_final_positions(&trajectory, &protected, &safe, n_attackers));
    Ok(ReplayData {
        name,
        outcome,
        seed,
        protected,
        safe,
        n_attackers,
        n_defenders,
        defender_team,
        phase_names: trajectory.phase_names,
        times_s: trajectory.times_s,
        frame_stride: trajectory.frame_stride,
        attackers_dm: trajectory.attackers_dm,
        defenders_dm: trajectory.defenders_dm,
        team_phase: trajectory.team_phase,
        nets,
        marks,
        fates,
        fates_recorded,
    })
}

fn net_span(f: &Field<'_>) -> Result<NetSpan, InputError> {
    Ok(NetSpan {
        t_from: required(f, "t_from", Field::f64)?,
        t_to: required(f, "t_to", Field::f64)?,
        team: optional(f, "team", Field::usize)?.unwrap_or(0),
        state: required(f, "state", |v| v.str().map(str::to_owned))?,
        edges: required(f, "edges", |v| each(v, indices::<2>))?,
        faces: required(f, "faces", |v| each(v, indices::<3>))?,
        attackers: optional(f, "attackers", |v| each(v, Field::usize))?.unwrap_or_default(),
    })
}

fn fate(f: &Field<'_>) -> Result<Fate, InputError> {
    Ok(Fate {
        id: required(f, "id", Field::usize)?,
        fate: required(f, "fate", |v| v.str().map(str::to_owned))?,
        t_s: optional(f, "t_s", Field::f64)?,
    })
}

fn mark(f: &Field<'_>) -> Result<Mark, InputError> {
    let kind = required(f, "kind", |v| v.str().map(str::to_owned))?;
    let t_s = required(f, "t_s", Field::f64)?;
    let text = |key: &str| optional(f, key, |v| Ok(v.value.to_string().trim_matches('"').to_owned()));
    let team = text("team")?.map(|t| format!("team {t}: ")).unwrap_or_default();
    let detail = match kind.as_str() {
        "phase_changed" => {
            format!("{} → {}", text("from")?.unwrap_or_default(), text("to")?.unwrap_or_default())
        }
        "net_attached" => format!("{} net attached", text("state")?.unwrap_or_default()),
        "contact" => format!(
            "attacker {} touches face {}",
            text("attacker")?.unwrap_or_default(),
            text("face")?.unwrap_or_default()
        ),
        "edge_violation" => format!(
            "Condition 1: edge {} is {} m",
            text("edge")?.unwrap_or_default(),
            text("length_m")?.unwrap_or_default()
        ),
        "warning" => text("message")?.unwrap_or_default(),
        "team_disbanded" => match text("reason")? {
            Some(reason) => format!("team disbanded ({})", reason.replace('_', " ")),
            None => String::from("team disbanded"),
        },
        "released" => format!(
            "attacker {} released ({})",
            text("attacker")?.unwrap_or_default(),
            text("reason")?.unwrap_or_default().replace('_', " ")
        ),
        "finished" => format!("finished: {}", text("outcome")?.unwrap_or_default()),
        other => other.replace('_', " "),
    };
    let kind = match kind.as_str() {
        "net_attached" => format!("net_{}", text("state")?.unwrap_or_default()),
        _ => kind,
    };
    Ok(Mark { t_s, label: format!("t = {t_s:.1} s  {team}{detail}"), kind })
}

/// Each defender's team: `summary.json`'s `teams[k].defenders` when present, else the team of
/// the nets whose edges use the defender, else 0.
fn defender_teams(s: &Field<'_>, nets: &[NetSpan], n_defenders: usize) -> Result<Vec<usize>, InputError> {
    let mut team = vec![0; n_defenders];
    let from_summary = optional(s, "teams", |teams| {
        each(teams, |t| {
            Ok((
                optional(t, "id", Field::usize)?,
                optional(t, "defenders", |d| each(d, Field::usize))?.unwrap_or_default(),
            ))
        })
    })?;
    let assignments: Vec<(usize, Vec<usize>)> = match from_summary {
        Some(teams) if teams.iter().any(|(_, d)| !d.is_empty()) => {
            teams.into_iter().enumerate().map(|(k, (id, d))| (id.unwrap_or(k), d)).collect()
        }
        _ => nets.iter().map(|n| (n.team, n.edges.iter().flatten().copied().collect())).collect(),
    };
    for (k, defenders) in assignments {
        for j in defenders {
            let slot = team.get_mut(j).ok_or_else(|| {
                InputError(format!("summary.json/net.json: defender id {j} but the run has {n_defenders}"))
            })?;
            *slot = k;
        }
    }
    Ok(team)
}

/// The display frames of `trajectory.csv`.
#[derive(Debug, Default)]
struct Trajectory {
    phase_names: Vec<String>,
    times_s: Vec<f64>,
    frame_stride: usize,
    attackers_dm: Vec<i32>,
    defenders_dm: Vec<i32>,
    team_phase: Vec<Vec<usize>>,
}

/// One sample of `trajectory.csv`.
#[derive(Debug)]
struct Sample {
    t_s: f64,
    attackers_dm: Vec<i32>,
    defenders_dm: Vec<i32>,
    phases: Vec<usize>,
}

/// One trajectory row as the page reads it (the values `trajectory.csv` holds).
#[derive(Debug)]
struct RowView<'a> {
    /// The row's line in `trajectory.csv` (1 is the header).
    line: usize,
    t_s: f64,
    phase: &'a str,
    role: &'a str,
    id: usize,
    xyz_m: [f64; 3],
}

fn bad(line: usize, what: &str) -> InputError {
    InputError(format!("trajectory.csv: line {line}: {what}"))
}

/// A row kept in memory, rounded as `trajectory.csv` writes it (`t_s`: its time so rounded).
fn row_view(line: usize, r: &TrajectoryRow, t_s: f64) -> RowView<'static> {
    RowView {
        line,
        t_s,
        phase: r.phase.as_str(),
        role: r.role.as_str(),
        id: r.id,
        xyz_m: r.position_m.map(quantise::<STATE_PLACES>),
    }
}

/// The rows of `trajectory.csv` (`t,phase,role,id,x,y,z,…`).
fn csv_rows(csv: &str) -> Result<Vec<RowView<'_>>, InputError> {
    let mut lines = csv.lines().enumerate();
    match lines.next() {
        Some((_, header)) if header.starts_with("t,phase,role,id,x,y,z") => {}
        _ => return Err(bad(1, "expected the header t,phase,role,id,x,y,z,…")),
    }
    lines
        .map(|(i, line)| {
            let n = i + 1;
            let cols: Vec<&str> = line.split(',').collect();
            let [t, phase, role, id, x, y, z, ..] = cols[..] else {
                return Err(bad(n, "expected at least 7 columns"));
            };
            let t_s = t.parse().map_err(|_| bad(n, "t: expected a number"))?;
            let id: usize = id.parse().map_err(|_| bad(n, "id: expected a non-negative integer"))?;
            let mut xyz_m = [0.0; 3];
            for (out, (name, text)) in xyz_m.iter_mut().zip([("x", x), ("y", y), ("z", z)]) {
                *out = text.parse().map_err(|_| bad(n, &format!("{name}: expected a number")))?;
            }
            Ok(RowView { line: n, t_s, phase, role, id, xyz_m })
        })
        .collect()
}

/// Groups the trajectory's rows into display frames (rows of equal `t`), keeping every k-th
/// sample (and the last) so that the positions stay within [`MAX_DISPLAY_NUMBERS`].
fn frames<'a>(
    rows: impl Iterator<Item = Result<RowView<'a>, InputError>>,
    n_attackers: usize,
    n_defenders: usize,
    defender_team: &[usize],
) -> Result<Trajectory, InputError> {
    let n_teams = defender_team.iter().max().map_or(1, |m| m + 1);
    let mut tr = Trajectory::default();
    let mut frame_t: Option<f64> = None;
    let mut att = vec![0i32; 3 * n_attackers];
    let mut def = vec![0i32; 3 * n_defenders];
    let mut phases = vec![0usize; n_teams];
    let mut frames: Vec<Sample> = Vec::new();
    for row in rows {
        let RowView { line: n, t_s, phase, role, id, xyz_m } = row?;
        if frame_t != Some(t_s) {
            if let Some(t_s) = frame_t {
                frames.push(Sample {
                    t_s,
                    attackers_dm: att.clone(),
                    defenders_dm: def.clone(),
                    phases: phases.clone(),
                });
            }
            frame_t = Some(t_s);
        }
        let mut xyz = [0i32; 3];
        for (out, (name, v)) in xyz.iter_mut().zip(["x", "y", "z"].into_iter().zip(xyz_m)) {
            if !v.is_finite() || v.abs() > 1e8 {
                return Err(bad(n, &format!("{name}: {v} is not a finite position")));
            }
            *out = (v / DISPLAY_RESOLUTION_M).round() as i32;
        }
        let (buf, count) = match role {
            "attacker" => (&mut att, n_attackers),
            "defender" => (&mut def, n_defenders),
            _ => continue,
        };
        if id >= count {
            return Err(bad(n, &format!("id: {role} {id} but summary.json has {count}")));
        }
        buf[3 * id..3 * id + 3].copy_from_slice(&xyz);
        if role == "defender" {
            let k = defender_team[id];
            phases[k] = match tr.phase_names.iter().position(|p| p == phase) {
                Some(p) => p,
                None => {
                    tr.phase_names.push(phase.to_owned());
                    tr.phase_names.len() - 1
                }
            };
        }
    }
    if let Some(t_s) = frame_t {
        frames.push(Sample { t_s, attackers_dm: att, defenders_dm: def, phases });
    }
    if frames.is_empty() {
        return Err(bad(2, "no samples"));
    }
    let per_frame = 3 * (n_attackers + n_defenders);
    tr.frame_stride = (frames.len() * per_frame).div_ceil(MAX_DISPLAY_NUMBERS).max(1);
    let last = frames.len() - 1;
    for (i, f) in frames.into_iter().enumerate() {
        if i % tr.frame_stride == 0 || i == last {
            tr.times_s.push(f.t_s);
            tr.attackers_dm.extend(f.attackers_dm);
            tr.defenders_dm.extend(f.defenders_dm);
            tr.team_phase.push(f.phases);
        }
    }
    Ok(tr)
}

/// Fates when `summary.json` has none: where each attacker is at the last sample.
fn fates_from_final_positions(tr: &Trajectory, p: &Sphere, s: &Sphere, n_attackers: usize) -> Vec<Fate> {
    let last = tr.attackers_dm.len().saturating_sub(3 * n_attackers);
    let inside = |a: &[i32], sphere: &Sphere| {
        let d2: f64 =
            (0..3).map(|k| (f64::from(a[k]) * DISPLAY_RESOLUTION_M - sphere.centre_m[k]).powi(2)).sum();
        d2.sqrt() <= sphere.radius_m
    };
    (0..n_attackers)
        .map(|id| {
            let a = &tr.attackers_dm[last + 3 * id..last + 3 * id + 3];
            let fate = if inside(a, p) {
                "ends in P"
            } else if inside(a, s) {
                "ends in S"
            } else {
                "ends outside P and S"
            };
            Fate { id, fate: fate.to_owned(), t_s: None }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_trajectory(
        csv: &str,
        n_a: usize,
        n_d: usize,
        teams: &[usize],
    ) -> Result<Trajectory, InputError> {
        frames(csv_rows(csv)?.into_iter().map(Ok), n_a, n_d, teams)
    }

    const CSV: &str = "t,phase,role,id,x,y,z,vx,vy,vz,ux,uy,uz,qw,qx,qy,qz\n\
        0,gathering,attacker,0,1,2,3,0,0,0,0,0,0,,,,\n\
        0,gathering,defender,0,4,5,6,0,0,0,0,0,0,,,,\n\
        0,gathering,centre,0,4,5,6,0,0,0,0,0,0,1,0,0,0\n\
        0.1,seeking,attacker,0,1.25,2,3,0,0,0,0,0,0,,,,\n\
        0.1,seeking,defender,0,4,5,6.04,0,0,0,0,0,0,,,,\n";

    #[test]
    fn trajectory_frames_group_rows_by_time_and_round_to_decimetres() {
        let tr = parse_trajectory(CSV, 1, 1, &[0]).unwrap();
        assert_eq!(tr.times_s, vec![0.0, 0.1]);
        assert_eq!(tr.attackers_dm, vec![10, 20, 30, 13, 20, 30]);
        assert_eq!(tr.defenders_dm, vec![40, 50, 60, 40, 50, 60]);
        assert_eq!(tr.phase_names, vec!["gathering", "seeking"]);
        assert_eq!(tr.team_phase, vec![vec![0], vec![1]]);
        assert_eq!(tr.frame_stride, 1);
    }

    #[test]
    fn trajectory_errors_name_the_line_and_column() {
        let e = parse_trajectory(&CSV.replace("1.25", "fast"), 1, 1, &[0]).unwrap_err();
        assert_eq!(e.0, "trajectory.csv: line 5: x: expected a number");
        let e = parse_trajectory(CSV, 1, 0, &[]).unwrap_err();
        assert!(e.0.contains("line 3: id: defender 0"), "{}", e.0);
    }

    #[test]
    fn a_released_attacker_is_labelled_with_its_reason() {
        let v = serde_json::json!(
            {"kind": "released", "t_s": 104.01, "team": 0, "attacker": 2, "reason": "escaped_net"}
        );
        let m = mark(&Field::root("events.json", &v)).unwrap();
        assert_eq!(m.label, "t = 104.0 s  team 0: attacker 2 released (escaped net)");
        assert_eq!(m.kind, "released");
    }

    #[test]
    fn net_json_accepts_a_missing_team_and_attackers() {
        let v =
            serde_json::json!([{"t_from": 0, "t_to": 1, "state": "open", "edges": [[0, 1]], "faces": []}]);
        let nets = each(&Field::root("net.json", &v), net_span).unwrap();
        assert_eq!((nets[0].team, nets[0].attackers.len()), (0, 0));
        let v = serde_json::json!([{"t_from": 0, "t_to": 1, "state": "open", "edges": [[0]], "faces": []}]);
        let e = each(&Field::root("net.json", &v), net_span).unwrap_err();
        assert_eq!(e.0, "net.json: [0].edges[0]: expected 2 indices");
    }

    #[test]
    fn long_runs_are_decimated_to_the_display_budget_keeping_the_last_sample() {
        let n_def = 500;
        let frames = 2 * MAX_DISPLAY_NUMBERS / (3 * (n_def + 1)) + 7;
        let mut csv = String::from("t,phase,role,id,x,y,z\n");
        for f in 0..frames {
            csv.push_str(&format!("{f},herding,attacker,0,{f},0,0\n"));
            for j in 0..n_def {
                csv.push_str(&format!("{f},herding,defender,{j},0,{j},0\n"));
            }
        }
        let tr = parse_trajectory(&csv, 1, n_def, &vec![0; n_def]).unwrap();
        assert_eq!(tr.frame_stride, 3);
        assert!(tr.attackers_dm.len() + tr.defenders_dm.len() <= MAX_DISPLAY_NUMBERS + 3 * (n_def + 1));
        assert_eq!(*tr.times_s.last().unwrap(), (frames - 1) as f64, "the last sample is kept");
        assert_eq!(tr.times_s[1], 3.0);
    }

    #[test]
    fn teams_come_from_the_summary_else_from_the_nets() {
        let nets = vec![NetSpan {
            t_from: 0.0,
            t_to: 1.0,
            team: 1,
            state: "open".into(),
            edges: vec![[2, 3]],
            faces: vec![],
            attackers: vec![],
        }];
        let empty = serde_json::json!({});
        assert_eq!(defender_teams(&Field::root("summary.json", &empty), &nets, 4).unwrap(), vec![0, 0, 1, 1]);
        let summary =
            serde_json::json!({"teams": [{"id": 0, "defenders": [0, 3]}, {"id": 1, "defenders": [1, 2]}]});
        let teams = defender_teams(&Field::root("summary.json", &summary), &nets, 4).unwrap();
        assert_eq!(teams, vec![0, 1, 1, 0]);
        let e = defender_teams(&Field::root("summary.json", &summary), &nets, 3).unwrap_err();
        assert!(e.0.contains("defender id 3"), "{}", e.0);
    }
}
