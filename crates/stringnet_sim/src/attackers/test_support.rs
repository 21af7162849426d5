//! Small hand-built worlds for the attacker models' unit tests.

use stringnet_math::Vec3;
use stringnet_math::dynamics::rk4_step;

use super::{AttackerPolicy, AttackerView};

/// Eight defenders at rest on a cube of half-diagonal `radius_m` around `centre_m`.
pub fn still_defenders(centre_m: Vec3, radius_m: f64) -> Vec<Vec3> {
    let h = radius_m / 3.0_f64.sqrt();
    let mut out = Vec::new();
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                out.push(centre_m + Vec3::new(sx, sy, sz) * h);
            }
        }
    }
    out
}

/// Fly the attackers from rest at `start` for `duration_s` (dt = 0.01 s, C_D = 0.2,
/// ū_a = 7.2) against still `defenders` with goal `goal_m`, asserting `|u| ≤ ū_a` at every step;
/// `observe(t, positions, commands)` after every step. Returns the final positions.
pub fn fly<P: AttackerPolicy>(
    policy: &mut P,
    start: &[Vec3],
    defenders: &[Vec3],
    goal_m: Vec3,
    duration_s: f64,
    observe: impl FnMut(f64, &[Vec3], &[Vec3]),
) -> Vec<Vec3> {
    fly_moving(
        policy,
        start,
        |_| (defenders.to_vec(), vec![Vec3::ZERO; defenders.len()]),
        goal_m,
        duration_s,
        observe,
    )
}

/// As [`fly`], with defenders given per time by `defenders_at(t) = (positions, velocities)`.
pub fn fly_moving<P: AttackerPolicy>(
    policy: &mut P,
    start: &[Vec3],
    defenders_at: impl Fn(f64) -> (Vec<Vec3>, Vec<Vec3>),
    goal_m: Vec3,
    duration_s: f64,
    mut observe: impl FnMut(f64, &[Vec3], &[Vec3]),
) -> Vec<Vec3> {
    let dt = 0.01;
    let mut r = start.to_vec();
    let mut v = vec![Vec3::ZERO; r.len()];
    let mut u = vec![Vec3::ZERO; r.len()];
    let steps = (duration_s / dt).round() as usize;
    for k in 0..steps {
        let t = k as f64 * dt;
        let (dp, dv) = defenders_at(t);
        let view = AttackerView {
            positions_m: &r,
            velocities_mps: &v,
            defender_positions_m: &dp,
            defender_velocities_mps: &dv,
            net_faces: &[],
            protected_centre_m: goal_m,
            herding_started: false,
            time_s: t,
        };
        policy.commands(&view, &mut u);
        for (i, c) in u.iter().enumerate() {
            assert!(c.length() <= 7.2 + 1e-9, "|u_{i}| = {} at t = {t}", c.length());
            (r[i], v[i]) = rk4_step(r[i], v[i], *c, 0.2, dt);
        }
        observe(t + dt, &r, &u);
    }
    r
}
