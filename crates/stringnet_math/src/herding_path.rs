//! The herding path around the protected area (`docs/paper_map.md`, "Geometry rules (issue 9)").
//!
//! The paper's herding agent heads straight for `S` (§IV-4: `u = −k1 (r − r_s)`, plus `−k2 v`
//! near `S`, capped and ramped). When `P` lies between the closure point and `S`, that straight
//! line carries the closed net, and the swarm inside it, through `P`. [`herding_guide_point`]
//! gives the point the same law should head for instead of `r_s`, so that the agent's path keeps
//! out of a keep-out ball (centre `c`, radius `R`) around `P`.
//!
//! **The path** lies in the plane through `c`, the agent `r` and the goal `g` (the shortest path
//! around a ball between two points outside it lies in that plane): the tangent from `r` to the
//! circle of radius `R`, the arc, the tangent to `g`. With `d = |r − c|`, `d_g = |g − c|`, `θ_g`
//! the angle at `c` between `r` and `g`, and the tangent angles `α = acos(R/d)`,
//! `α_g = acos(R/d_g)`:
//! - the straight segment `r g` is clear of the open ball iff `θ_g ≤ α + α_g`; then the guide is
//!   `g` itself;
//! - otherwise the path length is `L = √(d² − R²) + R (θ_g − α − α_g) + √(d_g² − R²)`, and the
//!   guide is `r + L t̂`, `t̂` the unit direction of the tangent from `r` (toward the tangent
//!   point `c + R (cos α ê1 + sin α ê2)`, `ê1 = (r − c)/d`, `ê2` in the plane toward `g`). The
//!   guide is as far from `r` as the goal is along the path (`L ≥ |g − r|`), so the gain law
//!   keeps the speed it would have toward `g` (the cap, not the distance, limits it far away).
//!
//! As the agent follows `t̂` it reaches the circle and the tangent turns with it: the commanded
//! direction never points into the ball, and the velocity, which lags the command under drag,
//! lags on the outer side (the direction turns toward `c`).
//!
//! **Degenerate cases** (no NaN for any finite input):
//! - `g` inside the ball (`d_g < R`): the goal is replaced by the point nearest it just outside
//!   the ball, `c + (1 + GOAL_CLEARANCE) R (g − c)/d_g` (1 % out, so the damped arrival's small
//!   overshoot stays outside); the agent stops there instead of entering the ball.
//! - `r` inside the ball (`d < R`): the guide is straight outward, `r + (R − d + |g − r|) ê1`.
//! - `r`, `c`, `g` collinear with `c` between them: the plane is the one through `ê1` and
//!   `ê1.any_orthonormal_vector()` (a fixed, deterministic choice).
//! - `r = c` or `g = c`: `ê1` (or the direction of `g`) falls back to the direction of the other
//!   point, then to `+x`.

use crate::Vec3;

/// How far outside the ball, relative to its radius, a goal inside it is moved.
pub const GOAL_CLEARANCE: f64 = 0.01;

/// The point the herding agent's gain law should head for instead of `goal_m` so that its path
/// from `position_m` keeps out of the ball of radius `keep_out_radius_m` around
/// `obstacle_centre_m` (all in m, one frame; see the module docs for the equations). Returns
/// `goal_m` when the straight segment is clear (and for a radius that is not finite and `> 0`).
///
/// ```
/// use stringnet_math::{Vec3, herding_path::herding_guide_point};
/// let (c, r_keep) = (Vec3::ZERO, 100.0);
/// // Clear segment: the goal itself.
/// let g = Vec3::new(300.0, 200.0, 0.0);
/// assert_eq!(herding_guide_point(Vec3::new(-300.0, 200.0, 0.0), g, c, r_keep), g);
/// // The goal behind the ball: head along the tangent, never into the ball.
/// let r = Vec3::new(-300.0, 0.0, 0.0);
/// let guide = herding_guide_point(r, Vec3::new(300.0, 0.0, 0.0), c, r_keep);
/// let dir = (guide - r).normalize();
/// assert!(dir.dot((c - r).normalize()) <= (1.0f64 - (100.0f64 / 300.0).powi(2)).sqrt() + 1e-12);
/// ```
pub fn herding_guide_point(
    position_m: Vec3,
    goal_m: Vec3,
    obstacle_centre_m: Vec3,
    keep_out_radius_m: f64,
) -> Vec3 {
    let radius = keep_out_radius_m;
    if !(radius.is_finite() && radius > 0.0) {
        return goal_m;
    }
    let c = obstacle_centre_m;
    let to_r = position_m - c;
    let d = to_r.length();
    let to_g_raw = goal_m - c;
    let d_g_raw = to_g_raw.length();
    // A goal inside the ball is replaced by the nearest point just outside it.
    let (goal, to_g, d_g) = if d_g_raw < radius {
        let dir = unit_or(to_g_raw, unit_or(to_r, Vec3::X));
        let d_g = (1.0 + GOAL_CLEARANCE) * radius;
        (c + d_g * dir, d_g * dir, d_g)
    } else {
        (goal_m, to_g_raw, d_g_raw)
    };
    let e1 = unit_or(to_r, unit_or(to_g, Vec3::X));
    if d < radius {
        return position_m + (radius - d + goal.distance(position_m)) * e1;
    }
    let along = to_g.dot(e1);
    let perp = to_g - along * e1;
    // Collinear (or the goal at c's direction exactly): a fixed plane through ê1.
    let e2 =
        if perp.length() > 1e-12 * d_g.max(1.0) { perp.normalize() } else { e1.any_orthonormal_vector() };
    let theta_g = perp.length().atan2(along);
    let alpha = (radius / d).clamp(-1.0, 1.0).acos();
    let alpha_g = (radius / d_g).clamp(-1.0, 1.0).acos();
    if theta_g <= alpha + alpha_g {
        return goal;
    }
    let tangent_point = c + radius * (alpha.cos() * e1 + alpha.sin() * e2);
    let tangent_dir = unit_or(tangent_point - position_m, e2);
    let length = (d * d - radius * radius).max(0.0).sqrt()
        + radius * (theta_g - alpha - alpha_g)
        + (d_g * d_g - radius * radius).max(0.0).sqrt();
    position_m + length * tangent_dir
}

/// `v/|v|`, or `fallback` when `v` is zero or not finite.
fn unit_or(v: Vec3, fallback: Vec3) -> Vec3 {
    let n = v.length();
    if n > 0.0 && n.is_finite() { v / n } else { fallback }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{rk4_step, saturate};
    use proptest::prelude::*;

    /// The herding law of paper §IV-4 toward the guide point, with the default gains
    /// (`k1 = 0.02`, `k2 = 0.1` within `3 ρ_sn` of the goal, cap 0.7 ū_a ramped over 20 s) and
    /// the attackers' limits (ū_a = 7.2 m/s², C_D = 0.2 1/m), from rest. Returns the closest
    /// approach to the obstacle's centre and the final distance to the goal.
    fn simulate(start: Vec3, goal: Vec3, centre: Vec3, radius: f64, duration_s: f64) -> (f64, f64) {
        simulate_from(start, Vec3::ZERO, goal, centre, radius, duration_s)
    }

    /// [`simulate`] from the initial velocity `v0`.
    fn simulate_from(
        start: Vec3,
        v0: Vec3,
        goal: Vec3,
        centre: Vec3,
        radius: f64,
        duration_s: f64,
    ) -> (f64, f64) {
        let (k1, k2, rho_sn, cap, ramp_s, drag, dt) = (0.02, 0.1, 73.56, 0.7 * 7.2, 20.0, 0.2, 0.05);
        let (mut r, mut v) = (start, v0);
        let mut closest = r.distance(centre);
        let steps = (duration_s / dt) as usize;
        for k in 0..steps {
            let t = k as f64 * dt;
            let guide = herding_guide_point(r, goal, centre, radius);
            let mut u = -k1 * (r - guide);
            if r.distance(goal) < 3.0 * rho_sn {
                u -= k2 * v;
            }
            let u = saturate(u, cap * (t / ramp_s).min(1.0));
            (r, v) = rk4_step(r, v, u, drag, dt);
            assert!(r.is_finite() && v.is_finite());
            closest = closest.min(r.distance(centre));
        }
        (closest, r.distance(goal))
    }

    fn vec_in(m: f64) -> impl Strategy<Value = Vec3> {
        (-m..m, -m..m, -m..m).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    /// The `s-behind-p` geometry: the swarm closed in on one side of `P`, `S` straight behind
    /// `P`. The straight path would cross P's centre; the guided one keeps out of the ball
    /// (ρ_p + ρ_sn + b_d + 10 m = 50 + 73.56 + 10 + 10) and reaches `S`.
    #[test]
    fn s_behind_p_goes_around_and_arrives() {
        let (centre, radius) = (Vec3::ZERO, 143.56);
        let start = Vec3::new(-400.0, 0.0, 150.0);
        let goal = Vec3::new(600.0, 0.0, -210.0);
        let (closest, miss) = simulate(start, goal, centre, radius, 900.0);
        assert!(closest >= radius, "entered the keep-out ball: closest {closest}");
        assert!(miss < 2.0, "did not reach S: {miss} m off");
        // Unguided, the same law goes through the ball.
        let straight_closest = {
            let dir = (goal - start).normalize();
            (centre - start - (centre - start).dot(dir) * dir).length()
        };
        assert!(straight_closest < 0.5 * radius);
    }

    #[test]
    fn degenerate_inputs_give_finite_guides() {
        let c = Vec3::new(10.0, -5.0, 3.0);
        let cases = [
            (c, Vec3::new(500.0, 0.0, 0.0)),   // agent at the centre
            (Vec3::new(-300.0, -5.0, 3.0), c), // goal at the centre
            (c, c),                            // both
            (Vec3::new(-300.0, -5.0, 3.0), Vec3::new(310.0, -5.0, 3.0)), // exactly collinear
            (Vec3::new(40.0, -5.0, 3.0), Vec3::new(400.0, 0.0, 0.0)), // agent inside
            (Vec3::new(-300.0, 0.0, 0.0), Vec3::new(30.0, 0.0, 0.0)), // goal inside
        ];
        for (r, g) in cases {
            let guide = herding_guide_point(r, g, c, 100.0);
            assert!(guide.is_finite(), "{r} {g} → {guide}");
        }
        // From inside, the guide points straight out.
        let r = Vec3::new(40.0, -5.0, 3.0);
        let guide = herding_guide_point(r, Vec3::new(400.0, 0.0, 0.0), c, 100.0);
        assert!((guide - r).normalize().dot((r - c).normalize()) > 1.0 - 1e-12);
        // A bad radius leaves the goal unchanged.
        assert_eq!(herding_guide_point(r, Vec3::ONE, c, f64::NAN), Vec3::ONE);
    }

    /// Claim: with the goal inside the ball the agent never enters it and stops just outside
    /// it, at the point nearest the goal.
    #[test]
    fn goal_inside_the_ball_stops_just_outside_it() {
        let (centre, radius) = (Vec3::ZERO, 150.0);
        let goal = Vec3::new(100.0, 20.0, 0.0);
        let (closest, _) = simulate(Vec3::new(-500.0, 0.0, 10.0), goal, centre, radius, 900.0);
        assert!(closest >= radius, "closest {closest}");
        let nearest = (1.0 + GOAL_CLEARANCE) * radius * goal.normalize();
        let (closest, miss) = simulate(Vec3::new(-500.0, 0.0, 10.0), nearest, centre, radius, 900.0);
        assert!(closest >= radius && miss < 2.0, "{closest} {miss}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        /// Claim: from random starts to random goals (both outside the ball), the herding law
        /// toward the guide never enters the keep-out ball and reaches the goal.
        #[test]
        fn guided_herding_never_enters_the_ball_and_arrives(
            start_dir in vec_in(1.0),
            goal_dir in vec_in(1.0),
            start_gap in 5.0..400.0f64,
            goal_gap in 5.0..400.0f64,
            radius in 60.0..200.0f64,
            centre in vec_in(300.0),
        ) {
            prop_assume!(start_dir.length() > 0.1 && goal_dir.length() > 0.1);
            let start = centre + (radius + start_gap) * start_dir.normalize();
            let goal = centre + (radius + goal_gap) * goal_dir.normalize();
            let (closest, miss) = simulate(start, goal, centre, radius, 1200.0);
            prop_assert!(closest >= radius, "closest {} < {}", closest, radius);
            prop_assert!(miss < 2.0, "{} m from the goal", miss);
        }

        /// Claim: the same holds when herding starts with the enclosing centre's velocity (up to
        /// the attackers' 6 m/s, in any direction) from at least 100 m outside the ball.
        #[test]
        fn guided_herding_from_a_moving_start_never_enters_the_ball(
            start_dir in vec_in(1.0),
            goal_dir in vec_in(1.0),
            v0 in vec_in(3.4),
            start_gap in 100.0..400.0f64,
            goal_gap in 5.0..400.0f64,
            radius in 60.0..200.0f64,
        ) {
            prop_assume!(start_dir.length() > 0.1 && goal_dir.length() > 0.1);
            let start = (radius + start_gap) * start_dir.normalize();
            let goal = (radius + goal_gap) * goal_dir.normalize();
            let (closest, miss) = simulate_from(start, v0, goal, Vec3::ZERO, radius, 1200.0);
            prop_assert!(closest >= radius, "closest {} < {}", closest, radius);
            prop_assert!(miss < 2.0, "{} m from the goal", miss);
        }
    }
}
