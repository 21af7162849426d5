//! Agent dynamics: the 3D damped double integrator with quadratic drag (paper §II, eq. 1).
//!
//! `ṙ = v`, `v̇ = u − C_D |v| v`, `|u| ≤ ū`, hence `|v| < v̄ = sqrt(ū / C_D)`.
//!
//! Every attacker, defender and virtual formation centre follows these dynamics. The input is
//! held constant over a step (zero-order hold) and the state advances by classic RK4
//! ([`rk4_step`]). Velocity components whose magnitude falls below [`SNAP_SPEED_MPS`] are set to
//! zero after each step: near convergence they would otherwise decay into subnormal floats, which
//! make every later operation on them about ten times slower.
//!
//! Also here: the vector saturation `Ω_ū(g) = min(|g|, ū) g/|g|` (paper §II, design §B0.3) and the
//! signed power `sig^α(x) = x |x|^{α−1}` (design §B0.3) used by the finite-time controllers.
//!
//! # References
//! - Zhang, Chipade, Panagou, *Herding an adversarial swarm in three-dimensional spaces*, ACC 2021,
//!   §II eq. 1.
//! - Chipade, Panagou, *Multi-agent planning and control for swarm herding in 2D obstacle
//!   environments under bounded inputs*, IEEE T-RO 37(6), 2021, eqs. 1–3 and 6.

use crate::Vec3;
use crate::param::{ParamError, positive};

/// Velocity components with magnitude below this (m/s) are snapped to zero after an integration
/// step, so converged states never become subnormal floats.
pub const SNAP_SPEED_MPS: f64 = 1e-30;

/// Input bound and drag of one agent type (or of a virtual formation body): validated `ū > 0`
/// and `C_D > 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentLimits {
    max_accel_mps2: f64,
    drag_coeff: f64,
}

impl AgentLimits {
    /// Checked limits: `max_accel_mps2` (ū, m/s²) and `drag_coeff` (C_D, 1/m) must be finite and
    /// `> 0`; the error names the offending parameter.
    ///
    /// ```
    /// use stringnet_math::dynamics::AgentLimits;
    /// let d = AgentLimits::new(21.0, 0.2).unwrap();
    /// assert!((d.max_speed_mps() - 10.2470).abs() < 1e-4);
    /// assert!(AgentLimits::new(0.0, 0.2).unwrap_err().to_string().starts_with("max_accel_mps2"));
    /// ```
    pub fn new(max_accel_mps2: f64, drag_coeff: f64) -> Result<Self, ParamError> {
        Ok(Self {
            max_accel_mps2: positive("max_accel_mps2", max_accel_mps2)?,
            drag_coeff: positive("drag_coeff", drag_coeff)?,
        })
    }

    /// Input bound ū in m/s².
    pub fn max_accel_mps2(&self) -> f64 {
        self.max_accel_mps2
    }

    /// Quadratic drag coefficient C_D in 1/m.
    pub fn drag_coeff(&self) -> f64 {
        self.drag_coeff
    }

    /// Terminal speed `v̄ = sqrt(ū / C_D)` in m/s: the supremum of the speed under `|u| ≤ ū`.
    pub fn max_speed_mps(&self) -> f64 {
        max_speed_mps(self.max_accel_mps2, self.drag_coeff)
    }

    /// The same drag with the input bound scaled by `factor` (e.g. the planning margin 0.8).
    pub fn scaled_accel(&self, factor: f64) -> Result<Self, ParamError> {
        Self::new(positive("accel_scale", factor)? * self.max_accel_mps2, self.drag_coeff)
    }
}

/// A validated integration time step `dt_s > 0` (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeStep(f64);

impl TimeStep {
    /// Checked step: `dt_s` must be finite and `> 0`.
    ///
    /// ```
    /// use stringnet_math::dynamics::TimeStep;
    /// assert_eq!(TimeStep::new(0.01).unwrap().dt_s(), 0.01);
    /// assert!(TimeStep::new(0.0).unwrap_err().to_string().starts_with("dt_s"));
    /// ```
    pub fn new(dt_s: f64) -> Result<Self, ParamError> {
        Ok(Self(positive("dt_s", dt_s)?))
    }

    /// The step in seconds.
    pub fn dt_s(&self) -> f64 {
        self.0
    }
}

/// Terminal speed `v̄ = sqrt(ū / C_D)` (m/s) for input bound `max_accel_mps2` and drag `drag_coeff`.
///
/// ```
/// use stringnet_math::dynamics::max_speed_mps;
/// assert!((max_speed_mps(7.2, 0.2) - 6.0).abs() < 1e-12);
/// ```
pub fn max_speed_mps(max_accel_mps2: f64, drag_coeff: f64) -> f64 {
    (max_accel_mps2 / drag_coeff).sqrt()
}

/// Vector saturation `Ω_limit(g) = min(|g|, limit) g/|g|`, with `Ω(0) = 0`.
///
/// ```
/// use stringnet_math::{Vec3, dynamics::saturate};
/// assert!((saturate(Vec3::new(3.0, 4.0, 0.0), 1.0) - Vec3::new(0.6, 0.8, 0.0)).length() < 1e-15);
/// assert_eq!(saturate(Vec3::new(0.3, 0.4, 0.0), 1.0), Vec3::new(0.3, 0.4, 0.0));
/// assert_eq!(saturate(Vec3::ZERO, 1.0), Vec3::ZERO);
/// ```
#[inline]
pub fn saturate(g: Vec3, limit: f64) -> Vec3 {
    let n2 = g.length_squared();
    if n2 > limit * limit { g * (limit / n2.sqrt()) } else { g }
}

/// Signed power `sig^α(x) = x |x|^{α−1}` (so `|sig^α(x)| = |x|^α`, same direction as `x`), with
/// `sig^α(0) = 0`. Vectors shorter than [`SNAP_SPEED_MPS`] map to 0.
///
/// ```
/// use stringnet_math::{Vec3, dynamics::sig};
/// let s = sig(Vec3::new(0.0, 4.0, 0.0), 0.5);
/// assert!((s - Vec3::new(0.0, 2.0, 0.0)).length() < 1e-15);
/// assert_eq!(sig(Vec3::ZERO, 0.5), Vec3::ZERO);
/// ```
#[inline]
pub fn sig(x: Vec3, alpha: f64) -> Vec3 {
    let n2 = x.length_squared();
    // |x|^(α−1) = exp((α−1)/2 · ln |x|²): no square root, and exp(a ln n) costs ~100
    // instructions against ~125 for powf (glibc, callgrind).
    if n2 < SNAP_SPEED_MPS * SNAP_SPEED_MPS { Vec3::ZERO } else { x * (0.5 * (alpha - 1.0) * n2.ln()).exp() }
}

/// Drag acceleration `−C_D |v| v` (m/s²) at velocity `velocity_mps`.
///
/// ```
/// use stringnet_math::{Vec3, dynamics::drag_accel};
/// assert_eq!(drag_accel(Vec3::new(10.0, 0.0, 0.0), 0.2), Vec3::new(-20.0, 0.0, 0.0));
/// ```
#[inline]
pub fn drag_accel(velocity_mps: Vec3, drag_coeff: f64) -> Vec3 {
    -drag_coeff * velocity_mps.length() * velocity_mps
}

/// State derivative of eq. 1: `(ṙ, v̇) = (v, u − C_D |v| v)`.
///
/// ```
/// use stringnet_math::{Vec3, dynamics::state_derivative};
/// let (r_dot, v_dot) = state_derivative(Vec3::X, Vec3::Y, 0.2);
/// assert_eq!(r_dot, Vec3::X);
/// assert_eq!(v_dot, Vec3::new(-0.2, 1.0, 0.0));
/// ```
#[inline]
pub fn state_derivative(velocity_mps: Vec3, accel_cmd_mps2: Vec3, drag_coeff: f64) -> (Vec3, Vec3) {
    (velocity_mps, accel_cmd_mps2 + drag_accel(velocity_mps, drag_coeff))
}

/// Snap vector components with magnitude below [`SNAP_SPEED_MPS`] to exactly zero.
#[inline]
pub fn snap_tiny(v: Vec3) -> Vec3 {
    let snap = |x: f64| if x.abs() < SNAP_SPEED_MPS { 0.0 } else { x };
    Vec3::new(snap(v.x), snap(v.y), snap(v.z))
}

/// One classic RK4 step of eq. 1 over `dt_s` with the input `accel_cmd_mps2` held constant
/// (zero-order hold). Returns the new `(position_m, velocity_mps)`; tiny velocity components are
/// snapped to zero ([`snap_tiny`]). The input is used as given: saturate it first.
///
/// ```
/// use stringnet_math::{Vec3, dynamics::rk4_step};
/// // From rest under constant thrust ū along x: v(t) = v̄ tanh(λ0 t).
/// let (u, cd, dt) = (21.0_f64, 0.2_f64, 0.01_f64);
/// let (_, v) = rk4_step(Vec3::ZERO, Vec3::ZERO, Vec3::new(u, 0.0, 0.0), cd, dt);
/// let exact = (u / cd).sqrt() * ((u * cd).sqrt() * dt).tanh();
/// assert!((v.x - exact).abs() < 1e-8);
/// ```
#[inline]
pub fn rk4_step(
    position_m: Vec3,
    velocity_mps: Vec3,
    accel_cmd_mps2: Vec3,
    drag_coeff: f64,
    dt_s: f64,
) -> (Vec3, Vec3) {
    let f = |v: Vec3| accel_cmd_mps2 + drag_accel(v, drag_coeff);
    let h = 0.5 * dt_s;
    let v1 = velocity_mps;
    let a1 = f(v1);
    let v2 = velocity_mps + h * a1;
    let a2 = f(v2);
    let v3 = velocity_mps + h * a2;
    let a3 = f(v3);
    let v4 = velocity_mps + dt_s * a3;
    let a4 = f(v4);
    let sixth = dt_s / 6.0;
    let position = position_m + sixth * (v1 + 2.0 * (v2 + v3) + v4);
    let velocity = velocity_mps + sixth * (a1 + 2.0 * (a2 + a3) + a4);
    (position, snap_tiny(velocity))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn input_sequence() -> impl Strategy<Value = Vec<Vec3>> {
        prop::collection::vec(
            (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, 0.0..=1.0f64).prop_map(|(x, y, z, m)| {
                let g = Vec3::new(x, y, z);
                if g.length() < 1e-9 { Vec3::ZERO } else { g.normalize() * m }
            }),
            1..40,
        )
    }

    #[test]
    fn bad_parameters_are_rejected_by_name() {
        assert!(AgentLimits::new(-1.0, 0.2).unwrap_err().to_string().starts_with("max_accel_mps2 = -1"));
        assert!(AgentLimits::new(21.0, 0.0).unwrap_err().to_string().starts_with("drag_coeff = 0"));
        assert!(AgentLimits::new(f64::NAN, 0.2).is_err());
        assert!(TimeStep::new(-0.01).unwrap_err().to_string().starts_with("dt_s"));
        assert!(AgentLimits::new(21.0, 0.2).unwrap().scaled_accel(0.0).is_err());
    }

    #[test]
    fn constant_thrust_reaches_terminal_speed_from_below() {
        let (u, cd) = (21.0, 0.2);
        let vbar = max_speed_mps(u, cd);
        let (mut r, mut v) = (Vec3::ZERO, Vec3::ZERO);
        for _ in 0..100_000 {
            (r, v) = rk4_step(r, v, Vec3::new(0.0, 0.0, u), cd, 0.01);
            assert!(v.length() <= vbar * (1.0 + 1e-14));
        }
        assert!((v.z - vbar).abs() < 1e-12 && r.z > 0.0);
    }

    #[test]
    fn subnormal_velocities_are_snapped() {
        let (_, v) = rk4_step(Vec3::ZERO, Vec3::new(1e-310, 1e-20, -1e-31), Vec3::ZERO, 0.2, 0.01);
        assert_eq!(v.x, 0.0);
        assert_eq!(v.z, 0.0);
        assert!(v.y > 0.0);
    }

    proptest! {
        /// Paper §II: under |u| ≤ ū the speed stays below v̄ = sqrt(ū/C_D), also in the integrator.
        #[test]
        fn speed_bound_holds_under_bounded_input(
            inputs in input_sequence(),
            v0 in (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, 0.0..0.999f64),
            hold_steps in 1usize..200,
        ) {
            let limits = AgentLimits::new(21.0, 0.2).unwrap();
            let vbar = limits.max_speed_mps();
            let dir = Vec3::new(v0.0, v0.1, v0.2);
            let mut v = if dir.length() < 1e-9 { Vec3::ZERO } else { dir.normalize() * v0.3 * vbar };
            let mut r = Vec3::ZERO;
            for u in inputs {
                let u = saturate(u * limits.max_accel_mps2(), limits.max_accel_mps2());
                for _ in 0..hold_steps {
                    (r, v) = rk4_step(r, v, u, limits.drag_coeff(), 0.01);
                    prop_assert!(v.length() <= vbar * (1.0 + 1e-12), "|v| = {} > v̄ = {}", v.length(), vbar);
                }
            }
        }

        /// RK4 at dt = 0.01 s agrees with 100× finer steps under any bounded zero-order-hold input
        /// sequence to `1e-7 max(t, 1) + n_stop C_D ū² dt³ / 50` (m and m/s), `n_stop` the input
        /// segments in which the velocity passes within `ū dt` of zero. Away from `v = 0` RK4 is
        /// fourth order (observed ≤ 3.3e-8 per simulated second); the drag `|v| v` is only C¹ at
        /// `v = 0`, so a step through a stop has an O(dt³) error (observed ≤ C_D ū² dt³ / 100).
        #[test]
        fn rk4_agrees_with_finer_step(inputs in input_sequence(), hold_steps in 1usize..50) {
            let (u_max, cd, dt) = (21.0, 0.2, 0.01);
            let (mut r, mut v) = (Vec3::ZERO, Vec3::new(3.0, -2.0, 1.0));
            let (mut rf, mut vf) = (r, v);
            let (mut t, mut stops) = (0.0, 0u32);
            for u in &inputs {
                let u = *u * u_max;
                let mut min_speed = f64::INFINITY;
                for _ in 0..hold_steps {
                    (r, v) = rk4_step(r, v, u, cd, dt);
                    for _ in 0..100 {
                        (rf, vf) = rk4_step(rf, vf, u, cd, dt / 100.0);
                        min_speed = min_speed.min(vf.length());
                    }
                    t += dt;
                }
                if min_speed < u_max * dt {
                    stops += 1;
                }
            }
            let tol = 1e-7 * t.max(1.0) + f64::from(stops) * cd * u_max * u_max * dt.powi(3) / 50.0;
            prop_assert!((r - rf).length() < tol, "position {} after {t} s, {stops} stops", (r - rf).length());
            prop_assert!((v - vf).length() < tol, "velocity {} after {t} s, {stops} stops", (v - vf).length());
        }
    }
}
