//! Observers of a run that produce its outputs (`docs/paper_map.md`, "What a run writes"): `summary.json`,
//! `trajectory.csv`, `net.json` and `events.json`, as bytes, and the sampled [`Trajectory`] itself
//! (for `trajectory.parquet`). Writing them to disk (atomically) is the caller's job. Same scenario
//! and seed → identical bytes, except `wall_time_s`.

use crate::mission::{Event, Mission, Outcome, StepReport};
use crate::outcome::{AttackerFate, ReleaseReason};
use crate::phases;
use crate::sampling::SampleSchedule;
use crate::team::PhaseTimes;
use crate::team::TeamId;
pub use crate::trajectory::TRAJECTORY_HEADER;
use crate::trajectory::{Role, Trajectory, TrajectoryRow};
use crate::world::NetState;
use serde::{Deserialize, Serialize};
use stringnet_math::Vec3;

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

/// What a finished run writes, with the trajectory still as numbers (`None` when it was not
/// sampled): the CLI writes it as CSV or Parquet.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutputs {
    /// `summary.json`.
    pub summary_json: String,
    /// The sampled trajectory (`None` when recording was off).
    pub trajectory: Option<Trajectory>,
    /// `net.json`.
    pub net_json: String,
    /// `events.json`.
    pub events_json: String,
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
    trajectory: Option<Trajectory>,
    schedule: SampleSchedule,
    events: Vec<Event>,
    nets: Vec<NetInterval>,
    /// Index in `nets` of each team's current interval.
    current_net: Vec<usize>,
}

impl Recorder {
    /// A recorder for `mission` (call before the first step); `trajectory` off keeps only the
    /// summary, the nets and the events, and never samples the agents.
    pub fn new(mission: &Mission, trajectory: bool) -> Recorder {
        let mut rec = Recorder {
            trajectory: trajectory.then(Trajectory::default),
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
            // A net changes when it attaches, when a lost defender takes its edges and faces, and
            // when an attacker gets out of it.
            let change = match e {
                Event::NetAttached { t_s, team, state, .. } => Some((*t_s, *team, *state)),
                Event::DefenderLost { t_s, team: Some(team), .. }
                | Event::Released { t_s, team, reason: ReleaseReason::EscapedNet, .. } => mission
                    .world
                    .teams
                    .get(team.0)
                    .map(|tm| (*t_s, *team, tm.net.state))
                    .filter(|(_, _, state)| *state != NetState::None),
                _ => None,
            };
            if let Some((t, team, state)) = change
                && let (Some(tm), Some(current)) =
                    (mission.world.teams.get(team.0), self.current_net.get_mut(team.0))
            {
                if let Some(last) = self.nets.get_mut(*current) {
                    last.t_to = t;
                }
                *current = self.nets.len();
                let topo = &tm.net.topology;
                let attackers = if state == NetState::Closed { tm.enclosed.clone() } else { Vec::new() };
                self.nets.push(NetInterval {
                    t_from: t,
                    t_to: t,
                    team,
                    state,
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

    /// Stops sampling and drops what was sampled (a resumed run that writes less than its
    /// checkpoint recorded).
    pub fn stop_sampling(&mut self) {
        self.trajectory = None;
    }

    fn sample(&mut self, mission: &Mission) {
        let Some(trajectory) = self.trajectory.as_mut() else { return };
        let w = &mission.world;
        let phase = mission.phase_name();
        let t_s = w.t_s;
        let agent = |role, id, position_m: Vec3, velocity_mps: Vec3, u: Vec3| TrajectoryRow {
            t_s,
            phase,
            role,
            id,
            position_m: position_m.to_array(),
            velocity_mps: velocity_mps.to_array(),
            input_mps2: u.to_array(),
            world_from_body: None,
        };
        let rows = &mut trajectory.rows;
        rows.reserve(w.attackers.len() + w.defenders.len() + w.teams.len());
        for (id, (a, u)) in w.attackers.iter().zip(&w.attacker_inputs_mps2).enumerate() {
            rows.push(agent(Role::Attacker, id, a.position_m, a.velocity_mps, *u));
        }
        for (id, (d, u)) in w.defenders.iter().zip(&w.defender_inputs_mps2).enumerate() {
            rows.push(agent(Role::Defender, id, d.position_m, d.velocity_mps, *u));
        }
        // A disbanded team (no members) has no centre any more.
        for team in w.teams.iter().filter(|t| !t.members.is_empty()) {
            let c = phases::centre(team);
            let q = c.world_from_body;
            rows.push(TrajectoryRow {
                world_from_body: Some([q.w, q.x, q.y, q.z]),
                ..agent(Role::Centre, team.id.0, c.position_m, c.velocity_mps, c.accel_cmd_mps2)
            });
        }
    }

    /// The run's outputs, the trajectory as numbers. `wall_time_s` is the only value that
    /// differs between identical runs.
    pub fn finish_outputs(self, mission: &Mission, outcome: Outcome, wall_time_s: f64) -> RunOutputs {
        let phase_times = PhaseTimes::first_of(mission.world.teams.iter().map(|t| &t.phase_times));
        let summary = summary(mission, outcome, wall_time_s, &phase_times);
        RunOutputs {
            summary_json: to_json(&summary),
            trajectory: self.trajectory,
            net_json: to_json(&self.nets),
            events_json: to_json(&self.events),
        }
    }

    /// The run's files. `wall_time_s` is the only value that differs between identical runs.
    pub fn finish(self, mission: &Mission, outcome: Outcome, wall_time_s: f64) -> RunFiles {
        let out = self.finish_outputs(mission, outcome, wall_time_s);
        RunFiles {
            summary_json: out.summary_json,
            trajectory_csv: out.trajectory.map_or_else(|| String::from(TRAJECTORY_HEADER), |t| t.to_csv()),
            net_json: out.net_json,
            events_json: out.events_json,
        }
    }
}

fn to_json<T: Serialize>(value: &T) -> String {
    // Serialising plain data with string keys cannot fail; an empty object is the safe fallback.
    let mut s = serde_json::to_string_pretty(value).unwrap_or_else(|_| String::from("{}"));
    s.push('\n');
    s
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
    /// Free attackers outside the sensing zone at the end, ascending (`World::free_out_of_sight`).
    free_out_of_sight: Vec<usize>,
    /// Free attackers a herding team's closed net holds at the end, ascending
    /// (`World::free_in_closed_net`).
    free_in_closed_net: Vec<usize>,
    /// Free attackers in sight and in no closed net whose cluster no team takes at the end,
    /// ascending (`World::free_untaken`).
    free_untaken: Vec<usize>,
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
        lost_defenders: w.defence.lost_defenders(),
        free_out_of_sight: w.free_out_of_sight(),
        free_in_closed_net: w.free_in_closed_net(),
        free_untaken: w.free_untaken(),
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
