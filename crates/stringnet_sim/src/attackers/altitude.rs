//! `altitude`: as `evade`, but passes over (`direction = "up"`, default) or under (`"down"`) the
//! defenders (design "An adversarial swarm and a closed-loop defence"): the evasion side is fixed to
//! `+z` or `−z` (its part perpendicular to the line to the ball's centre, see
//! [`super::steer::evade_direction`]). `docs/paper_map.md`, "Adversarial attackers, clusters,
//! allocation (issue 10)".

use serde::{Deserialize, Serialize};
use stringnet_math::Vec3;
use stringnet_math::dynamics::AgentLimits;
use stringnet_math::param::ParamError;

use super::evade::{Evade, EvadeParams, SideRule};

/// Over or under.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VerticalDirection {
    /// Over the defenders (`+z`).
    #[default]
    Up,
    /// Under the defenders (`−z`).
    Down,
}

/// Parameters of the `altitude` model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AltitudeParams {
    /// Sensing radius [m]; > 0. Default 400.
    pub sensing_radius_m: f64,
    /// Trigger distance to the nearest sensed defender [m]; > 0. Default 250.
    pub trigger_distance_m: f64,
    /// Clearance around the defenders' bounding ball [m]; ≥ 0. Default 60.
    pub clearance_m: f64,
    /// `"up"` (default) or `"down"`.
    pub direction: VerticalDirection,
    /// Gain `k_v` [1/s] of the velocity loop; > 0. Default 2.
    pub velocity_gain_per_s: f64,
}

impl Default for AltitudeParams {
    fn default() -> Self {
        let e = EvadeParams::default();
        Self {
            sensing_radius_m: e.sensing_radius_m,
            trigger_distance_m: e.trigger_distance_m,
            clearance_m: e.clearance_m,
            direction: VerticalDirection::Up,
            velocity_gain_per_s: e.velocity_gain_per_s,
        }
    }
}

impl AltitudeParams {
    /// The evasion parameters.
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
        self.evade().check()
    }

    /// The policy: `evade` with the side fixed up or down.
    pub fn build(&self, limits: AgentLimits) -> Evade {
        let side = match self.direction {
            VerticalDirection::Up => Vec3::Z,
            VerticalDirection::Down => -Vec3::Z,
        };
        Evade::new(&self.evade(), limits, SideRule::Fixed(side))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attackers::test_support::{fly, still_defenders};

    #[test]
    fn altitude_passes_over_or_under_the_defenders() {
        let limits = AgentLimits::new(7.2, 0.2).unwrap();
        let centre = Vec3::new(0.0, 0.0, 150.0);
        let defenders = still_defenders(centre, 30.0);
        let goal = Vec3::new(400.0, 0.0, 150.0);
        for (direction, sign) in [(VerticalDirection::Up, 1.0), (VerticalDirection::Down, -1.0)] {
            let mut pol = AltitudeParams { direction, ..AltitudeParams::default() }.build(limits);
            let start = [Vec3::new(-450.0, 5.0, 150.0)];
            let mut z_at_pass = f64::NAN;
            let mut closest = f64::INFINITY;
            fly(&mut pol, &start, &defenders, goal, 200.0, |_, r, _| {
                closest = closest.min(r[0].distance(centre));
                if r[0].x.abs() < 1.0 {
                    z_at_pass = r[0].z - centre.z;
                }
            });
            // Over (under) the ball, by about its radius plus the clearance (90 m).
            assert!(sign * z_at_pass > 80.0, "{direction:?}: dz {z_at_pass}");
            assert!(closest > 85.0, "{direction:?}: closest {closest}");
        }
    }
}
