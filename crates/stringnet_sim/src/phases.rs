//! The four phases of 3D-StringNet herding (paper §IV, SPEC "The four phases"): each phase's own
//! state, the references it gives the defenders, and the guards that end it.
//!
//! 1. **Gathering** — time-optimal straight-line references to the planar formation facing the
//!    attackers (paper §IV-1, digest §§6–7).
//! 2. **Seeking** — the plane as a virtual rigid body driven toward the future hemisphere apex
//!    `r_ac − ρ_sn ẑ_body`, attitude by the quaternion regulator (paper eqs. 8–9, digest §5).
//! 3. **Enclosing** — hemisphere around the swarm with a ratchet centre, then the morph to the
//!    sphere (paper §IV-3, SPEC phase 3).
//! 4. **Herding** — a virtual agent carries the rigid sphere into `S` (paper §IV-4, digest §5.4).

use crate::tracking::StraightLineReference;
use crate::virtual_body::VirtualBody;
use stringnet_math::{Quat, Vec3};

/// The phase names as written in outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PhaseName {
    /// Phase 1.
    Gathering,
    /// Phase 2.
    Seeking,
    /// Phase 3.
    Enclosing,
    /// Phase 4.
    Herding,
    /// The run has ended.
    Done,
}

impl PhaseName {
    /// The name as written in `trajectory.csv` and `events.json`.
    pub fn as_str(self) -> &'static str {
        match self {
            PhaseName::Gathering => "gathering",
            PhaseName::Seeking => "seeking",
            PhaseName::Enclosing => "enclosing",
            PhaseName::Herding => "herding",
            PhaseName::Done => "done",
        }
    }
}

/// Gathering state: one time-optimal straight-line reference per defender (by defender id).
#[derive(Debug, Clone)]
pub struct Gathering {
    /// Leg of each defender, start at rest → its assigned goal at rest.
    pub legs: Vec<StraightLineReference>,
}

/// Enclosing state: the frozen attitude and the ratchet centre.
#[derive(Debug, Clone, PartialEq)]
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
}

/// Herding state: the virtual agent that carries the rigid sphere.
#[derive(Debug, Clone, PartialEq)]
pub struct Herding {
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

/// The phase and its state.
#[derive(Debug, Clone)]
pub enum Phase {
    /// Phase 1.
    Gathering(Gathering),
    /// Phase 2: the virtual rigid body.
    Seeking(VirtualBody),
    /// Phase 3.
    Enclosing(Enclosing),
    /// Phase 4.
    Herding(Herding),
    /// Finished.
    Done,
}

impl Phase {
    /// The phase's name.
    pub fn name(&self) -> PhaseName {
        match self {
            Phase::Gathering(_) => PhaseName::Gathering,
            Phase::Seeking(_) => PhaseName::Seeking,
            Phase::Enclosing(_) => PhaseName::Enclosing,
            Phase::Herding(_) => PhaseName::Herding,
            Phase::Done => PhaseName::Done,
        }
    }
}

/// The ratchet of SPEC phase 3: the enclosing centre follows the swarm centre laterally and along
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

/// The closing tolerance of SPEC phase 3: `b_close = min(b_d, (R̄_sb − L_max)/2)` where `L_max`
/// is the longest sphere edge, so that closing edges stay below R̄_sb.
pub fn closing_tolerance_m(tracking_error_m: f64, max_edge_m: f64, longest_sphere_edge_m: f64) -> f64 {
    tracking_error_m.min(0.5 * (max_edge_m - longest_sphere_edge_m)).max(0.0)
}

/// The herding virtual agent's input (digest §5.4): `−k1 (r − r_s)`, plus `−k2 v` within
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
    fn smoothstep_ends_and_slope() {
        assert_eq!(smoothstep(-1.0), (0.0, 0.0));
        assert_eq!(smoothstep(2.0), (1.0, 0.0));
        assert_eq!(smoothstep(0.5), (0.5, 1.5));
    }

    #[test]
    fn closing_tolerance_default_scenario() {
        // SPEC: L_max ≈ 79.8 m, R̄_sb = 84.6 m → b_close ≈ 2.4 m.
        let b = closing_tolerance_m(10.0, 84.6, 79.8);
        assert!((b - 2.4).abs() < 1e-9);
    }
}
