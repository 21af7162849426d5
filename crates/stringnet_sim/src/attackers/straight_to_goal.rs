//! Non-risk-averse attackers: full speed straight at the protected area (design "Attackers").
//!
//! `u_i = Ω_ū_a( C_D |v_i| v_i + k_v (v̄_a ĝ_i − v_i) )`, `ĝ_i = (r_p − r_i)/|r_p − r_i|`,
//! `v̄_a = sqrt(ū_a / C_D)`: drag compensation plus a velocity loop toward the full-speed velocity
//! along the line of sight to `P`. No repulsion from defenders or nets; the goal is kept during
//! herding; only the physical net (`crate::net_contact`) stops these attackers. The velocity loop
//! (rather than a constant thrust `ū_a ĝ`) removes sideways velocity, so the path is straight.
//!
//! # References
//! - design "Attackers" (the non-risk-averse policy); paper §II eq. 1 for the dynamics.

use serde::{Deserialize, Serialize};
use stringnet_math::Vec3;
use stringnet_math::dynamics::{AgentLimits, drag_accel, saturate};
use stringnet_math::param::{ParamError, positive};

use super::{AttackerPolicy, AttackerView};

/// Parameters of the straight-to-goal model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StraightToGoalParams {
    /// Gain `k_v` [1/s] of the velocity loop toward full speed at `P`; > 0. Default 2.
    pub velocity_gain_per_s: f64,
}

impl Default for StraightToGoalParams {
    fn default() -> Self {
        Self { velocity_gain_per_s: 2.0 }
    }
}

impl StraightToGoalParams {
    /// Validate; the error names the field.
    pub fn check(&self) -> Result<(), ParamError> {
        positive("velocity_gain_per_s", self.velocity_gain_per_s).map(|_| ())
    }
}

/// The straight-to-goal policy (stateless).
#[derive(Debug, Clone)]
pub struct StraightToGoal {
    velocity_gain_per_s: f64,
    limits: AgentLimits,
}

impl StraightToGoal {
    /// The policy with the attackers' limits (`ū_a`, `C_D`).
    pub fn new(params: &StraightToGoalParams, limits: AgentLimits) -> Self {
        Self { velocity_gain_per_s: params.velocity_gain_per_s, limits }
    }

    /// The command of one attacker at `r`, `v` heading for `goal`.
    pub fn command(&self, position_m: Vec3, velocity_mps: Vec3, goal_m: Vec3) -> Vec3 {
        let to_goal = goal_m - position_m;
        let dist = to_goal.length();
        let v_des = if dist > 1e-9 { to_goal * (self.limits.max_speed_mps() / dist) } else { Vec3::ZERO };
        let u = -drag_accel(velocity_mps, self.limits.drag_coeff())
            + self.velocity_gain_per_s * (v_des - velocity_mps);
        saturate(u, self.limits.max_accel_mps2())
    }
}

impl AttackerPolicy for StraightToGoal {
    fn commands(&mut self, view: &AttackerView<'_>, out: &mut [Vec3]) {
        for ((u, r), v) in out.iter_mut().zip(view.positions_m).zip(view.velocities_mps) {
            *u = self.command(*r, *v, view.protected_centre_m);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use stringnet_math::dynamics::rk4_step;

    #[test]
    fn reaches_full_speed_straight_at_the_goal_and_ignores_defenders() {
        let limits = AgentLimits::new(7.2, 0.2).unwrap();
        let mut pol = StraightToGoal::new(&StraightToGoalParams::default(), limits);
        let mut r = vec![Vec3::new(-450.0, 100.0, 150.0)];
        let mut v = vec![Vec3::new(0.0, 3.0, 0.0)];
        let mut u = vec![Vec3::ZERO];
        let defenders = [Vec3::new(-440.0, 100.0, 150.0)];
        let dvel = [Vec3::ZERO];
        for _ in 0..3000 {
            let view = AttackerView {
                positions_m: &r,
                velocities_mps: &v,
                defender_positions_m: &defenders,
                defender_velocities_mps: &dvel,
                net_faces: &[],
                protected_centre_m: Vec3::ZERO,
                herding_started: true,
                time_s: 0.0,
            };
            pol.commands(&view, &mut u);
            assert!(u[0].length() <= 7.2 + 1e-12);
            // A defender right ahead changes nothing: same command as with no defender.
            assert_eq!(u[0], pol.command(r[0], v[0], Vec3::ZERO));
            (r[0], v[0]) = rk4_step(r[0], v[0], u[0], 0.2, 0.01);
        }
        let dir = -r[0].normalize();
        assert!((v[0].length() - 6.0).abs() < 1e-3, "speed {}", v[0].length());
        assert!(v[0].normalize().dot(dir) > 1.0 - 1e-9);
    }
}
