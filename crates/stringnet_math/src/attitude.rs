//! Attitude algebra of the virtual formation body (paper §IV-2, eqs. 8–9; design §B5.3).
//!
//! Hamilton quaternions, `q = world_from_body`, angular velocity `ω` in the body frame.
//! Kinematics `q̇ = ½ q ⊗ [ω; 0]` (the paper's eq. 8 drops the cross product and flips the sign
//! of `q̇4`; design §B5.3), rotational dynamics `ω̇ = u_rot` (unit inertia).
//! Error `q_e = q_des* ⊗ q`; regulator (Wie, Weiss, Arapostathis 1989)
//! `u_rot = Ω_ū(−D ω − K sign(q_e.w) vec(q_e))`, with `sign(0) = +1`, so the body always turns
//! the short way (no unwinding).
//!
//! Desired attitude "body z toward a point": the shortest arc that carries the **current** body z
//! onto the line of sight, composed with the current attitude. The twist about body z is left as
//! it is, so the desired attitude is continuous and has no singularity when the line of sight is
//! vertical (a fixed "up" reference would have one).
//!
//! # References
//! - Zhang, Chipade, Panagou, *Herding an adversarial swarm in three-dimensional spaces*, ACC 2021,
//!   §IV-2, eqs. 8–9.
//! - Wie, Weiss, Arapostathis, *Quaternion feedback regulator for spacecraft eigenaxis
//!   rotations*, J. Guidance 12(3), 1989.

use crate::dynamics::{saturate, snap_tiny};
use crate::{Quat, Vec3};

/// Lines of sight shorter than this (m) leave the desired attitude at the current one.
pub const MIN_LINE_OF_SIGHT_M: f64 = 1e-9;

/// Body `z` axis in the world frame, `world_from_body * ẑ`.
///
/// ```
/// use stringnet_math::{Quat, Vec3, attitude::body_z_in_world};
/// let q = Quat::from_rotation_x(std::f64::consts::FRAC_PI_2);
/// assert!((body_z_in_world(q) - Vec3::new(0.0, -1.0, 0.0)).length() < 1e-15);
/// ```
#[inline]
pub fn body_z_in_world(world_from_body: Quat) -> Vec3 {
    world_from_body * Vec3::Z
}

/// Quaternion derivative `q̇ = ½ q ⊗ [ω_body; 0]` (design §B5.3, corrected eq. 8).
///
/// ```
/// use stringnet_math::{Quat, Vec3, attitude::quat_derivative};
/// let dq = quat_derivative(Quat::IDENTITY, Vec3::new(0.0, 0.0, 2.0));
/// assert_eq!(dq, Quat::from_xyzw(0.0, 0.0, 1.0, 0.0));
/// ```
#[inline]
pub fn quat_derivative(world_from_body: Quat, omega_body_radps: Vec3) -> Quat {
    let w = Quat::from_xyzw(omega_body_radps.x, omega_body_radps.y, omega_body_radps.z, 0.0);
    (world_from_body * w) * 0.5
}

/// Error quaternion `q_e = q_des* ⊗ q` (design §B5.3: the "commanded quaternion matrix").
///
/// ```
/// use stringnet_math::{Quat, attitude::attitude_error};
/// let q = Quat::from_rotation_y(0.3);
/// let e = attitude_error(q, q);
/// assert!((e.w - 1.0).abs() < 1e-15 && e.xyz().length() < 1e-15);
/// ```
#[inline]
pub fn attitude_error(desired: Quat, world_from_body: Quat) -> Quat {
    desired.conjugate() * world_from_body
}

/// Rotation angle in rad (in `[0, π]`) between `desired` and `world_from_body`.
///
/// ```
/// use stringnet_math::{Quat, attitude::attitude_error_angle_rad};
/// let a = attitude_error_angle_rad(Quat::IDENTITY, Quat::from_rotation_z(-2.5));
/// assert!((a - 2.5).abs() < 1e-12);
/// ```
pub fn attitude_error_angle_rad(desired: Quat, world_from_body: Quat) -> f64 {
    let e = attitude_error(desired, world_from_body);
    2.0 * e.xyz().length().atan2(e.w.abs())
}

/// Quaternion regulator `Ω_max(−D ω − K sign(q_e.w) vec(q_e))` (rad/s²), with `q_e` from
/// [`attitude_error`] and `sign(0) = +1`.
///
/// ```
/// use stringnet_math::{Quat, Vec3, attitude::attitude_regulator};
/// // 90° about z ahead of the goal, at rest: accelerate back about −z.
/// let u = attitude_regulator(Quat::IDENTITY, Quat::from_rotation_z(1.5707963), Vec3::ZERO, 0.05, 0.35, 0.03);
/// assert!(u.z < 0.0 && (u.length() - 0.03).abs() < 1e-12);
/// ```
#[inline]
pub fn attitude_regulator(
    desired: Quat,
    world_from_body: Quat,
    omega_body_radps: Vec3,
    stiffness_k: f64,
    damping_d: f64,
    max_angular_accel_radps2: f64,
) -> Vec3 {
    let e = attitude_error(desired, world_from_body);
    let sign = if e.w < 0.0 { -1.0 } else { 1.0 };
    saturate(-damping_d * omega_body_radps - stiffness_k * sign * e.xyz(), max_angular_accel_radps2)
}

/// Desired attitude with body `z` along the line of sight `target_m − position_m`: the shortest
/// arc from the current body z, applied to the current attitude (so the twist about z is kept
/// and the result is continuous). A line of sight shorter than [`MIN_LINE_OF_SIGHT_M`] returns
/// `world_from_body` unchanged; an exactly opposite line of sight turns by π about the current
/// body x axis (deterministic).
///
/// ```
/// use stringnet_math::{Quat, Vec3, attitude::{body_z_in_world, desired_attitude_body_z_toward}};
/// // Straight up, from a body whose z points along +x: no singularity.
/// let q = Quat::from_rotation_y(std::f64::consts::FRAC_PI_2);
/// let des = desired_attitude_body_z_toward(q, Vec3::ZERO, Vec3::new(0.0, 0.0, 50.0));
/// assert!((body_z_in_world(des) - Vec3::Z).length() < 1e-12);
/// ```
pub fn desired_attitude_body_z_toward(world_from_body: Quat, position_m: Vec3, target_m: Vec3) -> Quat {
    let los = target_m - position_m;
    let len = los.length();
    if len.is_nan() || len < MIN_LINE_OF_SIGHT_M {
        return world_from_body;
    }
    let to = los / len;
    let from = body_z_in_world(world_from_body);
    let c = from.cross(to);
    let dot = from.dot(to);
    let arc = if dot < 0.0 && c.length_squared() < 1e-24 {
        Quat::from_axis_angle(world_from_body * Vec3::X, std::f64::consts::PI)
    } else {
        Quat::from_xyzw(c.x, c.y, c.z, 1.0 + dot).normalize()
    };
    (arc * world_from_body).normalize()
}

/// One RK4 step of `q̇ = ½ q ⊗ [ω; 0]`, `ω̇ = ω̇_cmd` over `dt_s` with `omega_dot_body_radps2` held
/// constant (so `ω(t) = ω0 + t ω̇` exactly), then renormalised. Returns `(q, ω)` at the end
/// (tiny `ω` components snapped to zero, as in `dynamics::rk4_step`).
///
/// ```
/// use stringnet_math::{Quat, Vec3, attitude::{attitude_error_angle_rad, integrate_attitude_rk4}};
/// let (mut q, mut w) = (Quat::IDENTITY, Vec3::new(0.0, 0.0, 0.5));
/// for _ in 0..100 {
///     (q, w) = integrate_attitude_rk4(q, w, Vec3::ZERO, 0.01);
/// }
/// assert!(attitude_error_angle_rad(Quat::from_rotation_z(0.5), q) < 1e-12);
/// ```
pub fn integrate_attitude_rk4(
    world_from_body: Quat,
    omega_body_radps: Vec3,
    omega_dot_body_radps2: Vec3,
    dt_s: f64,
) -> (Quat, Vec3) {
    let h = 0.5 * dt_s;
    let q0 = world_from_body;
    let w_mid = omega_body_radps + h * omega_dot_body_radps2;
    let w_end = omega_body_radps + dt_s * omega_dot_body_radps2;
    let k1 = quat_derivative(q0, omega_body_radps);
    let k2 = quat_derivative(q0 + k1 * h, w_mid);
    let k3 = quat_derivative(q0 + k2 * h, w_mid);
    let k4 = quat_derivative(q0 + k3 * dt_s, w_end);
    let q = q0 + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt_s / 6.0);
    (q.normalize(), snap_tiny(w_end))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    fn unit_quaternion() -> impl Strategy<Value = Quat> {
        (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_filter_map(
            "non-zero",
            |(x, y, z, w)| {
                let q = Quat::from_xyzw(x, y, z, w);
                (q.length() > 1e-3).then(|| q.normalize())
            },
        )
    }

    fn run_regulator(q_des: Quat, mut q: Quat, mut w: Vec3, seconds: f64) -> (Quat, Vec3, f64) {
        let dt = 0.01;
        let mut max_norm_err = 0.0f64;
        let mut t = 0.0;
        while t < seconds {
            let u = attitude_regulator(q_des, q, w, 0.05, 0.35, 0.03);
            (q, w) = integrate_attitude_rk4(q, w, u, dt);
            max_norm_err = max_norm_err.max((q.length() - 1.0).abs());
            t += dt;
        }
        (q, w, max_norm_err)
    }

    #[test]
    fn kinematics_match_the_scalar_last_form_of_the_digest() {
        // Digest §5.3: q̃̇ = ½(q4 ω − ω × q̃), q̇4 = −½ ωᵀ q̃.
        let q = Quat::from_xyzw(0.1, -0.4, 0.3, 0.8).normalize();
        let w = Vec3::new(0.3, -1.1, 0.7);
        let dq = quat_derivative(q, w);
        let v = q.xyz();
        let expect = 0.5 * (q.w * w - w.cross(v));
        assert!((dq.xyz() - expect).length() < 1e-15);
        assert!((dq.w + 0.5 * w.dot(v)).abs() < 1e-15);
    }

    #[test]
    fn regulator_converges_from_half_a_turn() {
        // Exactly 180° about x: q_e.w = 0, sign(0) = +1 picks a direction and the body turns.
        let q_des = Quat::IDENTITY;
        let q0 = Quat::from_rotation_x(PI);
        let (q, w, norm_err) = run_regulator(q_des, q0, Vec3::ZERO, 250.0);
        assert!(attitude_error_angle_rad(q_des, q) < 1e-3, "{}", attitude_error_angle_rad(q_des, q));
        assert!(w.length() < 1e-3 && norm_err < 1e-12);
    }

    #[test]
    fn body_z_pursuit_converges_from_antiparallel_start() {
        // Target straight below a body whose z points up: the antiparallel case.
        let (p, target) = (Vec3::ZERO, Vec3::new(0.0, 0.0, -100.0));
        let (mut q, mut w) = (Quat::IDENTITY, Vec3::ZERO);
        let twist_axis_before = q * Vec3::X;
        for _ in 0..25_000 {
            let des = desired_attitude_body_z_toward(q, p, target);
            let u = attitude_regulator(des, q, w, 0.05, 0.35, 0.03);
            (q, w) = integrate_attitude_rk4(q, w, u, 0.01);
        }
        assert!((body_z_in_world(q) - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-3);
        // The turn was about the body x axis picked for the antiparallel case: x is unchanged.
        assert!((q * Vec3::X - twist_axis_before).length() < 1e-6);
    }

    #[test]
    fn desired_attitude_degenerate_line_of_sight_keeps_current() {
        let q = Quat::from_rotation_y(0.7);
        assert_eq!(desired_attitude_body_z_toward(q, Vec3::ONE, Vec3::ONE), q);
        assert_eq!(desired_attitude_body_z_toward(q, Vec3::ONE, Vec3::splat(f64::NAN)), q);
    }

    proptest! {
        /// Digest §5.3 (Wie et al.): with sign(q_e.w) the regulator converges from any attitude
        /// and never turns more than the error angle (no unwinding), and q stays unit.
        #[test]
        fn quaternion_regulator_converges_without_unwinding(q_des in unit_quaternion(), q0 in unit_quaternion()) {
            let angle0 = attitude_error_angle_rad(q_des, q0);
            let dt = 0.01;
            let (mut q, mut w) = (q0, Vec3::ZERO);
            let mut turned = 0.0;
            for _ in 0..25_000 {
                let u = attitude_regulator(q_des, q, w, 0.05, 0.35, 0.03);
                let (q1, w1) = integrate_attitude_rk4(q, w, u, dt);
                turned += attitude_error_angle_rad(q, q1);
                (q, w) = (q1, w1);
                prop_assert!((q.length() - 1.0).abs() < 1e-12);
            }
            prop_assert!(attitude_error_angle_rad(q_des, q) < 1e-3);
            // Overdamped gains: the path length stays close to the initial error angle.
            prop_assert!(turned < angle0 + 0.05, "turned {turned} for an error of {angle0}");
        }

        /// The desired attitude points body z at the target and is the shortest arc: it differs
        /// from the current attitude by exactly the angle between body z and the line of sight.
        #[test]
        fn desired_attitude_is_the_shortest_arc(q in unit_quaternion(), t in (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)) {
            let target = Vec3::new(t.0, t.1, t.2) * 100.0;
            prop_assume!(target.length() > 1e-3);
            let des = desired_attitude_body_z_toward(q, Vec3::ZERO, target);
            prop_assert!((body_z_in_world(des) - target.normalize()).length() < 1e-9);
            let arc = body_z_in_world(q).dot(target.normalize()).clamp(-1.0, 1.0).acos();
            prop_assert!((attitude_error_angle_rad(des, q) - arc).abs() < 1e-6);
        }
    }
}
