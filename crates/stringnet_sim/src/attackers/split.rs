//! `split`: flies toward `P` together; within `trigger_distance_m` of the nearest defender it
//! splits into `groups` (2–4) groups, attacker `i` in group `i mod groups`, which pass the
//! defenders on different sides and then head for `P` (design "An adversarial swarm and a
//! closed-loop defence").
//!
//! The sides are spread evenly in azimuth about the line of sight `ℓ̂` from the swarm's centroid
//! to the defenders' bounding ball at the split: group `g` passes on the side
//! `cos θ_g ê_1 + sin θ_g ê_2`, `θ_g = 2πg/groups`, with `ê_1` horizontal and perpendicular to
//! `ℓ̂` and `ê_2 = ℓ̂ × ê_1`; each group evades the ball grown by `clearance_m` as `evade` does.
//! `docs/paper_map.md`, "Adversarial attackers, clusters, allocation (issue 10)".

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};
use stringnet_math::Vec3;
use stringnet_math::dynamics::AgentLimits;
use stringnet_math::param::ParamError;

use super::evade::{EvadeParams, Scratch, evade_commands};
use super::steer::{centroid_m, perpendicular};
use super::{AttackerPolicy, AttackerView};

/// Parameters of the `split` model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SplitParams {
    /// Sensing radius [m]; > 0. Default 400.
    pub sensing_radius_m: f64,
    /// Distance to the nearest sensed defender at which the swarm splits [m]; > 0. Default 250.
    pub trigger_distance_m: f64,
    /// Clearance around the defenders' bounding ball [m]; ≥ 0. Default 60.
    pub clearance_m: f64,
    /// Number of groups, 2–4. Default 2.
    pub groups: usize,
    /// Gain `k_v` [1/s] of the velocity loop; > 0. Default 2.
    pub velocity_gain_per_s: f64,
}

impl Default for SplitParams {
    fn default() -> Self {
        let e = EvadeParams::default();
        Self {
            sensing_radius_m: e.sensing_radius_m,
            trigger_distance_m: e.trigger_distance_m,
            clearance_m: e.clearance_m,
            groups: 2,
            velocity_gain_per_s: e.velocity_gain_per_s,
        }
    }
}

impl SplitParams {
    /// The evasion parameters of each group.
    pub fn evade(&self) -> EvadeParams {
        EvadeParams {
            sensing_radius_m: self.sensing_radius_m,
            trigger_distance_m: self.trigger_distance_m,
            clearance_m: self.clearance_m,
            velocity_gain_per_s: self.velocity_gain_per_s,
        }
    }

    /// Validate; the error names the field.
    pub fn check(&self) -> Result<(), ParamError> {
        self.evade().check()?;
        if !(2..=4).contains(&self.groups) {
            return Err(ParamError::new("groups", self.groups, "in 2..=4"));
        }
        Ok(())
    }
}

/// The memory of a splitting swarm (serialisable with the world).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SplitMemory {
    /// The side [unit; world] of every group, set at the split (empty before).
    pub sides: Vec<[f64; 3]>,
}

/// The `split` policy.
#[derive(Debug, Clone)]
pub struct Split {
    params: SplitParams,
    limits: AgentLimits,
    /// The swarm's memory.
    pub memory: SplitMemory,
    scratch: Scratch,
}

impl Split {
    /// The policy with the attackers' limits.
    pub fn new(params: &SplitParams, limits: AgentLimits) -> Self {
        Self { params: *params, limits, memory: SplitMemory::default(), scratch: Scratch::default() }
    }

    /// The group of attacker `i`.
    pub fn group_of(&self, attacker: usize) -> usize {
        attacker % self.params.groups
    }
}

impl AttackerPolicy for Split {
    fn commands(&mut self, view: &AttackerView<'_>, out: &mut [Vec3]) {
        let (ball, nearest) = self.scratch.sense(view, self.params.sensing_radius_m);
        if self.memory.sides.is_empty()
            && nearest <= self.params.trigger_distance_m
            && let Some(b) = ball
        {
            let los = (b.centre_m - centroid_m(view.positions_m)).normalize_or(Vec3::X);
            let e1 = perpendicular(los);
            let e2 = los.cross(e1);
            let n = self.params.groups;
            self.memory.sides = (0..n)
                .map(|g| {
                    let theta = TAU * g as f64 / n as f64;
                    (e1 * theta.cos() + e2 * theta.sin()).to_array()
                })
                .collect();
        }
        let sides = &self.memory.sides;
        let ball = if sides.is_empty() { None } else { ball };
        let groups = self.params.groups;
        let side_of = |i: usize| sides.get(i % groups).map_or(Vec3::ZERO, |s| Vec3::from_array(*s));
        evade_commands(view, ball, &self.params.evade(), self.limits, side_of, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attackers::test_support::{fly, still_defenders};
    use stringnet_math::clusters::{ClusterParams, cluster_attackers};

    #[test]
    fn a_split_swarm_ends_up_in_the_groups_asked_for_on_different_sides() {
        let limits = AgentLimits::new(7.2, 0.2).unwrap();
        let centre = Vec3::new(0.0, 0.0, 150.0);
        let defenders = still_defenders(centre, 30.0);
        let goal = Vec3::new(450.0, 0.0, 150.0);
        // The default swarm's shape: a leader and five followers 25 m away.
        let leader = Vec3::new(-450.0, 0.0, 150.0);
        let start: Vec<Vec3> = [Vec3::ZERO, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z, Vec3::X]
            .iter()
            .map(|o| leader + *o * 25.0)
            .collect();
        for groups in [2, 3] {
            let mut pol = Split::new(&SplitParams { groups, ..SplitParams::default() }, limits);
            // The attackers' positions when the swarm's centroid passes the defenders (x = 0).
            let mut at_pass: Option<Vec<Vec3>> = None;
            fly(&mut pol, &start, &defenders, goal, 200.0, |_, r, _| {
                if at_pass.is_none() && centroid_m(r).x >= 0.0 {
                    at_pass = Some(r.to_vec());
                }
            });
            let at_pass = at_pass.expect("the swarm passed the defenders");
            let ids: Vec<usize> = (0..start.len()).collect();
            let clusters = cluster_attackers(&ids, &at_pass, ClusterParams::new(60.0, 45.0).unwrap());
            assert_eq!(clusters.len(), groups, "{groups} groups: {clusters:?}");
            for c in &clusters {
                let g = pol.group_of(c.members[0]);
                assert!(c.members.iter().all(|&i| pol.group_of(i) == g), "{clusters:?}");
            }
            // Sides: offsets from the line of sight (the x axis), pairwise at least 90° apart,
            // each outside the ball plus most of the clearance.
            let offsets: Vec<Vec3> =
                clusters.iter().map(|c| (c.centroid_m - centre) * Vec3::new(0.0, 1.0, 1.0)).collect();
            for (a, oa) in offsets.iter().enumerate() {
                assert!(oa.length() > 70.0, "group offset {}", oa.length());
                for ob in &offsets[a + 1..] {
                    assert!(oa.normalize().dot(ob.normalize()) < 1e-6, "{offsets:?}");
                }
            }
        }
        let bad = SplitParams { groups: 5, ..SplitParams::default() }.check().unwrap_err();
        assert_eq!(bad.field, "groups");
    }
}
