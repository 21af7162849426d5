//! `feint`: flies toward `P` until `standoff_m` from the nearest sensed defender, then keeps that
//! standoff (backing off when defenders approach) until every sensed defender has been slower than
//! 1 m/s for `wait_s`, then dashes around them as `evade` (design "An adversarial swarm and a
//! closed-loop defence").
//!
//! Holding: the swarm moves as one body along the line `n̂` from its centroid to the defenders'
//! bounding ball with `v_des = clamp(k_s (D − standoff), −v̄_a, v̄_a) n̂`, where `D` is the gap
//! from the nearest attacker to the nearest sensed defender and `k_s` =
//! [`STANDOFF_GAIN_PER_S`]; the bounded velocity loop tracks it (`|u| ≤ ū_a`). The dash passes
//! on the shortest side, chosen when it starts. `docs/paper_map.md`, "Adversarial attackers,
//! clusters, allocation (issue 10)".

use serde::{Deserialize, Serialize};
use stringnet_math::Vec3;
use stringnet_math::dynamics::AgentLimits;
use stringnet_math::param::{ParamError, non_negative, positive};

use super::evade::{EvadeParams, Scratch, evade_commands};
use super::steer::{centroid_m, shortest_side, track_velocity, velocity_command};
use super::{AttackerPolicy, AttackerView};

/// Gain `k_s` [1/s] from the standoff error to the holding speed.
pub const STANDOFF_GAIN_PER_S: f64 = 0.5;

/// Defenders slower than this [m/s] count as stopped.
pub const STOPPED_SPEED_MPS: f64 = 1.0;

/// Parameters of the `feint` model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FeintParams {
    /// Sensing radius [m]; > 0. Default 400.
    pub sensing_radius_m: f64,
    /// Standoff from the nearest sensed defender [m]; > 0. Default 220.
    pub standoff_m: f64,
    /// How long every sensed defender must have been stopped before the dash [s]; ≥ 0. Default 5.
    pub wait_s: f64,
    /// Clearance around the defenders' bounding ball during the dash [m]; ≥ 0. Default 60.
    pub clearance_m: f64,
    /// Gain `k_v` [1/s] of the velocity loop; > 0. Default 2.
    pub velocity_gain_per_s: f64,
}

impl Default for FeintParams {
    fn default() -> Self {
        Self {
            sensing_radius_m: 400.0,
            standoff_m: 220.0,
            wait_s: 5.0,
            clearance_m: 60.0,
            velocity_gain_per_s: 2.0,
        }
    }
}

impl FeintParams {
    /// Validate; the error names the field.
    pub fn check(&self) -> Result<(), ParamError> {
        positive("sensing_radius_m", self.sensing_radius_m)?;
        positive("standoff_m", self.standoff_m)?;
        non_negative("wait_s", self.wait_s)?;
        non_negative("clearance_m", self.clearance_m)?;
        positive("velocity_gain_per_s", self.velocity_gain_per_s)?;
        Ok(())
    }

    /// The evasion parameters of the dash (it starts at once: the trigger is the sensing radius).
    fn evade(&self) -> EvadeParams {
        EvadeParams {
            sensing_radius_m: self.sensing_radius_m,
            trigger_distance_m: self.sensing_radius_m,
            clearance_m: self.clearance_m,
            velocity_gain_per_s: self.velocity_gain_per_s,
        }
    }
}

/// What a feinting swarm is doing.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FeintMode {
    /// Flying toward `P`.
    #[default]
    Approach,
    /// Keeping the standoff; `stopped_since_s` is when every sensed defender last became stopped.
    Hold {
        /// Start [s] of the current stretch with every sensed defender stopped.
        stopped_since_s: Option<f64>,
    },
    /// Dashing around the defenders on `side` [unit; world].
    Dash {
        /// The side it passes on.
        side: [f64; 3],
    },
}

/// The `feint` policy.
#[derive(Debug, Clone)]
pub struct Feint {
    params: FeintParams,
    limits: AgentLimits,
    /// The swarm's memory.
    pub mode: FeintMode,
    scratch: Scratch,
}

impl Feint {
    /// The policy with the attackers' limits.
    pub fn new(params: &FeintParams, limits: AgentLimits) -> Self {
        Self { params: *params, limits, mode: FeintMode::Approach, scratch: Scratch::default() }
    }
}

impl AttackerPolicy for Feint {
    fn commands(&mut self, view: &AttackerView<'_>, out: &mut [Vec3]) {
        let (ball, gap) = self.scratch.sense(view, self.params.sensing_radius_m);
        let stopped =
            self.scratch.sensed.iter().all(|&j| view.defender_velocities_mps[j].length() < STOPPED_SPEED_MPS);
        let centroid = centroid_m(view.positions_m);
        self.mode = match (self.mode, ball) {
            (FeintMode::Approach, Some(_)) if gap <= self.params.standoff_m => {
                FeintMode::Hold { stopped_since_s: stopped.then_some(view.time_s) }
            }
            (FeintMode::Hold { .. }, None) => FeintMode::Approach,
            (FeintMode::Hold { stopped_since_s }, Some(b)) => match (stopped, stopped_since_s) {
                (false, _) => FeintMode::Hold { stopped_since_s: None },
                (true, None) => FeintMode::Hold { stopped_since_s: Some(view.time_s) },
                (true, Some(t0)) if view.time_s - t0 >= self.params.wait_s => {
                    FeintMode::Dash { side: shortest_side(centroid, b, view.protected_centre_m).to_array() }
                }
                (true, since) => FeintMode::Hold { stopped_since_s: since },
            },
            (mode, _) => mode,
        };
        match (self.mode, ball) {
            (FeintMode::Hold { .. }, Some(b)) => {
                let n = (b.centre_m - centroid).normalize_or_zero();
                let speed = (STANDOFF_GAIN_PER_S * (gap - self.params.standoff_m))
                    .clamp(-self.limits.max_speed_mps(), self.limits.max_speed_mps());
                for (u, v) in out.iter_mut().zip(view.velocities_mps) {
                    *u = track_velocity(self.limits, self.params.velocity_gain_per_s, *v, n * speed);
                }
            }
            (FeintMode::Dash { side }, _) => {
                let side = Vec3::from_array(side);
                evade_commands(view, ball, &self.params.evade(), self.limits, |_| side, out);
            }
            _ => {
                for ((u, r), v) in out.iter_mut().zip(view.positions_m).zip(view.velocities_mps) {
                    let heading = (view.protected_centre_m - *r).normalize_or_zero();
                    *u = velocity_command(self.limits, self.params.velocity_gain_per_s, *v, heading);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attackers::test_support::fly_moving;

    #[test]
    fn a_feint_waits_at_its_standoff_while_defenders_move_and_dashes_after_they_stop() {
        let limits = AgentLimits::new(7.2, 0.2).unwrap();
        let goal = Vec3::new(500.0, 0.0, 100.0);
        // One defender pair circling near the goal's approach until t = 120 s, then still.
        let defenders_at = |t: f64| {
            let moving = t < 120.0;
            let phase = 0.05 * t.min(120.0);
            let c = Vec3::new(0.0, 20.0 * phase.sin(), 100.0);
            let v = if moving {
                Vec3::new(0.0, 20.0 * 0.05 * phase.cos(), 0.0) + Vec3::X * 1.5
            } else {
                Vec3::ZERO
            };
            let c = c + Vec3::X * 1.5 * t.min(120.0);
            (vec![c + Vec3::Y * 20.0, c - Vec3::Y * 20.0], vec![v, v])
        };
        let mut pol = Feint::new(&FeintParams::default(), limits);
        let start = [Vec3::new(-400.0, 0.0, 100.0)];
        let (mut gaps_held, mut closest_to_goal) = (Vec::new(), f64::INFINITY);
        fly_moving(&mut pol, &start, defenders_at, goal, 300.0, |t, r, _| {
            let (d, _) = defenders_at(t);
            let gap = d.iter().map(|p| p.distance(r[0])).fold(f64::INFINITY, f64::min);
            // Holding while the defenders move (from 60 s) and during the wait after they stop.
            if (60.0..124.5).contains(&t) {
                gaps_held.push(gap);
            }
            closest_to_goal = closest_to_goal.min(r[0].distance(goal));
        });
        assert!(
            gaps_held.iter().all(|g| (g - 220.0).abs() < 10.0),
            "{:?}",
            gaps_held.iter().fold((f64::INFINITY, 0.0_f64), |(a, b), g| (a.min(*g), b.max(*g)))
        );
        assert!(matches!(pol.mode, FeintMode::Dash { .. }), "mode {:?}", pol.mode);
        assert!(closest_to_goal < 5.0, "closest to the goal {closest_to_goal}");
        assert_eq!(
            FeintParams { wait_s: -1.0, ..FeintParams::default() }.check().unwrap_err().field,
            "wait_s"
        );
    }
}
