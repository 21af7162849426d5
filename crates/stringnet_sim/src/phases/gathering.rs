//! Phase 1, gathering (paper §IV-1): every team member flies a time-optimal rest-to-rest
//! straight-line reference (planned at the margin on ū_d) to its slot of the planar formation that
//! faces the attackers; the open net attaches when every member is within the arrival tolerance of
//! its goal and slower than the arrival speed.

use super::{PhaseContext, Transition};
use crate::team::Team;
use crate::tracking::{Reference, StraightLineReference};
use serde::{Deserialize, Serialize};
use stringnet_math::Vec3;
use stringnet_math::dynamics::AgentLimits;
use stringnet_math::gathering::GatheringPlan;
use stringnet_math::param::ParamError;

/// Gathering state: one time-optimal straight-line reference per team member.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Gathering {
    /// Leg of each member (in the team's member order), start at rest → its goal at rest.
    pub legs: Vec<StraightLineReference>,
}

impl Gathering {
    /// The legs from the members' positions `starts_m` to the plan's goals, starting at `t_s`.
    pub fn new(
        starts_m: &[Vec3],
        plan: &GatheringPlan,
        planning_limits: &AgentLimits,
        t_s: f64,
    ) -> Result<Gathering, ParamError> {
        let legs = starts_m
            .iter()
            .zip(&plan.goals_m)
            .map(|(start, goal)| StraightLineReference::new(*start, *goal, planning_limits, t_s))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Gathering { legs })
    }

    /// Whether the plan no longer fits the cluster's observed motion: its gathering centre is
    /// more than half the plane's radius off the cluster's line to `P` (`docs/paper_map.md`,
    /// "Closed-loop defence"). A swarm that keeps to its line keeps its plan.
    pub fn off_course(
        plan: &GatheringPlan,
        cluster_centre_m: Vec3,
        protected_centre_m: Vec3,
        plane_radius_m: f64,
    ) -> bool {
        let (closest, _) = stringnet_math::geometry::closest_point_on_segment(
            plan.centre_m,
            cluster_centre_m,
            protected_centre_m,
        );
        closest.distance(plan.centre_m) > 0.5 * plane_radius_m
    }

    /// Holding at rest until the swarm is sensed (no plan, no legs).
    pub fn holding() -> Gathering {
        Gathering { legs: Vec::new() }
    }

    /// Ends when every member is within the arrival tolerance of its goal and slower than the
    /// arrival speed; once the phase has stalled, when every member is within b_d of its goal
    /// (`docs/paper_map.md`, "Stalled phases").
    pub fn guard(&self, team: &Team, ctx: &PhaseContext<'_>) -> Option<Transition> {
        let plan = team.plan.as_ref()?;
        let g = &ctx.scenario.config.gathering;
        let b_d = ctx.scenario.config.stringnet.tracking_error_m;
        let arrived = team.members.iter().zip(&plan.goals_m).all(|(&j, goal)| {
            let d = &ctx.defenders[j];
            let distance_m = d.position_m.distance(*goal);
            if team.stall.stalled {
                distance_m <= b_d
            } else {
                distance_m <= g.arrival_tolerance_m && d.velocity_mps.length() < g.arrival_speed_mps
            }
        });
        arrived.then_some(Transition::ToSeeking)
    }

    /// The progress measure: the largest distance [m] of a member from its goal (`None` while
    /// holding before the swarm is sensed).
    pub fn progress_m(&self, team: &Team, ctx: &PhaseContext<'_>) -> Option<f64> {
        let plan = team.plan.as_ref()?;
        let worst = team
            .members
            .iter()
            .zip(&plan.goals_m)
            .map(|(&j, goal)| ctx.defenders[j].position_m.distance(*goal))
            .fold(0.0, f64::max);
        Some(worst)
    }

    /// Each member's leg sampled at the step's time; while holding, its start at rest.
    pub fn write_references(&self, team: &Team, ctx: &PhaseContext<'_>, refs: &mut [Reference]) {
        if self.legs.is_empty() {
            for &j in &team.members {
                let start = Vec3::from_array(ctx.scenario.config.defenders.positions_m[j]);
                refs[j] = Reference { position_m: start, velocity_mps: Vec3::ZERO, accel_mps2: Vec3::ZERO };
            }
            return;
        }
        for (&j, leg) in team.members.iter().zip(&self.legs) {
            refs[j] = leg.sample(ctx.t_s);
        }
    }
}
