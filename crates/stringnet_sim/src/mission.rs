//! The herding mission: the step pipeline (sense → decide → control → integrate → constrain →
//! observe) and the run loop that ends with a typed termination reason.
//!
//! Every agent decides from the same snapshot, then all move (RVO2's doStep). A phase transition
//! happens at a step boundary and re-plans once. Each phase's behaviour lives in
//! [`crate::phases`]; every piece of evolving state lives in [`World`]; what is derived once from
//! the scenario lives in [`Derived`].

use crate::agent::AgentState;
use crate::attackers::{AttackerPolicy, AttackerView};
use crate::defence::{
    AllocationRules, DefenceState, DisbandReason, Orders, REPLAN_PERIOD_S, TeamOrder, TrackedCluster,
    allocate, beater_point_m, beater_reference, cluster_params, disband_reason, escaped_while_enclosed,
    guard_point_m, held_attackers, herding_goal_apart_m, incumbent, picket_point_m, team_sensed,
    team_targets,
};
use crate::derived::Derived;
use crate::net_contact::{ContactEvent, NetContactParams, NetContactResolver, NetStep};
use crate::pairwise::PairwiseScratch;
use crate::perception::{Perception, SensedAttacker, SensingZone, SwarmEstimate, swarm_estimate};
use crate::phases::stall::StallMonitor;
use crate::phases::{self, Gathering, Phase, PhaseContext, PhaseName, SlotScratch, Transition};
use crate::scenario::Scenario;
use crate::team::{PhaseTimes, Team, TeamId};
use crate::team_geometry::{TeamDesign, TeamGeometry};
use crate::tracking::Reference;
use crate::world::{AttachedNet, Metrics, NetState, World};
use stringnet_math::Vec3;
use stringnet_math::allocation::AvailableDefender;
use stringnet_math::clusters::{ClusterEvent, ClusterId};
use stringnet_math::formation::FormationError;
use stringnet_math::gathering::GatheringError;
use stringnet_math::mesh::NetTopology;
use stringnet_math::param::ParamError;

pub use crate::outcome::Outcome;
use crate::outcome::{self, AttackerFate};

/// Something that happened during a step.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Event {
    /// A phase began.
    PhaseChanged {
        /// Time [s].
        t_s: f64,
        /// The team.
        team: TeamId,
        /// The phase that ended.
        from: PhaseName,
        /// The phase that began.
        to: PhaseName,
    },
    /// A net was attached (open after gathering, closed at the end of enclosing).
    NetAttached {
        /// Time [s].
        t_s: f64,
        /// The team.
        team: TeamId,
        /// `open` or `closed`.
        state: NetState,
        /// Edges in the attached net.
        edges: usize,
        /// Faces in the attached net.
        faces: usize,
    },
    /// The hemisphere began its morph to the sphere.
    MorphStarted {
        /// Time [s].
        t_s: f64,
        /// The team.
        team: TeamId,
    },
    /// An attacker came into contact with the attached net (start of a contact episode).
    Contact {
        /// Time [s].
        t_s: f64,
        /// The team whose net it touched.
        team: TeamId,
        /// Attacker id.
        attacker: usize,
        /// Face index in the attached net.
        face: usize,
    },
    /// Condition 1 violated: an attached edge became at least R̄_sb long.
    EdgeViolation {
        /// Time [s].
        t_s: f64,
        /// The team whose net it is.
        team: TeamId,
        /// The edge by defender ids.
        edge: [usize; 2],
        /// Its length [m].
        length_m: f64,
    },
    /// An attacker was outside the closed net at the moment it closed.
    NotEnclosedAtClosure {
        /// Time [s].
        t_s: f64,
        /// The team whose net closed.
        team: TeamId,
        /// Attacker id.
        attacker: usize,
    },
    /// The defence formed a team for a cluster (`docs/paper_map.md`, "Closed-loop defence").
    TeamFormed {
        /// Time [s].
        t_s: f64,
        /// The new team.
        team: TeamId,
        /// The cluster it takes.
        cluster: u32,
        /// Its defenders.
        defenders: Vec<usize>,
    },
    /// A herding team holds its net between `P` and a cluster that no team or reserve can take,
    /// instead of herding on (`docs/paper_map.md`, "Guarding"); it herds on once the cluster is
    /// taken or gone.
    Guarding {
        /// Time [s].
        t_s: f64,
        /// The guarding team.
        team: TeamId,
        /// The cluster it guards against.
        cluster: u32,
    },
    /// A team was disbanded: its defenders go to the next allocation.
    TeamDisbanded {
        /// Time [s].
        t_s: f64,
        /// The team.
        team: TeamId,
        /// Why (`None` only in a checkpoint written before the reason was recorded).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        reason: Option<DisbandReason>,
    },
    /// The closed net would not hold every member of its cluster: the sphere morphs back to the
    /// hemisphere and the team seeks again.
    ReSeek {
        /// Time [s].
        t_s: f64,
        /// The team.
        team: TeamId,
    },
    /// A team's gathering was re-planned from its cluster's observed motion.
    Replanned {
        /// Time [s].
        t_s: f64,
        /// The team.
        team: TeamId,
        /// Why: `off_course` (gathering) or `fell_behind` (seeking).
        reason: String,
    },
    /// A defender was lost (`[[faults]]`): it stops and leaves its net.
    DefenderLost {
        /// Time [s].
        t_s: f64,
        /// The defender.
        defender: usize,
        /// Its team, if it had one.
        team: Option<TeamId>,
    },
    /// An attacker a team's closed net held is no longer held: it got out through a hole left by
    /// a lost defender (`escaped_net`), or its net carried it out of `S` after it was herded
    /// (`left_safe_area`). Its fate is `free` again (`docs/paper_map.md`, "Outcomes and fates").
    Released {
        /// Time [s].
        t_s: f64,
        /// The team whose net held it.
        team: TeamId,
        /// Attacker id.
        attacker: usize,
        /// Why.
        reason: outcome::ReleaseReason,
    },
    /// A condition worth reporting that does not end the run.
    Warning {
        /// Time [s].
        t_s: f64,
        /// What happened.
        message: String,
    },
    /// The run ended.
    Finished {
        /// Time [s].
        t_s: f64,
        /// Why.
        outcome: Outcome,
    },
}

/// What a step did: its events and, on the last step, the outcome.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StepReport {
    /// Events in the order they happened.
    pub events: Vec<Event>,
    /// Set on the step that ended the run.
    pub finished: Option<Outcome>,
}

/// Why a mission could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum MissionError {
    /// A derived parameter is out of range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The formations could not be built.
    #[error(transparent)]
    Formation(#[from] FormationError),
    /// The gathering could not be planned.
    #[error(transparent)]
    Gathering(#[from] GatheringError),
    /// No subset of the defenders meets Condition 1 (the validator refuses such scenarios).
    #[error("no subset of the {0} defenders meets Condition 1")]
    NoAdmissibleTeam(usize),
    /// The allocation of defenders to clusters failed.
    #[error(transparent)]
    Allocation(#[from] stringnet_math::allocation::AllocationError),
    /// A checkpoint does not fit its scenario.
    #[error("checkpoint does not fit its scenario: {0}")]
    Checkpoint(String),
}

/// Buffers reused every step (rebuildable at any time; not part of the state).
#[derive(Debug, Clone, Default)]
struct Scratch {
    references: Vec<Reference>,
    uses_enclosing_pd: Vec<bool>,
    slots: SlotScratch,
    defender_positions: Vec<Vec3>,
    defender_velocities: Vec<Vec3>,
    attacker_positions: Vec<Vec3>,
    attacker_velocities: Vec<Vec3>,
    net_corners: NetCorners,
    attackers_before: Vec<Vec3>,
    held_before: Vec<Vec3>,
    sensed: Vec<SensedAttacker>,
    cluster_sensed: Vec<SensedAttacker>,
    contacts: Vec<ContactEvent>,
    net_faces: Vec<[usize; 3]>,
    pairwise: PairwiseScratch,
}

/// The defenders (the nets' corners) over the step being constrained.
#[derive(Debug, Clone, Default)]
struct NetCorners {
    before_m: Vec<Vec3>,
    after_m: Vec<Vec3>,
    velocities_after_mps: Vec<Vec3>,
}

impl NetCorners {
    /// The step of the net with `faces` over these corners.
    fn net<'a>(&'a self, faces: &'a [[usize; 3]]) -> NetStep<'a> {
        NetStep {
            corners_before_m: &self.before_m,
            corners_after_m: &self.after_m,
            corner_velocities_after_mps: &self.velocities_after_mps,
            faces,
        }
    }
}

/// A mission in progress: the scenario, the world and the pipeline.
pub struct Mission {
    /// The validated scenario.
    pub scenario: Scenario,
    /// All mutable state.
    pub world: World,
    /// What was derived from the scenario once.
    pub derived: Derived,
    policy: Box<dyn AttackerPolicy>,
    /// One contact resolver per team (its net); each keeps the per-attacker contact history.
    contacts: Vec<NetContactResolver>,
    /// Each team's net geometry, by team index (rebuilt from the teams' designs).
    geometries: Vec<TeamGeometry>,
    /// Events of the set-up (an allocation at t = 0), reported with the first step's.
    pending_events: Vec<Event>,
    /// Learner hook (Python bindings): replaces the defence's commands when set.
    defender_override: Option<Vec<Vec3>>,
    scratch: Scratch,
}

impl Mission {
    /// Sets up the run: formations at ρ_sn, the gathering plan at t = 0 from the sensed swarm,
    /// and every agent at rest at its start.
    pub fn new(scenario: Scenario) -> Result<Mission, MissionError> {
        let derived = Derived::from_scenario(&scenario)?;
        let cfg = &scenario.config;
        let defenders: Vec<AgentState> =
            cfg.defenders.positions_m.iter().map(|p| AgentState::at_rest(Vec3::from_array(*p))).collect();
        let attackers: Vec<AgentState> =
            cfg.attackers.positions_m.iter().map(|p| AgentState::at_rest(Vec3::from_array(*p))).collect();
        let zone = SensingZone::new(derived.protected_centre_m, cfg.defenders.sensing_radius_m)?;
        let mut perception = Perception::new(zone, cfg.defenders.noise, cfg.seed)?;
        let mut scratch = Scratch::default();
        let positions: Vec<Vec3> = attackers.iter().map(|a| a.position_m).collect();
        let velocities: Vec<Vec3> = attackers.iter().map(|a| a.velocity_mps).collect();
        perception.sense(&positions, &velocities, &mut scratch.sensed);
        // A swarm outside the sensing zone is not an error: the team holds until it senses it.
        let estimate = swarm_estimate(&scratch.sensed);
        let whole = &derived.geometry;
        let n_team = whole.net_size;
        let team = Team {
            id: TeamId(0),
            members: (0..n_team).collect(),
            slot_of_member: (0..n_team).collect(),
            reserves: (n_team..defenders.len()).collect(),
            plan: None,
            stall: StallMonitor::new(0.0),
            phase: Phase::Gathering(Gathering::holding()),
            net: AttachedNet { state: NetState::None, topology: NetTopology::default() },
            phase_times: PhaseTimes { gathering: Some(0.0), ..PhaseTimes::default() },
            enclosed: Vec::new(),
            cluster: None,
            design: whole.design,
            estimate: estimate.unwrap_or(SwarmEstimate {
                centre_m: derived.protected_centre_m,
                velocity_mps: Vec3::ZERO,
                count: 0,
            }),
            remesh_pending: false,
            plan_retry_s: 0.0,
            edge_violating: Vec::new(),
            last_centre: None,
        };
        let attackers_n = attackers.len();
        let world = World {
            t_s: 0.0,
            steps: 0,
            defender_inputs_mps2: vec![Vec3::ZERO; defenders.len()],
            attacker_inputs_mps2: vec![Vec3::ZERO; attackers.len()],
            defenders,
            attackers,
            gathering_infeasible: false,
            teams: vec![team],
            defence: DefenceState::new(cfg.defenders.positions_m.len(), cfg.faults.len()),
            fates: (0..attackers_n).map(AttackerFate::free).collect(),
            perception,
            swarm_sensed: estimate.is_some(),
            estimate: estimate.unwrap_or(SwarmEstimate {
                centre_m: derived.protected_centre_m,
                velocity_mps: Vec3::ZERO,
                count: 0,
            }),
            metrics: Metrics::default(),
            outcome: None,
        };
        let mut mission = Mission::with_world(scenario, derived, world)?;
        mission.scratch = scratch;
        let mut events = Vec::new();
        if let Err(e) = mission.defend(&mut events) {
            mission.world.metrics.warnings += 1;
            events.push(Event::Warning { t_s: 0.0, message: format!("gathering not planned: {e}") });
        }
        mission.pending_events = events;
        Ok(mission)
    }

    /// Plans the gathering of every active team that has a cluster but no plan yet (at t = 0 or
    /// later): the members fly from where they are. A team whose plan fails tries again a re-plan
    /// period later (the first failure is returned, for a warning).
    fn plan_teams(&mut self) -> Result<(), MissionError> {
        let (scenario, derived, w) = (&self.scenario, &self.derived, &mut self.world);
        let mut first_error = None;
        for (team, geometry) in w.teams.iter_mut().zip(&self.geometries) {
            if team.plan.is_some() || team.cluster.is_none() || !team.is_active() || w.t_s < team.plan_retry_s
            {
                continue;
            }
            let starts: Vec<Vec3> = team.members.iter().map(|&j| w.defenders[j].position_m).collect();
            let planned = derived
                .plan_gathering(scenario, geometry, &starts, team.estimate.centre_m)
                .map_err(MissionError::from)
                .and_then(|plan| {
                    let gathering = Gathering::new(&starts, &plan, &derived.planning_limits, w.t_s)?;
                    Ok((plan, gathering))
                });
            match planned {
                Ok((plan, gathering)) => {
                    team.phase = Phase::Gathering(gathering);
                    team.slot_of_member = plan.slot_of_defender.clone();
                    team.stall = StallMonitor::new(w.t_s);
                    w.gathering_infeasible |= !plan.feasible;
                    team.plan = Some(plan);
                }
                Err(e) => {
                    team.plan_retry_s = w.t_s + REPLAN_PERIOD_S;
                    first_error.get_or_insert(e);
                }
            }
        }
        first_error.map_or(Ok(()), Err)
    }

    /// The pipeline around `world`: the derived quantities, the attacker policy (built from the
    /// scenario's start positions) and one contact resolver per team.
    pub(crate) fn with_world(
        scenario: Scenario,
        derived: Derived,
        world: World,
    ) -> Result<Mission, MissionError> {
        let starts: Vec<Vec3> =
            scenario.config.attackers.positions_m.iter().map(|p| Vec3::from_array(*p)).collect();
        let (n_d, n_a) = (scenario.n_defenders(), scenario.n_attackers());
        let mut geometries: Vec<TeamGeometry> = Vec::with_capacity(world.teams.len());
        for t in &world.teams {
            let geometry = match geometries.iter().find(|g| g.design == t.design) {
                Some(g) => g.clone(),
                None => TeamGeometry::new(&scenario, t.design)?.ok_or_else(|| {
                    MissionError::Checkpoint(format!("team {} has no admissible net", t.id.0))
                })?,
            };
            geometries.push(geometry);
        }
        let sizes_fit = world.defenders.len() == n_d
            && world.attackers.len() == n_a
            && world.fates.len() == n_a
            && world.defender_inputs_mps2.len() == n_d
            && world.attacker_inputs_mps2.len() == n_a
            && world.defence.lost.len() == n_d
            && world.defence.faults_applied.len() == scenario.config.faults.len()
            && world.teams.iter().zip(&geometries).all(|(t, g)| {
                let n_slots = g.formations.n;
                let topology = &t.net.topology;
                t.defenders().all(|j| j < n_d)
                    && t.members.len() <= n_slots
                    && t.slot_of_member.len() == t.members.len()
                    && t.slot_of_member.iter().all(|&l| l < n_slots)
                    && t.enclosed.iter().all(|&i| i < n_a)
                    && topology
                        .edges
                        .iter()
                        .flatten()
                        .chain(topology.faces.iter().flatten())
                        .all(|&j| j < n_d)
                    && t.plan.as_ref().is_none_or(|p| p.goals_m.len() == t.members.len())
            });
        if !sizes_fit {
            return Err(MissionError::Checkpoint(String::from(
                "agent counts, team slots or net corners differ from the scenario's",
            )));
        }
        Ok(Mission {
            policy: scenario.attacker_model.build(scenario.attacker_limits, &starts),
            contacts: vec![NetContactResolver::new(NetContactParams::default()); world.teams.len()],
            geometries,
            pending_events: Vec::new(),
            defender_override: None,
            scratch: Scratch::default(),
            scenario,
            world,
            derived,
        })
    }

    /// Learner hook (Python bindings, docs/paper_map.md "Python bindings (issue 13)"): while
    /// `Some`, the defenders' inputs [m/s²; world] (by defender id; missing ids keep the defence's
    /// command) replace the defence's in the control stage. The phases, nets and contacts run on.
    pub fn set_defender_override(&mut self, commands_mps2: Option<Vec<Vec3>>) {
        self.defender_override = commands_mps2;
    }

    /// Learner hook (Python bindings): replaces the attackers' policy from the next step on.
    pub fn set_attacker_policy(&mut self, policy: Box<dyn AttackerPolicy>) {
        self.policy = policy;
    }

    /// The attacker policy's memory (for a checkpoint).
    pub(crate) fn policy_memory(&self) -> serde_json::Value {
        self.policy.memory()
    }

    /// Each team's contact history (for a checkpoint).
    pub(crate) fn contact_histories(&self) -> Vec<Vec<u32>> {
        self.contacts.iter().map(|c| c.contact_history().to_vec()).collect()
    }

    /// Restores the policy's memory and the contact histories of a checkpoint.
    pub(crate) fn restore_memories(
        &mut self,
        attacker_memory: &serde_json::Value,
        contact_history: Vec<Vec<u32>>,
    ) -> Result<(), MissionError> {
        self.policy.restore_memory(attacker_memory).map_err(MissionError::Checkpoint)?;
        if contact_history.len() != self.contacts.len() {
            return Err(MissionError::Checkpoint(String::from("one contact history per team")));
        }
        for (c, h) in self.contacts.iter_mut().zip(contact_history) {
            c.restore_contact_history(h);
        }
        Ok(())
    }

    /// The net geometry of team `team` (`None` for an id that is not a team).
    pub fn team_geometry(&self, team: TeamId) -> Option<&TeamGeometry> {
        self.geometries.get(team.0)
    }

    /// The mission's phase: the least advanced phase of any team (what `trajectory.csv` writes).
    pub fn phase_name(&self) -> PhaseName {
        self.world.teams.iter().map(|t| t.phase.name()).min().unwrap_or(PhaseName::Done)
    }

    /// One step of the pipeline; see the module docs. Returns what happened.
    pub fn step(&mut self) -> StepReport {
        let mut report = StepReport::default();
        if self.world.outcome.is_some() {
            return report;
        }
        report.events.append(&mut self.pending_events);
        // 1. Sense: the defenders' estimate of the swarm from the frozen snapshot; the closed
        //    loop re-clusters, re-allocates and re-plans at its rate.
        self.sense();
        if let Err(e) = self.defend(&mut report.events) {
            self.world.metrics.warnings += 1;
            report
                .events
                .push(Event::Warning { t_s: self.world.t_s, message: format!("gathering not planned: {e}") });
        }
        // 2. Decide: guards are functions of the snapshot; a transition re-plans once.
        // 3. Control: each team's formation, then its members' references.
        self.decide_and_steer(&mut report.events);
        self.defender_commands();
        self.attacker_commands();
        // 4. Integrate.
        self.integrate();
        // 5. Constrain.
        self.resolve_net_contacts(&mut report.events);
        self.check_condition_1(&mut report.events);
        self.release_escaped(&mut report.events);
        // 6. Observe.
        self.update_metrics();
        outcome::update_fates(&mut self.world, &self.scenario, &self.derived, &mut report.events);
        if let Some(outcome) = outcome::termination(&self.world, &self.scenario) {
            let t_s = self.world.t_s;
            report.events.push(Event::Finished { t_s, outcome });
            report.finished = Some(outcome);
            self.world.outcome = Some(outcome);
            for team in &mut self.world.teams {
                team.last_centre = Some(phases::centre(team));
                team.phase = Phase::Done;
                team.phase_times.enter(PhaseName::Done, t_s);
            }
        }
        report
    }

    /// The closed loop (`docs/paper_map.md`, "Closed-loop defence"): faults first; then, at the
    /// re-plan rate and at once after a defender is lost before its net closed, re-clustering,
    /// re-allocation when the clusters or the defenders changed, and the gathering and seeking
    /// checks; every step, each team's estimate of its cluster, and the plans still missing.
    fn defend(&mut self, events: &mut Vec<Event>) -> Result<(), MissionError> {
        let lost_before_closing = self.apply_faults(events)?;
        if !self.world.swarm_sensed {
            return Ok(());
        }
        let half_step_s = 0.5 * self.derived.dt.dt_s();
        let due = self.world.t_s >= self.world.defence.next_replan_s - half_step_s;
        if due || lost_before_closing {
            if due {
                self.world.defence.next_replan_s = self.world.t_s + REPLAN_PERIOD_S;
            }
            let excluded = held_attackers(&self.world.teams, &self.world.fates);
            let params = cluster_params(&self.scenario)?;
            let cluster_events = self.world.defence.recluster(&self.scratch.sensed, &excluded, params);
            if escaped_while_enclosed(&cluster_events, &self.world.teams) {
                self.world.defence.note_evasion();
            }
            let d = &self.world.defence;
            // A team is orphaned when its cluster is gone before its net closed, or when its closed
            // net holds nothing.
            let orphaned = self.world.teams.iter().any(|t| {
                t.is_active()
                    && (t.herds_nothing()
                        || !matches!(t.phase, Phase::Herding(_))
                            && t.cluster.is_none_or(|c| d.cluster(c).is_none()))
            });
            let confirmed = self.world.defence.settle(cluster_events, self.world.t_s);
            let beaters_due = self.world.defence.beaters_due;
            if confirmed.is_some() || lost_before_closing || orphaned || beaters_due {
                let changes = match confirmed {
                    Some(c) => c,
                    None => std::mem::take(&mut self.world.defence.unsettled_events),
                };
                self.world.defence.unsettled_since_s = None;
                self.world.defence.beaters_due = false;
                let reform_all = if lost_before_closing {
                    Some(DisbandReason::DefenderLost)
                } else {
                    beaters_due.then_some(DisbandReason::Evasion)
                };
                self.reallocate(&changes, &excluded, reform_all, events)?;
            }
            self.update_team_estimates();
            self.closed_loop_checks(events);
        } else {
            self.update_team_estimates();
        }
        self.plan_teams()
    }

    /// Each active team's estimate of its cluster (of the attackers it holds, once closed); when
    /// none of them is sensed, the last estimate propagated at its velocity.
    fn update_team_estimates(&mut self) {
        let dt_s = self.derived.dt.dt_s();
        let (w, s) = (&mut self.world, &mut self.scratch);
        for t in w.teams.iter_mut().filter(|t| t.is_active()) {
            // Enclosing: the attackers it committed to and still free count too (as in its close
            // test), so that a split inside the net does not move the centre to one part.
            team_sensed(&s.sensed, team_targets(t, &w.defence), &w.fates, &mut s.cluster_sensed);
            match swarm_estimate(&s.cluster_sensed) {
                Some(e) => t.estimate = e,
                None => t.estimate.centre_m += dt_s * t.estimate.velocity_mps,
            }
        }
    }

    /// At the re-plan rate: a gathering whose plan no longer fits its cluster's motion re-plans;
    /// a seeking team whose cluster got behind its plane goes back to gathering.
    fn closed_loop_checks(&mut self, events: &mut Vec<Event>) {
        let t_s = self.world.t_s;
        let p = self.derived.protected_centre_m;
        for (team, geometry) in self.world.teams.iter_mut().zip(&self.geometries) {
            if !team.is_active() || team.cluster.is_none() {
                continue;
            }
            let plane_radius_m = geometry.formations.k_pl * geometry.rho_sn_m;
            let reason = match (&team.phase, &team.plan) {
                (Phase::Gathering(_), Some(plan))
                    if Gathering::off_course(plan, team.estimate.centre_m, p, plane_radius_m) =>
                {
                    "off_course"
                }
                (Phase::Seeking(s), _) if s.fell_behind(team.estimate.centre_m) => "fell_behind",
                _ => continue,
            };
            events.push(Event::Replanned { t_s, team: team.id, reason: reason.to_string() });
            if matches!(team.phase, Phase::Seeking(_)) {
                team.detach_net(t_s, events);
                events.push(Event::PhaseChanged {
                    t_s,
                    team: team.id,
                    from: PhaseName::Seeking,
                    to: PhaseName::Gathering,
                });
            }
            team.phase = Phase::Gathering(Gathering::holding());
            team.plan = None;
            team.stall = StallMonitor::new(t_s);
        }
    }

    /// Re-allocates every defender that is not in a committed team (one herding, or enclosing a
    /// cluster that still exists with its whole net) or an incumbent one ([`incumbent`]; none when
    /// `reform_all` gives a reason: the first evidence of evasion, or a defender lost before its net
    /// closed) over the clusters that no such team holds. When keeping the incumbents would leave a
    /// cluster without a team, their reserves (their beaters) are allocated too; when that still
    /// leaves one, every team but the committed ones is re-allocated. A team whose defenders and
    /// design the allocation keeps goes on; the others are disbanded, each with its
    /// [`disband_reason`], and new teams formed.
    fn reallocate(
        &mut self,
        cluster_events: &[ClusterEvent],
        excluded: &[bool],
        reform_all: Option<DisbandReason>,
        events: &mut Vec<Event>,
    ) -> Result<(), MissionError> {
        let t_s = self.world.t_s;
        let w = &self.world;
        let sensed = &self.scratch.sensed;
        let committed: Vec<bool> = w
            .teams
            .iter()
            .zip(&self.geometries)
            .map(|(t, g)| {
                t.is_active()
                    && (matches!(t.phase, Phase::Herding(_)) && !t.herds_nothing()
                        || match &t.phase {
                            // Enclosing with its whole net its cluster as it was when enclosing
                            // began, or every part of it still inside the net's sphere.
                            Phase::Enclosing(e) => {
                                t.members.len() == g.formations.n
                                    && (t
                                        .cluster
                                        .and_then(|c| w.defence.cluster(c))
                                        .is_some_and(|c| c.members == e.committed)
                                        || e.surrounds_committed(g.rho_sn_m, sensed, &w.fates))
                            }
                            _ => false,
                        })
            })
            .collect();
        // Incumbent teams go on (docs/paper_map.md, "Incumbent teams") unless that leaves a cluster
        // without a team: then every team that has not committed is re-allocated.
        let incumbents: Vec<bool> = w
            .teams
            .iter()
            .zip(&committed)
            .map(|(t, &c)| reform_all.is_none() && !c && incumbent(t, &w.defence))
            .collect();
        let mut keep: Vec<bool> = committed.iter().zip(&incumbents).map(|(&c, &i)| c || i).collect();
        let mut orders = self.orders_around(&keep, &committed, false, cluster_events, excluded)?;
        if !orders.unserved.is_empty() && incumbents.contains(&true) {
            // First the incumbents' reserves (their beaters) are allocated too; only if that still
            // leaves a cluster without a team is every incumbent re-formed.
            let with_reserves = self.orders_around(&keep, &committed, true, cluster_events, excluded)?;
            if with_reserves.unserved.is_empty() {
                orders = with_reserves;
                for (t, _) in self.world.teams.iter_mut().zip(&incumbents).filter(|(_, i)| **i) {
                    t.reserves.clear();
                }
            } else {
                keep.clone_from(&committed);
                orders = self.orders_around(&keep, &committed, false, cluster_events, excluded)?;
            }
        }
        // The incumbents' defenders stay on their clusters for the next allocation's carry-over.
        let going_on: Vec<(usize, ClusterId)> = (0..self.world.teams.len())
            .filter(|&k| keep[k] && !committed[k])
            .filter_map(|k| self.world.teams[k].cluster.map(|c| (&self.world.teams[k], c)))
            .flat_map(|(t, c)| t.defenders().map(move |j| (j, c)))
            .collect();
        let mut kept = vec![false; self.world.teams.len()];
        let mut to_form: Vec<TeamOrder> = Vec::new();
        for order in &orders.teams {
            let same = self.world.teams.iter().enumerate().position(|(k, t)| {
                let mut defenders: Vec<usize> = t.defenders().collect();
                defenders.sort_unstable();
                !keep[k]
                    && !kept[k]
                    && t.is_active()
                    && !t.herds_nothing()
                    && defenders == order.defenders
                    && t.design == order.design
                    && t.cluster.is_none_or(|c| c == order.cluster)
            });
            match same {
                Some(k) => {
                    kept[k] = true;
                    self.world.teams[k].cluster = Some(order.cluster);
                }
                None => to_form.push(order.clone()),
            }
        }
        for k in 0..self.world.teams.len() {
            let t = &mut self.world.teams[k];
            if t.is_active() && !keep[k] && !kept[k] {
                let reason = Some(disband_reason(t, &self.world.defence, reform_all));
                t.detach_net(t_s, events);
                t.last_centre = Some(phases::centre(t));
                t.members.clear();
                t.slot_of_member.clear();
                t.reserves.clear();
                t.plan = None;
                t.phase = Phase::Done;
                events.push(Event::TeamDisbanded { t_s, team: t.id, reason });
            }
        }
        for order in to_form {
            self.form_team(order, events)?;
        }
        let d = &mut self.world.defence;
        d.allocation = orders
            .teams
            .iter()
            .flat_map(|o| o.defenders.iter().map(|&j| (j, o.cluster)))
            .chain(going_on)
            .collect();
        d.allocation.sort_unstable();
        d.picket = orders.unserved.first().copied();
        Ok(())
    }

    /// The allocation of every defender outside the teams `keep` marks over the clusters those
    /// teams do not hold (their own, and a part of a split inside a `committed` enclosing net: every
    /// member one its team committed to). With `release_incumbent_reserves`, the reserves of the
    /// kept teams that have not committed are allocated too.
    fn orders_around(
        &self,
        keep: &[bool],
        committed: &[bool],
        release_incumbent_reserves: bool,
        cluster_events: &[ClusterEvent],
        excluded: &[bool],
    ) -> Result<Orders, MissionError> {
        let w = &self.world;
        // Held: the kept teams' clusters, and a part of a split inside a committed net (every
        // member one its team committed to).
        let inside_committed = |c: &TrackedCluster| {
            w.teams.iter().zip(committed).any(|(t, &k)| {
                k && matches!(&t.phase, Phase::Enclosing(e)
                    if c.members.iter().all(|i| e.committed.binary_search(i).is_ok()))
            })
        };
        let held: Vec<ClusterId> = w
            .teams
            .iter()
            .zip(keep)
            .filter(|(_, c)| **c)
            .filter_map(|(t, _)| t.cluster)
            .chain(w.defence.clusters.iter().filter(|c| inside_committed(c)).map(|c| c.id))
            .collect();
        let free_clusters: Vec<TrackedCluster> =
            w.defence.clusters.iter().filter(|c| !held.contains(&c.id)).cloned().collect();
        let mut in_kept = vec![false; w.defenders.len()];
        for ((t, &is_committed), _) in w.teams.iter().zip(committed).zip(keep).filter(|(_, k)| **k) {
            // An incumbent's reserves (its beaters) are the allocation's too when released.
            let reserves: &[usize] =
                if release_incumbent_reserves && !is_committed { &[] } else { &t.reserves };
            for &j in t.members.iter().chain(reserves) {
                in_kept[j] = true;
            }
        }
        let available: Vec<AvailableDefender> = (0..w.defenders.len())
            .filter(|&j| !w.defence.lost[j] && !in_kept[j])
            .map(|j| AvailableDefender { id: j, position_m: w.defenders[j].position_m })
            .collect();
        // A part of the swarm out of sight will need a team when it comes back: the spare
        // defenders are not all given to the clusters in sight (`docs/paper_map.md`, "Closed-loop
        // defence", "Part of the swarm out of sight").
        let out_of_sight = w.defence.part_out_of_sight(excluded);
        Ok(if free_clusters.is_empty() {
            Orders { reserves: available.iter().map(|d| d.id).collect(), ..Orders::default() }
        } else {
            allocate(
                &self.scenario,
                &free_clusters,
                &available,
                &w.defence.allocation,
                cluster_events,
                self.derived.protected_centre_m,
                self.derived.planning_limits.max_accel_mps2(),
                AllocationRules {
                    whole_swarm: held.is_empty() && !out_of_sight,
                    beaters_per_team: w.defence.beaters_per_team(),
                    keep_spares: out_of_sight,
                },
            )?
        })
    }

    /// The geometry of a team designed as `design` (from the teams' geometries when one matches).
    fn geometry_for(&self, design: TeamDesign) -> Result<Option<TeamGeometry>, MissionError> {
        match self.geometries.iter().find(|g| g.design == design) {
            Some(g) => Ok(Some(g.clone())),
            None => TeamGeometry::new(&self.scenario, design),
        }
    }

    /// A new team for `order`, gathering from where its defenders are (its plan follows once its
    /// estimate is known); an order whose design admits no net leaves its defenders in reserve.
    fn form_team(&mut self, order: TeamOrder, events: &mut Vec<Event>) -> Result<(), MissionError> {
        let Some(geometry) = self.geometry_for(order.design)? else { return Ok(()) };
        let t_s = self.world.t_s;
        let id = TeamId(self.world.teams.len());
        let n = geometry.net_size;
        let estimate = self.world.defence.cluster(order.cluster).map_or(self.world.estimate, |c| {
            SwarmEstimate { centre_m: c.centroid_m, velocity_mps: Vec3::ZERO, count: c.members.len() }
        });
        events.push(Event::TeamFormed {
            t_s,
            team: id,
            cluster: order.cluster.0,
            defenders: order.defenders.clone(),
        });
        self.world.teams.push(Team {
            id,
            members: order.defenders[..n].to_vec(),
            slot_of_member: (0..n).collect(),
            reserves: order.defenders[n..].to_vec(),
            plan: None,
            stall: StallMonitor::new(t_s),
            phase: Phase::Gathering(Gathering::holding()),
            net: AttachedNet { state: NetState::None, topology: NetTopology::default() },
            phase_times: PhaseTimes { gathering: Some(t_s), ..PhaseTimes::default() },
            enclosed: Vec::new(),
            cluster: Some(order.cluster),
            design: order.design,
            estimate,
            remesh_pending: false,
            plan_retry_s: 0.0,
            edge_violating: Vec::new(),
            last_centre: None,
        });
        self.geometries.push(geometry);
        self.contacts.push(NetContactResolver::new(NetContactParams::default()));
        Ok(())
    }

    /// Applies the faults due by now: the defender stops and leaves its net. A herding team
    /// re-meshes (a reserve takes the slot, or the members left form the largest admissible
    /// sphere); returns whether a team that had not closed its net lost a defender (it is then
    /// re-allocated at once).
    fn apply_faults(&mut self, events: &mut Vec<Event>) -> Result<bool, MissionError> {
        let t_s = self.world.t_s;
        let half_step_s = 0.5 * self.derived.dt.dt_s();
        let mut before_closing = false;
        for k in 0..self.scenario.config.faults.len() {
            let fault = self.scenario.config.faults[k];
            let d = &mut self.world.defence;
            if d.faults_applied[k] || t_s < fault.at_s - half_step_s {
                continue;
            }
            d.faults_applied[k] = true;
            let j = fault.defender;
            if d.lost[j] {
                continue;
            }
            d.lost[j] = true;
            let team_k = self.world.teams.iter().position(|t| t.is_active() && t.has_defender(j));
            events.push(Event::DefenderLost { t_s, defender: j, team: team_k.map(TeamId) });
            let Some(k) = team_k else { continue };
            let team = &mut self.world.teams[k];
            let slot = team.members.iter().position(|&m| m == j).map(|i| team.slot_of_member[i]);
            team.lose_defender(j);
            match (&team.phase, slot) {
                (Phase::Herding(_), Some(l)) => self.remesh(k, l)?,
                (Phase::Herding(_), None) => {}
                _ => before_closing = true,
            }
        }
        Ok(before_closing)
    }

    /// After herding team `k` lost the holder of slot `l`: the nearest of its reserves, or of the
    /// defenders in no team, takes the slot, and the whole closed net attaches again once it is
    /// there (`Transition::Remeshed`); with none, the net keeps its hole.
    fn remesh(&mut self, k: usize, l: usize) -> Result<(), MissionError> {
        let w = &self.world;
        let team = &w.teams[k];
        let Phase::Herding(h) = &team.phase else { return Ok(()) };
        let goal = h.position_m + h.world_from_body * self.geometries[k].formations.sphere_in_body[l];
        let in_team: Vec<bool> = (0..w.defenders.len())
            .map(|j| w.teams.iter().any(|t| t.is_active() && t.has_defender(j)))
            .collect();
        let distance = |j: usize| w.defenders[j].position_m.distance(goal);
        let nearest =
            |ids: &mut dyn Iterator<Item = usize>| ids.min_by(|&a, &b| distance(a).total_cmp(&distance(b)));
        let reserve = nearest(&mut team.reserves.iter().copied())
            .or_else(|| nearest(&mut (0..w.defenders.len()).filter(|&j| !w.defence.lost[j] && !in_team[j])));
        if let Some(r) = reserve {
            let team = &mut self.world.teams[k];
            team.reserves.retain(|&x| x != r);
            team.members.push(r);
            team.slot_of_member.push(l);
            team.remesh_pending = true;
            return Ok(());
        }
        // No one to take the slot: the net keeps its hole (docs/paper_map.md, "Faults"); re-meshing
        // a closed net in motion would stretch its strings past R̄_sb on the way.
        Ok(())
    }

    /// The defenders' estimate of the swarm; when no attacker is sensed, the last estimate
    /// (propagated at its velocity) stands.
    fn sense(&mut self) {
        let s = &mut self.scratch;
        s.attacker_positions.clear();
        s.attacker_velocities.clear();
        s.attacker_positions.extend(self.world.attackers.iter().map(|a| a.position_m));
        s.attacker_velocities.extend(self.world.attackers.iter().map(|a| a.velocity_mps));
        self.world.perception.sense(&s.attacker_positions, &s.attacker_velocities, &mut s.sensed);
        let est = &mut self.world.estimate;
        match swarm_estimate(&s.sensed) {
            Some(e) => {
                *est = e;
                self.world.swarm_sensed = true;
            }
            None => est.centre_m += self.derived.dt.dt_s() * est.velocity_mps,
        }
    }

    /// Every team's guard and transition, its formation's command, and its members' references;
    /// team reserves hold their start at rest, the defenders in no team picket the most urgent
    /// unserved cluster (or hold their start), lost defenders get no reference.
    fn decide_and_steer(&mut self, events: &mut Vec<Event>) {
        let Mission { scenario, world, derived, scratch, geometries, .. } = self;
        let World { teams, defenders, attackers, t_s, metrics, defence, fates, .. } = world;
        let refs = &mut scratch.references;
        refs.resize(defenders.len(), Reference::default());
        scratch.uses_enclosing_pd.clear();
        scratch.uses_enclosing_pd.resize(defenders.len(), false);
        let mut in_team = vec![false; defenders.len()];
        let held = held_attackers(teams, fates);
        let herding_goals: Vec<Vec3> = teams
            .iter()
            .filter(|t| t.is_active())
            .filter_map(|t| match &t.phase {
                Phase::Herding(h) => Some(h.goal_m),
                _ => None,
            })
            .collect();
        let single_team = teams.len() == 1;
        let mut evasion_seen = false;
        // A threat nobody else can take: a herding net guards P (docs/paper_map.md, "Guarding").
        let guard = guarding_team(teams, geometries, defence, fates, derived.protected_centre_m);
        let guarding = guard.zip(defence.picket).map(|((k, _), cluster)| (teams[k].id, cluster));
        if guarding != defence.guarding {
            if let Some((team, cluster)) = guarding {
                events.push(Event::Guarding { t_s: *t_s, team, cluster: cluster.0 });
            }
            defence.guarding = guarding;
        }
        for (k, (team, geometry)) in teams.iter_mut().zip(geometries.iter()).enumerate() {
            if !team.is_active() {
                continue;
            }
            team_sensed(&scratch.sensed, team_targets(team, defence), fates, &mut scratch.cluster_sensed);
            let ctx = PhaseContext {
                scenario,
                derived,
                geometry,
                t_s: *t_s,
                estimate: team.estimate,
                defenders,
                attackers,
                cluster_sensed: &scratch.cluster_sensed,
                held: &held,
                herding_goal_m: if single_team || !matches!(team.phase, Phase::Enclosing(_)) {
                    derived.safe_centre_m
                } else {
                    herding_goal_apart_m(
                        derived.safe_centre_m,
                        scenario.config.safe_area.radius_m
                            - geometry.rho_sn_m
                            - scenario.config.stringnet.tracking_error_m,
                        &herding_goals,
                    )
                },
                guard_point_m: guard.filter(|(g, _)| *g == k).map(|(_, p)| p),
            };
            // Evidence that the swarm evades (`docs/paper_map.md`, "Beaters"): seeking stalls while
            // its cluster recedes, or the cluster recedes out of its reach, or a close test fails.
            if let Some(warning) = phases::watch_progress(team, &ctx) {
                metrics.warnings += 1;
                events.push(warning);
                evasion_seen |= matches!(&team.phase, Phase::Seeking(s) if s.recedes(&team.estimate));
            }
            evasion_seen |= matches!(&team.phase, Phase::Seeking(s) if s.evaded(*t_s));
            evasion_seen |= single_team && matches!(&team.phase, Phase::Seeking(s) if s.evaded_near(*t_s));
            if let Some(transition) = phases::guard(team, &ctx) {
                evasion_seen |= transition == Transition::Reopen;
                phases::apply(team, transition, &ctx, events);
            }
            phases::steer(team, &ctx);
            phases::write_references(team, &ctx, &mut scratch.slots, refs);
            let enclosing = matches!(team.phase, Phase::Enclosing(_));
            for &j in &team.members {
                scratch.uses_enclosing_pd[j] = enclosing;
                in_team[j] = true;
            }
            // Once the team keeps beaters, every reserve beats (also one left over from the
            // admissible subset) while the net is still to close on its cluster; otherwise, and
            // once the team herds, reserves wait where they started.
            let beating = team.design.beaters > 0 && !matches!(team.phase, Phase::Herding(_));
            let axis = beating.then(|| {
                team.opening_axis().unwrap_or_else(|| {
                    // Before its first plan: the net will face the cluster from `P`'s side.
                    (team.estimate.centre_m - derived.protected_centre_m).normalize_or(Vec3::X)
                })
            });
            for (k, &j) in team.reserves.iter().enumerate() {
                in_team[j] = true;
                refs[j] = if let Some(axis) = axis {
                    let station_m = beater_point_m(
                        team.estimate.centre_m,
                        axis,
                        geometry.rho_sn_m,
                        geometry.design.swarm_radius_m,
                        k,
                        team.reserves.len(),
                    );
                    beater_reference(
                        station_m,
                        defenders[j].position_m,
                        team.estimate.velocity_mps,
                        scenario.defender_limits.max_speed_mps(),
                    )
                } else {
                    let start = Vec3::from_array(scenario.config.defenders.positions_m[j]);
                    Reference { position_m: start, velocity_mps: Vec3::ZERO, accel_mps2: Vec3::ZERO }
                };
            }
        }
        if evasion_seen {
            defence.note_evasion();
        }
        let free: Vec<usize> = (0..defenders.len()).filter(|&j| !in_team[j] && !defence.lost[j]).collect();
        let picket = defence.picket.and_then(|c| defence.cluster(c));
        for (k, &j) in free.iter().enumerate() {
            let position_m = match picket {
                Some(c) => picket_point_m(
                    c.centroid_m,
                    derived.protected_centre_m,
                    scenario.config.protected_area.radius_m,
                    k,
                    free.len(),
                ),
                None => Vec3::from_array(scenario.config.defenders.positions_m[j]),
            };
            refs[j] = Reference { position_m, velocity_mps: Vec3::ZERO, accel_mps2: Vec3::ZERO };
        }
    }

    /// Defender inputs: the tracker (or the enclosing PD) toward each reference, with
    /// defender–defender avoidance.
    fn defender_commands(&mut self) {
        let positions = &mut self.scratch.defender_positions;
        let velocities = &mut self.scratch.defender_velocities;
        positions.clear();
        velocities.clear();
        positions.extend(self.world.defenders.iter().map(|d| d.position_m));
        velocities.extend(self.world.defenders.iter().map(|d| d.velocity_mps));
        // Every pair once, summed per defender in id order: equal to the per-defender sum bit for bit.
        let avoidance = self.scratch.pairwise.avoidance(positions, velocities, &self.derived.avoidance);
        for (j, ((d, r), avoid)) in self
            .world
            .defenders
            .iter()
            .zip(&self.scratch.references)
            .zip(avoidance.iter().copied())
            .enumerate()
        {
            self.world.defender_inputs_mps2[j] = if self.scratch.uses_enclosing_pd[j] {
                self.derived.enclosing_pd.command(d.position_m, d.velocity_mps, r, avoid)
            } else {
                self.derived.tracker.command(d.position_m, d.velocity_mps, r, avoid)
            };
        }
        for (u, _) in
            self.world.defender_inputs_mps2.iter_mut().zip(&self.world.defence.lost).filter(|(_, l)| **l)
        {
            *u = Vec3::ZERO;
        }
        if let Some(commands) = &self.defender_override {
            for (u, c) in self.world.defender_inputs_mps2.iter_mut().zip(commands) {
                *u = *c;
            }
        }
    }

    /// Attacker inputs from the policy, which sees only what attackers sense; between the policy's
    /// decisions ([`AttackerPolicy::decision_period_s`]) the last inputs are held.
    fn attacker_commands(&mut self) {
        let steps_per_decision = (self.policy.decision_period_s() / self.derived.dt.dt_s()).round().max(1.0);
        if !self.world.steps.is_multiple_of(steps_per_decision as u64) {
            return;
        }
        let s = &mut self.scratch;
        s.attacker_positions.clear();
        s.attacker_velocities.clear();
        s.attacker_positions.extend(self.world.attackers.iter().map(|a| a.position_m));
        s.attacker_velocities.extend(self.world.attackers.iter().map(|a| a.velocity_mps));
        s.net_faces.clear();
        s.net_faces.extend(self.world.teams.iter().flat_map(|t| t.net.topology.faces.iter().copied()));
        let view = AttackerView {
            positions_m: &s.attacker_positions,
            velocities_mps: &s.attacker_velocities,
            defender_positions_m: &s.defender_positions,
            defender_velocities_mps: &s.defender_velocities,
            net_faces: &s.net_faces,
            protected_centre_m: self.derived.protected_centre_m,
            herding_started: self.world.teams.iter().any(|t| matches!(t.phase, Phase::Herding(_))),
            time_s: self.world.t_s,
        };
        self.policy.commands(&view, &mut self.world.attacker_inputs_mps2);
    }

    /// Every agent and the virtual body advance one step (RK4, input held); the clock advances once.
    fn integrate(&mut self) {
        let dt = self.derived.dt;
        let s = &mut self.scratch;
        s.net_corners.before_m.clear();
        s.net_corners.before_m.extend(self.world.defenders.iter().map(|d| d.position_m));
        s.attackers_before.clear();
        s.attackers_before.extend(self.world.attackers.iter().map(|a| a.position_m));
        let (dl, al) = (self.scenario.defender_limits, self.scenario.attacker_limits);
        // The inputs stay as commanded (so the run's record shows what the controllers asked for);
        // `AgentState::step` applies them through Ω_ū as a last guard.
        for (d, u) in self.world.defenders.iter_mut().zip(&self.world.defender_inputs_mps2) {
            d.step(*u, &dl, dt);
        }
        for (a, u) in self.world.attackers.iter_mut().zip(&self.world.attacker_inputs_mps2) {
            a.step(*u, &al, dt);
        }
        let cd = self.scenario.config.drag_coeff;
        for team in &mut self.world.teams {
            phases::integrate(&mut team.phase, cd, dt);
        }
        // A whole number of steps, rounded to the nanosecond so that it prints as the decimal it is.
        self.world.t_s = ((self.world.steps + 1) as f64 * dt.dt_s() * 1e9).round() / 1e9;
        self.world.steps += 1;
    }

    /// Attached nets are impenetrable: attackers are stopped at each team's net in the faces'
    /// moving frame.
    fn resolve_net_contacts(&mut self, events: &mut Vec<Event>) {
        let s = &mut self.scratch;
        let corners = &mut s.net_corners;
        corners.after_m.clear();
        corners.velocities_after_mps.clear();
        corners.after_m.extend(self.world.defenders.iter().map(|d| d.position_m));
        corners.velocities_after_mps.extend(self.world.defenders.iter().map(|d| d.velocity_mps));
        let mut contacts_anywhere = false;
        for (team, resolver) in self.world.teams.iter().zip(&mut self.contacts) {
            if team.net.state == NetState::None {
                continue;
            }
            s.attacker_positions.clear();
            s.attacker_velocities.clear();
            s.attacker_positions.extend(self.world.attackers.iter().map(|a| a.position_m));
            s.attacker_velocities.extend(self.world.attackers.iter().map(|a| a.velocity_mps));
            let net = s.net_corners.net(&team.net.topology.faces);
            s.contacts.clear();
            let summary = resolver.resolve(
                &net,
                &s.attackers_before,
                &mut s.attacker_positions,
                &mut s.attacker_velocities,
                &mut s.contacts,
            );
            if summary.contacts == 0 {
                continue;
            }
            contacts_anywhere = true;
            for (a, (p, v)) in
                self.world.attackers.iter_mut().zip(s.attacker_positions.iter().zip(&s.attacker_velocities))
            {
                a.position_m = *p;
                a.velocity_mps = *v;
            }
            self.world.metrics.net_contact_steps += summary.contacts as u64;
            let t_s = self.world.t_s;
            for c in s.contacts.iter().filter(|c| c.onset) {
                self.world.metrics.net_contacts += 1;
                events.push(Event::Contact { t_s, team: team.id, attacker: c.attacker, face: c.face });
            }
            warn_unresolved(&mut self.world.metrics, events, t_s, summary.unresolved);
        }
        if contacts_anywhere && self.world.teams.iter().filter(|t| t.net.state != NetState::None).count() > 1
        {
            self.holders_have_the_last_word(events);
        }
    }

    /// Where two teams' nets meet (several herding teams in `S`: nets stop attackers, not each
    /// other), a contact with one net can push an attacker that another net holds out through
    /// its holder's face. So, on a step with contacts and several nets, each herding team's
    /// closed net resolves the motion of the attackers it holds once more, last: a held attacker
    /// never leaves its net, and the other net's face passes over it (`docs/paper_map.md`,
    /// "Contacts keep the state consistent"). These second contacts are counted in
    /// `net_contact_steps`; they start no contact episode.
    fn holders_have_the_last_word(&mut self, events: &mut Vec<Event>) {
        let s = &mut self.scratch;
        let mut resolver = NetContactResolver::new(NetContactParams::default());
        for team in &self.world.teams {
            if team.net.state != NetState::Closed
                || !matches!(team.phase, Phase::Herding(_))
                || team.enclosed.is_empty()
            {
                continue;
            }
            s.attacker_positions.clear();
            s.attacker_velocities.clear();
            s.held_before.clear();
            for &i in &team.enclosed {
                s.attacker_positions.push(self.world.attackers[i].position_m);
                s.attacker_velocities.push(self.world.attackers[i].velocity_mps);
                s.held_before.push(s.attackers_before[i]);
            }
            let net = s.net_corners.net(&team.net.topology.faces);
            s.contacts.clear();
            let summary = resolver.resolve(
                &net,
                &s.held_before,
                &mut s.attacker_positions,
                &mut s.attacker_velocities,
                &mut s.contacts,
            );
            for (k, &i) in team.enclosed.iter().enumerate() {
                self.world.attackers[i].position_m = s.attacker_positions[k];
                self.world.attackers[i].velocity_mps = s.attacker_velocities[k];
            }
            self.world.metrics.net_contact_steps += summary.contacts as u64;
            warn_unresolved(&mut self.world.metrics, events, self.world.t_s, summary.unresolved);
        }
    }

    /// A closed net with a hole (fewer faces than its closed net: a defender lost, no reserve in
    /// its slot yet) holds only the attackers still inside its faces; each one out is `released`
    /// (`escaped_net`) and free again (`docs/paper_map.md`, "Faults").
    fn release_escaped(&mut self, events: &mut Vec<Event>) {
        let w = &mut self.world;
        // The defenders' positions at the step's end, as the contacts used them.
        let corners_m = &self.scratch.net_corners.after_m;
        for (team, geometry) in w.teams.iter_mut().zip(&self.geometries) {
            let holed = team.net.state == NetState::Closed
                && team.net.topology.faces.len() < geometry.formations.closed_net.faces.len();
            if !holed || team.enclosed.is_empty() {
                continue;
            }
            for attacker in team.release_escaped(corners_m, &w.attackers) {
                events.push(Event::Released {
                    t_s: w.t_s,
                    team: team.id,
                    attacker,
                    reason: outcome::ReleaseReason::EscapedNet,
                });
            }
        }
    }

    /// Condition 1 on every attached edge of every team: a violation is an event, never silent.
    fn check_condition_1(&mut self, events: &mut Vec<Event>) {
        let limit = self.scenario.config.stringnet.max_edge_m;
        let defenders = &self.world.defenders;
        let mut longest_sq: f64 = 0.0;
        let length_sq =
            |e: &[usize; 2]| defenders[e[0]].position_m.distance_squared(defenders[e[1]].position_m);
        for team in &mut self.world.teams {
            let edges = &team.net.topology.edges;
            let violating = &mut team.edge_violating;
            violating.resize(edges.len(), false);
            let team_longest_sq = edges.iter().map(length_sq).fold(0.0, f64::max);
            longest_sq = longest_sq.max(team_longest_sq);
            // No edge at the limit now and none flagged: nothing starts or ends (the fold skips
            // NaN lengths, which are not at the limit below either).
            if team_longest_sq < limit * limit && !violating.contains(&true) {
                continue;
            }
            for (k, e) in edges.iter().enumerate() {
                let length_sq = length_sq(e);
                let now = length_sq >= limit * limit;
                if now && !violating[k] {
                    self.world.metrics.edge_violations += 1;
                    events.push(Event::EdgeViolation {
                        t_s: self.world.t_s,
                        team: team.id,
                        edge: *e,
                        length_m: length_sq.sqrt(),
                    });
                }
                violating[k] = now;
            }
        }
        let m = &mut self.world.metrics;
        m.max_attached_edge_m = m.max_attached_edge_m.max(longest_sq.sqrt());
    }

    fn update_metrics(&mut self) {
        let m = &mut self.world.metrics;
        let (p, rho_p) = (self.derived.protected_centre_m, self.scenario.config.protected_area.radius_m);
        // Square roots, and subtracting ρ_P, are monotone in floating point: the extreme of the
        // squares, then one root, is the extreme of the roots bit for bit (NaNs skipped by
        // `f64::min`/`max` either way).
        let closest_sq = self
            .world
            .attackers
            .iter()
            .map(|a| a.position_m.distance_squared(p))
            .fold(f64::INFINITY, f64::min);
        if !self.world.attackers.is_empty() {
            m.min_attacker_gap_to_p_m = m.min_attacker_gap_to_p_m.min(closest_sq.sqrt() - rho_p);
        }
        m.max_attacker_speed_mps = m
            .max_attacker_speed_mps
            .max(root_of_largest(self.world.attackers.iter().map(|a| a.velocity_mps.length_squared())));
        m.max_attacker_input_mps2 = m
            .max_attacker_input_mps2
            .max(root_of_largest(self.world.attacker_inputs_mps2.iter().map(|u| u.length_squared())));
        m.max_defender_input_mps2 = m
            .max_defender_input_mps2
            .max(root_of_largest(self.world.defender_inputs_mps2.iter().map(|u| u.length_squared())));
        m.max_defender_speed_mps = m
            .max_defender_speed_mps
            .max(root_of_largest(self.world.defenders.iter().map(|a| a.velocity_mps.length_squared())));
        // The closest pair so far bounds the sweep.
        let positions = &mut self.scratch.defender_positions;
        positions.clear();
        positions.extend(self.world.defenders.iter().map(|d| d.position_m));
        let bound_sq = m.min_defender_separation_m * m.min_defender_separation_m;
        m.min_defender_separation_m =
            self.scratch.pairwise.closest_pair_sq(positions, bound_sq, &self.derived.avoidance).sqrt();
    }

    /// Runs to the end, calling `observe` after every step; returns the outcome.
    pub fn run(&mut self, mut observe: impl FnMut(&Mission, &StepReport)) -> Outcome {
        loop {
            // A world that has already ended (a checkpoint edited to hold an outcome) steps no more.
            if let Some(outcome) = self.world.outcome {
                return outcome;
            }
            let report = self.step();
            observe(self, &report);
            if let Some(outcome) = report.finished {
                return outcome;
            }
        }
    }
}

/// The herding team that guards `P` (`docs/paper_map.md`, "Guarding"), with its guard point: when
/// a cluster is unserved (`DefenceState::picket`) and no defender is left to picket it (every one
/// not lost is in a team), the herding team nearest its guard point among those whose net holds
/// an attacker not yet herded (a team whose attackers are all in `S` stays there).
fn guarding_team(
    teams: &[Team],
    geometries: &[TeamGeometry],
    defence: &DefenceState,
    fates: &[AttackerFate],
    protected_centre_m: Vec3,
) -> Option<(usize, Vec3)> {
    let threat = defence.picket.and_then(|c| defence.cluster(c))?;
    let mut in_team = defence.lost.clone();
    for t in teams.iter().filter(|t| t.is_active()) {
        for j in t.defenders() {
            in_team[j] = true;
        }
    }
    if in_team.contains(&false) {
        // A defender is left to picket it.
        return None;
    }
    teams
        .iter()
        .zip(geometries)
        .enumerate()
        .filter_map(|(k, (t, g))| match &t.phase {
            Phase::Herding(h)
                if t.is_active() && t.enclosed.iter().any(|&i| fates[i].fate == outcome::Fate::Free) =>
            {
                let point = guard_point_m(threat.centroid_m, protected_centre_m, g.herding_keep_out_m);
                Some((k, point, h.position_m.distance(point)))
            }
            _ => None,
        })
        .min_by(|a, b| a.2.total_cmp(&b.2))
        .map(|(k, point, _)| (k, point))
}

/// A `warning` for `unresolved` net contacts of one step (none when 0), counted in `metrics`.
/// `sqrt(max squares)`: the largest of their square roots, bit for bit (the root is monotone);
/// NaN when there is none (or only NaNs), which `f64::max` then skips.
fn root_of_largest(squares: impl Iterator<Item = f64>) -> f64 {
    squares.fold(f64::NEG_INFINITY, f64::max).sqrt()
}

fn warn_unresolved(metrics: &mut Metrics, events: &mut Vec<Event>, t_s: f64, unresolved: usize) {
    if unresolved > 0 {
        metrics.warnings += 1;
        events.push(Event::Warning {
            t_s,
            message: format!("{unresolved} net contacts could not be resolved"),
        });
    }
}
