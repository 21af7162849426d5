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

    /// Ends when every member is within the arrival tolerance of its goal and slower than the
    /// arrival speed.
    pub fn guard(&self, team: &Team, ctx: &PhaseContext<'_>) -> Option<Transition> {
        let g = &ctx.scenario.config.gathering;
        let arrived = team.members.iter().zip(&team.plan.goals_m).all(|(&j, goal)| {
            let d = &ctx.defenders[j];
            d.position_m.distance(*goal) <= g.arrival_tolerance_m
                && d.velocity_mps.length() < g.arrival_speed_mps
        });
        arrived.then_some(Transition::ToSeeking)
    }

    /// Each member's leg sampled at `t_s`.
    pub fn write_references(&self, team: &Team, t_s: f64, refs: &mut [Reference]) {
        for (&j, leg) in team.members.iter().zip(&self.legs) {
            refs[j] = leg.sample(t_s);
        }
    }
}
