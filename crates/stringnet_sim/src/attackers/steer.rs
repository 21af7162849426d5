//! Shared kernels of the reactive attacker models: what the swarm senses, the defenders' bounding
//! ball, the tangent steering around it, and the bounded velocity loop.
//!
//! - **Sensing:** defender `j` is sensed when it is within the sensing radius of *any* attacker
//!   (what one attacker senses, the swarm shares).
//! - **Bounding ball:** the smallest ball around every sensed defender
//!   ([`stringnet_math::enclosing_ball`]).
//! - **Evasion** ([`evade_direction`]): inside the ball, straight away from its centre; else, while
//!   the ball grown by the clearance `c` blocks the straight line to the goal and its centre is
//!   still ahead, along the tangent of the grown ball on the chosen side: with `d = |r_b − r|`,
//!   `R = ρ_b + c`, the heading `cos α d̂ + sin α ŝ`, `sin α = R/d`, where `ŝ` is the unit of
//!   `2 P⊥(side) + P⊥(ĝ)` (`P⊥` removes the part along `d̂`, `ĝ` the unit toward the goal: the
//!   chosen side near the line of sight, the goal's way on once alongside); inside the grown ball
//!   the heading turns sideways and outward. Otherwise straight at the goal.
//! - **Velocity loop:** `u = Ω_ū_a( C_D |v| v + k_v (v̄_a ĥ − v) )` (drag compensation plus a
//!   velocity loop toward full speed along the heading `ĥ`), so `|u| ≤ ū_a` always (paper §II eq. 1).
//!
//! `docs/paper_map.md`, "Adversarial attackers, clusters, allocation (issue 10)".

use stringnet_math::Vec3;
use stringnet_math::dynamics::{AgentLimits, drag_accel, saturate};
use stringnet_math::enclosing_ball::{Ball, min_enclosing_ball};
use stringnet_math::geometry::closest_point_on_segment;

use super::AttackerView;

/// Indices of the defenders within `sensing_radius_m` of any attacker, into `out` (cleared first).
pub fn sensed_defenders(view: &AttackerView<'_>, sensing_radius_m: f64, out: &mut Vec<usize>) {
    out.clear();
    let r2 = sensing_radius_m * sensing_radius_m;
    for (j, d) in view.defender_positions_m.iter().enumerate() {
        if view.positions_m.iter().any(|a| a.distance_squared(*d) <= r2) {
            out.push(j);
        }
    }
}

/// The smallest ball around the sensed defenders `sensed`; `None` when none is sensed.
pub fn bounding_ball(view: &AttackerView<'_>, sensed: &[usize], scratch: &mut Vec<Vec3>) -> Option<Ball> {
    scratch.clear();
    scratch.extend(sensed.iter().map(|&j| view.defender_positions_m[j]));
    min_enclosing_ball(scratch)
}

/// Distance [m] from `r` to the nearest sensed defender (`+∞` when none).
pub fn nearest_sensed_m(view: &AttackerView<'_>, sensed: &[usize], position_m: Vec3) -> f64 {
    sensed.iter().map(|&j| view.defender_positions_m[j].distance(position_m)).fold(f64::INFINITY, f64::min)
}

/// Mean position of the attackers [m; world] (the origin for an empty swarm).
pub fn centroid_m(positions_m: &[Vec3]) -> Vec3 {
    if positions_m.is_empty() {
        Vec3::ZERO
    } else {
        positions_m.iter().copied().sum::<Vec3>() / positions_m.len() as f64
    }
}

/// A unit vector perpendicular to the unit vector `axis` (horizontal when `axis` is not vertical).
pub fn perpendicular(axis: Vec3) -> Vec3 {
    let h = Vec3::Z.cross(axis);
    if h.length_squared() > 1e-12 { h.normalize() } else { Vec3::X }
}

/// The side to pass the ball on by the shortest way: the part of `goal − centre` perpendicular
/// to the line from `from` to the ball's centre (a horizontal perpendicular when the goal is
/// right behind the centre).
pub fn shortest_side(from_m: Vec3, ball: Ball, goal_m: Vec3) -> Vec3 {
    let axis = (ball.centre_m - from_m).normalize_or_zero();
    if axis == Vec3::ZERO {
        return Vec3::X;
    }
    let g = goal_m - ball.centre_m;
    let side = g - axis * g.dot(axis);
    if side.length_squared() > 1e-6 { side.normalize() } else { perpendicular(axis) }
}

/// The unit heading of an attacker at `position_m` evading `ball` grown by `clearance_m` on the
/// side `side` (any vector; its part perpendicular to the line to the centre is used) on its way
/// to `goal_m`. See the module docs.
pub fn evade_direction(position_m: Vec3, goal_m: Vec3, ball: Ball, clearance_m: f64, side: Vec3) -> Vec3 {
    let to_goal = (goal_m - position_m).normalize_or_zero();
    let to_centre = ball.centre_m - position_m;
    let dist = to_centre.length();
    if dist < ball.radius_m {
        // Inside the defenders' ball: straight away from its centre until outside.
        return if dist > 1e-9 { -to_centre / dist } else { side.normalize_or(Vec3::X) };
    }
    let grown = ball.radius_m + clearance_m;
    let (closest, _) = closest_point_on_segment(ball.centre_m, position_m, goal_m);
    let ahead = to_centre.dot(to_goal) > 0.0;
    if !ahead || closest.distance(ball.centre_m) >= grown {
        return to_goal;
    }
    let axis = to_centre / dist;
    // The chosen side dominates near the line of sight; alongside the ball (where the side's part
    // perpendicular to the axis vanishes) the goal's perpendicular part carries the attacker on.
    let mut s = (side - axis * side.dot(axis)) * 2.0 + (to_goal - axis * to_goal.dot(axis));
    if s.length_squared() < 1e-12 {
        s = perpendicular(axis);
    }
    let s = s.normalize();
    if dist > grown {
        let sin_a = grown / dist;
        axis * (1.0 - sin_a * sin_a).sqrt() + s * sin_a
    } else {
        (s - axis * ((grown - dist) / grown)).normalize()
    }
}

/// The bounded velocity loop toward full speed along the unit `heading` (zero heading: brake).
pub fn velocity_command(limits: AgentLimits, gain_per_s: f64, velocity_mps: Vec3, heading: Vec3) -> Vec3 {
    track_velocity(limits, gain_per_s, velocity_mps, heading * limits.max_speed_mps())
}

/// The bounded velocity loop toward `desired_mps`: `Ω_ū_a(C_D |v| v + k_v (v_des − v))`.
pub fn track_velocity(limits: AgentLimits, gain_per_s: f64, velocity_mps: Vec3, desired_mps: Vec3) -> Vec3 {
    let u = -drag_accel(velocity_mps, limits.drag_coeff()) + gain_per_s * (desired_mps - velocity_mps);
    saturate(u, limits.max_accel_mps2())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evasion_goes_straight_when_clear_tangent_when_blocked_and_out_when_inside() {
        let ball = Ball { centre_m: Vec3::new(100.0, 0.0, 0.0), radius_m: 30.0 };
        let goal = Vec3::new(300.0, 0.0, 0.0);
        // Clear line (far to the side): straight at the goal.
        let r = Vec3::new(0.0, 200.0, 0.0);
        assert!((evade_direction(r, goal, ball, 20.0, Vec3::Y) - (goal - r).normalize()).length() < 1e-12);
        // Blocked: the heading is tangent to the grown ball (50 m), on the +y side.
        let r = Vec3::ZERO;
        let h = evade_direction(r, goal, ball, 20.0, Vec3::Y);
        assert!((h.length() - 1.0).abs() < 1e-12 && h.y > 0.0);
        let miss = (ball.centre_m - r) - h * (ball.centre_m - r).dot(h);
        assert!((miss.length() - 50.0).abs() < 1e-9, "{}", miss.length());
        // On the −y side when asked.
        assert!(evade_direction(r, goal, ball, 20.0, -Vec3::Y).y < 0.0);
        // Inside the ball: straight away from its centre.
        let h = evade_direction(Vec3::new(90.0, 5.0, 0.0), goal, ball, 20.0, Vec3::Y);
        assert!((h - Vec3::new(-10.0, 5.0, 0.0).normalize()).length() < 1e-12);
        // Past the ball (centre behind): straight at the goal.
        let r = Vec3::new(160.0, 10.0, 0.0);
        assert!((evade_direction(r, goal, ball, 20.0, Vec3::Y) - (goal - r).normalize()).length() < 1e-12);
        // In the clearance band: sideways and outward.
        let h = evade_direction(Vec3::new(60.0, 0.0, 0.0), goal, ball, 20.0, Vec3::Y);
        assert!(h.y > 0.0 && h.x < 0.0);
    }

    #[test]
    fn the_velocity_loop_is_bounded_and_the_shortest_side_points_at_the_goal() {
        let limits = AgentLimits::new(7.2, 0.2).unwrap();
        for v in [Vec3::ZERO, Vec3::new(6.0, 0.0, 0.0), Vec3::new(-6.0, 3.0, 1.0)] {
            assert!(velocity_command(limits, 2.0, v, Vec3::Y).length() <= 7.2 + 1e-12);
        }
        let ball = Ball { centre_m: Vec3::new(100.0, 0.0, 0.0), radius_m: 30.0 };
        assert!(shortest_side(Vec3::ZERO, ball, Vec3::new(200.0, 0.0, -50.0)).z < -0.99);
        assert!(perpendicular(Vec3::Z).length() > 0.99);
    }
}
