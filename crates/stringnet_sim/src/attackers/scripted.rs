//! `scripted`: groups of attackers that fly waypoints, for red-team scenarios (design "An
//! adversarial swarm and a closed-loop defence").
//!
//! A group holds at rest until `start_s`, then each member flies toward the current waypoint plus
//! its own offset from the group's centre at t = 0, with the bounded velocity loop toward full
//! speed ([`super::steer::velocity_command`]: drag compensation, saturated at `ū_a`). A waypoint
//! is passed when the member comes within [`WAYPOINT_PASSED_M`] of it; after the last, the member
//! flies straight at `P` (not risk-averse, stopped only by nets). Attackers in no group go
//! straight to `P`. `docs/paper_map.md`, "Adversarial attackers, clusters, allocation (issue 10)".

use serde::{Deserialize, Serialize};
use stringnet_math::Vec3;
use stringnet_math::dynamics::AgentLimits;
use stringnet_math::param::{ParamError, non_negative, positive};

use super::steer::{centroid_m, track_velocity, velocity_command};
use super::{AttackerPolicy, AttackerView};

/// A member has passed its waypoint within this distance [m].
pub const WAYPOINT_PASSED_M: f64 = 5.0;

/// One scripted group (`[[attackers.model.groups]]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScriptGroup {
    /// Attacker indices of the members (at least one; no attacker in two groups).
    pub members: Vec<usize>,
    /// Hold at rest until this time [s]; ≥ 0. Default 0.
    #[serde(default)]
    pub start_s: f64,
    /// Waypoints [m; world], at least one, flown in order.
    pub waypoints_m: Vec<[f64; 3]>,
}

/// Parameters of the `scripted` model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScriptedParams {
    /// The groups. Default none (every attacker straight at `P`).
    pub groups: Vec<ScriptGroup>,
    /// Gain `k_v` [1/s] of the velocity loop; > 0. Default 2.
    pub velocity_gain_per_s: f64,
}

impl Default for ScriptedParams {
    fn default() -> Self {
        Self { groups: Vec::new(), velocity_gain_per_s: 2.0 }
    }
}

impl ScriptedParams {
    /// Validate; the error names the field, e.g. `groups[1].waypoints_m[0]`.
    pub fn check(&self) -> Result<(), ParamError> {
        positive("velocity_gain_per_s", self.velocity_gain_per_s)?;
        let mut seen: Vec<usize> = Vec::new();
        for (g, group) in self.groups.iter().enumerate() {
            non_negative(&format!("groups[{g}].start_s"), group.start_s)?;
            if group.members.is_empty() {
                return Err(ParamError::new(
                    format!("groups[{g}].members"),
                    "[]",
                    "at least one attacker index",
                ));
            }
            for (k, m) in group.members.iter().enumerate() {
                if seen.contains(m) {
                    return Err(ParamError::new(format!("groups[{g}].members[{k}]"), m, "in no other group"));
                }
                seen.push(*m);
            }
            if group.waypoints_m.is_empty() {
                return Err(ParamError::new(
                    format!("groups[{g}].waypoints_m"),
                    "[]",
                    "at least one waypoint",
                ));
            }
            for (k, w) in group.waypoints_m.iter().enumerate() {
                if w.iter().any(|x| !x.is_finite()) {
                    return Err(ParamError::new(
                        format!("groups[{g}].waypoints_m[{k}]"),
                        format!("{w:?}"),
                        "finite",
                    ));
                }
            }
        }
        Ok(())
    }

    /// Check the member indices against the number of attackers `n`.
    pub fn check_members(&self, n: usize) -> Result<(), ParamError> {
        for (g, group) in self.groups.iter().enumerate() {
            if let Some((k, m)) = group.members.iter().enumerate().find(|(_, m)| **m >= n) {
                return Err(ParamError::new(
                    format!("groups[{g}].members[{k}]"),
                    m,
                    format!("< {n} (the number of attackers)"),
                ));
            }
        }
        Ok(())
    }
}

/// What one attacker follows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScriptedMember {
    /// Its group, `None` for an attacker in no group.
    pub group: Option<usize>,
    /// Its offset from the group's centre at t = 0 [m; world].
    pub offset_m: [f64; 3],
    /// Index of the next waypoint (= the number of waypoints once all are passed).
    pub next_waypoint: usize,
}

/// The `scripted` policy.
#[derive(Debug, Clone)]
pub struct Scripted {
    params: ScriptedParams,
    limits: AgentLimits,
    /// Per-attacker progress (serialisable with the world).
    pub members: Vec<ScriptedMember>,
}

impl Scripted {
    /// The policy for a swarm starting at `initial_positions_m` (member indices checked by
    /// [`ScriptedParams::check_members`]; out-of-range members are ignored).
    pub fn new(params: &ScriptedParams, limits: AgentLimits, initial_positions_m: &[Vec3]) -> Self {
        let mut members: Vec<ScriptedMember> = (0..initial_positions_m.len())
            .map(|_| ScriptedMember { group: None, offset_m: [0.0; 3], next_waypoint: 0 })
            .collect();
        for (g, group) in params.groups.iter().enumerate() {
            let at_start: Vec<Vec3> =
                group.members.iter().filter_map(|&m| initial_positions_m.get(m).copied()).collect();
            let centre = centroid_m(&at_start);
            for &m in &group.members {
                if let (Some(slot), Some(r)) = (members.get_mut(m), initial_positions_m.get(m)) {
                    *slot = ScriptedMember {
                        group: Some(g),
                        offset_m: (*r - centre).to_array(),
                        next_waypoint: 0,
                    };
                }
            }
        }
        Self { params: params.clone(), limits, members }
    }
}

impl AttackerPolicy for Scripted {
    fn commands(&mut self, view: &AttackerView<'_>, out: &mut [Vec3]) {
        let gain = self.params.velocity_gain_per_s;
        for (i, ((u, r), v)) in out.iter_mut().zip(view.positions_m).zip(view.velocities_mps).enumerate() {
            let Some(member) = self.members.get_mut(i) else {
                *u = Vec3::ZERO;
                continue;
            };
            let Some(group) = member.group.and_then(|g| self.params.groups.get(g)) else {
                *u = velocity_command(
                    self.limits,
                    gain,
                    *v,
                    (view.protected_centre_m - *r).normalize_or_zero(),
                );
                continue;
            };
            if view.time_s < group.start_s {
                *u = track_velocity(self.limits, gain, *v, Vec3::ZERO);
                continue;
            }
            let offset = Vec3::from_array(member.offset_m);
            let target_of = |k: usize| group.waypoints_m.get(k).map(|w| Vec3::from_array(*w) + offset);
            while target_of(member.next_waypoint).is_some_and(|t| t.distance(*r) <= WAYPOINT_PASSED_M) {
                member.next_waypoint += 1;
            }
            let target = target_of(member.next_waypoint).unwrap_or(view.protected_centre_m);
            *u = velocity_command(self.limits, gain, *v, (target - *r).normalize_or_zero());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attackers::test_support::fly;

    #[test]
    fn a_scripted_group_passes_each_waypoint_within_5_m_and_waits_for_its_start() {
        let limits = AgentLimits::new(7.2, 0.2).unwrap();
        let start = vec![
            Vec3::new(-450.0, 100.0, 150.0),
            Vec3::new(-450.0, 125.0, 150.0),
            Vec3::new(-450.0, 75.0, 150.0),
            Vec3::new(-425.0, 100.0, 150.0),
        ];
        let waypoints = vec![[-300.0, 300.0, 150.0], [-100.0, 250.0, 60.0], [-150.0, 50.0, 100.0]];
        let params = ScriptedParams {
            groups: vec![ScriptGroup {
                members: vec![0, 1, 2],
                start_s: 10.0,
                waypoints_m: waypoints.clone(),
            }],
            ..ScriptedParams::default()
        };
        params.check().unwrap();
        params.check_members(4).unwrap();
        let mut pol = Scripted::new(&params, limits, &start);
        let centre = centroid_m(&start[..3]);
        let mut closest = [[f64::INFINITY; 3]; 3];
        let mut moved_before_start = 0.0_f64;
        let goal = Vec3::ZERO;
        let mut free_closest = f64::INFINITY;
        fly(&mut pol, &start, &[], goal, 250.0, |t, r, _| {
            for m in 0..3 {
                if t < 10.0 {
                    moved_before_start = moved_before_start.max(r[m].distance(start[m]));
                }
                for (k, w) in waypoints.iter().enumerate() {
                    let target = Vec3::from_array(*w) + (start[m] - centre);
                    closest[m][k] = closest[m][k].min(r[m].distance(target));
                }
            }
            free_closest = free_closest.min(r[3].distance(goal));
        });
        assert!(moved_before_start < 1e-9, "moved {moved_before_start} before start_s");
        assert!(closest.iter().flatten().all(|d| *d <= 5.0), "{closest:?}");
        assert!(pol.members[..3].iter().all(|m| m.next_waypoint == 3));
        // The attacker in no group went straight at P.
        assert!(free_closest < 5.0, "{free_closest}");
        let bad = ScriptedParams {
            groups: vec![ScriptGroup { members: vec![0, 7], start_s: 0.0, waypoints_m: waypoints }],
            ..ScriptedParams::default()
        };
        assert_eq!(bad.check_members(4).unwrap_err().field, "groups[0].members[1]");
        let mut dup = bad.clone();
        dup.groups.push(dup.groups[0].clone());
        assert_eq!(dup.check().unwrap_err().field, "groups[1].members[0]");
    }
}
