//! The herding mission: the step pipeline (sense → decide → control → integrate → constrain →
//! observe) and the run loop that ends with a typed termination reason.
//!
//! Every agent decides from the same snapshot, then all move (RVO2's doStep). A phase transition
//! happens at a step boundary and re-plans once. Each phase's behaviour lives in
//! [`crate::phases`]; every piece of evolving state lives in [`World`]; what is derived once from
//! the scenario lives in [`Derived`].

use crate::agent::AgentState;
use crate::attackers::{AttackerPolicy, AttackerView};
use crate::derived::Derived;
use crate::net_contact::{ContactEvent, NetContactParams, NetContactResolver, NetStep};
use crate::pairwise::PairwiseScratch;
use crate::perception::{Perception, SensedAttacker, SensingZone, SwarmEstimate, swarm_estimate};
use crate::phases::stall::StallMonitor;
use crate::phases::{self, Gathering, Phase, PhaseContext, PhaseName, SlotScratch};
use crate::scenario::Scenario;
use crate::team::{PhaseTimes, Team, TeamId};
use crate::tracking::Reference;
use crate::world::{AttachedNet, Metrics, NetState, World};
use stringnet_math::Vec3;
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
    defenders_before: Vec<Vec3>,
    attackers_before: Vec<Vec3>,
    sensed: Vec<SensedAttacker>,
    contacts: Vec<ContactEvent>,
    net_faces: Vec<[usize; 3]>,
    pairwise: PairwiseScratch,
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
        let n_team = derived.team_size;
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
            fates: (0..attackers_n).map(AttackerFate::free).collect(),
            perception,
            swarm_sensed: estimate.is_some(),
            estimate: estimate.unwrap_or(SwarmEstimate {
                centre_m: derived.protected_centre_m,
                velocity_mps: Vec3::ZERO,
                spread_m: 0.0,
                count: 0,
            }),
            metrics: Metrics::default(),
        };
        let mut mission = Mission::with_world(scenario, derived, world)?;
        mission.scratch = scratch;
        mission.plan_teams_if_sensed()?;
        Ok(mission)
    }

    /// Plans the gathering of every team that has no plan yet, once the swarm is sensed (at t = 0
    /// or later): the members fly from where they hold, at rest.
    fn plan_teams_if_sensed(&mut self) -> Result<(), MissionError> {
        if !self.world.swarm_sensed {
            return Ok(());
        }
        let (scenario, derived, w) = (&self.scenario, &self.derived, &mut self.world);
        for team in w.teams.iter_mut().filter(|t| t.plan.is_none()) {
            let starts: Vec<Vec3> = team.members.iter().map(|&j| w.defenders[j].position_m).collect();
            let plan = derived.plan_gathering(scenario, &starts, w.estimate.centre_m)?;
            team.phase = Phase::Gathering(Gathering::new(&starts, &plan, &derived.planning_limits, w.t_s)?);
            team.slot_of_member = plan.slot_of_defender.clone();
            team.stall = StallMonitor::new(w.t_s);
            w.gathering_infeasible |= !plan.feasible;
            team.plan = Some(plan);
        }
        Ok(())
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
        let sizes_fit = world.defenders.len() == n_d
            && world.attackers.len() == n_a
            && world.fates.len() == n_a
            && world.defender_inputs_mps2.len() == n_d
            && world.attacker_inputs_mps2.len() == n_a
            && world.teams.iter().all(|t| {
                let n_slots = derived.formations.n;
                let topology = &t.net.topology;
                t.members.iter().chain(&t.reserves).all(|&j| j < n_d)
                    && t.members.len() == n_slots
                    && t.slot_of_member.len() == n_slots
                    && t.slot_of_member.iter().all(|&l| l < n_slots)
                    && t.enclosed.iter().all(|&i| i < n_a)
                    && topology
                        .edges
                        .iter()
                        .flatten()
                        .chain(topology.faces.iter().flatten())
                        .all(|&j| j < n_d)
                    && t.plan.as_ref().is_none_or(|p| p.goals_m.len() == n_slots)
            });
        if !sizes_fit {
            return Err(MissionError::Checkpoint(String::from(
                "agent counts, team slots or net corners differ from the scenario's",
            )));
        }
        Ok(Mission {
            policy: scenario.attacker_model.build(scenario.attacker_limits, &starts),
            contacts: vec![NetContactResolver::new(NetContactParams::default()); world.teams.len()],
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

    /// The mission's phase: the least advanced phase of any team (what `trajectory.csv` writes).
    pub fn phase_name(&self) -> PhaseName {
        self.world.teams.iter().map(|t| t.phase.name()).min().unwrap_or(PhaseName::Done)
    }

    /// One step of the pipeline; see the module docs. Returns what happened.
    pub fn step(&mut self) -> StepReport {
        let mut report = StepReport::default();
        if self.world.teams.iter().all(|t| t.phase == Phase::Done) {
            return report;
        }
        // 1. Sense: the defenders' estimate of the swarm from the frozen snapshot.
        self.sense();
        if let Err(e) = self.plan_teams_if_sensed() {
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
        // 6. Observe.
        self.update_metrics();
        outcome::update_fates(&mut self.world, &self.scenario, &self.derived);
        if let Some(outcome) = outcome::termination(&self.world, &self.scenario) {
            let t_s = self.world.t_s;
            report.events.push(Event::Finished { t_s, outcome });
            report.finished = Some(outcome);
            for team in &mut self.world.teams {
                team.last_centre = Some(phases::centre(team));
                team.phase = Phase::Done;
                team.phase_times.enter(PhaseName::Done, t_s);
            }
        }
        report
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

    /// Every team's guard and transition, its formation's command, and its members' references
    /// (reserves hold their start at rest).
    fn decide_and_steer(&mut self, events: &mut Vec<Event>) {
        let Mission { scenario, world, derived, scratch, .. } = self;
        let World { teams, defenders, attackers, estimate, t_s, metrics, .. } = world;
        let ctx = PhaseContext { scenario, derived, t_s: *t_s, estimate: *estimate, defenders, attackers };
        let refs = &mut scratch.references;
        refs.resize(defenders.len(), Reference::default());
        scratch.uses_enclosing_pd.clear();
        scratch.uses_enclosing_pd.resize(defenders.len(), false);
        for team in teams.iter_mut() {
            if let Some(warning) = phases::watch_progress(team, &ctx) {
                metrics.warnings += 1;
                events.push(warning);
            }
            if let Some(transition) = phases::guard(team, &ctx) {
                phases::apply(team, transition, &ctx, events);
            }
            phases::steer(team, &ctx);
            phases::write_references(team, &ctx, &mut scratch.slots, refs);
            let enclosing = matches!(team.phase, Phase::Enclosing(_));
            for &j in &team.members {
                scratch.uses_enclosing_pd[j] = enclosing;
            }
            for &j in &team.reserves {
                let start = Vec3::from_array(scenario.config.defenders.positions_m[j]);
                refs[j] = Reference { position_m: start, velocity_mps: Vec3::ZERO, accel_mps2: Vec3::ZERO };
            }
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
        if let Some(commands) = &self.defender_override {
            for (u, c) in self.world.defender_inputs_mps2.iter_mut().zip(commands) {
                *u = *c;
            }
        }
    }

    /// Attacker inputs from the policy, which sees only what attackers sense.
    fn attacker_commands(&mut self) {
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
        s.defenders_before.clear();
        s.defenders_before.extend(self.world.defenders.iter().map(|d| d.position_m));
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
        s.defender_positions.clear();
        s.defender_velocities.clear();
        s.defender_positions.extend(self.world.defenders.iter().map(|d| d.position_m));
        s.defender_velocities.extend(self.world.defenders.iter().map(|d| d.velocity_mps));
        for (team, resolver) in self.world.teams.iter().zip(&mut self.contacts) {
            if team.net.state == NetState::None {
                continue;
            }
            s.attacker_positions.clear();
            s.attacker_velocities.clear();
            s.attacker_positions.extend(self.world.attackers.iter().map(|a| a.position_m));
            s.attacker_velocities.extend(self.world.attackers.iter().map(|a| a.velocity_mps));
            let net = NetStep {
                corners_before_m: &s.defenders_before,
                corners_after_m: &s.defender_positions,
                corner_velocities_after_mps: &s.defender_velocities,
                faces: &team.net.topology.faces,
            };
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
            if summary.unresolved > 0 {
                self.world.metrics.warnings += 1;
                events.push(Event::Warning {
                    t_s,
                    message: format!("{} net contacts could not be resolved", summary.unresolved),
                });
            }
        }
    }

    /// Condition 1 on every attached edge of every team: a violation is an event, never silent.
    fn check_condition_1(&mut self, events: &mut Vec<Event>) {
        let limit = self.scenario.config.stringnet.max_edge_m;
        let defenders = &self.world.defenders;
        let mut longest_sq: f64 = 0.0;
        for team in &mut self.world.teams {
            let edges = &team.net.topology.edges;
            let violating = &mut team.edge_violating;
            violating.resize(edges.len(), false);
            for (k, e) in edges.iter().enumerate() {
                let length_sq = defenders[e[0]].position_m.distance_squared(defenders[e[1]].position_m);
                longest_sq = longest_sq.max(length_sq);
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
        for a in &self.world.attackers {
            m.min_attacker_gap_to_p_m = m.min_attacker_gap_to_p_m.min(a.position_m.distance(p) - rho_p);
            m.max_attacker_speed_mps = m.max_attacker_speed_mps.max(a.velocity_mps.length());
        }
        for u in &self.world.attacker_inputs_mps2 {
            m.max_attacker_input_mps2 = m.max_attacker_input_mps2.max(u.length());
        }
        for u in &self.world.defender_inputs_mps2 {
            m.max_defender_input_mps2 = m.max_defender_input_mps2.max(u.length());
        }
        for a in &self.world.defenders {
            m.max_defender_speed_mps = m.max_defender_speed_mps.max(a.velocity_mps.length());
        }
        // The closest pair so far bounds the search (the grid's radius above the brute-force size).
        let positions = &mut self.scratch.defender_positions;
        positions.clear();
        positions.extend(self.world.defenders.iter().map(|d| d.position_m));
        let bound_sq = m.min_defender_separation_m * m.min_defender_separation_m;
        m.min_defender_separation_m = self.scratch.pairwise.closest_pair_sq(positions, bound_sq).sqrt();
    }

    /// Runs to the end, calling `observe` after every step; returns the outcome.
    pub fn run(&mut self, mut observe: impl FnMut(&Mission, &StepReport)) -> Outcome {
        loop {
            let report = self.step();
            observe(self, &report);
            if let Some(outcome) = report.finished {
                return outcome;
            }
        }
    }
}
