//! `evade`: flies toward `P`; once a defender is sensed within `trigger_distance_m`, it steers
//! along the tangent of the sensed defenders' bounding ball grown by `clearance_m` and resumes
//! toward `P` past them (design "An adversarial swarm and a closed-loop defence").
//!
//! The side is chosen once, at the trigger, as the shortest way around ([`steer::shortest_side`])
//! and shared by the swarm; headings follow [`steer::evade_direction`], commands the bounded
//! velocity loop [`steer::velocity_command`] (`|u| ≤ ū_a`, paper §II eq. 1). Not repelled by nets:
//! an attached net stops these attackers physically. `docs/paper_map.md`, "Adversarial attackers,
//! clusters, allocation (issue 10)".

use serde::{Deserialize, Serialize};
use stringnet_math::Vec3;
use stringnet_math::dynamics::AgentLimits;
use stringnet_math::enclosing_ball::Ball;
use stringnet_math::param::{ParamError, non_negative, positive};

use super::steer::{self, bounding_ball, centroid_m, evade_direction, nearest_sensed_m, sensed_defenders};
use super::{AttackerPolicy, AttackerView};

/// Parameters of the `evade` model (also the evasion part of `split`, `feint` and `altitude`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvadeParams {
    /// Sensing radius of every attacker [m]; > 0. Default 400.
    pub sensing_radius_m: f64,
    /// Distance to the nearest sensed defender [m] that starts the evasion; > 0. Default 250.
    pub trigger_distance_m: f64,
    /// Clearance added to the defenders' bounding ball [m]; ≥ 0. Default 60.
    pub clearance_m: f64,
    /// Gain `k_v` [1/s] of the velocity loop toward full speed; > 0. Default 2.
    pub velocity_gain_per_s: f64,
}

impl Default for EvadeParams {
    fn default() -> Self {
        Self {
            sensing_radius_m: 400.0,
            trigger_distance_m: 250.0,
            clearance_m: 60.0,
            velocity_gain_per_s: 2.0,
        }
    }
}

impl EvadeParams {
    /// Validate; the error names the field.
    pub fn check(&self) -> Result<(), ParamError> {
        positive("sensing_radius_m", self.sensing_radius_m)?;
        positive("trigger_distance_m", self.trigger_distance_m)?;
        non_negative("clearance_m", self.clearance_m)?;
        positive("velocity_gain_per_s", self.velocity_gain_per_s)?;
        Ok(())
    }
}

/// The memory of an evading swarm (serialisable with the world).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EvadeMemory {
    /// Whether a defender has been sensed within the trigger distance.
    pub triggered: bool,
    /// The side [unit; world] the swarm passes the defenders on, chosen at the trigger.
    pub side: Option<[f64; 3]>,
}

/// How the side is chosen at the trigger.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SideRule {
    /// The shortest way around the ball.
    Shortest,
    /// A fixed direction [world] (`altitude`: up or down).
    Fixed(Vec3),
}

/// Per-step scratch memory (not state).
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    /// Sensed defender indices.
    pub sensed: Vec<usize>,
    /// Sensed defender positions.
    pub points: Vec<Vec3>,
}

impl Scratch {
    /// Sense the defenders; the bounding ball and the distance from the nearest attacker to the
    /// nearest sensed defender.
    pub fn sense(&mut self, view: &AttackerView<'_>, sensing_radius_m: f64) -> (Option<Ball>, f64) {
        sensed_defenders(view, sensing_radius_m, &mut self.sensed);
        let ball = bounding_ball(view, &self.sensed, &mut self.points);
        let nearest = view
            .positions_m
            .iter()
            .map(|r| nearest_sensed_m(view, &self.sensed, *r))
            .fold(f64::INFINITY, f64::min);
        (ball, nearest)
    }
}

/// Commands of attackers evading `ball` (or flying at `P` when `ball` is `None`), attacker `i` on
/// side `side_of(i)`.
pub fn evade_commands(
    view: &AttackerView<'_>,
    ball: Option<Ball>,
    params: &EvadeParams,
    limits: AgentLimits,
    side_of: impl Fn(usize) -> Vec3,
    out: &mut [Vec3],
) {
    let goal = view.protected_centre_m;
    for (i, ((u, r), v)) in out.iter_mut().zip(view.positions_m).zip(view.velocities_mps).enumerate() {
        let heading = match ball {
            Some(b) => evade_direction(*r, goal, b, params.clearance_m, side_of(i)),
            None => (goal - *r).normalize_or_zero(),
        };
        *u = steer::velocity_command(limits, params.velocity_gain_per_s, *v, heading);
    }
}

/// The `evade` policy (and `altitude`, with a fixed side).
#[derive(Debug, Clone)]
pub struct Evade {
    params: EvadeParams,
    limits: AgentLimits,
    side_rule: SideRule,
    /// The swarm's memory.
    pub memory: EvadeMemory,
    scratch: Scratch,
}

impl Evade {
    /// The policy with the attackers' limits, choosing its side by `side_rule`.
    pub fn new(params: &EvadeParams, limits: AgentLimits, side_rule: SideRule) -> Self {
        Self {
            params: *params,
            limits,
            side_rule,
            memory: EvadeMemory::default(),
            scratch: Scratch::default(),
        }
    }
}

impl AttackerPolicy for Evade {
    fn commands(&mut self, view: &AttackerView<'_>, out: &mut [Vec3]) {
        let (ball, nearest) = self.scratch.sense(view, self.params.sensing_radius_m);
        if !self.memory.triggered
            && nearest <= self.params.trigger_distance_m
            && let Some(b) = ball
        {
            self.memory.triggered = true;
            let side = match self.side_rule {
                SideRule::Shortest => {
                    steer::shortest_side(centroid_m(view.positions_m), b, view.protected_centre_m)
                }
                SideRule::Fixed(s) => s,
            };
            self.memory.side = Some(side.to_array());
        }
        let side = self.memory.side.map_or(Vec3::ZERO, Vec3::from_array);
        let ball = if self.memory.triggered { ball } else { None };
        evade_commands(view, ball, &self.params, self.limits, |_| side, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attackers::test_support::{fly, still_defenders};

    #[test]
    fn evade_keeps_its_clearance_around_the_ball_and_reaches_the_goal() {
        let limits = AgentLimits::new(7.2, 0.2).unwrap();
        let defenders = still_defenders(Vec3::new(0.0, 0.0, 100.0), 30.0);
        let start = vec![Vec3::new(-450.0, 10.0, 100.0), Vec3::new(-450.0, 30.0, 100.0)];
        let mut pol = Evade::new(&EvadeParams::default(), limits, SideRule::Shortest);
        let goal = Vec3::new(400.0, 0.0, 100.0);
        let ball_radius = 30.0;
        let mut closest: f64 = f64::INFINITY;
        let mut to_goal = [f64::INFINITY; 2];
        fly(&mut pol, &start, &defenders, goal, 200.0, |_, r, _| {
            for (i, p) in r.iter().enumerate() {
                closest = closest.min(p.distance(Vec3::new(0.0, 0.0, 100.0)));
                to_goal[i] = to_goal[i].min(p.distance(goal));
            }
        });
        assert!(pol.memory.triggered);
        // The clearance is kept up to the tangent's discretisation (a few metres).
        assert!(closest > ball_radius + 60.0 - 3.0, "closest {closest}");
        assert!(to_goal.iter().all(|d| *d < 5.0), "{to_goal:?}");
    }
}
