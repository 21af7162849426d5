//! The one module of the bindings that is coupled to `stringnet_sim`: loading scenarios, running a
//! mission into arrays, and one learning world (a mission whose attackers or defenders take their
//! commands from Python). Everything else in the crate works on plain data, so an API change of the
//! mission is adapted here only (docs/paper_map.md, "Python bindings (issue 13)").

use crate::observation::{ObservationLayout, SideView, write_observation};
use crate::reward::{Terminal, step_rewards};
use std::sync::{Arc, Mutex};
use std::time::Instant;
use stringnet_math::Vec3;
use stringnet_math::dominance::DominanceConfig;
use stringnet_math::dynamics::saturate;
use stringnet_sim::attackers::{AttackerPolicy, AttackerView};
use stringnet_sim::derived::Derived;
use stringnet_sim::mission::{Mission, Outcome, StepReport};
use stringnet_sim::recorder::Recorder;
use stringnet_sim::sampling::SampleSchedule;
use stringnet_sim::scenario::{BUNDLED, Scenario, ScenarioError, load_scenario};

/// Why a call failed: bad input (a scenario field, a file) or an internal error.
#[derive(Debug, Clone, PartialEq)]
pub enum BridgeError {
    /// The scenario is bad input; `field` is the dotted field when one is known.
    Scenario {
        /// One line naming the source and the field.
        message: String,
        /// The full dotted field (`attackers.max_accel_mps2`), when known.
        field: Option<String>,
    },
}

impl BridgeError {
    fn from_scenario(e: &ScenarioError) -> Self {
        let field = match e {
            ScenarioError::Invalid { error, .. } => Some(error.field.clone()),
            ScenarioError::Read { .. } | ScenarioError::Parse { .. } => None,
        };
        BridgeError::Scenario { message: e.to_string(), field }
    }
}

/// Where a scenario comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum ScenarioSource {
    /// A bundled scenario's name or a TOML file's path.
    NameOrPath(String),
    /// TOML text (from a Python dict); `source_name` names it in errors.
    Toml {
        /// How errors name the source, e.g. `<dict>`.
        source_name: String,
        /// The TOML text.
        text: String,
    },
}

/// The names of the bundled scenarios.
pub fn bundled_names() -> Vec<&'static str> {
    BUNDLED.iter().map(|(n, _)| *n).collect()
}

/// A validated scenario, with its seed replaced when `seed` is given.
pub fn load(source: &ScenarioSource, seed: Option<u64>) -> Result<Scenario, BridgeError> {
    let mut scenario = match source {
        ScenarioSource::NameOrPath(s) => load_scenario(s),
        ScenarioSource::Toml { source_name, text } => Scenario::from_toml(source_name, text),
    }
    .map_err(|e| BridgeError::from_scenario(&e))?;
    if let Some(seed) = seed {
        scenario.config.seed = seed;
    }
    Ok(scenario)
}

fn new_mission(scenario: Scenario) -> Result<Mission, BridgeError> {
    let name = scenario.config.name.clone();
    Mission::new(scenario).map_err(|e| BridgeError::Scenario {
        message: format!("{name}: scenario cannot be set up: {e}"),
        field: None,
    })
}

/// A finished run as arrays: agents are the defenders, then the attackers.
#[derive(Debug, Clone, PartialEq)]
pub struct RunArrays {
    /// `summary.json`.
    pub summary_json: String,
    /// `net.json`.
    pub net_json: String,
    /// `events.json`.
    pub events_json: String,
    /// Sample times [s].
    pub t_s: Vec<f64>,
    /// `defender` or `attacker`, per agent.
    pub roles: Vec<&'static str>,
    /// The agent's id within its role.
    pub ids: Vec<usize>,
    /// Positions [m; world], `[sample][agent][xyz]` flattened.
    pub positions_m: Vec<f64>,
    /// Velocities [m/s; world], same layout.
    pub velocities_mps: Vec<f64>,
    /// Commanded inputs [m/s²; world], same layout.
    pub inputs_mps2: Vec<f64>,
}

impl RunArrays {
    fn sample(&mut self, m: &Mission) {
        let w = &m.world;
        self.t_s.push(w.t_s);
        let defenders = w.defenders.iter().zip(&w.defender_inputs_mps2);
        for (a, u) in defenders.chain(w.attackers.iter().zip(&w.attacker_inputs_mps2)) {
            self.positions_m.extend(a.position_m.to_array());
            self.velocities_mps.extend(a.velocity_mps.to_array());
            self.inputs_mps2.extend(u.to_array());
        }
    }
}

/// Runs `scenario` to its end, sampling the agents on the recorder's schedule
/// ([`SampleSchedule`]: the initial state, every `record_every_s`, and the last step).
pub fn run(scenario: Scenario) -> Result<RunArrays, BridgeError> {
    let started = Instant::now();
    let schedule = SampleSchedule::new(&scenario.config.time);
    let (n_d, n_a) = (scenario.n_defenders(), scenario.n_attackers());
    let mut mission = new_mission(scenario)?;
    let mut recorder = Recorder::new(&mission, false);
    let mut arrays = RunArrays {
        summary_json: String::new(),
        net_json: String::new(),
        events_json: String::new(),
        t_s: Vec::new(),
        roles: [vec!["defender"; n_d], vec!["attacker"; n_a]].concat(),
        ids: (0..n_d).chain(0..n_a).collect(),
        positions_m: Vec::new(),
        velocities_mps: Vec::new(),
        inputs_mps2: Vec::new(),
    };
    arrays.sample(&mission);
    let outcome = mission.run(|m, report: &StepReport| {
        recorder.observe(m, report);
        if schedule.is_due(m.world.steps, report.finished.is_some()) {
            arrays.sample(m);
        }
    });
    let files = recorder.finish(&mission, outcome, started.elapsed().as_secs_f64());
    arrays.summary_json = files.summary_json;
    arrays.net_json = files.net_json;
    arrays.events_json = files.events_json;
    Ok(arrays)
}

/// Which side learns (takes its commands from Python); the other runs stringnet's own strategy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Learner {
    /// The attackers learn; the defence runs the four phases.
    Attackers,
    /// The defenders learn; the attackers run the scenario's attacker model.
    Defenders,
}

/// Settings of a learning world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvSettings {
    /// The learning side.
    pub learner: Learner,
    /// Simulation steps per control step (≥ 1).
    pub steps_per_action: u32,
    /// What the observation holds.
    pub layout: ObservationLayout,
}

/// Attacker commands written from Python, read by the mission as its attacker policy.
#[derive(Debug, Clone, Default)]
struct ExternalAttackers {
    commands_mps2: Arc<Mutex<Vec<Vec3>>>,
}

impl AttackerPolicy for ExternalAttackers {
    fn commands(&mut self, view: &AttackerView<'_>, out: &mut [Vec3]) {
        out.fill(Vec3::ZERO);
        if let Ok(c) = self.commands_mps2.lock() {
            for (o, u) in out.iter_mut().zip(c.iter()) {
                *o = *u;
            }
        }
        debug_assert_eq!(out.len(), view.positions_m.len());
    }
}

/// What one control step did.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlStep {
    /// Reward per learning agent.
    pub rewards: Vec<f64>,
    /// The mission reached its outcome (not `timeout`).
    pub terminated: bool,
    /// The mission reached `t_max` (`timeout`).
    pub truncated: bool,
    /// The outcome's name once the episode ended.
    pub outcome: Option<&'static str>,
}

/// One learning world: a mission whose learning side is commanded from outside.
pub struct LearningWorld {
    template: Scenario,
    settings: EnvSettings,
    mission: Mission,
    attacker_commands: Arc<Mutex<Vec<Vec3>>>,
    outcome: Option<Outcome>,
    gaps_before_m: Vec<f64>,
    gaps_after_m: Vec<f64>,
    commands: Vec<Vec3>,
}

impl LearningWorld {
    /// A world for `scenario` (reset with the scenario's own seed).
    pub fn new(scenario: Scenario, settings: EnvSettings) -> Result<LearningWorld, BridgeError> {
        let seed = scenario.config.seed;
        let mission = new_mission(scenario.clone())?;
        let mut world = LearningWorld {
            template: scenario,
            settings,
            mission,
            attacker_commands: Arc::default(),
            outcome: None,
            gaps_before_m: Vec::new(),
            gaps_after_m: Vec::new(),
            commands: Vec::new(),
        };
        world.reset(seed)?;
        Ok(world)
    }

    /// Starts a new episode with `seed` (the scenario's seed: perception noise and any seeded
    /// choice of the mission).
    pub fn reset(&mut self, seed: u64) -> Result<(), BridgeError> {
        let mut scenario = self.template.clone();
        scenario.config.seed = seed;
        self.mission = new_mission(scenario)?;
        self.outcome = None;
        let n = self.n_learners();
        self.commands = vec![Vec3::ZERO; n];
        match self.settings.learner {
            Learner::Attackers => {
                self.attacker_commands = Arc::new(Mutex::new(vec![Vec3::ZERO; n]));
                let policy = ExternalAttackers { commands_mps2: Arc::clone(&self.attacker_commands) };
                self.mission.set_attacker_policy(Box::new(policy));
            }
            Learner::Defenders => self.mission.set_defender_override(Some(vec![Vec3::ZERO; n])),
        }
        Ok(())
    }

    /// Number of learning agents.
    pub fn n_learners(&self) -> usize {
        match self.settings.learner {
            Learner::Attackers => self.template.n_attackers(),
            Learner::Defenders => self.template.n_defenders(),
        }
    }

    /// Number of agents of the other side.
    pub fn n_others(&self) -> usize {
        match self.settings.learner {
            Learner::Attackers => self.template.n_defenders(),
            Learner::Defenders => self.template.n_attackers(),
        }
    }

    /// The learning side's input bound ū [m/s²].
    pub fn max_accel_mps2(&self) -> f64 {
        match self.settings.learner {
            Learner::Attackers => self.template.attacker_limits.max_accel_mps2(),
            Learner::Defenders => self.template.defender_limits.max_accel_mps2(),
        }
    }

    /// Simulated time [s].
    pub fn t_s(&self) -> f64 {
        self.mission.world.t_s
    }

    /// Whether the episode has ended.
    pub fn finished(&self) -> bool {
        self.outcome.is_some()
    }

    /// Applies `actions_mps2` (one per learning agent, clipped to ū by Ω_ū) for
    /// `steps_per_action` simulation steps, or until the mission ends.
    pub fn step(&mut self, actions_mps2: &[Vec3]) -> ControlStep {
        let n = self.n_learners();
        let max_accel = self.max_accel_mps2();
        for (c, a) in self.commands.iter_mut().zip(actions_mps2) {
            *c = saturate(*a, max_accel);
        }
        match self.settings.learner {
            Learner::Attackers => {
                if let Ok(mut shared) = self.attacker_commands.lock() {
                    shared.clone_from(&self.commands);
                }
            }
            Learner::Defenders => self.mission.set_defender_override(Some(self.commands.clone())),
        }
        let protected = self.protected_area();
        attacker_gaps_m(&self.mission, protected, &mut self.gaps_before_m);
        if self.outcome.is_none() {
            for _ in 0..self.settings.steps_per_action.max(1) {
                if let Some(o) = self.mission.step().finished {
                    self.outcome = Some(o);
                    break;
                }
            }
        }
        attacker_gaps_m(&self.mission, protected, &mut self.gaps_after_m);
        let terminal = match self.outcome {
            Some(Outcome::Breached) => Terminal::AttackersWon,
            Some(Outcome::Herded) => Terminal::DefendersWon,
            Some(Outcome::Timeout | Outcome::NonFinite) | None => Terminal::None,
        };
        let attackers_learn = self.settings.learner == Learner::Attackers;
        let rewards = step_rewards(attackers_learn, n, &self.gaps_before_m, &self.gaps_after_m, terminal);
        ControlStep {
            rewards,
            terminated: self.outcome.is_some_and(|o| o != Outcome::Timeout),
            truncated: self.outcome == Some(Outcome::Timeout),
            outcome: self.outcome.map(Outcome::as_str),
        }
    }

    fn protected_area(&self) -> (Vec3, f64) {
        let p = &self.template.config.protected_area;
        (Vec3::from_array(p.centre_m), p.radius_m)
    }

    /// Writes the observation of every learning agent into `out` (`n_learners × dim` floats).
    pub fn observe(&self, out: &mut [f32]) {
        let w = &self.mission.world;
        let cfg = &self.template.config;
        let defenders: Vec<(Vec3, Vec3)> =
            w.defenders.iter().map(|a| (a.position_m, a.velocity_mps)).collect();
        let attackers: Vec<(Vec3, Vec3)> =
            w.attackers.iter().map(|a| (a.position_m, a.velocity_mps)).collect();
        let (own, other) = match self.settings.learner {
            Learner::Attackers => (&attackers, &defenders),
            Learner::Defenders => (&defenders, &attackers),
        };
        let faces: Vec<[usize; 3]> =
            w.teams.iter().flat_map(|t| t.net.topology.faces.iter().copied()).collect();
        let view = SideView {
            own,
            other,
            net_corners_m: &defenders,
            net_faces: &faces,
            protected_centre_m: Vec3::from_array(cfg.protected_area.centre_m),
            safe_centre_m: Vec3::from_array(cfg.safe_area.centre_m),
        };
        write_observation(&self.settings.layout, &view, out);
    }
}

/// Each attacker's distance [m] to the surface of `P` (`(centre, radius)`).
fn attacker_gaps_m(m: &Mission, (centre_m, radius_m): (Vec3, f64), out: &mut Vec<f64>) {
    out.clear();
    out.extend(m.world.attackers.iter().map(|a| a.position_m.distance(centre_m) - radius_m));
}

/// The inputs of the dominance analysis from a scenario, as `stringnet dominance --paper` derives
/// them: defenders relative to `P`, the simulation's plane slots, and the parameters (δ and the
/// search tolerance given).
pub fn dominance_inputs(
    scenario: &Scenario,
    paper: bool,
    delta: f64,
    tolerance_m: f64,
) -> Result<(Vec<Vec3>, Vec<Vec3>, DominanceConfig), BridgeError> {
    let derived = Derived::from_scenario(scenario).map_err(|e| BridgeError::Scenario {
        message: format!("{}: {e}", scenario.config.name),
        field: None,
    })?;
    let config = derived.dominance_config(scenario, paper, delta, tolerance_m);
    Ok((derived.dominance_defenders_m(scenario), derived.geometry.formations.plane_in_body, config))
}
