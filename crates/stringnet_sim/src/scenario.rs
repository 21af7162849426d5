//! Scenarios: a TOML file (`scenarios/*.toml`) parsed into [`ScenarioConfig`] with unknown fields
//! denied, then validated once into a [`Scenario`]; only validated scenarios enter the simulation.
//!
//! Every field documents its unit and its default. The default scenario (`scenarios/default.toml`)
//! is embedded in the binary; bundled scenarios are selected by name.

use crate::attackers::{AttackerModel, CheckedAttackerModel};
use crate::perception::MeasurementNoise;
pub use crate::scenario_error::ScenarioError;
use crate::scenario_error::parse_config;
use serde::{Deserialize, Serialize};
use stringnet_math::Vec3;
use stringnet_math::dynamics::AgentLimits;
use stringnet_math::min_defenders::{RadiusRule, StartRule, TABLE_MAX_N, min_defenders, sphere_radius_m};
use stringnet_math::param::{ParamError, in_open_interval, non_negative, positive};

/// The most steps a run may take (`time.t_max_s / time.dt_s`): 10⁸ steps of the default scenario
/// take about half an hour.
pub const MAX_STEPS: f64 = 1e8;

/// The bundled scenarios: (name, TOML text). The first is the default.
pub const BUNDLED: &[(&str, &str)] = &[
    ("default", include_str!("../../../scenarios/default.toml")),
    ("straight-to-goal", include_str!("../../../scenarios/straight-to-goal.toml")),
    ("from-above", include_str!("../../../scenarios/from-above.toml")),
    ("from-below", include_str!("../../../scenarios/from-below.toml")),
    ("head-on", include_str!("../../../scenarios/head-on.toml")),
    ("close-start", include_str!("../../../scenarios/close-start.toml")),
    ("twelve-vs-four", include_str!("../../../scenarios/twelve-vs-four.toml")),
    ("s-behind-p", include_str!("../../../scenarios/s-behind-p.toml")),
    ("minimum-team", include_str!("../../../scenarios/minimum-team.toml")),
    ("beyond-sensing", include_str!("../../../scenarios/beyond-sensing.toml")),
    ("large-100v50", include_str!("../../../scenarios/large-100v50.toml")),
    ("large-200v100", include_str!("../../../scenarios/large-200v100.toml")),
    ("two-defenders-lost", include_str!("../../../scenarios/two-defenders-lost.toml")),
];

/// A sphere in the world frame: the protected area `P` or the safe area `S`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallConfig {
    /// Centre [m; world].
    #[serde(deserialize_with = "triple")]
    pub centre_m: [f64; 3],
    /// Radius [m], > 0.
    pub radius_m: f64,
}

/// Simulation clock and recording.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TimeConfig {
    /// Integration step [s]; default 0.01.
    pub dt_s: f64,
    /// Run limit [s]; the run ends `timeout` there; default 600.
    pub t_max_s: f64,
    /// Trajectory sampling period [s] of `trajectory.csv`; default 0.1.
    pub record_every_s: f64,
    /// A phase that makes no progress for this long [s] raises a `warning` event and takes its
    /// fallback (`docs/paper_map.md`, "Stalled phases"); default 20.
    pub stall_s: f64,
}

/// The attacking swarm (unknown to the defenders except through perception).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AttackersConfig {
    /// Input bound ū_a [m/s²]; must be below the defenders' ū_d. Default 7.2 (v̄_a = 6 m/s).
    pub max_accel_mps2: f64,
    /// Body radius ρ_a [m] (paper §II); default 0.5. Validated, but the simulation treats attackers
    /// as points (`docs/paper_map.md`, "Attackers are points for contacts and for one another").
    pub radius_m: f64,
    /// Start positions [m; world], at rest; the first is the leader.
    #[serde(deserialize_with = "triples")]
    pub positions_m: Vec<[f64; 3]>,
    /// The attackers' behaviour; default the leader–follower model.
    pub model: AttackerModel,
}

/// The defending team.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DefendersConfig {
    /// Input bound ū_d [m/s²]; default 21 (v̄_d ≈ 10.25 m/s).
    pub max_accel_mps2: f64,
    /// Body radius ρ_d [m]; default 0.5.
    pub radius_m: f64,
    /// Start positions [m; world], at rest. Their number is N_d.
    #[serde(deserialize_with = "triples")]
    pub positions_m: Vec<[f64; 3]>,
    /// Radius ϱ_d [m] of the defenders' sensing zone around `P`; default 1000.
    pub sensing_radius_m: f64,
    /// Gaussian measurement noise on the sensed attacker states (`[defenders.noise]`); absent
    /// means none. When present its fields default to the 2D code's 0.3 m and 0.12 m/s.
    pub noise: Option<MeasurementNoise>,
}

/// The StringNet design (paper §III).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StringNetConfig {
    /// R̄_sb [m]: the longest an attached edge may be (Condition 1). Default 84.6.
    pub max_edge_m: f64,
    /// ρ_ac [m]: the radius the defenders assume the swarm stays within. Default 45.
    pub swarm_radius_m: f64,
    /// b_d [m]: the defenders' tracking-error bound. Default 10.
    pub tracking_error_m: f64,
    /// The radius rule: `conservative` (default; docs/paper_map.md, "Mesh, formations, minimum
    /// defenders") or `paper`.
    pub radius_rule: RadiusRule,
    /// Margin [m] taken off R̄_sb for the plane's scale in simulation, `k_pl = (R̄_sb − margin)/R_hs^max`
    /// (room for the arrival tolerance at both ends of an edge). Default 4.
    pub plane_edge_margin_m: f64,
}

/// Gathering (phase 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GatheringConfig {
    /// ΔT_g [s]: the lead the defenders want over the attackers at the gathering centre. Default 16.
    pub lead_s: f64,
    /// Fraction of ū_d the references are planned with, in (0, 1). Default 0.8.
    pub planning_margin: f64,
    /// The open net attaches when every defender is within this distance [m] of its goal. Default 2.
    pub arrival_tolerance_m: f64,
    /// … and slower than this [m/s] relative to it. Default 1.
    pub arrival_speed_mps: f64,
    /// Extra keep-out [m] of the gathering centre beyond ρ_p + k_pl ρ_sn. Default 10.
    pub keep_out_extra_m: f64,
}

/// The finite-time tracking controller of the defenders ([TRO] eqs. 17–18; docs/paper_map.md §IV).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackerConfig {
    /// α2 in (0, 1); α1 = α2/(2 − α2). Default 0.9.
    pub alpha2: f64,
    /// ū1 [m/s²]: saturation of the position term. Default 2.5.
    pub position_saturation_mps2: f64,
    /// ū2 [m/s²]: saturation of the velocity term. Default 1.7.
    pub velocity_saturation_mps2: f64,
}

/// Seeking (phase 2): the virtual rigid body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SeekingConfig {
    /// k1 [1/s²]: position gain toward the seek target. Default 0.02.
    pub position_gain: f64,
    /// k2 [1/s]: velocity-matching gain. Default 0.1.
    pub velocity_gain: f64,
    /// Each translational term is capped at this fraction of ū_a. Default 0.6.
    pub cap_fraction_of_attacker_accel: f64,
    /// K [1/s²]: attitude regulator stiffness. Default 0.05.
    pub attitude_gain: f64,
    /// D [1/s]: attitude regulator damping. Default 0.35.
    pub attitude_damping: f64,
    /// |ω̇| bound [rad/s²]. Default 0.03.
    pub max_angular_accel_radps2: f64,
    /// ε1 [m]: one-sided axial and lateral end test. Default 5.
    pub end_distance_m: f64,
    /// ε2 [deg]: attitude end test. Default 3.
    pub end_angle_deg: f64,
}

/// Enclosing (phase 3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnclosingConfig {
    /// Duration [s] of the smoothstep morph hemisphere → sphere. Default 15.
    pub morph_s: f64,
}

/// Herding (phase 4): the virtual agent toward `S`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HerdingConfig {
    /// Position gain [1/s²] toward the centre of `S`. Default 0.02.
    pub position_gain: f64,
    /// Velocity damping [1/s] within `3 ρ_sn` of the centre of `S`. Default 0.1.
    pub velocity_gain: f64,
    /// Input cap as a fraction of ū_a (below 1, so the swarm can keep up). Default 0.7.
    pub cap_fraction_of_attacker_accel: f64,
    /// The cap ramps up from 0 over this time [s]. Default 20.
    pub ramp_s: f64,
}

/// A scenario as written in TOML. See `scenarios/default.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioConfig {
    /// Name used for the default output directory `runs/<name>/`.
    pub name: String,
    /// Seed of every random choice (measurement noise, seeded searches). Default 1.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Drag coefficient C_D [1/m] of every agent and virtual body. Default 0.2.
    #[serde(default = "default_drag_coeff")]
    pub drag_coeff: f64,
    /// Clock and recording.
    #[serde(default)]
    pub time: TimeConfig,
    /// The protected area `P`.
    pub protected_area: BallConfig,
    /// The safe area `S`.
    pub safe_area: BallConfig,
    /// The attackers.
    pub attackers: AttackersConfig,
    /// The defenders.
    pub defenders: DefendersConfig,
    /// The StringNet design.
    #[serde(default)]
    pub stringnet: StringNetConfig,
    /// Gathering.
    #[serde(default)]
    pub gathering: GatheringConfig,
    /// The defenders' tracking controller.
    #[serde(default)]
    pub tracker: TrackerConfig,
    /// Seeking.
    #[serde(default)]
    pub seeking: SeekingConfig,
    /// Enclosing.
    #[serde(default)]
    pub enclosing: EnclosingConfig,
    /// Herding.
    #[serde(default)]
    pub herding: HerdingConfig,
    /// Defender losses (`[[faults]]`), in any order; none by default.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub faults: Vec<FaultConfig>,
}

/// A defender lost at a time (`[[faults]] defender = 3, at_s = 50.0`): from then on it stops
/// (its input is zero and drag brings it to rest) and leaves its net; its team re-meshes or takes
/// a reserve (`docs/paper_map.md`, "Faults").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultConfig {
    /// The lost defender's index in `defenders.positions_m`.
    pub defender: usize,
    /// When it is lost [s] (≥ 0).
    pub at_s: f64,
}

/// A validated scenario: every value finite and in range, physics consistent. Only this type
/// enters the simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The configuration as resolved (defaults filled in); serialised into `summary.json`.
    pub config: ScenarioConfig,
    /// Defenders' input bound and drag.
    pub defender_limits: AgentLimits,
    /// Attackers' input bound and drag.
    pub attacker_limits: AgentLimits,
    /// The attackers' validated behaviour.
    pub attacker_model: CheckedAttackerModel,
    /// ρ_sn [m] from the radius rule.
    pub rho_sn_m: f64,
    /// The smallest N_d the formation needs (Algorithm 1 over the stored table).
    pub min_defenders: usize,
}

impl Scenario {
    /// Number of defenders N_d.
    pub fn n_defenders(&self) -> usize {
        self.config.defenders.positions_m.len()
    }

    /// Number of attackers N_a.
    pub fn n_attackers(&self) -> usize {
        self.config.attackers.positions_m.len()
    }

    /// The embedded default scenario.
    pub fn default_embedded() -> Result<Scenario, ScenarioError> {
        let (name, text) = BUNDLED[0];
        Scenario::from_toml(name, text)
    }

    /// Parses and validates TOML text; `source_name` names it in errors.
    pub fn from_toml(source_name: &str, text: &str) -> Result<Scenario, ScenarioError> {
        let config = parse_config(source_name, text)?;
        config
            .validate()
            .map_err(|error| ScenarioError::Invalid { source_name: source_name.to_owned(), error })
    }
}

/// Loads a scenario by bundled name (`default`, `straight-to-goal`, …) or by TOML file path.
pub fn load_scenario(name_or_path: &str) -> Result<Scenario, ScenarioError> {
    if let Some((name, text)) = BUNDLED.iter().find(|(n, _)| *n == name_or_path) {
        return Scenario::from_toml(name, text);
    }
    let text = std::fs::read_to_string(name_or_path)
        .map_err(|e| ScenarioError::Read { path: name_or_path.to_owned(), reason: e.to_string() })?;
    Scenario::from_toml(name_or_path, &text)
}

/// `[x, y, z]`: exactly three numbers (serde's fixed-size arrays drop extra TOML elements).
fn triple<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    <[f64; 3]>::try_from(v.as_slice())
        .map_err(|_| serde::de::Error::invalid_length(v.len(), &"3 numbers [x, y, z]"))
}

/// A list of [`triple`]s.
fn triples<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<[f64; 3]>, D::Error> {
    #[derive(Deserialize)]
    struct Triple(#[serde(deserialize_with = "triple")] [f64; 3]);
    Ok(Vec::<Triple>::deserialize(d)?.into_iter().map(|t| t.0).collect())
}

fn finite_vec(field: &str, v: [f64; 3]) -> Result<Vec3, ParamError> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(Vec3::from_array(v))
    } else {
        Err(ParamError::new(field, format!("{v:?}"), "three finite numbers"))
    }
}

/// A scenario name is any non-empty text without control characters (it is shown in outputs and
/// pages, always as text); the default output folder is [`folder_name`] of it.
fn check_name(name: &str) -> Result<(), ParamError> {
    if !name.trim().is_empty() && !name.chars().any(char::is_control) {
        Ok(())
    } else {
        Err(ParamError::new("name", format!("{name:?}"), "a non-empty name without control characters"))
    }
}

/// The one path component `runs/<name>/` uses for a scenario name: `/`, `\` and a leading `.`
/// become `_`, so no name can leave `runs/` or name a hidden folder.
///
/// ```
/// use stringnet_sim::scenario::folder_name;
/// assert_eq!(folder_name("default"), "default");
/// assert_eq!(folder_name("</script><script>alert(1)</script>"), "<_script><script>alert(1)<_script>");
/// assert_eq!(folder_name(".."), "_.");
/// ```
pub fn folder_name(name: &str) -> String {
    let mut folder: String = name.chars().map(|c| if c == '/' || c == '\\' { '_' } else { c }).collect();
    if folder.starts_with('.') {
        folder.replace_range(0..1, "_");
    }
    folder
}

/// `S` must not overlap `P`: `|c_s − c_p| ≥ ρ_s + ρ_p` (an attacker herded into an overlapping
/// `S` would be inside `P`).
fn check_areas_apart(protected: &BallConfig, safe: &BallConfig) -> Result<(), ParamError> {
    let distance_m = Vec3::from_array(safe.centre_m).distance(Vec3::from_array(protected.centre_m));
    let least_m = safe.radius_m + protected.radius_m;
    if distance_m >= least_m {
        Ok(())
    } else {
        Err(ParamError::new(
            "safe_area.centre_m",
            format!("{:?} ({distance_m:.2} m from protected_area.centre_m)", safe.centre_m),
            format!(
                "at least safe_area.radius_m + protected_area.radius_m = {least_m} m from protected_area.centre_m (S must not overlap P)"
            ),
        ))
    }
}

impl ScenarioConfig {
    /// Checks every field once and resolves the derived quantities.
    pub fn validate(&self) -> Result<Scenario, ParamError> {
        positive("drag_coeff", self.drag_coeff)?;
        let t = &self.time;
        positive("time.dt_s", t.dt_s)?;
        positive("time.t_max_s", t.t_max_s)?;
        // At least one step fits in the run, and at most MAX_STEPS (a run that would take hours).
        if !(t.dt_s <= t.t_max_s && t.t_max_s / t.dt_s <= MAX_STEPS) {
            return Err(ParamError::new(
                "time.dt_s",
                t.dt_s,
                format!("at most time.t_max_s = {} and at least time.t_max_s / {MAX_STEPS:e}", t.t_max_s),
            ));
        }
        positive("time.record_every_s", t.record_every_s)?;
        positive("time.stall_s", t.stall_s)?;
        check_name(&self.name)?;
        for (section, ball) in [("protected_area", &self.protected_area), ("safe_area", &self.safe_area)] {
            finite_vec(&format!("{section}.centre_m"), ball.centre_m)?;
            positive(&format!("{section}.radius_m"), ball.radius_m)?;
        }
        check_areas_apart(&self.protected_area, &self.safe_area)?;
        let attacker_limits = AgentLimits::new(self.attackers.max_accel_mps2, self.drag_coeff)
            .map_err(|e| e.within("attackers"))?;
        let defender_limits = AgentLimits::new(self.defenders.max_accel_mps2, self.drag_coeff)
            .map_err(|e| e.within("defenders"))?;
        for (section, limits) in [("attackers", &attacker_limits), ("defenders", &defender_limits)] {
            if !limits.max_speed_mps().is_finite() {
                return Err(ParamError::new(
                    "drag_coeff",
                    self.drag_coeff,
                    format!(
                        "large enough that the {section}' top speed sqrt(max_accel_mps2 / drag_coeff) is finite"
                    ),
                ));
            }
        }
        if self.attackers.max_accel_mps2 >= self.defenders.max_accel_mps2 {
            return Err(ParamError::new(
                "attackers.max_accel_mps2",
                self.attackers.max_accel_mps2,
                format!(
                    "< defenders.max_accel_mps2 = {} (defenders must be faster)",
                    self.defenders.max_accel_mps2
                ),
            ));
        }
        positive("attackers.radius_m", self.attackers.radius_m)?;
        positive("defenders.radius_m", self.defenders.radius_m)?;
        positive("defenders.sensing_radius_m", self.defenders.sensing_radius_m)?;
        if let Some(noise) = &self.defenders.noise {
            noise.check().map_err(|e| e.within("defenders.noise"))?;
        }
        if self.attackers.positions_m.is_empty() {
            return Err(ParamError::new("attackers.positions_m", "[]", "at least one attacker"));
        }
        let protected_centre = Vec3::from_array(self.protected_area.centre_m);
        for (i, p) in self.attackers.positions_m.iter().enumerate() {
            let p = finite_vec(&format!("attackers.positions_m[{i}]"), *p)?;
            if p.distance(protected_centre) <= self.protected_area.radius_m {
                return Err(ParamError::new(
                    format!("attackers.positions_m[{i}]"),
                    format!("{:?}", p.to_array()),
                    "outside the protected area",
                ));
            }
        }
        let defenders: Vec<Vec3> = self
            .defenders
            .positions_m
            .iter()
            .enumerate()
            .map(|(j, p)| finite_vec(&format!("defenders.positions_m[{j}]"), *p))
            .collect::<Result<_, _>>()?;
        for (j, a) in defenders.iter().enumerate() {
            if let Some(k) =
                defenders[j + 1..].iter().position(|b| a.distance(*b) < 2.0 * self.defenders.radius_m)
            {
                return Err(ParamError::new(
                    format!("defenders.positions_m[{}]", j + 1 + k),
                    format!("{:?}", defenders[j + 1 + k].to_array()),
                    format!("at least 2 defender radii from defenders.positions_m[{j}]"),
                ));
            }
        }
        let attacker_model = self.attackers.model.check().map_err(|e| e.within("attackers.model"))?;
        attacker_model
            .check_attacker_count(self.attackers.positions_m.len())
            .map_err(|e| e.within("attackers.model"))?;

        let s = &self.stringnet;
        positive("stringnet.max_edge_m", s.max_edge_m)?;
        positive("stringnet.swarm_radius_m", s.swarm_radius_m)?;
        positive("stringnet.tracking_error_m", s.tracking_error_m)?;
        non_negative("stringnet.plane_edge_margin_m", s.plane_edge_margin_m)?;
        if s.plane_edge_margin_m >= s.max_edge_m {
            return Err(ParamError::new(
                "stringnet.plane_edge_margin_m",
                s.plane_edge_margin_m,
                format!("< stringnet.max_edge_m = {}", s.max_edge_m),
            ));
        }
        let rho_sn_m = sphere_radius_m(s.radius_rule, s.swarm_radius_m, s.tracking_error_m, s.max_edge_m)
            .map_err(|e| e.within("stringnet"))?;
        let min_defenders = min_defenders(s.max_edge_m, rho_sn_m, StartRule::Table, TABLE_MAX_N)
            .map_err(|_| {
                ParamError::new(
                    "stringnet.max_edge_m",
                    s.max_edge_m,
                    format!("large enough that some N <= {TABLE_MAX_N} meets Condition 1 at rho_sn = {rho_sn_m:.2} m"),
                )
            })?
            .n_defenders;
        let n_d = self.defenders.positions_m.len();
        if n_d < min_defenders {
            return Err(ParamError::new(
                "defenders.positions_m",
                format!("{n_d} defenders"),
                format!(
                    "at least {min_defenders} defenders (Algorithm 1 for R̄_sb/ρ_sn = {:.3})",
                    s.max_edge_m / rho_sn_m
                ),
            ));
        }
        // A team whose own sphere breaks Condition 1 (R_rel is not monotone in N) is not refused:
        // its net is formed from the largest admissible subset (docs/paper_map.md, "Errors,
        // validation and dominance").

        let g = &self.gathering;
        non_negative("gathering.lead_s", g.lead_s)?;
        in_open_interval("gathering.planning_margin", g.planning_margin, 0.0, 1.0)?;
        positive("gathering.arrival_tolerance_m", g.arrival_tolerance_m)?;
        positive("gathering.arrival_speed_mps", g.arrival_speed_mps)?;
        non_negative("gathering.keep_out_extra_m", g.keep_out_extra_m)?;

        let tr = &self.tracker;
        in_open_interval("tracker.alpha2", tr.alpha2, 0.0, 1.0)?;
        positive("tracker.position_saturation_mps2", tr.position_saturation_mps2)?;
        positive("tracker.velocity_saturation_mps2", tr.velocity_saturation_mps2)?;
        let feedback = tr.position_saturation_mps2 + tr.velocity_saturation_mps2;
        let budget = (1.0 - g.planning_margin) * self.defenders.max_accel_mps2;
        if feedback > budget + 1e-9 {
            return Err(ParamError::new(
                "tracker.position_saturation_mps2",
                tr.position_saturation_mps2,
                format!(
                    "such that position + velocity saturations ≤ (1 − planning_margin)·ū_d = {budget:.3} m/s² (now {feedback:.3})"
                ),
            ));
        }

        let sk = &self.seeking;
        positive("seeking.position_gain", sk.position_gain)?;
        non_negative("seeking.velocity_gain", sk.velocity_gain)?;
        positive("seeking.cap_fraction_of_attacker_accel", sk.cap_fraction_of_attacker_accel)?;
        positive("seeking.attitude_gain", sk.attitude_gain)?;
        positive("seeking.attitude_damping", sk.attitude_damping)?;
        positive("seeking.max_angular_accel_radps2", sk.max_angular_accel_radps2)?;
        positive("seeking.end_distance_m", sk.end_distance_m)?;
        positive("seeking.end_angle_deg", sk.end_angle_deg)?;
        positive("enclosing.morph_s", self.enclosing.morph_s)?;
        let h = &self.herding;
        positive("herding.position_gain", h.position_gain)?;
        non_negative("herding.velocity_gain", h.velocity_gain)?;
        in_open_interval(
            "herding.cap_fraction_of_attacker_accel",
            h.cap_fraction_of_attacker_accel,
            0.0,
            1.0,
        )?;
        non_negative("herding.ramp_s", h.ramp_s)?;
        for (k, f) in self.faults.iter().enumerate() {
            if f.defender >= n_d {
                return Err(ParamError::new(
                    format!("faults[{k}].defender"),
                    f.defender,
                    format!("a defender index below {n_d}"),
                ));
            }
            // A defender is lost once: a second loss of it would be ignored without a word.
            if let Some(first) = self.faults[..k].iter().position(|e| e.defender == f.defender) {
                return Err(ParamError::new(
                    format!("faults[{k}].defender"),
                    f.defender,
                    format!("a defender that no earlier fault loses (faults[{first}] loses it)"),
                ));
            }
            non_negative(&format!("faults[{k}].at_s"), f.at_s)?;
        }

        Ok(Scenario {
            config: self.clone(),
            defender_limits,
            attacker_limits,
            attacker_model,
            rho_sn_m,
            min_defenders,
        })
    }
}

impl Default for TimeConfig {
    fn default() -> Self {
        Self { dt_s: 0.01, t_max_s: 600.0, record_every_s: 0.1, stall_s: 20.0 }
    }
}

impl Default for AttackersConfig {
    fn default() -> Self {
        Self {
            max_accel_mps2: 7.2,
            radius_m: 0.5,
            positions_m: Default::default(),
            model: Default::default(),
        }
    }
}

impl Default for DefendersConfig {
    fn default() -> Self {
        Self {
            max_accel_mps2: 21.0,
            radius_m: 0.5,
            positions_m: Default::default(),
            sensing_radius_m: 1000.0,
            noise: None,
        }
    }
}

impl Default for StringNetConfig {
    fn default() -> Self {
        Self {
            max_edge_m: 84.6,
            swarm_radius_m: 45.0,
            tracking_error_m: 10.0,
            radius_rule: Default::default(),
            plane_edge_margin_m: 4.0,
        }
    }
}

impl Default for GatheringConfig {
    fn default() -> Self {
        Self {
            lead_s: 16.0,
            planning_margin: 0.8,
            arrival_tolerance_m: 2.0,
            arrival_speed_mps: 1.0,
            keep_out_extra_m: 10.0,
        }
    }
}

impl Default for TrackerConfig {
    fn default() -> Self {
        Self { alpha2: 0.9, position_saturation_mps2: 2.5, velocity_saturation_mps2: 1.7 }
    }
}

impl Default for SeekingConfig {
    fn default() -> Self {
        Self {
            position_gain: 0.02,
            velocity_gain: 0.1,
            cap_fraction_of_attacker_accel: 0.6,
            attitude_gain: 0.05,
            attitude_damping: 0.35,
            max_angular_accel_radps2: 0.03,
            end_distance_m: 5.0,
            end_angle_deg: 3.0,
        }
    }
}

impl Default for EnclosingConfig {
    fn default() -> Self {
        Self { morph_s: 15.0 }
    }
}

impl Default for HerdingConfig {
    fn default() -> Self {
        Self { position_gain: 0.02, velocity_gain: 0.1, cap_fraction_of_attacker_accel: 0.7, ramp_s: 20.0 }
    }
}

fn default_seed() -> u64 {
    1
}

fn default_drag_coeff() -> f64 {
    0.2
}

#[cfg(test)]
mod tests {
    use super::*;

    fn default_text() -> &'static str {
        BUNDLED[0].1
    }

    fn error_of(text: &str) -> String {
        Scenario::from_toml("test.toml", text).expect_err("must be rejected").to_string()
    }

    #[test]
    fn every_bundled_scenario_validates() {
        for (name, text) in BUNDLED {
            let s = Scenario::from_toml(name, text).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(s.config.name, *name);
            assert!(s.n_defenders() >= s.min_defenders);
        }
    }

    #[test]
    fn default_scenario_resolves_the_spec_numbers() {
        let s = Scenario::default_embedded().unwrap();
        assert_eq!((s.n_defenders(), s.n_attackers()), (20, 6));
        assert!((s.rho_sn_m - 73.5576).abs() < 1e-3);
        assert_eq!(s.min_defenders, 12);
        assert!((s.defender_limits.max_speed_mps() - 10.247).abs() < 1e-3);
        assert!((s.attacker_limits.max_speed_mps() - 6.0).abs() < 1e-12);
    }

    #[test]
    fn unknown_field_is_named_with_its_line() {
        let text = default_text().replace("[time]\n", "[time]\nwarp_factor = 9\n");
        let e = error_of(&text);
        assert!(e.contains("warp_factor") && e.contains("line "), "{e}");
        assert!(!e.contains('\n'));
    }

    #[test]
    fn wrong_type_is_named() {
        let text = default_text().replace("dt_s = 0.01", "dt_s = \"fast\"");
        let e = error_of(&text);
        assert!(e.contains("time.dt_s") && e.contains("line 7"), "{e}");
        let text = default_text().replace("[-450.0, 100.0, 150.0]", "[-450.0, 100.0]");
        assert!(error_of(&text).contains("attackers.positions_m"), "{}", error_of(&text));
        let text = default_text().replace("radius_rule = \"conservative\"", "radius_rule = \"fancy\"");
        assert!(error_of(&text).contains("stringnet.radius_rule"), "{}", error_of(&text));
    }

    #[test]
    fn attackers_not_slower_than_defenders_are_rejected() {
        let text = default_text().replace("max_accel_mps2 = 7.2", "max_accel_mps2 = 21.0");
        assert!(error_of(&text).contains("attackers.max_accel_mps2"));
    }

    #[test]
    fn too_few_defenders_are_rejected() {
        // Keep 8 of the 20 defenders: below the 12 that Algorithm 1 requires.
        let e = error_of(&with_defenders(8));
        assert!(e.contains("defenders.positions_m") && e.contains("at least 12"), "{e}");
    }

    #[test]
    fn negative_radius_and_nan_are_rejected_naming_the_field() {
        let text = default_text().replace("radius_m = 40.0", "radius_m = -40.0");
        assert!(error_of(&text).contains("protected_area.radius_m"));
        let text = default_text().replace("max_edge_m = 84.6", "max_edge_m = nan");
        assert!(error_of(&text).contains("stringnet.max_edge_m"));
        let text = default_text().replace("[-450.0, 100.0, 150.0]", "[-450.0, nan, 150.0]");
        assert!(error_of(&text).contains("attackers.positions_m[0]"));
        let text = default_text().replace("tracking_error_m = 10.0", "tracking_error_m = -1.0");
        assert!(error_of(&text).contains("stringnet.tracking_error_m"));
        // b_d = 0 would make the closing tolerance 0: the net could never close.
        let text = default_text().replace("tracking_error_m = 10.0", "tracking_error_m = 0.0");
        assert!(error_of(&text).contains("stringnet.tracking_error_m"));
    }

    /// Keeps the first `n` defenders of the default scenario.
    fn with_defenders(n: usize) -> String {
        let start = default_text().find("[defenders]").unwrap();
        let (head, tail) = default_text().split_at(start);
        let mut kept = 0;
        let tail: String = tail
            .lines()
            .filter(|l| {
                let is_position = l.trim_start().starts_with('[') && l.contains(", 20.0]");
                kept += usize::from(is_position);
                !is_position || kept <= n
            })
            .map(|l| format!("{l}\n"))
            .collect();
        format!("{head}{tail}")
    }

    #[test]
    fn a_defender_count_whose_own_net_breaks_condition_1_is_accepted() {
        // R_rel is not monotone: 12 defenders meet Condition 1 (1.051 ρ) but 13 do not
        // (86.66 m > 84.6 m); 13 are accepted, the net is formed from an admissible subset.
        assert!(Scenario::from_toml("12", &with_defenders(12)).is_ok());
        assert!(Scenario::from_toml("13", &with_defenders(13)).is_ok());
        let e = error_of(&with_defenders(11));
        assert!(e.contains("defenders.positions_m") && e.contains("at least 12"), "{e}");
    }

    fn parse_error_of(text: &str) -> ScenarioError {
        Scenario::from_toml("test.toml", text).expect_err("must be rejected")
    }

    #[test]
    fn missing_field_names_its_full_dotted_path() {
        let text = default_text().replace("radius_m = 40.0\n", "");
        let e = parse_error_of(&text);
        assert_eq!(e.field(), Some("protected_area.radius_m"), "{e}");
        assert!(e.to_string().starts_with("test.toml: protected_area.radius_m: missing"), "{e}");
        // A file with only a name blames the first missing section, not `name`.
        let e = parse_error_of("name = \"x\"\n");
        assert_eq!(e.field(), Some("protected_area"), "{e}");
        let text = default_text().replace("[safe_area]", "[safe_area_typo]");
        let e = parse_error_of(&text);
        assert_eq!(e.field(), Some("safe_area_typo"), "{e}");
    }

    #[test]
    fn type_errors_and_unknown_keys_name_the_full_path() {
        let text = default_text().replace("[time]\n", "[time]\nwarp_factor = 9\n");
        let e = parse_error_of(&text);
        assert_eq!(e.field(), Some("time.warp_factor"), "{e}");
        let text = default_text().replace("[-450.0, 100.0, 175.0]", "[-450.0, \"a\", 175.0]");
        assert_eq!(parse_error_of(&text).field(), Some("attackers.positions_m[3][1]"));
        let text = default_text().replace("seed = 1", "seed = -1");
        assert_eq!(parse_error_of(&text).field(), Some("seed"));
        let text =
            default_text().replace("[attackers]\n", "[attackers.model]\nkind = \"nope\"\n[attackers]\n");
        let e = parse_error_of(&text);
        assert_eq!(e.field(), Some("attackers.model.kind"), "{e}");
        assert!(e.to_string().contains("unknown variant"), "{e}");
        // Inside the (internally tagged) model, a wrong type names the model's key.
        let model = "[attackers.model]\nleader_goal_gain = \"high\"\nkind = \"leader_follower\"\n";
        let e = parse_error_of(&format!("{}\n{model}", default_text()));
        assert_eq!(e.field(), Some("attackers.model.leader_goal_gain"), "{e}");
        assert!(e.to_string().contains("invalid type"), "{e}");
        let text = format!("{}\n[attackers.model]\nkind = \"leader_follower\"\nwarp = 1\n", default_text());
        let e = parse_error_of(&text);
        assert_eq!(e.field(), Some("attackers.model.warp"), "{e}");
        let text = format!("{}\n[attackers.model]\nkind = 3\n", default_text());
        assert_eq!(parse_error_of(&text).field(), Some("attackers.model.kind"));
        let text = format!("{}\n[attackers.model]\nsensing_radius_m = 1.0\n", default_text());
        assert_eq!(parse_error_of(&text).field(), Some("attackers.model.kind"));
    }

    #[test]
    fn safe_area_overlapping_protected_area_is_rejected() {
        // |c_s − c_p| = 327.9 m: ρ_s = 280 m clears ρ_p = 40 m, 290 m does not.
        let text = default_text().replace("radius_m = 100.0", "radius_m = 280.0");
        assert!(Scenario::from_toml("t", &text).is_ok());
        let text = default_text().replace("radius_m = 100.0", "radius_m = 290.0");
        let e = parse_error_of(&text);
        assert_eq!(e.field(), Some("safe_area.centre_m"), "{e}");
        assert!(e.to_string().contains("must not overlap"), "{e}");
    }

    /// A swarm outside the defenders' sensing range at t = 0 is not bad input (the defenders
    /// wait until they sense it).
    #[test]
    fn a_swarm_beyond_the_sensing_range_validates() {
        let text = default_text().replace("sensing_radius_m = 1000.0", "sensing_radius_m = 300.0");
        assert!(Scenario::from_toml("t", &text).is_ok());
    }

    #[test]
    fn a_drag_so_small_that_top_speeds_overflow_is_rejected() {
        let text = default_text().replace("drag_coeff = 0.2", "drag_coeff = 1e-308");
        assert_eq!(parse_error_of(&text).field(), Some("drag_coeff"));
    }

    #[test]
    fn an_empty_name_or_one_with_control_characters_is_rejected() {
        for bad in ["", "  ", "a\\nb", "a\\u0007b"] {
            let text = default_text().replace("name = \"default\"", &format!("name = \"{bad}\""));
            assert_eq!(parse_error_of(&text).field(), Some("name"), "{bad:?}");
        }
        // Any other text is a name; the output folder is made safe by `folder_name`.
        let text = default_text().replace("name = \"default\"", "name = \"a/../b\"");
        assert!(Scenario::from_toml("t", &text).is_ok());
        assert_eq!(folder_name("a/../b"), "a_.._b");
    }

    #[test]
    fn attackers_inside_p_and_coincident_defenders_are_rejected() {
        let text = default_text().replace("[-450.0, 100.0, 150.0]", "[10.0, 0.0, 0.0]");
        assert!(error_of(&text).contains("attackers.positions_m[0]"));
        let text = default_text().replace("[60.0, -22.5, 20.0]", "[45.0, -22.5, 20.0]");
        let e = error_of(&text);
        assert!(e.contains("defenders.positions_m[4]") && e.contains("defenders.positions_m[0]"), "{e}");
    }

    #[test]
    fn missing_file_is_a_read_error() {
        let e = load_scenario("/nonexistent/scenario.toml").unwrap_err().to_string();
        assert!(e.contains("/nonexistent/scenario.toml") && e.contains("cannot read"), "{e}");
    }
}
