//! The virtual rigid body carrying a formation (paper §IV-2, eqs. 8–9; `docs/paper_map.md`).
//!
//! Translation: the agents' damped double integrator `ṙ = v`, `v̇ = u_trans − C_D |v| v`.
//! Rotation: `q̇ = ½ q ⊗ [ω; 0]`, `ω̇ = u_rot` (unit inertia, `ω` in the body frame).
//! Slot `ξ⁰` (body frame) of the formation, with `R = R(q)` (`docs/paper_map.md`, the paper's eq. 9 with
//! the rotation applied):
//! `ξ = r + R ξ⁰`, `η = v + R(ω × ξ⁰)`, `η̇ = v̇ + R(ω̇ × ξ⁰ + ω × (ω × ξ⁰))`.
//!
//! Seeking feedback (`docs/paper_map.md`, "Simulation pipeline"):
//! `u_trans = Ω_c1(−k1 (r − r_target)) + Ω_c2(−k2 (v − v_target) + C_D |v| v)` and the quaternion
//! regulator toward "body z at a point" (`stringnet_math::attitude`).
//!
//! # References
//! - Zhang, Chipade, Panagou, *Herding an adversarial swarm in three-dimensional spaces*, ACC 2021,
//!   §IV-2, eqs. 8–9.
//! - Wie, Weiss, Arapostathis, *Quaternion feedback regulator for spacecraft eigenaxis
//!   rotations*, J. Guidance 12(3), 1989.

use crate::tracking::Reference;
use stringnet_math::attitude::{
    attitude_regulator, body_z_in_world, desired_attitude_body_z_toward, integrate_attitude_rk4,
};
use stringnet_math::dynamics::{TimeStep, drag_accel, rk4_step, saturate};
use stringnet_math::param::{ParamError, positive};
use stringnet_math::{Quat, Vec3};

/// State of the virtual formation body.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VirtualBody {
    /// Centre position [m; world].
    pub position_m: Vec3,
    /// Centre velocity [m/s; world].
    pub velocity_mps: Vec3,
    /// Attitude, body → world (Hamilton, unit).
    pub world_from_body: Quat,
    /// Angular velocity [rad/s; body].
    pub omega_body_radps: Vec3,
    /// Centre acceleration `v̇ = u_trans − C_D |v| v` at the current state under the last
    /// translational command [m/s²; world] (zero before the first step).
    pub accel_mps2: Vec3,
    /// Last commanded angular acceleration `ω̇` [rad/s²; body].
    pub angular_accel_body_radps2: Vec3,
}

impl VirtualBody {
    /// A body at rest at `position_m` with attitude `world_from_body` (normalised).
    pub fn at_rest(position_m: Vec3, world_from_body: Quat) -> Self {
        Self {
            position_m,
            velocity_mps: Vec3::ZERO,
            world_from_body: world_from_body.normalize(),
            omega_body_radps: Vec3::ZERO,
            accel_mps2: Vec3::ZERO,
            angular_accel_body_radps2: Vec3::ZERO,
        }
    }

    /// Advance one step with both commands held over `dt` (RK4 for the translation; RK4 on
    /// `(q, ω)` with renormalisation for the rotation). The commands are used as given (the
    /// seeking laws saturate their own output). Stores `v̇` at the new state and `ω̇`.
    pub fn step(
        &mut self,
        trans_accel_cmd_mps2: Vec3,
        rot_accel_cmd_radps2: Vec3,
        drag_coeff: f64,
        dt: TimeStep,
    ) {
        (self.position_m, self.velocity_mps) =
            rk4_step(self.position_m, self.velocity_mps, trans_accel_cmd_mps2, drag_coeff, dt.dt_s());
        (self.world_from_body, self.omega_body_radps) = integrate_attitude_rk4(
            self.world_from_body,
            self.omega_body_radps,
            rot_accel_cmd_radps2,
            dt.dt_s(),
        );
        self.accel_mps2 = trans_accel_cmd_mps2 + drag_accel(self.velocity_mps, drag_coeff);
        self.angular_accel_body_radps2 = rot_accel_cmd_radps2;
    }

    /// Body `z` (the formation's orientation vector) in the world frame.
    pub fn body_z(&self) -> Vec3 {
        body_z_in_world(self.world_from_body)
    }

    /// World position of a slot: `r + R(q) ξ⁰` [m; world].
    pub fn slot_position(&self, slot_in_body: Vec3) -> Vec3 {
        self.position_m + self.world_from_body * slot_in_body
    }

    /// Position, velocity and acceleration of a body-fixed slot (`docs/paper_map.md`):
    /// `ξ = r + R ξ⁰`, `η = v + R(ω × ξ⁰)`, `η̇ = v̇ + R(ω̇ × ξ⁰ + ω × (ω × ξ⁰))`.
    pub fn slot_kinematics(&self, slot_in_body: Vec3) -> Reference {
        let q = self.world_from_body;
        let w = self.omega_body_radps;
        let w_cross = w.cross(slot_in_body);
        Reference {
            position_m: self.position_m + q * slot_in_body,
            velocity_mps: self.velocity_mps + q * w_cross,
            accel_mps2: self.accel_mps2
                + q * (self.angular_accel_body_radps2.cross(slot_in_body) + w.cross(w_cross)),
        }
    }

    /// Angle in rad between body `z` and the line of sight to `target_m` (0 when the line of
    /// sight is degenerate): the attitude error of "body z toward the target".
    pub fn pointing_error_rad(&self, target_m: Vec3) -> f64 {
        let los = target_m - self.position_m;
        let n = los.length();
        if n.is_nan() || n < stringnet_math::attitude::MIN_LINE_OF_SIGHT_M {
            return 0.0;
        }
        let z = self.body_z();
        z.cross(los / n).length().atan2(z.dot(los / n))
    }
}

/// Gains of the seeking translation law (`docs/paper_map.md`: `k1 = 0.02`, `k2 = 0.1`, each term capped at
/// `0.6 ū_a`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeekTranslationGains {
    /// Position gain k1, 1/s².
    pub k1: f64,
    /// Velocity gain k2, 1/s.
    pub k2: f64,
    /// Cap c1 of the position term, m/s².
    pub c1_max_mps2: f64,
    /// Cap c2 of the velocity + drag term, m/s².
    pub c2_max_mps2: f64,
}

impl SeekTranslationGains {
    /// Checked gains, all finite and `> 0`.
    pub fn new(k1: f64, k2: f64, c1_max_mps2: f64, c2_max_mps2: f64) -> Result<Self, ParamError> {
        Ok(Self {
            k1: positive("k1", k1)?,
            k2: positive("k2", k2)?,
            c1_max_mps2: positive("c1_max_mps2", c1_max_mps2)?,
            c2_max_mps2: positive("c2_max_mps2", c2_max_mps2)?,
        })
    }

    /// Documented defaults (`docs/paper_map.md`) for attackers with input bound `attacker_max_accel_mps2` (ū_a):
    /// `k1 = 0.02`, `k2 = 0.1`, `c1 = c2 = 0.6 ū_a` ([CODE] `kDFphir`, `kDFphiv`).
    pub fn spec_default(attacker_max_accel_mps2: f64) -> Result<Self, ParamError> {
        let cap = 0.6 * positive("attacker_max_accel_mps2", attacker_max_accel_mps2)?;
        Self::new(0.02, 0.1, cap, cap)
    }
}

/// Seeking translation command [m/s²; world]:
/// `Ω_c1(−k1 (r − r_target)) + Ω_c2(−k2 (v − v_target) + C_D |v| v)`; `|u| ≤ c1 + c2`.
pub fn seek_translation_accel(
    body: &VirtualBody,
    target_position_m: Vec3,
    target_velocity_mps: Vec3,
    gains: &SeekTranslationGains,
    drag_coeff: f64,
) -> Vec3 {
    let v = body.velocity_mps;
    saturate(-gains.k1 * (body.position_m - target_position_m), gains.c1_max_mps2)
        + saturate(-gains.k2 * (v - target_velocity_mps) - drag_accel(v, drag_coeff), gains.c2_max_mps2)
}

/// Gains of the attitude regulator (`docs/paper_map.md`: `K = 0.05`, `D = 0.35`, `|ω̇| ≤ 0.03 rad/s²`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeGains {
    /// Stiffness K on `sign(q_e.w) vec(q_e)`, 1/s².
    pub stiffness_k: f64,
    /// Damping D on ω, 1/s.
    pub damping_d: f64,
    /// Cap on `|ω̇|`, rad/s².
    pub max_angular_accel_radps2: f64,
}

impl AttitudeGains {
    /// Checked gains, all finite and `> 0`.
    pub fn new(stiffness_k: f64, damping_d: f64, max_angular_accel_radps2: f64) -> Result<Self, ParamError> {
        Ok(Self {
            stiffness_k: positive("stiffness_k", stiffness_k)?,
            damping_d: positive("damping_d", damping_d)?,
            max_angular_accel_radps2: positive("max_angular_accel_radps2", max_angular_accel_radps2)?,
        })
    }
}

impl Default for AttitudeGains {
    /// Documented defaults (`docs/paper_map.md`): `K = 0.05`, `D = 0.35`, `|ω̇| ≤ 0.03 rad/s²`.
    fn default() -> Self {
        Self { stiffness_k: 0.05, damping_d: 0.35, max_angular_accel_radps2: 0.03 }
    }
}

/// Attitude command [rad/s²; body] turning body `z` toward `look_at_m`: the quaternion regulator
/// toward the shortest-arc desired attitude (`desired_attitude_body_z_toward`).
pub fn seek_attitude_accel(body: &VirtualBody, look_at_m: Vec3, gains: &AttitudeGains) -> Vec3 {
    let desired = desired_attitude_body_z_toward(body.world_from_body, body.position_m, look_at_m);
    attitude_regulator(
        desired,
        body.world_from_body,
        body.omega_body_radps,
        gains.stiffness_k,
        gains.damping_d,
        gains.max_angular_accel_radps2,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dt() -> TimeStep {
        TimeStep::new(0.01).unwrap()
    }

    #[test]
    fn slot_velocity_and_acceleration_match_finite_differences() {
        // Commands held constant, so the stored v̇ and ω̇ are the true derivatives.
        let mut body = VirtualBody::at_rest(Vec3::new(10.0, -5.0, 3.0), Quat::from_rotation_x(0.4));
        body.velocity_mps = Vec3::new(2.0, 1.0, -0.5);
        body.omega_body_radps = Vec3::new(0.05, -0.1, 0.2);
        let (u, w_dot) = (Vec3::new(1.0, -2.0, 0.5), Vec3::new(0.02, 0.01, -0.03));
        let slot = Vec3::new(30.0, -12.0, 4.0);
        let mut refs = Vec::new();
        body.step(u, w_dot, 0.2, dt());
        for _ in 0..3 {
            refs.push(body.slot_kinematics(slot));
            body.step(u, w_dot, 0.2, dt());
        }
        let h = dt().dt_s();
        let fd_v = (refs[2].position_m - refs[0].position_m) / (2.0 * h);
        let fd_a = (refs[2].velocity_mps - refs[0].velocity_mps) / (2.0 * h);
        let fd_a2 = (refs[2].position_m - 2.0 * refs[1].position_m + refs[0].position_m) / (h * h);
        assert!((fd_v - refs[1].velocity_mps).length() < 1e-4, "{fd_v} vs {}", refs[1].velocity_mps);
        assert!((fd_a - refs[1].accel_mps2).length() < 1e-4, "{fd_a} vs {}", refs[1].accel_mps2);
        assert!((fd_a2 - refs[1].accel_mps2).length() < 1e-3);
        assert_eq!(body.slot_kinematics(slot).position_m, body.slot_position(slot));
        // Dropping R(q) (the paper's eq. 9 as printed) would miss by metres per second here.
        let unrotated = body.velocity_mps + body.omega_body_radps.cross(slot);
        assert!((unrotated - body.slot_kinematics(slot).velocity_mps).length() > 0.5);
    }

    #[test]
    fn quaternion_stays_unit_and_pointing_converges_from_half_a_turn() {
        // The target is exactly behind the body (180°), 400 m away and moving at 1.1 m/s.
        let gains = AttitudeGains::default();
        let mut body = VirtualBody::at_rest(Vec3::ZERO, Quat::IDENTITY);
        let target = |t: f64| Vec3::new(0.0, 0.0, -400.0) + t * Vec3::new(1.0, 0.5, 0.0);
        let (mut t, mut settled_at) = (0.0, f64::NAN);
        while t < 300.0 {
            let w_dot = seek_attitude_accel(&body, target(t), &gains);
            assert!(w_dot.length() <= gains.max_angular_accel_radps2 * (1.0 + 1e-12));
            body.step(Vec3::ZERO, w_dot, 0.2, dt());
            t += dt().dt_s();
            assert!((body.world_from_body.length() - 1.0).abs() < 1e-12);
            let err = body.pointing_error_rad(target(t));
            if err < 3f64.to_radians() && settled_at.is_nan() {
                settled_at = t;
            }
            if !settled_at.is_nan() {
                assert!(err < 3f64.to_radians(), "left the 3° band at t = {t}");
            }
        }
        // The regulator has no feed-forward of the line of sight's rotation (≈ 3 mrad/s here), so
        // it trails by ≈ D ω_los / (K/2) ≈ 2°: within the 3° seeking threshold, not at zero.
        assert!(settled_at < 120.0, "settled at {settled_at}");
    }

    #[test]
    fn pointing_at_a_vertical_line_of_sight_is_regular() {
        // Body z horizontal, target straight above: desired attitude well defined, converges.
        let gains = AttitudeGains::default();
        let mut body = VirtualBody::at_rest(Vec3::ZERO, Quat::from_rotation_y(std::f64::consts::FRAC_PI_2));
        let target = Vec3::new(0.0, 0.0, 300.0);
        for _ in 0..20_000 {
            let w_dot = seek_attitude_accel(&body, target, &gains);
            assert!(w_dot.is_finite());
            body.step(Vec3::ZERO, w_dot, 0.2, dt());
        }
        assert!(body.pointing_error_rad(target) < 1e-3);
    }

    #[test]
    fn seeking_translation_reaches_a_moving_target_at_bounded_input() {
        let gains = SeekTranslationGains::spec_default(7.2).unwrap();
        let mut body = VirtualBody::at_rest(Vec3::new(300.0, 0.0, 50.0), Quat::IDENTITY);
        let v_target = Vec3::new(-2.0, 2.0, 0.0);
        let target = |t: f64| Vec3::new(-100.0, 50.0, 0.0) + t * v_target;
        let mut t = 0.0;
        while t < 400.0 {
            let u = seek_translation_accel(&body, target(t), v_target, &gains, 0.2);
            assert!(u.length() <= gains.c1_max_mps2 + gains.c2_max_mps2 + 1e-12);
            body.step(u, Vec3::ZERO, 0.2, dt());
            t += dt().dt_s();
        }
        assert!((body.position_m - target(t)).length() < 0.5);
        assert!((body.velocity_mps - v_target).length() < 0.05);
    }

    #[test]
    fn bad_gains_are_rejected_by_name() {
        assert_eq!(SeekTranslationGains::new(0.02, 0.0, 1.0, 1.0).unwrap_err().field, "k2");
        assert_eq!(SeekTranslationGains::spec_default(-7.2).unwrap_err().field, "attacker_max_accel_mps2");
        assert_eq!(AttitudeGains::new(0.05, 0.35, 0.0).unwrap_err().field, "max_angular_accel_radps2");
        assert_eq!(AttitudeGains::new(0.05, 0.35, 0.03).unwrap(), AttitudeGains::default());
    }
}
