//! The herding mission: the step pipeline (sense → decide → control → integrate → constrain →
//! observe) and the run loop that ends with a typed termination reason.
//!
//! Every agent decides from the same snapshot, then all move (RVO2's doStep). A phase transition
//! happens at a step boundary and re-plans once.

use crate::agent::AgentState;
use crate::attackers::{AttackerPolicy, AttackerView};
use crate::net_contact::{ContactEvent, NetContactParams, NetContactResolver, NetStep};
use crate::perception::{Perception, SensedAttacker, SensingZone, SwarmEstimate, swarm_estimate};
use crate::phases::{
    Enclosing, Gathering, Herding, Phase, PhaseName, closing_tolerance_m, herding_accel, ratchet_centre,
    smoothstep,
};
use crate::scenario::Scenario;
use crate::tracking::{EnclosingPd, FiniteTimeTracker, Reference, StraightLineReference};
use crate::virtual_body::{
    AttitudeGains, SeekTranslationGains, VirtualBody, seek_attitude_accel, seek_translation_accel,
};
use crate::world::{AttachedNet, Metrics, NetState, World};
use stringnet_math::avoidance::{AvoidanceParams, avoidance_accel_against_all};
use stringnet_math::dynamics::{TimeStep, drag_accel, rk4_step};
use stringnet_math::formation::{FormationError, Formations, formations};
use stringnet_math::gathering::{
    GatheringError, GatheringPlan, GatheringProblem, GatheringSettings, plan_gathering,
};
use stringnet_math::geometry::point_inside_closed_net;
use stringnet_math::mesh::NetTopology;
use stringnet_math::param::ParamError;
use stringnet_math::{Quat, Vec3};

/// Why a run ended (SPEC "The four phases", 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Every attacker was enclosed at closure and every one is inside `S`.
    Herded,
    /// The enclosed attackers are inside `S`, but some attacker was outside the net at closure.
    NotAllEnclosed,
    /// An attacker entered `P`.
    Breached,
    /// `t_max` was reached.
    Timeout,
    /// Some state stopped being finite.
    NonFinite,
}

impl Outcome {
    /// The outcome as written in `summary.json`.
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Herded => "herded",
            Outcome::NotAllEnclosed => "not_all_enclosed",
            Outcome::Breached => "breached",
            Outcome::Timeout => "timeout",
            Outcome::NonFinite => "non_finite",
        }
    }
}

/// Something that happened during a step.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Event {
    /// A phase began.
    PhaseChanged {
        /// Time [s].
        t_s: f64,
        /// The phase that ended.
        from: PhaseName,
        /// The phase that began.
        to: PhaseName,
    },
    /// A net was attached (open after gathering, closed at the end of enclosing).
    NetAttached {
        /// Time [s].
        t_s: f64,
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
    },
    /// An attacker came into contact with the attached net (start of a contact episode).
    Contact {
        /// Time [s].
        t_s: f64,
        /// Attacker id.
        attacker: usize,
        /// Face index in the attached net.
        face: usize,
    },
    /// Condition 1 violated: an attached edge became at least R̄_sb long.
    EdgeViolation {
        /// Time [s].
        t_s: f64,
        /// The edge by defender ids.
        edge: [usize; 2],
        /// Its length [m].
        length_m: f64,
    },
    /// An attacker was outside the closed net at the moment it closed.
    NotEnclosedAtClosure {
        /// Time [s].
        t_s: f64,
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
    /// No attacker is inside the defenders' sensing zone at the start.
    #[error("no attacker is inside the defenders' sensing zone (defenders.sensing_radius_m) at t = 0")]
    NothingSensed,
}

/// Quantities derived once from the scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Derived {
    /// The three formations and their nets at ρ_sn (plane at the simulation `k_pl`).
    pub formations: Formations,
    /// The gathering plan made at t = 0 (its assignment is kept through every phase).
    pub plan: GatheringPlan,
    /// The closing tolerance b_close [m].
    pub closing_tolerance_m: f64,
    /// Longest sphere edge L_max [m].
    pub longest_sphere_edge_m: f64,
    /// Whether no gathering centre gave the lead ΔT_g.
    pub gathering_infeasible: bool,
}

/// The formation's centre as written in `trajectory.csv` (role `centre`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CentreState {
    /// Position [m; world].
    pub position_m: Vec3,
    /// Velocity [m/s; world].
    pub velocity_mps: Vec3,
    /// Commanded acceleration [m/s²; world].
    pub accel_cmd_mps2: Vec3,
    /// Attitude `world_from_body`.
    pub world_from_body: Quat,
}

/// Buffers reused every step (rebuildable at any time; not part of the state).
#[derive(Debug, Clone, Default)]
struct Scratch {
    references: Vec<Reference>,
    slots_in_body: Vec<Vec3>,
    slots_behind_in_body: Vec<Vec3>,
    defender_positions: Vec<Vec3>,
    defender_velocities: Vec<Vec3>,
    attacker_positions: Vec<Vec3>,
    attacker_velocities: Vec<Vec3>,
    defenders_before: Vec<Vec3>,
    attackers_before: Vec<Vec3>,
    sensed: Vec<SensedAttacker>,
    contacts: Vec<ContactEvent>,
    edge_violating: Vec<bool>,
    seek_cmd: (Vec3, Vec3),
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
    perception: Perception,
    tracker: FiniteTimeTracker,
    enclosing_pd: EnclosingPd,
    avoidance: AvoidanceParams,
    seek_translation: SeekTranslationGains,
    seek_attitude: AttitudeGains,
    contacts: NetContactResolver,
    protected_centre_m: Vec3,
    dt: TimeStep,
    last_estimate: SwarmEstimate,
    last_centre: Option<CentreState>,
    /// Learner hook (Python bindings): replaces the defence's commands when set.
    defender_override: Option<Vec<Vec3>>,
    scratch: Scratch,
}

impl Mission {
    /// Sets up the run: formations at ρ_sn, the gathering plan at t = 0 from the sensed swarm,
    /// and every agent at rest at its start.
    pub fn new(scenario: Scenario) -> Result<Mission, MissionError> {
        let cfg = &scenario.config;
        let n_d = scenario.n_defenders();
        let rho_sn = scenario.rho_sn_m;
        let unit = formations(n_d, rho_sn, 1.0)?;
        let k_pl =
            (cfg.stringnet.max_edge_m - cfg.stringnet.plane_edge_margin_m) / unit.hemisphere_max_edge_m();
        let formations = unit.with_k_pl(k_pl)?;
        let longest_sphere_edge_m = formations.sphere_max_edge_m();
        let closing_tolerance_m = closing_tolerance_m(
            cfg.stringnet.tracking_error_m,
            cfg.stringnet.max_edge_m,
            longest_sphere_edge_m,
        );
        let protected_centre_m = Vec3::from_array(cfg.protected_area.centre_m);

        let defenders: Vec<AgentState> =
            cfg.defenders.positions_m.iter().map(|p| AgentState::at_rest(Vec3::from_array(*p))).collect();
        let attackers: Vec<AgentState> =
            cfg.attackers.positions_m.iter().map(|p| AgentState::at_rest(Vec3::from_array(*p))).collect();
        let zone = SensingZone::new(protected_centre_m, cfg.defenders.sensing_radius_m)?;
        let mut perception = Perception::new(zone, cfg.defenders.noise, cfg.seed)?;
        let mut scratch = Scratch::default();
        let positions: Vec<Vec3> = attackers.iter().map(|a| a.position_m).collect();
        let velocities: Vec<Vec3> = attackers.iter().map(|a| a.velocity_mps).collect();
        perception.sense(&positions, &velocities, &mut scratch.sensed);
        let estimate = swarm_estimate(&scratch.sensed).ok_or(MissionError::NothingSensed)?;
        let defender_positions: Vec<Vec3> = defenders.iter().map(|d| d.position_m).collect();
        let plan = plan_gathering(
            &GatheringProblem {
                defenders_m: &defender_positions,
                plane_slots_in_body: &formations.plane_in_body,
                attackers_centre_m: estimate.centre_m,
                protected_centre_m,
                protected_radius_m: cfg.protected_area.radius_m,
                attackers_radius_m: cfg.stringnet.swarm_radius_m,
                attackers_max_speed_mps: scenario.attacker_limits.max_speed_mps(),
                defenders_max_accel_mps2: cfg.defenders.max_accel_mps2,
                drag_coeff: cfg.drag_coeff,
                plane_radius_m: formations.k_pl * rho_sn,
            },
            &GatheringSettings {
                planning_margin: cfg.gathering.planning_margin,
                lead_time_s: cfg.gathering.lead_s,
                keep_out_clearance_m: cfg.gathering.keep_out_extra_m,
                ..GatheringSettings::default()
            },
        )?;
        let planning_limits = scenario.defender_limits.scaled_accel(cfg.gathering.planning_margin)?;
        let legs = defenders
            .iter()
            .zip(&plan.goals_m)
            .map(|(d, goal)| StraightLineReference::new(d.position_m, *goal, &planning_limits, 0.0))
            .collect::<Result<Vec<_>, _>>()?;
        let max_reference_speed_mps = planning_limits.max_speed_mps();
        let k0 = FiniteTimeTracker::gain_rule_k0(
            &scenario.defender_limits,
            max_reference_speed_mps,
            cfg.tracker.alpha2,
        )?;
        let tracker = FiniteTimeTracker::new(
            cfg.tracker.alpha2,
            k0,
            cfg.tracker.position_saturation_mps2,
            cfg.tracker.velocity_saturation_mps2,
            &scenario.defender_limits,
        )?;
        let sk = &cfg.seeking;
        let cap = sk.cap_fraction_of_attacker_accel * cfg.attackers.max_accel_mps2;
        let seek_translation = SeekTranslationGains::new(sk.position_gain, sk.velocity_gain, cap, cap)?;
        let seek_attitude =
            AttitudeGains::new(sk.attitude_gain, sk.attitude_damping, sk.max_angular_accel_radps2)?;
        let world = World {
            t_s: 0.0,
            steps: 0,
            defender_inputs_mps2: vec![Vec3::ZERO; defenders.len()],
            attacker_inputs_mps2: vec![Vec3::ZERO; attackers.len()],
            defenders,
            attackers,
            phase: Phase::Gathering(Gathering { legs }),
            net: AttachedNet { state: NetState::None, topology: NetTopology::default() },
            enclosed_at_closure: Vec::new(),
            metrics: Metrics::default(),
        };
        let derived = Derived {
            gathering_infeasible: !plan.feasible,
            formations,
            plan,
            closing_tolerance_m,
            longest_sphere_edge_m,
        };
        Ok(Mission {
            policy: scenario.attacker_model.build(scenario.attacker_limits, &positions),
            enclosing_pd: EnclosingPd::spec_default(&scenario.defender_limits)?,
            avoidance: AvoidanceParams::defender_default(),
            contacts: NetContactResolver::new(NetContactParams::default()),
            dt: TimeStep::new(cfg.time.dt_s)?,
            last_estimate: estimate,
            last_centre: None,
            defender_override: None,
            tracker,
            seek_translation,
            seek_attitude,
            perception,
            protected_centre_m,
            scratch,
            scenario,
            world,
            derived,
        })
    }

    /// The formation centre for `trajectory.csv`: the gathering centre, the virtual body, the
    /// enclosing centre or the herding agent.
    pub fn formation_centre(&self) -> CentreState {
        let plan = &self.derived.plan;
        let fixed = |position_m, velocity_mps, world_from_body| CentreState {
            position_m,
            velocity_mps,
            accel_cmd_mps2: Vec3::ZERO,
            world_from_body,
        };
        match &self.world.phase {
            Phase::Gathering(_) | Phase::Done => match &self.last_centre {
                Some(c) => *c,
                None => fixed(plan.centre_m, Vec3::ZERO, plan.world_from_body),
            },
            Phase::Seeking(b) => CentreState {
                position_m: b.position_m,
                velocity_mps: b.velocity_mps,
                accel_cmd_mps2: self.scratch.seek_cmd.0,
                world_from_body: b.world_from_body,
            },
            Phase::Enclosing(e) => fixed(e.centre_m, e.centre_velocity_mps, e.world_from_body),
            Phase::Herding(h) => CentreState {
                position_m: h.position_m,
                velocity_mps: h.velocity_mps,
                accel_cmd_mps2: h.accel_cmd_mps2,
                world_from_body: h.world_from_body,
            },
        }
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
}

/// A phase transition decided from the snapshot, applied at the step boundary.
enum Transition {
    ToSeeking,
    ToEnclosing,
    StartMorph,
    ToHerding,
}

impl Mission {
    /// One step of the pipeline; see the module docs. Returns what happened.
    pub fn step(&mut self) -> StepReport {
        let mut report = StepReport::default();
        if matches!(self.world.phase, Phase::Done) {
            return report;
        }
        // 1. Sense: the defenders' estimate of the swarm from the frozen snapshot.
        self.sense();
        // 2. Decide: guards are functions of the snapshot; a transition re-plans once.
        if let Some(transition) = self.guard() {
            self.apply(transition, &mut report.events);
        }
        // 3. Control.
        let est = self.last_estimate;
        self.steer_formation(&est);
        self.defender_references();
        self.defender_commands();
        self.attacker_commands();
        // 4. Integrate.
        self.integrate();
        // 5. Constrain.
        self.resolve_net_contacts(&mut report.events);
        self.check_condition_1(&mut report.events);
        // 6. Observe.
        self.update_metrics();
        if let Some(outcome) = self.termination() {
            report.events.push(Event::Finished { t_s: self.world.t_s, outcome });
            report.finished = Some(outcome);
            self.last_centre = Some(self.formation_centre());
            self.world.phase = Phase::Done;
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
        self.perception.sense(&s.attacker_positions, &s.attacker_velocities, &mut s.sensed);
        match swarm_estimate(&s.sensed) {
            Some(est) => self.last_estimate = est,
            None => self.last_estimate.centre_m += self.dt.dt_s() * self.last_estimate.velocity_mps,
        }
    }

    /// Phase guards: functions of the snapshot only.
    fn guard(&self) -> Option<Transition> {
        let est = &self.last_estimate;
        let cfg = &self.scenario.config;
        let rho_sn = self.scenario.rho_sn_m;
        match &self.world.phase {
            Phase::Gathering(_) => {
                let arrived = self.world.defenders.iter().zip(&self.derived.plan.goals_m).all(|(d, goal)| {
                    d.position_m.distance(*goal) <= cfg.gathering.arrival_tolerance_m
                        && d.velocity_mps.length() < cfg.gathering.arrival_speed_mps
                });
                arrived.then_some(Transition::ToSeeking)
            }
            Phase::Seeking(body) => {
                let z = body.body_z();
                let rel = est.centre_m - body.position_m;
                let axial = z.dot(rel);
                let lateral = (rel - axial * z).length();
                let done = axial <= rho_sn + cfg.seeking.end_distance_m
                    && lateral <= cfg.seeking.end_distance_m
                    && body.pointing_error_rad(est.centre_m).to_degrees() <= cfg.seeking.end_angle_deg;
                done.then_some(Transition::ToEnclosing)
            }
            Phase::Enclosing(e) => {
                let b_close = self.derived.closing_tolerance_m;
                let f = &self.derived.formations;
                match e.morph_start_s {
                    None => {
                        self.all_within(b_close, e, &f.hemisphere_in_body).then_some(Transition::StartMorph)
                    }
                    Some(t0) => {
                        let morphed = self.world.t_s - t0 >= cfg.enclosing.morph_s;
                        (morphed && self.all_within(b_close, e, &f.sphere_in_body))
                            .then_some(Transition::ToHerding)
                    }
                }
            }
            Phase::Herding(_) | Phase::Done => None,
        }
    }

    /// Applies a transition at the step boundary: attaches nets and sets up the next phase's state.
    fn apply(&mut self, transition: Transition, events: &mut Vec<Event>) {
        let t = self.world.t_s;
        let rho_sn = self.scenario.rho_sn_m;
        let est = self.last_estimate;
        let next = match (&self.world.phase, transition) {
            (Phase::Gathering(_), Transition::ToSeeking) => {
                self.attach(NetState::Open, t, events);
                let plan = &self.derived.plan;
                Phase::Seeking(VirtualBody::at_rest(plan.centre_m, plan.world_from_body))
            }
            (Phase::Seeking(body), Transition::ToEnclosing) => {
                let z = body.body_z();
                // The hemisphere's apex starts where the plane's centre is; the ratchet does the rest.
                let (centre_m, clamped) = ratchet_centre(body.position_m + rho_sn * z, est.centre_m, z);
                Phase::Enclosing(Enclosing {
                    world_from_body: body.world_from_body,
                    centre_m,
                    centre_velocity_mps: ratchet_velocity(est.velocity_mps, z, clamped),
                    morph_start_s: None,
                })
            }
            (Phase::Enclosing(e), Transition::StartMorph) => {
                events.push(Event::MorphStarted { t_s: t });
                Phase::Enclosing(Enclosing { morph_start_s: Some(t), ..e.clone() })
            }
            (Phase::Enclosing(e), Transition::ToHerding) => {
                let herding = Herding {
                    world_from_body: e.world_from_body,
                    position_m: e.centre_m,
                    velocity_mps: e.centre_velocity_mps,
                    accel_cmd_mps2: Vec3::ZERO,
                    start_s: t,
                };
                self.attach(NetState::Closed, t, events);
                self.record_enclosure(t, events);
                Phase::Herding(herding)
            }
            _ => return,
        };
        let (from, to) = (self.world.phase.name(), next.name());
        if from != to {
            events.push(Event::PhaseChanged { t_s: t, from, to });
        }
        self.world.phase = next;
    }
}

/// The slots' common velocity in enclosing, consistent with the ratchet: while it clamps the
/// centre moves only laterally (the swarm's axial component removed, SPEC); otherwise it follows the
/// swarm except toward `−ẑ_body`, where the ratchet would stop it the next step.
fn ratchet_velocity(swarm_velocity_mps: Vec3, body_z: Vec3, clamped: bool) -> Vec3 {
    let axial = swarm_velocity_mps.dot(body_z);
    let kept = if clamped { 0.0 } else { axial.max(0.0) };
    swarm_velocity_mps - (axial - kept) * body_z
}

impl Mission {
    /// Whether every defender is within `tol_m` of its enclosing slot (`slots_in_body`: the
    /// hemisphere's or the sphere's).
    fn all_within(&self, tol_m: f64, e: &Enclosing, slots_in_body: &[Vec3]) -> bool {
        let slot_of = self.slot_of();
        self.world.defenders.iter().enumerate().all(|(j, d)| {
            let goal = e.centre_m + e.world_from_body * slots_in_body[slot_of[j]];
            d.position_m.distance(goal) <= tol_m
        })
    }

    /// Defender id → slot index (the gathering assignment, kept through every phase).
    fn slot_of(&self) -> &[usize] {
        &self.derived.plan.slot_of_defender
    }

    fn attach(&mut self, state: NetState, t_s: f64, events: &mut Vec<Event>) {
        let f = &self.derived.formations;
        let topology = if state == NetState::Closed { f.closed_net.clone() } else { f.open_net.clone() };
        // Topology is by slot; the net joins the defenders that hold those slots.
        let defender_of_slot = invert(self.slot_of());
        let topology = NetTopology {
            edges: topology
                .edges
                .iter()
                .map(|e| sorted2(defender_of_slot[e[0]], defender_of_slot[e[1]]))
                .collect(),
            faces: topology.faces.iter().map(|t| t.map(|l| defender_of_slot[l])).collect(),
        };
        events.push(Event::NetAttached {
            t_s,
            state,
            edges: topology.edges.len(),
            faces: topology.faces.len(),
        });
        self.world.net = AttachedNet { state, topology };
    }

    fn record_enclosure(&mut self, t_s: f64, events: &mut Vec<Event>) {
        let corners: Vec<Vec3> = self.world.defenders.iter().map(|d| d.position_m).collect();
        let faces = &self.world.net.topology.faces;
        self.world.enclosed_at_closure = self
            .world
            .attackers
            .iter()
            .map(|a| point_inside_closed_net(a.position_m, &corners, faces))
            .collect();
        for (i, inside) in self.world.enclosed_at_closure.iter().enumerate() {
            if !inside {
                events.push(Event::NotEnclosedAtClosure { t_s, attacker: i });
            }
        }
    }
}

fn invert(perm: &[usize]) -> Vec<usize> {
    let mut inv = vec![0; perm.len()];
    for (j, &l) in perm.iter().enumerate() {
        inv[l] = j;
    }
    inv
}

fn sorted2(a: usize, b: usize) -> [usize; 2] {
    if a < b { [a, b] } else { [b, a] }
}

impl Mission {
    /// Each defender's reference for this step, from the phase (slot `l = slot_of[j]`).
    fn defender_references(&mut self) {
        let t = self.world.t_s;
        let cd = self.scenario.config.drag_coeff;
        let f = &self.derived.formations;
        let slot_of = &self.derived.plan.slot_of_defender;
        let refs = &mut self.scratch.references;
        refs.resize(self.world.defenders.len(), Reference::default());
        let (slots, behind) = (&mut self.scratch.slots_in_body, &mut self.scratch.slots_behind_in_body);
        match &self.world.phase {
            Phase::Gathering(g) => {
                for (r, leg) in refs.iter_mut().zip(&g.legs) {
                    *r = leg.sample(t);
                }
            }
            Phase::Seeking(body) => {
                for (j, r) in refs.iter_mut().enumerate() {
                    *r = body.slot_kinematics(f.plane_in_body[slot_of[j]]);
                }
            }
            Phase::Enclosing(e) => {
                let morph_s = self.scenario.config.enclosing.morph_s;
                let (s, ds_dt) = match e.morph_start_s {
                    None => (0.5, 0.0),
                    Some(t0) => {
                        let (x, dx) = smoothstep((t - t0) / morph_s);
                        (0.5 + 0.5 * x, 0.5 * dx / morph_s)
                    }
                };
                slots.resize(f.n, Vec3::ZERO);
                f.write_slots_at_azimuth_scale(s, slots);
                // d slot / d s by a backward difference (the map is smooth in s), only while the
                // morph moves the slots: before and after it the slots are still in the body.
                const DS: f64 = 1e-6;
                let morphing = ds_dt > 0.0;
                if morphing {
                    behind.resize(f.n, Vec3::ZERO);
                    f.write_slots_at_azimuth_scale(s - DS, behind);
                }
                for (j, r) in refs.iter_mut().enumerate() {
                    let l = slot_of[j];
                    let morph_velocity_in_body =
                        if morphing { (slots[l] - behind[l]) / DS * ds_dt } else { Vec3::ZERO };
                    *r = Reference {
                        position_m: e.centre_m + e.world_from_body * slots[l],
                        velocity_mps: e.centre_velocity_mps + e.world_from_body * morph_velocity_in_body,
                        accel_mps2: Vec3::ZERO,
                    };
                }
            }
            Phase::Herding(h) => {
                let accel = h.accel_cmd_mps2 - cd * h.velocity_mps.length() * h.velocity_mps;
                for (j, r) in refs.iter_mut().enumerate() {
                    *r = Reference {
                        position_m: h.position_m + h.world_from_body * f.sphere_in_body[slot_of[j]],
                        velocity_mps: h.velocity_mps,
                        accel_mps2: accel,
                    };
                }
            }
            Phase::Done => {}
        }
    }

    /// Defender inputs: the tracker (or the enclosing PD) toward each reference, with
    /// defender–defender avoidance.
    fn defender_commands(&mut self) {
        let enclosing = matches!(self.world.phase, Phase::Enclosing(_));
        let positions = &mut self.scratch.defender_positions;
        let velocities = &mut self.scratch.defender_velocities;
        positions.clear();
        velocities.clear();
        positions.extend(self.world.defenders.iter().map(|d| d.position_m));
        velocities.extend(self.world.defenders.iter().map(|d| d.velocity_mps));
        for (j, (d, r)) in self.world.defenders.iter().zip(&self.scratch.references).enumerate() {
            let avoid = avoidance_accel_against_all(j, positions, velocities, &self.avoidance);
            self.world.defender_inputs_mps2[j] = if enclosing {
                self.enclosing_pd.command(d.position_m, d.velocity_mps, r, avoid)
            } else {
                self.tracker.command(d.position_m, d.velocity_mps, r, avoid)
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
        let view = AttackerView {
            positions_m: &s.attacker_positions,
            velocities_mps: &s.attacker_velocities,
            defender_positions_m: &s.defender_positions,
            defender_velocities_mps: &s.defender_velocities,
            net_faces: &self.world.net.topology.faces,
            protected_centre_m: self.protected_centre_m,
            herding_started: matches!(self.world.phase, Phase::Herding(_)),
            time_s: self.world.t_s,
        };
        self.policy.commands(&view, &mut self.world.attacker_inputs_mps2);
    }

    /// Every agent and the virtual body advance one step (RK4, input held); the clock advances once.
    fn integrate(&mut self) {
        let dt = self.dt;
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
        match &mut self.world.phase {
            Phase::Seeking(body) => {
                let (trans, rot) = self.scratch.seek_cmd;
                body.step(trans, rot, cd, dt);
            }
            Phase::Herding(h) => {
                (h.position_m, h.velocity_mps) =
                    rk4_step(h.position_m, h.velocity_mps, h.accel_cmd_mps2, cd, dt.dt_s());
            }
            _ => {}
        }
        // A whole number of steps, rounded to the nanosecond so that it prints as the decimal it is.
        self.world.t_s = ((self.world.steps + 1) as f64 * dt.dt_s() * 1e9).round() / 1e9;
        self.world.steps += 1;
    }

    /// Attached nets are impenetrable: attackers are stopped at the net in the faces' moving frame.
    fn resolve_net_contacts(&mut self, events: &mut Vec<Event>) {
        if self.world.net.state == NetState::None {
            return;
        }
        let s = &mut self.scratch;
        s.defender_positions.clear();
        s.defender_velocities.clear();
        s.defender_positions.extend(self.world.defenders.iter().map(|d| d.position_m));
        s.defender_velocities.extend(self.world.defenders.iter().map(|d| d.velocity_mps));
        s.attacker_positions.clear();
        s.attacker_velocities.clear();
        s.attacker_positions.extend(self.world.attackers.iter().map(|a| a.position_m));
        s.attacker_velocities.extend(self.world.attackers.iter().map(|a| a.velocity_mps));
        let net = NetStep {
            corners_before_m: &s.defenders_before,
            corners_after_m: &s.defender_positions,
            corner_velocities_after_mps: &s.defender_velocities,
            faces: &self.world.net.topology.faces,
        };
        s.contacts.clear();
        let summary = self.contacts.resolve(
            &net,
            &s.attackers_before,
            &mut s.attacker_positions,
            &mut s.attacker_velocities,
            &mut s.contacts,
        );
        if summary.contacts == 0 {
            return;
        }
        for (a, (p, v)) in
            self.world.attackers.iter_mut().zip(s.attacker_positions.iter().zip(&s.attacker_velocities))
        {
            a.position_m = *p;
            a.velocity_mps = *v;
        }
        self.world.metrics.net_contacts += summary.contacts as u64;
        let t_s = self.world.t_s;
        for c in s.contacts.iter().filter(|c| c.onset) {
            events.push(Event::Contact { t_s, attacker: c.attacker, face: c.face });
        }
        if summary.unresolved > 0 {
            events.push(Event::Warning {
                t_s,
                message: format!("{} net contacts could not be resolved", summary.unresolved),
            });
        }
    }

    /// Condition 1 on every attached edge: a violation is an event, never silent.
    fn check_condition_1(&mut self, events: &mut Vec<Event>) {
        let limit = self.scenario.config.stringnet.max_edge_m;
        let edges = &self.world.net.topology.edges;
        let violating = &mut self.scratch.edge_violating;
        violating.resize(edges.len(), false);
        let mut longest_sq: f64 = 0.0;
        for (k, e) in edges.iter().enumerate() {
            let length_sq =
                self.world.defenders[e[0]].position_m.distance_squared(self.world.defenders[e[1]].position_m);
            longest_sq = longest_sq.max(length_sq);
            let now = length_sq >= limit * limit;
            if now && !violating[k] {
                self.world.metrics.edge_violations += 1;
                events.push(Event::EdgeViolation {
                    t_s: self.world.t_s,
                    edge: *e,
                    length_m: length_sq.sqrt(),
                });
            }
            violating[k] = now;
        }
        let m = &mut self.world.metrics;
        m.max_attached_edge_m = m.max_attached_edge_m.max(longest_sq.sqrt());
    }
}

impl Mission {
    /// The virtual formation's own command for this step (before the defenders' references, so
    /// the slots' acceleration feedforward is this step's).
    fn steer_formation(&mut self, est: &SwarmEstimate) {
        let rho_sn = self.scenario.rho_sn_m;
        let t = self.world.t_s;
        match &mut self.world.phase {
            Phase::Seeking(body) => {
                let target = est.centre_m - rho_sn * body.body_z();
                let cd = self.scenario.config.drag_coeff;
                let trans =
                    seek_translation_accel(body, target, est.velocity_mps, &self.seek_translation, cd);
                let rot = seek_attitude_accel(body, est.centre_m, &self.seek_attitude);
                self.scratch.seek_cmd = (trans, rot);
                // The slots' feedforward is this step's motion of the body, not the last step's.
                body.accel_mps2 = trans + drag_accel(body.velocity_mps, cd);
                body.angular_accel_body_radps2 = rot;
            }
            Phase::Enclosing(e) => {
                let z = e.world_from_body * Vec3::Z;
                let (centre_m, clamped) = ratchet_centre(e.centre_m, est.centre_m, z);
                e.centre_m = centre_m;
                e.centre_velocity_mps = ratchet_velocity(est.velocity_mps, z, clamped);
            }
            Phase::Herding(h) => {
                let cfg = &self.scenario.config;
                h.accel_cmd_mps2 = herding_accel(
                    h,
                    t,
                    Vec3::from_array(cfg.safe_area.centre_m),
                    rho_sn,
                    &cfg.herding,
                    cfg.attackers.max_accel_mps2,
                );
            }
            Phase::Gathering(_) | Phase::Done => {}
        }
    }

    fn update_metrics(&mut self) {
        let m = &mut self.world.metrics;
        let (p, rho_p) = (self.protected_centre_m, self.scenario.config.protected_area.radius_m);
        for a in &self.world.attackers {
            m.min_attacker_distance_to_p_m =
                m.min_attacker_distance_to_p_m.min(a.position_m.distance(p) - rho_p);
            m.max_attacker_speed_mps = m.max_attacker_speed_mps.max(a.velocity_mps.length());
        }
        for u in &self.world.attacker_inputs_mps2 {
            m.max_attacker_input_mps2 = m.max_attacker_input_mps2.max(u.length());
        }
        for u in &self.world.defender_inputs_mps2 {
            m.max_defender_input_mps2 = m.max_defender_input_mps2.max(u.length());
        }
        let d = &self.world.defenders;
        let mut closest_sq = m.min_defender_separation_m * m.min_defender_separation_m;
        for (j, a) in d.iter().enumerate() {
            m.max_defender_speed_mps = m.max_defender_speed_mps.max(a.velocity_mps.length());
            for b in &d[j + 1..] {
                closest_sq = closest_sq.min(a.position_m.distance_squared(b.position_m));
            }
        }
        m.min_defender_separation_m = closest_sq.sqrt();
    }

    /// The termination reason, if the run ends after this step.
    fn termination(&self) -> Option<Outcome> {
        let w = &self.world;
        if !w.defenders.iter().chain(&w.attackers).all(AgentState::is_finite) {
            return Some(Outcome::NonFinite);
        }
        let cfg = &self.scenario.config;
        let rho_p = cfg.protected_area.radius_m;
        if w.attackers.iter().any(|a| a.position_m.distance(self.protected_centre_m) <= rho_p) {
            return Some(Outcome::Breached);
        }
        if let Phase::Herding(_) = w.phase {
            let (s, rho_s) = (Vec3::from_array(cfg.safe_area.centre_m), cfg.safe_area.radius_m);
            let enclosed = w.attackers.iter().zip(&w.enclosed_at_closure).filter(|(_, inside)| **inside);
            let mut any = false;
            let all_in_s = enclosed.inspect(|_| any = true).all(|(a, _)| a.position_m.distance(s) < rho_s);
            if any && all_in_s {
                let all_enclosed = w.enclosed_at_closure.iter().all(|e| *e);
                return Some(if all_enclosed { Outcome::Herded } else { Outcome::NotAllEnclosed });
            }
            if !any {
                return Some(Outcome::NotAllEnclosed);
            }
        }
        (w.t_s >= cfg.time.t_max_s - 0.5 * cfg.time.dt_s).then_some(Outcome::Timeout)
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
