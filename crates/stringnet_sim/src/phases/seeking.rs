//! Phase 2, seeking (paper §IV-2, eqs. 8–9): the planar formation becomes a virtual rigid body,
//! a damped double integrator with saturated feedback toward the future hemisphere apex
//! `r_ac − ρ_sn ẑ_body` and a quaternion regulator pointing body z at the swarm. The end test is
//! one-sided (`docs/paper_map.md`, "Seeking").

use super::enclosing::{Enclosing, ratchet_centre, ratchet_velocity, smoothstep};
use super::{CentreState, PhaseContext, Transition};
use crate::perception::SwarmEstimate;
use crate::team::Team;
use crate::tracking::Reference;
use crate::virtual_body::{VirtualBody, seek_attitude_accel, seek_translation_accel};
use serde::{Deserialize, Serialize};
use stringnet_math::Vec3;
use stringnet_math::dynamics::{TimeStep, drag_accel};
use stringnet_math::formation::unfold_hemisphere_to_plane;
use stringnet_math::gathering::GatheringPlan;

/// How long [s] a cluster must recede from the seeking plane without a break to count as evading.
pub const RECEDING_EVASION_S: f64 = 5.0;

/// A cluster counts as evading only while it is farther ahead of the plane than this many ρ_sn
/// (a cluster the net is about to enclose is not out of reach).
pub const EVASION_GAP_FACTOR: f64 = 2.0;

/// The first team's nearer evidence (`docs/paper_map.md`, "Beaters"): while the defence has formed
/// only its first team (the paper's whole-swarm team), a cluster that recedes from the seeking plane
/// more than this many ρ_sn ahead of it for [`RECEDING_EVASION_S`] also evades. A swarm that flees
/// the plane's bounding ball from the standoff stays just beyond ρ_sn, never 2 ρ_sn ahead.
pub const FIRST_TEAM_EVASION_GAP_FACTOR: f64 = 1.0;

/// Seeking state: the virtual body and this step's command.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Seeking {
    /// The plane as a virtual rigid body.
    pub body: VirtualBody,
    /// This step's translational command [m/s²; world].
    pub translation_cmd_mps2: Vec3,
    /// This step's angular acceleration command [rad/s²; body].
    pub angular_cmd_body_radps2: Vec3,
    /// Since when [s] the cluster has receded from the plane, out of reach, without a break
    /// (`None`: it comes at it, or the net is near it).
    #[serde(default)]
    pub receding_since_s: Option<f64>,
    /// Since when [s] the cluster has receded from the plane more than
    /// [`FIRST_TEAM_EVASION_GAP_FACTOR`] ρ_sn ahead of it without a break.
    #[serde(default)]
    pub receding_near_since_s: Option<f64>,
    /// When the net began to unfold from the hemisphere back to the plane [s] (seeking again after
    /// a failed close, `docs/paper_map.md`, "Re-seeking"; `None`: the plane from the start).
    #[serde(default)]
    pub unfold_start_s: Option<f64>,
}

impl Seeking {
    /// The body at rest at the gathering centre with the plan's attitude.
    pub fn from_plan(plan: &GatheringPlan) -> Seeking {
        Seeking {
            body: VirtualBody::at_rest(plan.centre_m, plan.world_from_body),
            translation_cmd_mps2: Vec3::ZERO,
            angular_cmd_body_radps2: Vec3::ZERO,
            receding_since_s: None,
            receding_near_since_s: None,
            unfold_start_s: None,
        }
    }

    /// Back from enclosing (the close test failed, `docs/paper_map.md`, "Closed-loop defence"):
    /// the plane's centre at the hemisphere's apex, moving with it, with its attitude.
    /// The slots unfold from the hemisphere to the plane from `t_s` on ([`unfold_hemisphere_to_plane`]).
    pub fn from_enclosing(e: &Enclosing, rho_sn_m: f64, t_s: f64) -> Seeking {
        let mut body =
            VirtualBody::at_rest(e.centre_m - rho_sn_m * (e.world_from_body * Vec3::Z), e.world_from_body);
        body.velocity_mps = e.centre_velocity_mps;
        Seeking {
            body,
            translation_cmd_mps2: Vec3::ZERO,
            angular_cmd_body_radps2: Vec3::ZERO,
            receding_since_s: None,
            receding_near_since_s: None,
            unfold_start_s: Some(t_s),
        }
    }

    /// Whether the cluster has got behind the plane (between it and `P`, or past it): seeking
    /// cannot catch it from here and the team re-plans its gathering.
    pub fn fell_behind(&self, estimate_centre_m: Vec3) -> bool {
        self.body.body_z().dot(estimate_centre_m - self.body.position_m) < 0.0
    }

    /// Whether by `t_s` the cluster has receded from the plane, more than [`EVASION_GAP_FACTOR`]
    /// ρ_sn ahead of it, for [`RECEDING_EVASION_S`] without a break: it evades the net (the defence
    /// then keeps beaters, `docs/paper_map.md`, "Beaters").
    pub fn evaded(&self, t_s: f64) -> bool {
        receded_long_enough(self.receding_since_s, t_s)
    }

    /// Whether by `t_s` the cluster has receded from the plane, more than
    /// [`FIRST_TEAM_EVASION_GAP_FACTOR`] ρ_sn ahead of it, for [`RECEDING_EVASION_S`] without a
    /// break (evidence only for the defence's first team, see the constant).
    pub fn evaded_near(&self, t_s: f64) -> bool {
        receded_long_enough(self.receding_near_since_s, t_s)
    }

    /// Whether the cluster of estimate `estimate` moves away from the plane (along body z).
    pub fn recedes(&self, estimate: &SwarmEstimate) -> bool {
        estimate.velocity_mps.dot(self.body.body_z()) > 0.0
    }

    /// The one-sided end test: axial distance `ẑ_body·(r_ac − c) ≤ ρ_sn + ε1`, lateral offset
    /// `≤ ε1`, attitude error `≤ ε2`.
    /// Once the phase has stalled (`docs/paper_map.md`, "Stalled phases"), enclosing begins from
    /// where the plane is.
    pub fn guard(&self, team: &Team, ctx: &PhaseContext<'_>) -> Option<Transition> {
        let (cfg, body, est) = (&ctx.scenario.config.seeking, &self.body, &ctx.estimate);
        let z = body.body_z();
        let rel = est.centre_m - body.position_m;
        let axial = z.dot(rel);
        let lateral = (rel - axial * z).length();
        let done = axial <= ctx.geometry.rho_sn_m + cfg.end_distance_m
            && lateral <= cfg.end_distance_m
            && body.pointing_error_rad(est.centre_m).to_degrees() <= cfg.end_angle_deg;
        (done || team.stall.stalled).then_some(Transition::ToEnclosing)
    }

    /// The progress measure: the distance [m] of the body from its target, the future apex.
    pub fn progress_m(&self, ctx: &PhaseContext<'_>) -> f64 {
        let target = ctx.estimate.centre_m - ctx.geometry.rho_sn_m * self.body.body_z();
        self.body.position_m.distance(target)
    }

    /// The body's command toward the future apex; the slots' feedforward is this step's motion of
    /// the body, not the last step's.
    pub fn steer(&mut self, ctx: &PhaseContext<'_>) {
        let (d, est, cd) = (ctx.derived, &ctx.estimate, ctx.scenario.config.drag_coeff);
        let target = est.centre_m - ctx.geometry.rho_sn_m * self.body.body_z();
        // A cluster that recedes from the plane is chased at the defenders' pace (the closed
        // loop); one that comes at it is met as in the paper.
        let receding = self.recedes(est);
        let body = &mut self.body;
        let gap_m = body.body_z().dot(est.centre_m - body.position_m);
        let out_of_reach = gap_m > EVASION_GAP_FACTOR * ctx.geometry.rho_sn_m;
        let beyond = gap_m > FIRST_TEAM_EVASION_GAP_FACTOR * ctx.geometry.rho_sn_m;
        self.receding_since_s = (receding && out_of_reach).then(|| self.receding_since_s.unwrap_or(ctx.t_s));
        self.receding_near_since_s =
            (receding && beyond).then(|| self.receding_near_since_s.unwrap_or(ctx.t_s));
        let gains = if receding { &d.seek_chase } else { &d.seek_translation };
        let trans = seek_translation_accel(body, target, est.velocity_mps, gains, cd);
        let rot = seek_attitude_accel(body, est.centre_m, &d.seek_attitude);
        self.translation_cmd_mps2 = trans;
        self.angular_cmd_body_radps2 = rot;
        body.accel_mps2 = trans + drag_accel(body.velocity_mps, cd);
        body.angular_accel_body_radps2 = rot;
    }

    /// Each member's plane slot carried by the body, with the R(q) velocity and acceleration terms;
    /// while the net unfolds after a failed close, its slot on the way from the hemisphere
    /// ([`unfold_hemisphere_to_plane`]), with the unfolding's own velocity.
    pub fn write_references(&self, team: &Team, ctx: &PhaseContext<'_>, refs: &mut [Reference]) {
        let f = &ctx.geometry.formations;
        let unfolding = self
            .unfold_start_s
            .map(|t0| smoothstep((ctx.t_s - t0) / ctx.geometry.morph_duration_s))
            .filter(|&(x, _)| x < 1.0);
        for (&j, &l) in team.members.iter().zip(&team.slot_of_member) {
            refs[j] = match unfolding {
                None => self.body.slot_kinematics(f.plane_in_body[l]),
                Some((x, dx)) => {
                    let rho_sn_m = ctx.geometry.rho_sn_m;
                    let (hemisphere, plane) = (f.hemisphere_in_body[l], f.plane_in_body[l]);
                    // d slot / dx = p − (h + ρ_sn ẑ), times dx/dt.
                    let unfold_velocity_in_body =
                        (plane - (hemisphere + rho_sn_m * Vec3::Z)) * (dx / ctx.geometry.morph_duration_s);
                    let mut r =
                        self.body.slot_kinematics(unfold_hemisphere_to_plane(hemisphere, plane, rho_sn_m, x));
                    r.velocity_mps += self.body.world_from_body * unfold_velocity_in_body;
                    r
                }
            };
        }
    }

    /// The body advances one step under this step's command.
    pub fn integrate(&mut self, drag_coeff: f64, dt: TimeStep) {
        self.body.step(self.translation_cmd_mps2, self.angular_cmd_body_radps2, drag_coeff, dt);
    }

    /// The hemisphere's apex starts where the plane's centre is; the ratchet does the rest.
    pub fn to_enclosing(&self, ctx: &PhaseContext<'_>) -> Enclosing {
        let body = &self.body;
        let z = body.body_z();
        let est = &ctx.estimate;
        let (centre_m, clamped) =
            ratchet_centre(body.position_m + ctx.geometry.rho_sn_m * z, est.centre_m, z);
        Enclosing {
            world_from_body: body.world_from_body,
            centre_m,
            centre_velocity_mps: ratchet_velocity(est.velocity_mps, z, clamped),
            morph_start_s: None,
            reopen_start_s: None,
            committed: ctx.cluster_sensed.iter().map(|s| s.id).collect(),
        }
    }

    /// The body as the formation centre.
    pub fn centre(&self) -> CentreState {
        CentreState {
            position_m: self.body.position_m,
            velocity_mps: self.body.velocity_mps,
            accel_cmd_mps2: self.translation_cmd_mps2,
            world_from_body: self.body.world_from_body,
        }
    }
}

/// Whether a receding that began at `since_s` (if it did) has lasted [`RECEDING_EVASION_S`] by `t_s`.
fn receded_long_enough(since_s: Option<f64>, t_s: f64) -> bool {
    since_s.is_some_and(|t0| t_s - t0 >= RECEDING_EVASION_S)
}

#[cfg(test)]
mod tests {
    use super::*;
    use stringnet_math::Quat;

    #[test]
    fn recedes_follows_body_z_and_evaded_needs_receding_evasion_s_without_a_break() {
        let body = VirtualBody::at_rest(Vec3::ZERO, Quat::IDENTITY);
        let mut s = Seeking {
            body,
            translation_cmd_mps2: Vec3::ZERO,
            angular_cmd_body_radps2: Vec3::ZERO,
            receding_since_s: None,
            receding_near_since_s: None,
            unfold_start_s: None,
        };
        let away =
            SwarmEstimate { centre_m: Vec3::new(0.0, 0.0, 300.0), velocity_mps: Vec3::Z * 6.0, count: 6 };
        let toward = SwarmEstimate { velocity_mps: -Vec3::Z * 6.0, ..away };
        assert!(s.recedes(&away) && !s.recedes(&toward));
        s.receding_since_s = Some(10.0);
        assert!(!s.evaded(14.9) && s.evaded(10.0 + RECEDING_EVASION_S));
    }

    #[test]
    fn the_net_unfolds_from_the_hemisphere_to_the_plane_with_no_edge_longer_than_at_either_end() {
        for (n, rho_sn_m) in [(4, 30.0), (6, 45.0), (12, 58.4), (20, 73.6), (32, 90.0)] {
            let f = stringnet_math::formation::formations(n, rho_sn_m, 1.0).expect("formations");
            let k_pl = f.k_pl_bound(84.6 - 4.0).expect("k_pl"); // as the simulation scales the plane
            let f = f.with_k_pl(k_pl).expect("k_pl");
            let world_from_body = Quat::from_rotation_y(0.7) * Quat::from_rotation_x(-0.3);
            let e = Enclosing {
                world_from_body,
                centre_m: Vec3::new(-300.0, 120.0, 80.0),
                centre_velocity_mps: Vec3::new(1.0, -2.0, 0.5),
                morph_start_s: Some(0.0),
                reopen_start_s: Some(20.0),
                committed: vec![0],
            };
            let s = Seeking::from_enclosing(&e, rho_sn_m, 40.0);
            assert_eq!(s.unfold_start_s, Some(40.0));
            let at = |x: f64, l: usize| {
                s.body.slot_position(unfold_hemisphere_to_plane(
                    f.hemisphere_in_body[l],
                    f.plane_in_body[l],
                    rho_sn_m,
                    x,
                ))
            };
            for l in 0..n {
                // It starts where the enclosing hemisphere left each slot and ends on the plane.
                let hemisphere_m = e.centre_m + world_from_body * f.hemisphere_in_body[l];
                assert!(at(0.0, l).distance(hemisphere_m) < 1e-9, "n = {n}, slot {l}");
                assert!(at(1.0, l).distance(s.body.slot_position(f.plane_in_body[l])) < 1e-9);
            }
            for &[a, b] in &f.open_net.edges {
                let ends = at(0.0, a).distance(at(0.0, b)).max(at(1.0, a).distance(at(1.0, b)));
                for k in 0..=50 {
                    let x = f64::from(k) / 50.0;
                    assert!(at(x, a).distance(at(x, b)) <= ends + 1e-9, "n = {n}, edge {a}-{b}, x = {x}");
                }
                assert!(
                    ends <= 84.6 - 4.0 + 1e-9,
                    "n = {n}: the plane and the hemisphere leave the tracking room"
                );
            }
        }
    }
}
