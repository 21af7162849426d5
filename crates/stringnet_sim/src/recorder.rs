//! Observers of a run that produce its outputs (`docs/paper_map.md`, "What a run writes"): `summary.json`,
//! `trajectory.csv`, `net.json` and `events.json`, as bytes. Writing them to disk (atomically) is
//! the caller's job. Same scenario and seed → identical bytes, except `wall_time_s`.

use crate::mission::{Event, Mission, Outcome, StepReport};
use crate::outcome::AttackerFate;
use crate::phases;
use crate::sampling::SampleSchedule;
use crate::team::PhaseTimes;
use crate::team::TeamId;
use crate::world::NetState;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use stringnet_math::{Quat, Vec3};

/// The CSV header of `trajectory.csv`.
pub const TRAJECTORY_HEADER: &str = "t,phase,role,id,x,y,z,vx,vy,vz,ux,uy,uz,qw,qx,qy,qz\n";

/// One interval of `net.json`: a team's attached net between two times.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NetInterval {
    /// Start [s].
    pub t_from: f64,
    /// End [s] (the run's end for a team's last interval).
    pub t_to: f64,
    /// The team whose net it is.
    pub team: TeamId,
    /// none, open or closed.
    pub state: NetState,
    /// Edges by defender id.
    pub edges: Vec<[usize; 2]>,
    /// Faces by defender id.
    pub faces: Vec<[usize; 3]>,
    /// The attackers this closed net holds (empty while open).
    pub attackers: Vec<usize>,
}

/// The files of a finished run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunFiles {
    /// `summary.json`.
    pub summary_json: String,
    /// `trajectory.csv` (header only when recording was off).
    pub trajectory_csv: String,
    /// `net.json`.
    pub net_json: String,
    /// `events.json`.
    pub events_json: String,
}

/// Records a run step by step (serialisable, so that a checkpoint carries what it has recorded).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Recorder {
    trajectory: Option<String>,
    schedule: SampleSchedule,
    events: Vec<Event>,
    nets: Vec<NetInterval>,
    /// Index in `nets` of each team's current interval.
    current_net: Vec<usize>,
}

impl Recorder {
    /// A recorder for `mission` (call before the first step); `trajectory` off keeps only the
    /// summary, the nets and the events (for benchmarks).
    pub fn new(mission: &Mission, trajectory: bool) -> Recorder {
        let mut rec = Recorder {
            trajectory: trajectory.then(|| String::from(TRAJECTORY_HEADER)),
            schedule: SampleSchedule::new(&mission.scenario.config.time),
            events: Vec::new(),
            nets: mission
                .world
                .teams
                .iter()
                .map(|t| NetInterval {
                    t_from: 0.0,
                    t_to: 0.0,
                    team: t.id,
                    state: NetState::None,
                    edges: Vec::new(),
                    faces: Vec::new(),
                    attackers: Vec::new(),
                })
                .collect(),
            current_net: (0..mission.world.teams.len()).collect(),
        };
        rec.sample(mission);
        rec
    }

    /// Observes one step's result.
    pub fn observe(&mut self, mission: &Mission, report: &StepReport) {
        // Teams formed during the step start with no net (docs/paper_map.md, "Closed-loop defence").
        for t in &mission.world.teams[self.current_net.len().min(mission.world.teams.len())..] {
            self.current_net.push(self.nets.len());
            let t_from = t.phase_times.gathering.unwrap_or(mission.world.t_s);
            self.nets.push(NetInterval {
                t_from,
                t_to: t_from,
                team: t.id,
                state: NetState::None,
                edges: Vec::new(),
                faces: Vec::new(),
                attackers: Vec::new(),
            });
        }
        for e in &report.events {
            if let Event::NetAttached { t_s: t, team, state, .. } = e
                && let (Some(tm), Some(current)) =
                    (mission.world.teams.get(team.0), self.current_net.get_mut(team.0))
            {
                if let Some(last) = self.nets.get_mut(*current) {
                    last.t_to = *t;
                }
                *current = self.nets.len();
                let topo = &tm.net.topology;
                let attackers = if *state == NetState::Closed { tm.enclosed.clone() } else { Vec::new() };
                self.nets.push(NetInterval {
                    t_from: *t,
                    t_to: *t,
                    team: *team,
                    state: *state,
                    edges: topo.edges.clone(),
                    faces: topo.faces.clone(),
                    attackers,
                });
            }
        }
        self.events.extend(report.events.iter().cloned());
        for &k in &self.current_net {
            if let Some(interval) = self.nets.get_mut(k) {
                interval.t_to = mission.world.t_s;
            }
        }
        if self.schedule.is_due(mission.world.steps, report.finished.is_some()) {
            self.sample(mission);
        }
    }

    fn sample(&mut self, mission: &Mission) {
        let Some(csv) = self.trajectory.as_mut() else { return };
        let w = &mission.world;
        let phase = mission.phase_name().as_str();
        let t = w.t_s;
        for (id, (a, u)) in w.attackers.iter().zip(&w.attacker_inputs_mps2).enumerate() {
            row(csv, t, phase, "attacker", id, a.position_m, a.velocity_mps, *u, None);
        }
        for (id, (d, u)) in w.defenders.iter().zip(&w.defender_inputs_mps2).enumerate() {
            row(csv, t, phase, "defender", id, d.position_m, d.velocity_mps, *u, None);
        }
        // A disbanded team (no members) has no centre any more.
        for team in w.teams.iter().filter(|t| !t.members.is_empty()) {
            let c = phases::centre(team);
            row(
                csv,
                t,
                phase,
                "centre",
                team.id.0,
                c.position_m,
                c.velocity_mps,
                c.accel_cmd_mps2,
                Some(c.world_from_body),
            );
        }
    }

    /// The run's files. `wall_time_s` is the only value that differs between identical runs.
    pub fn finish(self, mission: &Mission, outcome: Outcome, wall_time_s: f64) -> RunFiles {
        let phase_times = PhaseTimes::first_of(mission.world.teams.iter().map(|t| &t.phase_times));
        let summary = summary(mission, outcome, wall_time_s, &phase_times);
        RunFiles {
            summary_json: to_json(&summary),
            trajectory_csv: self.trajectory.unwrap_or_else(|| String::from(TRAJECTORY_HEADER)),
            net_json: to_json(&self.nets),
            events_json: to_json(&self.events),
        }
    }
}

fn to_json<T: Serialize>(value: &T) -> String {
    // Serialising plain data with string keys cannot fail; an empty object is the safe fallback.
    let mut s = serde_json::to_string_pretty(value).unwrap_or_else(|_| String::from("{}"));
    s.push('\n');
    s
}

#[allow(clippy::too_many_arguments)]
fn row(
    csv: &mut String,
    t: f64,
    phase: &str,
    role: &str,
    id: usize,
    r: Vec3,
    v: Vec3,
    u: Vec3,
    q: Option<Quat>,
) {
    // Writing into a String cannot fail.
    let _ = write!(
        csv,
        "{t:.2},{phase},{role},{id},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4}",
        r.x, r.y, r.z, v.x, v.y, v.z, u.x, u.y, u.z
    );
    let _ = match q {
        Some(q) => writeln!(csv, ",{:.6},{:.6},{:.6},{:.6}", q.w, q.x, q.y, q.z),
        None => writeln!(csv, ",,,,"),
    };
}

/// `summary.json`.
#[derive(Debug, Serialize)]
struct Summary<'a> {
    scenario_name: &'a str,
    seed: u64,
    n_defenders: usize,
    n_attackers: usize,
    outcome: &'static str,
    flags: Vec<&'static str>,
    phase_times: &'a PhaseTimes,
    attackers: &'a [AttackerFate],
    teams: Vec<TeamSummary<'a>>,
    /// Defenders lost to faults, ascending.
    lost_defenders: Vec<usize>,
    min_attacker_gap_to_p_m: f64,
    max_attached_edge_m: f64,
    max_edge_limit_m: f64,
    rho_sn_m: f64,
    k_pl: f64,
    closing_tolerance_m: f64,
    longest_sphere_edge_m: f64,
    min_defenders: usize,
    min_defender_separation_m: f64,
    net_contacts: u64,
    net_contact_steps: u64,
    edge_violations: u64,
    warnings: u64,
    max_defender_input_mps2: f64,
    max_attacker_input_mps2: f64,
    max_defender_speed_mps: f64,
    max_attacker_speed_mps: f64,
    gathering: Option<GatheringSummary>,
    steps: u64,
    sim_time_s: f64,
    wall_time_s: f64,
    scenario: &'a crate::scenario::ScenarioConfig,
}

/// One team in `summary.json`: its defenders, the attackers it enclosed and its phase times.
#[derive(Debug, Serialize)]
struct TeamSummary<'a> {
    id: TeamId,
    /// The cluster it took (`null` for a team that never sensed one).
    cluster: Option<u32>,
    /// Its net's radius ρ_sn [m].
    rho_sn_m: f64,
    /// Whether it was disbanded before the end (its defenders went to other teams).
    disbanded: bool,
    defenders: &'a [usize],
    reserves: &'a [usize],
    attackers: &'a [usize],
    phase_times: &'a PhaseTimes,
}

/// The gathering plan's headline numbers.
#[derive(Debug, Serialize)]
struct GatheringSummary {
    centre_m: [f64; 3],
    gamma_m: f64,
    latest_arrival_s: f64,
    attackers_arrival_s: f64,
    lead_s: f64,
}

fn summary<'a>(
    mission: &'a Mission,
    outcome: Outcome,
    wall_time_s: f64,
    phase_times: &'a PhaseTimes,
) -> Summary<'a> {
    let w = &mission.world;
    let m = &w.metrics;
    let s = &mission.scenario;
    let plan = mission.world.teams.first().and_then(|t| t.plan.as_ref());
    let mut flags = Vec::new();
    if w.gathering_infeasible {
        flags.push("gathering_infeasible");
    }
    Summary {
        scenario_name: &s.config.name,
        seed: s.config.seed,
        n_defenders: s.n_defenders(),
        n_attackers: s.n_attackers(),
        outcome: outcome.as_str(),
        flags,
        phase_times,
        attackers: &w.fates,
        teams: w
            .teams
            .iter()
            .map(|t| TeamSummary {
                id: t.id,
                cluster: t.cluster.map(|c| c.0),
                rho_sn_m: mission.team_geometry(t.id).map_or(s.rho_sn_m, |g| g.rho_sn_m),
                disbanded: t.members.is_empty(),
                defenders: &t.members,
                reserves: &t.reserves,
                attackers: &t.enclosed,
                phase_times: &t.phase_times,
            })
            .collect(),
        lost_defenders: (0..w.defence.lost.len()).filter(|&j| w.defence.lost[j]).collect(),
        min_attacker_gap_to_p_m: m.min_attacker_gap_to_p_m,
        max_attached_edge_m: m.max_attached_edge_m,
        max_edge_limit_m: s.config.stringnet.max_edge_m,
        rho_sn_m: s.rho_sn_m,
        k_pl: mission.derived.geometry.formations.k_pl,
        closing_tolerance_m: mission.derived.geometry.closing_tolerance_m,
        longest_sphere_edge_m: mission.derived.geometry.longest_sphere_edge_m,
        min_defenders: s.min_defenders,
        min_defender_separation_m: m.min_defender_separation_m,
        net_contacts: m.net_contacts,
        net_contact_steps: m.net_contact_steps,
        edge_violations: m.edge_violations,
        warnings: m.warnings,
        max_defender_input_mps2: m.max_defender_input_mps2,
        max_attacker_input_mps2: m.max_attacker_input_mps2,
        max_defender_speed_mps: m.max_defender_speed_mps,
        max_attacker_speed_mps: m.max_attacker_speed_mps,
        gathering: plan.map(|plan| GatheringSummary {
            centre_m: plan.centre_m.to_array(),
            gamma_m: plan.gamma_m,
            latest_arrival_s: plan.latest_arrival_s,
            attackers_arrival_s: plan.attackers_arrival_s,
            lead_s: plan.lead_s,
        }),
        steps: w.steps,
        sim_time_s: w.t_s,
        wall_time_s,
        scenario: &s.config,
    }
}
