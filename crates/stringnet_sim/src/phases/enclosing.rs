//! Phase 3, enclosing (paper §IV-3): the hemisphere centred at the swarm, attitude frozen. The
//! centre is a ratchet (it never moves toward the apex side and `P`); when every member is within
//! `b_close` of its hemisphere slot the slots morph to the sphere (azimuth scale ½ → 1 by a
//! smoothstep), and the closed net attaches when every member is within `b_close` of its final
//! sphere slot (`docs/paper_map.md`, "Enclosing").

use super::herding::Herding;
use super::{PhaseContext, SlotScratch, Transition};
use crate::outcome::{AttackerFate, Fate};
use crate::perception::SensedAttacker;
use crate::team::Team;
use crate::tracking::Reference;
use serde::{Deserialize, Serialize};
use stringnet_math::enclosing_ball::min_enclosing_ball;
use stringnet_math::geometry::point_inside_closed_net;
use stringnet_math::{Quat, Vec3};

/// The fastest the enclosing centre moves, as a multiple of the attackers' top speed v̄_a
/// (`docs/paper_map.md`, "Enclosing"). No swarm's centre moves faster than v̄_a, so a faster change
/// of the estimate is a change of who is in it (a part joining or leaving the cluster, or coming
/// into sight), not motion; the slots must not jump with it, or the members lag them and stretch
/// the net's edges past R̄_sb. The headroom above 1 lets the centre catch up with a swarm at full
/// speed and with measurement noise (at the defaults, 9 m/s against v̄_d ≈ 10.25 m/s).
pub const CENTRE_SPEED_FACTOR: f64 = 1.5;

/// Enclosing state: the frozen attitude and the ratchet centre.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Enclosing {
    /// Attitude frozen at the end of seeking (`world_from_body`).
    pub world_from_body: Quat,
    /// The hemisphere / sphere centre [m; world].
    pub centre_m: Vec3,
    /// The slots' common velocity [m/s; world]: the swarm's, with the `−ẑ_body` component removed
    /// while the ratchet clamps.
    pub centre_velocity_mps: Vec3,
    /// When the morph to the sphere began [s], if it has.
    pub morph_start_s: Option<f64>,
    /// When the close test failed [s], if it has: the slots morph back from the sphere to the
    /// hemisphere (the morph reversed, so Condition 1 holds on the way as it does on the way in),
    /// then the team seeks again (`docs/paper_map.md`, "Re-seeking").
    #[serde(default)]
    pub reopen_start_s: Option<f64>,
    /// The attackers (ids, ascending) of the team's cluster when enclosing began: the close test
    /// wants every one of them still free inside the net (`docs/paper_map.md`, "Closed-loop defence").
    #[serde(default)]
    pub committed: Vec<usize>,
}

impl Enclosing {
    /// Starts the morph (`StartMorph`) once every member is within `b_close` of its hemisphere
    /// slot; closes the net (`ToHerding`) once the morph is over and every member is within
    /// `b_close` of its sphere slot.
    pub fn guard(&self, team: &Team, ctx: &PhaseContext<'_>) -> Option<Transition> {
        let b_close = ctx.geometry.closing_tolerance_m;
        let f = &ctx.geometry.formations;
        if let Some(t1) = self.reopen_start_s {
            return (ctx.t_s - t1 >= ctx.geometry.morph_duration_s).then_some(Transition::ReSeek);
        }
        match self.morph_start_s {
            // Stalled before the morph (docs/paper_map.md, "Stalled phases"): the morph begins.
            None => (team.stall.stalled || self.all_within(team, ctx, b_close, &f.hemisphere_in_body))
                .then_some(Transition::StartMorph),
            Some(t0) => {
                let morphed = ctx.t_s - t0 >= ctx.geometry.morph_duration_s;
                if !(morphed && self.all_within(team, ctx, b_close, &f.sphere_in_body)) {
                    return None;
                }
                Some(if holds_cluster(team, ctx) { Transition::ToHerding } else { Transition::Reopen })
            }
        }
    }

    /// The progress measure: the largest distance [m] of a member from its hemisphere slot (before
    /// the morph) or its sphere slot (after it began).
    pub fn progress_m(&self, team: &Team, ctx: &PhaseContext<'_>) -> f64 {
        let f = &ctx.geometry.formations;
        let slots = if self.morph_start_s.is_none() { &f.hemisphere_in_body } else { &f.sphere_in_body };
        team.members
            .iter()
            .zip(&team.slot_of_member)
            .map(|(&j, &l)| {
                ctx.defenders[j].position_m.distance(self.centre_m + self.world_from_body * slots[l])
            })
            .fold(0.0, f64::max)
    }

    /// Whether every member is within `tol_m` of its slot in `slots_in_body` (hemisphere or sphere).
    fn all_within(&self, team: &Team, ctx: &PhaseContext<'_>, tol_m: f64, slots_in_body: &[Vec3]) -> bool {
        team.members.iter().zip(&team.slot_of_member).all(|(&j, &l)| {
            let goal = self.centre_m + self.world_from_body * slots_in_body[l];
            ctx.defenders[j].position_m.distance(goal) <= tol_m
        })
    }

    /// The ratchet centre follows the swarm estimate, at most [`CENTRE_SPEED_FACTOR`] v̄_a fast
    /// (`docs/paper_map.md`, "Enclosing").
    pub fn steer(&mut self, ctx: &PhaseContext<'_>) {
        let z = self.world_from_body * Vec3::Z;
        let (centre_m, clamped) = ratchet_centre(self.centre_m, ctx.estimate.centre_m, z);
        let max_step_m =
            CENTRE_SPEED_FACTOR * ctx.scenario.attacker_limits.max_speed_mps() * ctx.derived.dt.dt_s();
        self.centre_m += (centre_m - self.centre_m).clamp_length_max(max_step_m);
        self.centre_velocity_mps = ratchet_velocity(ctx.estimate.velocity_mps, z, clamped);
    }

    /// Each member's slot on the (morphing) hemisphere around the centre.
    pub fn write_references(
        &self,
        team: &Team,
        ctx: &PhaseContext<'_>,
        scratch: &mut SlotScratch,
        refs: &mut [Reference],
    ) {
        let f = &ctx.geometry.formations;
        let morph_s = ctx.geometry.morph_duration_s;
        let (s, ds_dt) = match (self.morph_start_s, self.reopen_start_s) {
            (None, _) => (0.5, 0.0),
            (Some(t0), None) => {
                let (x, dx) = smoothstep((ctx.t_s - t0) / morph_s);
                (0.5 + 0.5 * x, 0.5 * dx / morph_s)
            }
            (Some(_), Some(t1)) => {
                let (x, dx) = smoothstep((ctx.t_s - t1) / morph_s);
                (1.0 - 0.5 * x, -0.5 * dx / morph_s)
            }
        };
        let (slots, behind) = (&mut scratch.slots_in_body, &mut scratch.slots_behind_in_body);
        slots.resize(f.n, Vec3::ZERO);
        if self.morph_start_s.is_none() {
            // The hemisphere is the morph at s = ½, computed once by the same function.
            slots.copy_from_slice(&f.hemisphere_in_body);
        } else {
            f.write_slots_at_azimuth_scale(s, slots);
        }
        // d slot / d s by a backward difference (the map is smooth in s), only while the morph
        // moves the slots: before and after it the slots are still in the body.
        const DS: f64 = 1e-6;
        let morphing = ds_dt != 0.0;
        if morphing {
            behind.resize(f.n, Vec3::ZERO);
            f.write_slots_at_azimuth_scale(s - DS, behind);
        }
        for (&j, &l) in team.members.iter().zip(&team.slot_of_member) {
            let morph_velocity_in_body =
                if morphing { (slots[l] - behind[l]) / DS * ds_dt } else { Vec3::ZERO };
            refs[j] = Reference {
                position_m: self.centre_m + self.world_from_body * slots[l],
                velocity_mps: self.centre_velocity_mps + self.world_from_body * morph_velocity_in_body,
                accel_mps2: Vec3::ZERO,
            };
        }
    }

    /// Whether the net still surrounds what it is closing on (`docs/paper_map.md`, "A split
    /// inside the net"): some attacker it committed to is still free, and every one still free
    /// (by `fates`) is sensed within the sphere of radius `rho_sn_m` around the
    /// centre. A cluster pressing on the net may re-cluster into parts while every part is still
    /// inside; the team then keeps its net instead of being re-allocated.
    pub fn surrounds_committed(
        &self,
        rho_sn_m: f64,
        sensed: &[SensedAttacker],
        fates: &[AttackerFate],
    ) -> bool {
        let is_free = |i: usize| fates.get(i).is_some_and(|f| f.fate == Fate::Free);
        let inside = |i: usize| {
            sensed
                .iter()
                .any(|s| s.id == i && s.position_m.distance_squared(self.centre_m) <= rho_sn_m * rho_sn_m)
        };
        self.committed.iter().any(|&i| is_free(i)) && self.committed.iter().all(|&i| !is_free(i) || inside(i))
    }

    /// The same state with the morph started at `t_s`.
    pub fn with_morph_started(&self, t_s: f64) -> Enclosing {
        Enclosing { morph_start_s: Some(t_s), ..self.clone() }
    }

    /// The same state with the morph back to the hemisphere started at `t_s` (the close test
    /// failed).
    pub fn with_reopen_started(&self, t_s: f64) -> Enclosing {
        Enclosing { reopen_start_s: Some(t_s), ..self.clone() }
    }

    /// The herding agent, starting at the enclosing centre with its clamped velocity, bound for
    /// `goal_m` (in `S`).
    pub fn to_herding(&self, t_s: f64, goal_m: Vec3) -> Herding {
        Herding {
            goal_m,
            world_from_body: self.world_from_body,
            position_m: self.centre_m,
            velocity_mps: self.centre_velocity_mps,
            accel_cmd_mps2: Vec3::ZERO,
            start_s: t_s,
        }
    }
}

/// The close test of the closed loop (`docs/paper_map.md`, "Closed-loop defence"): every sensed
/// member of the team's cluster (and of its cluster when enclosing began) is inside the closed net
/// that would attach now (at the members' positions), and the cluster's spread is within ρ_ac
/// (SPEC's close test; paper §II's connectivity ball). The spread is the radius of the members'
/// smallest enclosing ball, the measure the clustering holds within ρ_ac, not the farthest
/// member's distance from their mean, which a trailing member pushes past ρ_ac while the ball
/// fits; and the bound is ρ_ac, not the smaller radius a part of the swarm's net is designed for:
/// whether the part fits that net is the insideness test's to say (`docs/paper_map.md`, "The close
/// test's spread").
pub fn holds_cluster(team: &Team, ctx: &PhaseContext<'_>) -> bool {
    let positions_m: Vec<Vec3> = ctx.cluster_sensed.iter().map(|s| s.position_m).collect();
    let spread_m = min_enclosing_ball(&positions_m).map_or(0.0, |b| b.radius_m);
    if spread_m > ctx.scenario.config.stringnet.swarm_radius_m {
        return false;
    }
    let closed = team.topology_of(&ctx.geometry.formations.closed_net);
    let corners: Vec<Vec3> = ctx.defenders.iter().map(|d| d.position_m).collect();
    ctx.cluster_sensed.iter().all(|s| point_inside_closed_net(s.position_m, &corners, &closed.faces))
}

/// The slots' common velocity in enclosing, consistent with the ratchet: while it clamps the
/// centre moves only laterally (the swarm's axial component removed); otherwise it follows the
/// swarm except toward `−ẑ_body`, where the ratchet would stop it the next step.
pub(crate) fn ratchet_velocity(swarm_velocity_mps: Vec3, body_z: Vec3, clamped: bool) -> Vec3 {
    let axial = swarm_velocity_mps.dot(body_z);
    let kept = if clamped { 0.0 } else { axial.max(0.0) };
    swarm_velocity_mps - (axial - kept) * body_z
}

/// The ratchet of paper §IV-3 (`docs/paper_map.md`, "Enclosing"): the enclosing centre follows the swarm centre laterally and along
/// `+ẑ_body`, never along `−ẑ_body` (toward the apex side and `P`). Returns the new centre and
/// whether the clamp is active.
///
/// ```
/// use stringnet_sim::phases::ratchet_centre;
/// use stringnet_math::Vec3;
/// let z = Vec3::Z;
/// // The swarm moves toward P (−z): only the lateral part is followed.
/// let (c, clamped) = ratchet_centre(Vec3::ZERO, Vec3::new(3.0, 0.0, -2.0), z);
/// assert_eq!(c, Vec3::new(3.0, 0.0, 0.0));
/// assert!(clamped);
/// ```
pub fn ratchet_centre(centre_m: Vec3, swarm_centre_m: Vec3, body_z: Vec3) -> (Vec3, bool) {
    let delta = swarm_centre_m - centre_m;
    let axial = delta.dot(body_z);
    if axial >= 0.0 { (swarm_centre_m, false) } else { (centre_m + delta - axial * body_z, true) }
}

/// The smoothstep `3x² − 2x³` on `[0, 1]` (clamped), and its derivative.
pub fn smoothstep(x: f64) -> (f64, f64) {
    let x = x.clamp(0.0, 1.0);
    (x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x))
}

/// The closing tolerance of `docs/paper_map.md` ("Enclosing"): `b_close = min(b_d, (R̄_sb − L_max)/2)` where `L_max`
/// is the longest sphere edge, so that closing edges stay below R̄_sb.
pub fn closing_tolerance_m(tracking_error_m: f64, max_edge_m: f64, longest_sphere_edge_m: f64) -> f64 {
    tracking_error_m.min(0.5 * (max_edge_m - longest_sphere_edge_m)).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratchet_follows_away_from_p_and_laterally() {
        let z = Vec3::Z;
        let (c, clamped) = ratchet_centre(Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0), z);
        assert_eq!(c, Vec3::new(1.0, 2.0, 3.0));
        assert!(!clamped);
        let (c, clamped) = ratchet_centre(Vec3::ZERO, Vec3::new(1.0, 2.0, -3.0), z);
        assert_eq!(c, Vec3::new(1.0, 2.0, 0.0));
        assert!(clamped);
    }

    #[test]
    fn a_net_surrounds_its_committed_attackers_while_every_free_one_is_sensed_in_its_sphere() {
        let e = Enclosing {
            world_from_body: Quat::IDENTITY,
            centre_m: Vec3::ZERO,
            centre_velocity_mps: Vec3::ZERO,
            morph_start_s: Some(0.0),
            reopen_start_s: None,
            committed: vec![1, 3, 4],
        };
        let at = |id: usize, x: f64| SensedAttacker {
            id,
            position_m: Vec3::new(x, 0.0, 0.0),
            velocity_mps: Vec3::ZERO,
        };
        let rho_sn = 70.0;
        let fates_of = |free: [bool; 5]| -> Vec<AttackerFate> {
            (0..5)
                .map(|id| AttackerFate {
                    id,
                    fate: if free[id] { Fate::Free } else { Fate::Herded },
                    t_s: None,
                    team: None,
                })
                .collect()
        };
        let free = fates_of([true; 5]);
        // Split in two parts, both inside: still surrounded (an attacker outside the set is no matter).
        let sensed = [at(0, 500.0), at(1, -40.0), at(3, 35.0), at(4, 69.0)];
        assert!(e.surrounds_committed(rho_sn, &sensed, &free));
        // One part left the sphere, or is not sensed: not surrounded.
        let out = [at(1, -40.0), at(3, 35.0), at(4, 71.0)];
        assert!(!e.surrounds_committed(rho_sn, &out, &free));
        assert!(!e.surrounds_committed(rho_sn, &sensed[..3], &free));
        // Only the free ones count; with none of them free there is nothing to surround.
        let some_held = fates_of([true, true, true, true, false]);
        assert!(e.surrounds_committed(rho_sn, &out, &some_held));
        assert!(!e.surrounds_committed(rho_sn, &sensed, &fates_of([true, false, true, false, false])));
    }

    #[test]
    fn smoothstep_ends_and_slope() {
        assert_eq!(smoothstep(-1.0), (0.0, 0.0));
        assert_eq!(smoothstep(2.0), (1.0, 0.0));
        assert_eq!(smoothstep(0.5), (0.5, 1.5));
    }

    #[test]
    fn closing_tolerance_default_scenario() {
        // docs/paper_map.md: L_max ≈ 79.8 m, R̄_sb = 84.6 m → b_close ≈ 2.4 m.
        let b = closing_tolerance_m(10.0, 84.6, 79.8);
        assert!((b - 2.4).abs() < 1e-9);
    }
}
