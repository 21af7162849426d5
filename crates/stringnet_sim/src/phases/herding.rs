//! Phase 4, herding (paper §IV-4): a virtual agent, starting at the enclosing centre with its
//! clamped velocity, moves toward `S` and the members track the rigid sphere around it
//! (`docs/paper_map.md`, "Herding").

use super::{CentreState, PhaseContext, Transition};
use crate::team::Team;
use crate::tracking::{APPROACH_GAIN_PER_S, Reference, TRANSIT_SPEED_FRACTION};
use serde::{Deserialize, Serialize};
use stringnet_math::dynamics::{TimeStep, rk4_step};
use stringnet_math::herding_path::herding_guide_point;
use stringnet_math::{Quat, Vec3};

/// Herding state: the virtual agent that carries the rigid sphere.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Herding {
    /// Where in `S` it herds to [m; world].
    pub goal_m: Vec3,
    /// Attitude frozen since enclosing.
    pub world_from_body: Quat,
    /// Virtual agent position [m; world].
    pub position_m: Vec3,
    /// Virtual agent velocity [m/s; world].
    pub velocity_mps: Vec3,
    /// Last commanded virtual agent input [m/s²; world].
    pub accel_cmd_mps2: Vec3,
    /// When herding began [s].
    pub start_s: f64,
}

impl Herding {
    /// After a defender's loss (`Team::remesh_pending`), `Remeshed` once every member is within
    /// b_d of its sphere slot and every edge of the whole closed net is at least 1 m below R̄_sb
    /// (Condition 1 when it attaches); otherwise the phase runs until the run ends.
    pub fn guard(&self, team: &Team, ctx: &PhaseContext<'_>) -> Option<Transition> {
        if !team.remesh_pending || team.members.len() != ctx.geometry.formations.n {
            return None;
        }
        let sphere = &ctx.geometry.formations.sphere_in_body;
        let b_d = ctx.scenario.config.stringnet.tracking_error_m;
        let at_slots = team.members.iter().zip(&team.slot_of_member).all(|(&j, &l)| {
            let goal = self.position_m + self.world_from_body * sphere[l];
            ctx.defenders[j].position_m.distance(goal) <= b_d
        });
        let limit_m = ctx.scenario.config.stringnet.max_edge_m - 1.0;
        let short = || {
            team.topology_of(&ctx.geometry.formations.closed_net)
                .edges
                .iter()
                .all(|e| ctx.defenders[e[0]].position_m.distance(ctx.defenders[e[1]].position_m) < limit_m)
        };
        (at_slots && short()).then_some(Transition::Remeshed)
    }

    /// The agent's input for this step.
    pub fn steer(&mut self, ctx: &PhaseContext<'_>) {
        let cfg = &ctx.scenario.config;
        // The law heads for the guide point around P's keep-out ball instead of S itself
        // (docs/paper_map.md, "Herding never goes through P").
        let d = ctx.derived;
        let guide_m = herding_guide_point(
            self.position_m,
            ctx.guard_point_m.unwrap_or(self.goal_m),
            d.protected_centre_m,
            ctx.geometry.herding_keep_out_m,
        );
        self.accel_cmd_mps2 = herding_accel(
            self,
            ctx.t_s,
            guide_m,
            ctx.geometry.rho_sn_m,
            &cfg.herding,
            cfg.attackers.max_accel_mps2,
        );
    }

    /// Each member's sphere slot around the agent, moving with it.
    pub fn write_references(&self, team: &Team, ctx: &PhaseContext<'_>, refs: &mut [Reference]) {
        let cd = ctx.scenario.config.drag_coeff;
        let sphere = &ctx.geometry.formations.sphere_in_body;
        let accel = self.accel_cmd_mps2 - cd * self.velocity_mps.length() * self.velocity_mps;
        let b_d = ctx.scenario.config.stringnet.tracking_error_m;
        let transit_max_mps = TRANSIT_SPEED_FRACTION * ctx.scenario.defender_limits.max_speed_mps();
        for (&j, &l) in team.members.iter().zip(&team.slot_of_member) {
            let slot_m = self.position_m + self.world_from_body * sphere[l];
            // A reserve joining after a loss flies to its slot: the slot's velocity plus an
            // approach of 0.1/s × the distance, within 0.9 v̄_d (docs/paper_map.md, "Faults").
            let to_slot = slot_m - ctx.defenders[j].position_m;
            let approach_mps = if team.remesh_pending && to_slot.length() > b_d {
                let room = (transit_max_mps - self.velocity_mps.length()).max(0.0);
                to_slot.normalize_or_zero() * (APPROACH_GAIN_PER_S * to_slot.length()).min(room)
            } else {
                Vec3::ZERO
            };
            refs[j] = Reference {
                position_m: slot_m,
                velocity_mps: self.velocity_mps + approach_mps,
                accel_mps2: accel,
            };
        }
    }

    /// The agent advances one step (RK4, input held).
    pub fn integrate(&mut self, drag_coeff: f64, dt: TimeStep) {
        (self.position_m, self.velocity_mps) =
            rk4_step(self.position_m, self.velocity_mps, self.accel_cmd_mps2, drag_coeff, dt.dt_s());
    }

    /// The agent as the formation centre.
    pub fn centre(&self) -> CentreState {
        CentreState {
            position_m: self.position_m,
            velocity_mps: self.velocity_mps,
            accel_cmd_mps2: self.accel_cmd_mps2,
            world_from_body: self.world_from_body,
        }
    }
}

/// The herding virtual agent's input (paper §IV-4): `−k1 (r − r_s)`, plus `−k2 v` within
/// `3 ρ_sn` of `r_s`, saturated at `cap · min(1, (t − t_h)/ramp)`.
pub fn herding_accel(
    agent: &Herding,
    t_s: f64,
    safe_centre_m: Vec3,
    rho_sn_m: f64,
    cfg: &crate::scenario::HerdingConfig,
    attacker_max_accel_mps2: f64,
) -> Vec3 {
    let offset = agent.position_m - safe_centre_m;
    let mut u = -cfg.position_gain * offset;
    if offset.length() < 3.0 * rho_sn_m {
        u -= cfg.velocity_gain * agent.velocity_mps;
    }
    let ramp = if cfg.ramp_s > 0.0 { ((t_s - agent.start_s) / cfg.ramp_s).clamp(0.0, 1.0) } else { 1.0 };
    stringnet_math::dynamics::saturate(u, ramp * cfg.cap_fraction_of_attacker_accel * attacker_max_accel_mps2)
}
