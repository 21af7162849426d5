//! Attacker policies behind one small trait, selected by [`AttackerModel`] in the scenario.
//!
//! Every attacker obeys `ṙ = v`, `v̇ = u − C_D |v| v`, `|u| ≤ ū_a` (paper §II, eq. 1); a policy
//! maps what the attackers can sense ([`AttackerView`]) to the commands `u_i`. The defenders never
//! read the policy: they only perceive attacker states (`crate::perception`). Adding a behaviour
//! (e.g. one that aims at the largest gap of the net) is a new type implementing
//! [`AttackerPolicy`] plus a variant of [`AttackerModel`]; the simulation loop does not change.
//!
//! Shipped models:
//! - [`leader_follower`]: the authors' own leader–follower model (design §B4.2, [CODE]
//!   `controlAttacker4.m`) ported to 3D; risk-averse (repelled by defenders and the net);
//! - [`straight_to_goal`]: non-risk-averse, full speed straight at `P`, goal kept during herding,
//!   stopped only by the physical net (design "Attackers");
//! - the adversarial models (`docs/paper_map.md`, "Adversarial attackers, clusters, allocation
//!   (issue 10)"), all deciding only from what the swarm senses, bounded by `ū_a`, not repelled by
//!   nets: [`evade`] (around the defenders' bounding ball), [`split`] (in 2–4 groups on different
//!   sides), [`feint`] (hold a standoff, dash once the defenders stop), [`altitude`] (over or
//!   under), [`press`] (push at the net from inside), [`scripted`] (red-team waypoints). Their
//!   shared kernels are in [`steer`].
//!
//! # References
//! - Zhang, Chipade, Panagou, *Herding an adversarial swarm in three-dimensional spaces*, ACC 2021, §II.
//! - Chipade, Panagou, IEEE T-RO 37(6), 2021, §II-C; the authors' MATLAB code
//!   `vishnuchipade/StringNet_Herding` (`controlAttacker4.m`, `AllParameters.m`).

pub mod altitude;
pub mod evade;
pub mod feint;
pub mod leader_follower;
pub mod press;
pub mod scripted;
pub mod split;
pub mod steer;
pub mod straight_to_goal;
#[cfg(test)]
mod test_support;

use serde::{Deserialize, Serialize};
use stringnet_math::Vec3;
use stringnet_math::dynamics::AgentLimits;
use stringnet_math::param::ParamError;

pub use altitude::{AltitudeParams, VerticalDirection};
pub use evade::{Evade, EvadeParams, SideRule};
pub use feint::{Feint, FeintParams};
pub use leader_follower::{LeaderFollower, LeaderFollowerChecked, LeaderFollowerParams};
pub use press::{Press, PressParams, PressTarget};
pub use scripted::{ScriptGroup, Scripted, ScriptedParams};
pub use split::{Split, SplitParams};
pub use straight_to_goal::{StraightToGoal, StraightToGoalParams};

/// What the attackers can sense at one step, from the frozen snapshot. A policy must use only
/// the defenders and faces within its own sensing radius; the view holds everything and the
/// policy culls (so the sensing radius is the policy's parameter).
#[derive(Debug, Clone, Copy)]
pub struct AttackerView<'a> {
    /// Attacker positions [m; world], index = attacker id; index 0 is the leader.
    pub positions_m: &'a [Vec3],
    /// Attacker velocities [m/s; world].
    pub velocities_mps: &'a [Vec3],
    /// Defender positions [m; world] (also the net's corners).
    pub defender_positions_m: &'a [Vec3],
    /// Defender velocities [m/s; world].
    pub defender_velocities_mps: &'a [Vec3],
    /// Attached net faces `[j, k, l]` by defender index (empty while no net is attached).
    pub net_faces: &'a [[usize; 3]],
    /// Centre of the protected area `P` [m; world]: the attackers' goal.
    pub protected_centre_m: Vec3,
    /// Whether the defenders have started herding (the leader–follower model then drops its goal
    /// term, as [CODE] does with `flagHerd`).
    pub herding_started: bool,
    /// Mission time [s] (the feint's wait and the scripted groups' start times).
    pub time_s: f64,
}

/// An attacker behaviour: commands for every attacker from what they sense.
pub trait AttackerPolicy: std::fmt::Debug + Send {
    /// Write the command `u_i` [m/s²; world] of every attacker into `out` (same length as
    /// `view.positions_m`), each with `|u_i| ≤ ū_a`.
    fn commands(&mut self, view: &AttackerView<'_>, out: &mut [Vec3]);

    /// The policy's decision period [s] (default 0: every step). The mission calls
    /// [`AttackerPolicy::commands`] on the steps that are multiples of the period (rounded to whole
    /// steps, at least 1) and holds the last commands in between (zero-order hold); the held
    /// commands are the world's `attacker_inputs_mps2`, so a checkpoint resumes mid-hold exactly.
    fn decision_period_s(&self) -> f64 {
        0.0
    }

    /// What the policy remembers between steps, for a checkpoint (default: nothing). A policy
    /// rebuilt by [`CheckedAttackerModel::build`] and given this memory by
    /// [`AttackerPolicy::restore_memory`] must command exactly what the original would.
    fn memory(&self) -> serde_json::Value {
        serde_json::Value::Null
    }

    /// Restores memory written by [`AttackerPolicy::memory`]; `Err` names what does not fit.
    fn restore_memory(&mut self, memory: &serde_json::Value) -> Result<(), String> {
        let _ = memory;
        Ok(())
    }
}

/// The attacker model of a scenario (`[attackers.model]`, `kind = "leader_follower"` (default),
/// `"straight_to_goal"`, `"evade"`, `"split"`, `"feint"`, `"altitude"`, `"press"` or
/// `"scripted"`; every parameter optional, defaults documented per field).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum AttackerModel {
    /// The authors' leader–follower model, risk-averse (design §B4.2).
    LeaderFollower(LeaderFollowerParams),
    /// Non-risk-averse: straight at `P` at full speed, no repulsion.
    StraightToGoal(StraightToGoalParams),
    /// Around the defenders' bounding ball.
    Evade(EvadeParams),
    /// In groups, on different sides of the defenders.
    Split(SplitParams),
    /// Holds a standoff, dashes once the defenders stop.
    Feint(FeintParams),
    /// Over or under the defenders.
    Altitude(AltitudeParams),
    /// Straight at `P`, then pushes at the net from inside.
    Press(PressParams),
    /// Red-team waypoint groups.
    Scripted(ScriptedParams),
}

impl Default for AttackerModel {
    fn default() -> Self {
        Self::LeaderFollower(LeaderFollowerParams::default())
    }
}

/// An [`AttackerModel`] whose parameters passed [`AttackerModel::check`].
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedAttackerModel {
    model: AttackerModel,
    prepared: Prepared,
}

/// The validated parameters, prepared for building a policy.
#[derive(Debug, Clone, PartialEq)]
enum Prepared {
    LeaderFollower(Box<LeaderFollowerChecked>),
    StraightToGoal(StraightToGoalParams),
    Evade(EvadeParams),
    Split(SplitParams),
    Feint(FeintParams),
    Altitude(AltitudeParams),
    Press(PressParams),
    Scripted(ScriptedParams),
}

impl AttackerModel {
    /// Validate the parameters once; the error names the field (without the section prefix: the
    /// scenario adds `attackers.model.` with [`ParamError::within`]).
    pub fn check(&self) -> Result<CheckedAttackerModel, ParamError> {
        let prepared = match self {
            Self::LeaderFollower(p) => Prepared::LeaderFollower(Box::new(p.check()?)),
            Self::StraightToGoal(p) => {
                p.check()?;
                Prepared::StraightToGoal(*p)
            }
            Self::Evade(p) => {
                p.check()?;
                Prepared::Evade(*p)
            }
            Self::Split(p) => {
                p.check()?;
                Prepared::Split(*p)
            }
            Self::Feint(p) => {
                p.check()?;
                Prepared::Feint(*p)
            }
            Self::Altitude(p) => {
                p.check()?;
                Prepared::Altitude(*p)
            }
            Self::Press(p) => {
                p.check()?;
                Prepared::Press(*p)
            }
            Self::Scripted(p) => {
                p.check()?;
                Prepared::Scripted(p.clone())
            }
        };
        Ok(CheckedAttackerModel { model: self.clone(), prepared })
    }
}

impl CheckedAttackerModel {
    /// The validated model.
    pub fn model(&self) -> &AttackerModel {
        &self.model
    }

    /// Check the parameters that depend on the number of attackers `n` (the scripted groups'
    /// member indices); the error names the field.
    pub fn check_attacker_count(&self, n: usize) -> Result<(), ParamError> {
        match &self.prepared {
            Prepared::Scripted(p) => p.check_members(n),
            _ => Ok(()),
        }
    }

    /// The policy for a swarm starting at `initial_positions_m` (the leader–follower model keeps
    /// the followers' initial offsets to the leader) with the attackers' limits `ū_a`, `C_D`.
    pub fn build(&self, limits: AgentLimits, initial_positions_m: &[Vec3]) -> Box<dyn AttackerPolicy> {
        match &self.prepared {
            Prepared::LeaderFollower(p) => Box::new(LeaderFollower::new(p, limits, initial_positions_m)),
            Prepared::StraightToGoal(p) => Box::new(StraightToGoal::new(p, limits)),
            Prepared::Evade(p) => Box::new(Evade::new(p, limits, SideRule::Shortest)),
            Prepared::Split(p) => Box::new(Split::new(p, limits)),
            Prepared::Feint(p) => Box::new(Feint::new(p, limits)),
            Prepared::Altitude(p) => Box::new(p.build(limits)),
            Prepared::Press(p) => Box::new(Press::new(p, limits)),
            Prepared::Scripted(p) => Box::new(Scripted::new(p, limits, initial_positions_m)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_kind_is_read_from_toml_and_unknown_fields_are_rejected() {
        let m: AttackerModel = toml::from_str("kind = \"straight_to_goal\"").unwrap();
        assert!(matches!(m, AttackerModel::StraightToGoal(_)));
        let m: AttackerModel =
            toml::from_str("kind = \"leader_follower\"\nsensing_radius_m = 120.0").unwrap();
        let AttackerModel::LeaderFollower(p) = m else { panic!("wrong kind") };
        assert_eq!(p.sensing_radius_m, 120.0);
        assert_eq!(p.leader_goal_gain, LeaderFollowerParams::default().leader_goal_gain);
        let e =
            toml::from_str::<AttackerModel>("kind = \"leader_follower\"\nsensing_radius = 1.0").unwrap_err();
        assert!(e.to_string().contains("sensing_radius"), "{e}");
        assert!(toml::from_str::<AttackerModel>("kind = \"greedy\"").is_err());
    }

    #[test]
    fn adversarial_models_read_their_spec_parameters_and_reject_unknown_keys() {
        let parse = |s: &str| toml::from_str::<AttackerModel>(s);
        let AttackerModel::Evade(e) = parse("kind = \"evade\"").unwrap() else { panic!("evade") };
        assert_eq!((e.sensing_radius_m, e.trigger_distance_m, e.clearance_m), (400.0, 250.0, 60.0));
        let AttackerModel::Split(s) = parse("kind = \"split\"\ngroups = 3").unwrap() else { panic!("split") };
        assert_eq!(s.groups, 3);
        let AttackerModel::Feint(f) = parse("kind = \"feint\"").unwrap() else { panic!("feint") };
        assert_eq!((f.standoff_m, f.wait_s), (220.0, 5.0));
        let AttackerModel::Altitude(a) = parse("kind = \"altitude\"\ndirection = \"down\"").unwrap() else {
            panic!("altitude")
        };
        assert_eq!(a.direction, VerticalDirection::Down);
        let AttackerModel::Press(p) = parse("kind = \"press\"\ntarget = \"vertex\"").unwrap() else {
            panic!("press")
        };
        assert_eq!(p.target, PressTarget::Vertex);
        let scripted = "kind = \"scripted\"\n[[groups]]\nmembers = [0, 1, 2]\nstart_s = 0.0\n\
                        waypoints_m = [[-300.0, 300.0, 150.0], [-100.0, 250.0, 60.0]]";
        let AttackerModel::Scripted(sc) = parse(scripted).unwrap() else { panic!("scripted") };
        assert_eq!(sc.groups[0].members, vec![0, 1, 2]);
        let checked = AttackerModel::Scripted(sc).check().unwrap();
        assert!(checked.check_attacker_count(3).is_ok());
        assert_eq!(checked.check_attacker_count(2).unwrap_err().field, "groups[0].members[2]");
        for bad in [
            "kind = \"evade\"\nclearance = 1.0",
            "kind = \"split\"\ngroup = 2",
            "kind = \"feint\"\nstandoff = 1.0",
            "kind = \"altitude\"\ndirection = \"sideways\"",
            "kind = \"press\"\ntarget = \"face\"",
            "kind = \"scripted\"\n[[groups]]\nmembers = [0]\nwaypoints_m = [[0.0, 0.0, 0.0]]\nspeed = 1.0",
        ] {
            assert!(parse(bad).is_err(), "{bad}");
        }
        let field = |m: AttackerModel| m.check().unwrap_err().field;
        assert_eq!(
            field(AttackerModel::Evade(EvadeParams { clearance_m: -1.0, ..EvadeParams::default() })),
            "clearance_m"
        );
        assert_eq!(
            field(AttackerModel::Split(SplitParams { groups: 1, ..SplitParams::default() })),
            "groups"
        );
        assert_eq!(
            field(AttackerModel::Feint(FeintParams { standoff_m: 0.0, ..FeintParams::default() })),
            "standoff_m"
        );
        assert_eq!(
            field(AttackerModel::Altitude(AltitudeParams {
                trigger_distance_m: f64::NAN,
                ..AltitudeParams::default()
            })),
            "trigger_distance_m"
        );
        assert_eq!(
            field(AttackerModel::Press(PressParams { sensing_radius_m: -5.0, ..PressParams::default() })),
            "sensing_radius_m"
        );
        let empty = ScriptedParams {
            groups: vec![ScriptGroup { members: vec![0], start_s: 0.0, waypoints_m: vec![] }],
            ..ScriptedParams::default()
        };
        assert_eq!(field(AttackerModel::Scripted(empty)), "groups[0].waypoints_m");
    }

    #[test]
    fn adversarial_memories_round_trip_through_json() {
        fn round_trip<T: Serialize + for<'de> Deserialize<'de> + PartialEq + std::fmt::Debug>(x: T) {
            let text = serde_json::to_string(&x).unwrap();
            assert_eq!(serde_json::from_str::<T>(&text).unwrap(), x, "{text}");
        }
        round_trip(evade::EvadeMemory { triggered: true, side: Some([0.0, -1.0, 0.25]) });
        round_trip(split::SplitMemory { sides: vec![[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]] });
        round_trip(feint::FeintMode::Hold { stopped_since_s: Some(12.5) });
        round_trip(feint::FeintMode::Dash { side: [0.0, 0.0, 1.0] });
        round_trip(scripted::ScriptedMember {
            group: Some(1),
            offset_m: [25.0, 0.0, -3.0],
            next_waypoint: 2,
        });
    }

    #[test]
    fn bad_parameters_are_rejected_naming_the_field() {
        let lf = |f: fn(&mut LeaderFollowerParams)| {
            let mut p = LeaderFollowerParams::default();
            f(&mut p);
            AttackerModel::LeaderFollower(p).check().unwrap_err().field
        };
        assert_eq!(lf(|p| p.sensing_radius_m = 0.0), "sensing_radius_m");
        assert_eq!(lf(|p| p.defender_gain = -0.5), "defender_gain");
        assert_eq!(lf(|p| p.net_blend_outer_m = -1.0), "net_blend_outer_m");
        assert_eq!(lf(|p| p.defender_min_distance_m = f64::NAN), "defender_min_distance_m");
        assert_eq!(lf(|p| p.net_faces_considered = 0), "net_faces_considered");
        assert_eq!(lf(|p| p.formation_gain = -1.0), "formation_gain");
        let e = AttackerModel::StraightToGoal(StraightToGoalParams { velocity_gain_per_s: -2.0 }).check();
        assert_eq!(e.unwrap_err().field, "velocity_gain_per_s");
        assert!(AttackerModel::default().check().is_ok());
        // Every numeric field, through the scenario's own TOML path: −1 is rejected naming that
        // field (gains, radii, distances); 0 is rejected for the radii that must be > 0.
        let defaults = toml::Value::try_from(LeaderFollowerParams::default()).unwrap();
        let table = defaults.as_table().unwrap();
        let must_be_positive = [
            "sensing_radius_m",
            "net_sensing_radius_m",
            "neighbour_radius_m",
            "potential_clip",
            "defender_blend_outer_m",
            "net_blend_outer_m",
            "separation_blend_outer_m",
        ];
        let mut floats = 0;
        for (key, value) in table {
            if !value.is_float() {
                continue;
            }
            floats += 1;
            let bad_values: &[f64] =
                if must_be_positive.contains(&key.as_str()) { &[-1.0, 0.0] } else { &[-1.0] };
            for bad in bad_values {
                let mut t = table.clone();
                t.insert(key.clone(), toml::Value::Float(*bad));
                let p: LeaderFollowerParams = toml::Value::Table(t).try_into().unwrap();
                let e = AttackerModel::LeaderFollower(p).check().unwrap_err();
                assert_eq!(e.field, *key, "{key} = {bad}: {e}");
            }
        }
        assert_eq!(floats, 24);
        assert!(
            AttackerModel::LeaderFollower(LeaderFollowerParams::default())
                .check()
                .unwrap()
                .model()
                .eq(&AttackerModel::default())
        );
    }
}
