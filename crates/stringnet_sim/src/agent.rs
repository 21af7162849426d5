//! Agent state and typed ids. Every agent obeys the damped double integrator of the paper's eq. 1
//! (`stringnet_math::dynamics`), advanced by RK4 with the input held over the step.

use stringnet_math::Vec3;
use stringnet_math::dynamics::{AgentLimits, TimeStep, rk4_step, saturate};

/// Index of a defender (0-based, stable for the whole run).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize)]
pub struct DefenderId(pub usize);

/// Index of an attacker (0-based, stable for the whole run).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize)]
pub struct AttackerId(pub usize);

/// Kinematic state of one point agent.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct AgentState {
    /// Position [m; world].
    pub position_m: Vec3,
    /// Velocity [m/s; world].
    pub velocity_mps: Vec3,
}

impl AgentState {
    /// An agent at rest at `position_m` [m; world].
    pub fn at_rest(position_m: Vec3) -> Self {
        Self { position_m, velocity_mps: Vec3::ZERO }
    }

    /// Advance one step: the command is saturated at `ū` (`Ω_ū`, the actuator limit), held over
    /// `dt`, and the state integrated by RK4. Returns the input actually applied [m/s²; world].
    #[inline]
    pub fn step(&mut self, accel_cmd_mps2: Vec3, limits: &AgentLimits, dt: TimeStep) -> Vec3 {
        let u = saturate(accel_cmd_mps2, limits.max_accel_mps2());
        (self.position_m, self.velocity_mps) =
            rk4_step(self.position_m, self.velocity_mps, u, limits.drag_coeff(), dt.dt_s());
        u
    }

    /// Whether position and velocity are both finite.
    pub fn is_finite(&self) -> bool {
        self.position_m.is_finite() && self.velocity_mps.is_finite()
    }
}

/// The performance anchor (`docs/performance.md`): `agents` damped double integrators (eq. 1)
/// under a saturated PD law toward fixed goals, `u = −k_p (r − g) − k_d v + C_D |v| v`
/// (`k_p = 1 1/s²`, `k_d = 2 1/s`), each advanced `steps` times by [`AgentState::step`] (RK4,
/// input held, saturated at `ū`). `goals_m` pairs with `agents` (extra entries of either are
/// ignored). This is the bare loop a mission step is compared with per agent-step.
///
/// ```
/// use stringnet_math::{Vec3, dynamics::{AgentLimits, TimeStep}};
/// use stringnet_sim::agent::{AgentState, bare_pd_loop};
/// let limits = AgentLimits::new(21.0, 0.2).unwrap();
/// let mut agents = [AgentState::at_rest(Vec3::new(50.0, 0.0, 0.0))];
/// bare_pd_loop(&mut agents, &[Vec3::ZERO], &limits, TimeStep::new(0.01).unwrap(), 3000);
/// assert!(agents[0].position_m.length() < 1e-3);
/// ```
pub fn bare_pd_loop(
    agents: &mut [AgentState],
    goals_m: &[Vec3],
    limits: &AgentLimits,
    dt: TimeStep,
    steps: usize,
) {
    const POSITION_GAIN_PER_S2: f64 = 1.0;
    const VELOCITY_GAIN_PER_S: f64 = 2.0;
    let cd = limits.drag_coeff();
    for _ in 0..steps {
        for (a, g) in agents.iter_mut().zip(goals_m) {
            let u = -POSITION_GAIN_PER_S2 * (a.position_m - *g) - VELOCITY_GAIN_PER_S * a.velocity_mps
                + cd * a.velocity_mps.length() * a.velocity_mps;
            a.step(u, limits, dt);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_saturates_the_command() {
        let limits = AgentLimits::new(7.2, 0.2).unwrap();
        let dt = TimeStep::new(0.01).unwrap();
        let mut a = AgentState::at_rest(Vec3::ZERO);
        let u = a.step(Vec3::new(100.0, 0.0, 0.0), &limits, dt);
        assert!((u.length() - 7.2).abs() < 1e-12);
        for _ in 0..10_000 {
            a.step(Vec3::new(0.0, 100.0, 100.0), &limits, dt);
        }
        assert!(a.velocity_mps.length() <= limits.max_speed_mps() * (1.0 + 1e-12));
        assert!(a.is_finite());
    }
}
