//! Defender tracking controllers (digest §3; [TRO] eqs. 17–18, 20–21) with the feedforward
//! arrangement of SPEC "The four phases".
//!
//! **Finite-time bounded tracker** (gathering, seeking, herding), reference `(ξ, η, η̇)`,
//! `r̃ = r − ξ`, `ṽ = v − η`, `p = r̃ + sig^{2−α2}(ṽ) / (k0 (2 − α2))`, `α1 = α2 / (2 − α2)`:
//!
//! `u = Ω_ū_d[ (η̇ + C_D|η|η) + Ω_ū1(−k0 sig^α1(p) + u_col) + Ω_ū2(−k0 sig^α2(ṽ) + C_D(|v|v − |η|η)) ]`.
//!
//! The reference's own drag sits outside the saturations (SPEC: with it inside `Ω_ū2` a defender
//! cannot hold more than `sqrt(ū2/C_D)`); while `Ω_ū2` is not saturated the drag is cancelled
//! exactly and the error obeys `ṽ̇ = Ω_ū1(…) − k0 sig^α2(ṽ)`. With references planned at
//! `0.8 ū_d` the feedforward is at most `0.8 ū_d`, so `ū1 + ū2 ≤ 0.2 ū_d` keeps the sum feasible
//! ([TRO] Assumption 4a); the outer `Ω_ū_d` is only a last guard.
//!
//! **Enclosing PD** ([TRO] eqs. 20–21), same arrangement:
//! `u = Ω_ū_d[ (η̇ + C_D|η|η) + Ω_e1(−k1 r̃ + u_col) + Ω_e2(−k2 ṽ + C_D(|v|v − |η|η)) ]`.
//!
//! # References
//! - Chipade, Panagou, *Multi-agent planning and control for swarm herding in 2D obstacle
//!   environments under bounded inputs*, IEEE T-RO 37(6), 2021, eqs. 17–18, 20–21, 25, Thm 3.
//! - Bhat, Bernstein, *Geometric homogeneity with applications to finite-time stability*, 2005.

use stringnet_math::Vec3;
use stringnet_math::dynamics::{AgentLimits, saturate, sig};
use stringnet_math::param::{ParamError, in_open_interval, non_negative, positive};
use stringnet_math::time_optimal::RestToRestProfile;

/// SPEC planning margin: references are planned with `0.8 ū_d`.
pub const PLANNING_MARGIN: f64 = 0.8;

/// A desired trajectory point `(ξ, η, η̇)` [world].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reference {
    /// Desired position ξ [m; world].
    pub position_m: Vec3,
    /// Desired velocity η [m/s; world].
    pub velocity_mps: Vec3,
    /// Desired acceleration η̇ [m/s²; world].
    pub accel_mps2: Vec3,
}

impl Reference {
    /// A reference at rest at `position_m`.
    pub fn at_rest(position_m: Vec3) -> Self {
        Self { position_m, velocity_mps: Vec3::ZERO, accel_mps2: Vec3::ZERO }
    }

    /// The input that keeps an agent exactly on this reference: `η̇ + C_D |η| η` [m/s²; world].
    pub fn feedforward_accel(&self, drag_coeff: f64) -> Vec3 {
        self.accel_mps2 + drag_coeff * self.velocity_mps.length() * self.velocity_mps
    }
}

/// A time-optimal rest-to-rest reference along the straight segment `start_m → end_m`, starting
/// at `start_time_s` (gathering legs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StraightLineReference {
    start_m: Vec3,
    direction: Vec3,
    start_time_s: f64,
    profile: RestToRestProfile,
}

impl StraightLineReference {
    /// Plan the leg with the input bound of `planning_limits` (apply the margin first, e.g.
    /// `defender_limits.scaled_accel(PLANNING_MARGIN)`). A zero-length leg holds at `start_m`.
    pub fn new(
        start_m: Vec3,
        end_m: Vec3,
        planning_limits: &AgentLimits,
        start_time_s: f64,
    ) -> Result<Self, ParamError> {
        let d = end_m - start_m;
        let distance = d.length();
        let direction = if distance > 0.0 { d / distance } else { Vec3::ZERO };
        if !start_time_s.is_finite() {
            return Err(ParamError::new("start_time_s", start_time_s, "finite"));
        }
        Ok(Self {
            start_m,
            direction,
            start_time_s,
            profile: RestToRestProfile::new(
                distance,
                planning_limits.max_accel_mps2(),
                planning_limits.drag_coeff(),
            )?,
        })
    }

    /// The scalar profile along the segment.
    pub fn profile(&self) -> &RestToRestProfile {
        &self.profile
    }

    /// Time at which the reference comes to rest at the end, s.
    pub fn arrival_time_s(&self) -> f64 {
        self.start_time_s + self.profile.duration_s()
    }

    /// The reference at absolute time `t_s` (at rest at the start before `start_time_s`, at rest
    /// at the end after the arrival).
    pub fn sample(&self, t_s: f64) -> Reference {
        let (s, v, a) = self.profile.sample(t_s - self.start_time_s);
        Reference {
            position_m: self.start_m + s * self.direction,
            velocity_mps: v * self.direction,
            accel_mps2: a * self.direction,
        }
    }
}

/// The finite-time bounded tracking controller (digest §3.1) with SPEC's feedforward.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FiniteTimeTracker {
    alpha1: f64,
    alpha2: f64,
    k0: f64,
    u1_max_mps2: f64,
    u2_max_mps2: f64,
    max_accel_mps2: f64,
    drag_coeff: f64,
}

impl FiniteTimeTracker {
    /// Checked tracker: `alpha2 ∈ (0, 1)` (then `α1 = α2/(2 − α2)`), `k0 > 0`, the feedback
    /// saturations `u1_max_mps2`, `u2_max_mps2 > 0`; `limits` gives ū_d and C_D.
    pub fn new(
        alpha2: f64,
        k0: f64,
        u1_max_mps2: f64,
        u2_max_mps2: f64,
        limits: &AgentLimits,
    ) -> Result<Self, ParamError> {
        let alpha2 = in_open_interval("alpha2", alpha2, 0.0, 1.0)?;
        Ok(Self {
            alpha1: alpha2 / (2.0 - alpha2),
            alpha2,
            k0: positive("k0", k0)?,
            u1_max_mps2: positive("u1_max_mps2", u1_max_mps2)?,
            u2_max_mps2: positive("u2_max_mps2", u2_max_mps2)?,
            max_accel_mps2: limits.max_accel_mps2(),
            drag_coeff: limits.drag_coeff(),
        })
    }

    /// [TRO] gain rule `k0 = C_D v̄_d² / (v̄_d − η̄)^α2`, with `η̄` the reference speed bound
    /// (`0 ≤ η̄ < v̄_d`).
    ///
    /// ```
    /// use stringnet_math::dynamics::AgentLimits;
    /// use stringnet_sim::tracking::FiniteTimeTracker;
    /// let d = AgentLimits::new(21.0, 0.2).unwrap();
    /// let eta_bar = d.max_speed_mps() * 0.8f64.sqrt(); // references planned at 0.8 ū_d
    /// let k0 = FiniteTimeTracker::gain_rule_k0(&d, eta_bar, 0.9).unwrap();
    /// assert!((k0 - 19.49).abs() < 0.01);
    /// ```
    pub fn gain_rule_k0(
        limits: &AgentLimits,
        max_reference_speed_mps: f64,
        alpha2: f64,
    ) -> Result<f64, ParamError> {
        let alpha2 = in_open_interval("alpha2", alpha2, 0.0, 1.0)?;
        let vbar = limits.max_speed_mps();
        let eta = non_negative("max_reference_speed_mps", max_reference_speed_mps)?;
        if eta >= vbar {
            return Err(ParamError::new("max_reference_speed_mps", eta, format!("< v̄_d = {vbar}")));
        }
        Ok(limits.drag_coeff() * vbar * vbar / (vbar - eta).powf(alpha2))
    }

    /// SPEC defaults for a defender with `limits` (ū_d, C_D): `α2 = 0.9` (T-RO run), feedback
    /// saturations `ū1 = 2.5/21 ū_d` and `ū2 = 1.7/21 ū_d` (2.5 and 1.7 m/s² at ū_d = 21, so
    /// `0.8 ū_d + ū1 + ū2 = ū_d`), `k0` by the gain rule with `η̄ = v̄_d sqrt(0.8)` (the top speed
    /// of a reference planned at 0.8 ū_d): `k0 ≈ 19.5`.
    pub fn spec_default(limits: &AgentLimits) -> Result<Self, ParamError> {
        let alpha2 = 0.9;
        let eta_bar = limits.max_speed_mps() * PLANNING_MARGIN.sqrt();
        let k0 = Self::gain_rule_k0(limits, eta_bar, alpha2)?;
        let u = limits.max_accel_mps2();
        Self::new(alpha2, k0, u * 2.5 / 21.0, u * 1.7 / 21.0, limits)
    }

    /// `α1 = α2 / (2 − α2)`.
    pub fn alpha1(&self) -> f64 {
        self.alpha1
    }

    /// `α2`.
    pub fn alpha2(&self) -> f64 {
        self.alpha2
    }

    /// Gain `k0`.
    pub fn k0(&self) -> f64 {
        self.k0
    }

    /// Saturation ū1 of the position/avoidance term, m/s².
    pub fn u1_max_mps2(&self) -> f64 {
        self.u1_max_mps2
    }

    /// Saturation ū2 of the velocity term, m/s².
    pub fn u2_max_mps2(&self) -> f64 {
        self.u2_max_mps2
    }

    /// The command [m/s²; world] for an agent at `position_m`, `velocity_mps` tracking
    /// `reference`, with `avoidance_accel_mps2` (`u_col`, e.g. from
    /// `stringnet_math::avoidance::avoidance_accel_against_all`) inside the first saturation.
    /// `|u| ≤ ū_d` always.
    #[inline]
    pub fn command(
        &self,
        position_m: Vec3,
        velocity_mps: Vec3,
        reference: &Reference,
        avoidance_accel_mps2: Vec3,
    ) -> Vec3 {
        let cd = self.drag_coeff;
        let r_err = position_m - reference.position_m;
        let v_err = velocity_mps - reference.velocity_mps;
        let eta_drag = cd * reference.velocity_mps.length() * reference.velocity_mps;
        let own_drag = cd * velocity_mps.length() * velocity_mps;
        let p = r_err + sig(v_err, 2.0 - self.alpha2) / (self.k0 * (2.0 - self.alpha2));
        let u1 = saturate(-self.k0 * sig(p, self.alpha1) + avoidance_accel_mps2, self.u1_max_mps2);
        let u2 = saturate(-self.k0 * sig(v_err, self.alpha2) + own_drag - eta_drag, self.u2_max_mps2);
        saturate(reference.accel_mps2 + eta_drag + u1 + u2, self.max_accel_mps2)
    }
}

/// The enclosing-phase saturated PD (digest §3.2) with SPEC's feedforward arrangement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnclosingPd {
    k1: f64,
    k2: f64,
    u1_max_mps2: f64,
    u2_max_mps2: f64,
    max_accel_mps2: f64,
    drag_coeff: f64,
}

impl EnclosingPd {
    /// Checked PD: gains `k1` (1/s²), `k2` (1/s) and saturations `u1_max_mps2`, `u2_max_mps2`
    /// all finite and `> 0`; `limits` gives ū_d and C_D.
    pub fn new(
        k1: f64,
        k2: f64,
        u1_max_mps2: f64,
        u2_max_mps2: f64,
        limits: &AgentLimits,
    ) -> Result<Self, ParamError> {
        Ok(Self {
            k1: positive("k1", k1)?,
            k2: positive("k2", k2)?,
            u1_max_mps2: positive("u1_max_mps2", u1_max_mps2)?,
            u2_max_mps2: positive("u2_max_mps2", u2_max_mps2)?,
            max_accel_mps2: limits.max_accel_mps2(),
            drag_coeff: limits.drag_coeff(),
        })
    }

    /// Defaults: [CODE] gains `k1 = 1.5`, `k2 = 1` (`kDDesr`, `kDDesv`); saturations `0.3 ū_d`
    /// each (decision: [CODE] has 0.5 ū_d each but no drag feedforward; 0.3 + 0.3 leaves 0.4 ū_d,
    /// 8.4 m/s² at ū_d = 21, for the slots' feedforward, above the swarm's ū_a = 7.2).
    pub fn spec_default(limits: &AgentLimits) -> Result<Self, ParamError> {
        let u = limits.max_accel_mps2();
        Self::new(1.5, 1.0, 0.3 * u, 0.3 * u, limits)
    }

    /// The command [m/s²; world], `|u| ≤ ū_d`.
    #[inline]
    pub fn command(
        &self,
        position_m: Vec3,
        velocity_mps: Vec3,
        reference: &Reference,
        avoidance_accel_mps2: Vec3,
    ) -> Vec3 {
        let cd = self.drag_coeff;
        let eta_drag = cd * reference.velocity_mps.length() * reference.velocity_mps;
        let own_drag = cd * velocity_mps.length() * velocity_mps;
        let u1 =
            saturate(-self.k1 * (position_m - reference.position_m) + avoidance_accel_mps2, self.u1_max_mps2);
        let u2 = saturate(
            -self.k2 * (velocity_mps - reference.velocity_mps) + own_drag - eta_drag,
            self.u2_max_mps2,
        );
        saturate(reference.accel_mps2 + eta_drag + u1 + u2, self.max_accel_mps2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::AgentState;
    use stringnet_math::avoidance::{AvoidanceParams, avoidance_accel_against_all};
    use stringnet_math::dynamics::TimeStep;

    fn defender() -> AgentLimits {
        AgentLimits::new(21.0, 0.2).unwrap()
    }

    #[test]
    fn bad_tracker_parameters_are_rejected_by_name() {
        let d = defender();
        assert_eq!(FiniteTimeTracker::new(1.0, 2.0, 2.5, 1.7, &d).unwrap_err().field, "alpha2");
        assert_eq!(FiniteTimeTracker::new(0.0, 2.0, 2.5, 1.7, &d).unwrap_err().field, "alpha2");
        assert_eq!(FiniteTimeTracker::new(0.9, -2.0, 2.5, 1.7, &d).unwrap_err().field, "k0");
        assert_eq!(FiniteTimeTracker::new(0.9, 2.0, 0.0, 1.7, &d).unwrap_err().field, "u1_max_mps2");
        assert_eq!(
            FiniteTimeTracker::gain_rule_k0(&d, 11.0, 0.9).unwrap_err().field,
            "max_reference_speed_mps"
        );
        assert_eq!(EnclosingPd::new(1.5, f64::NAN, 6.0, 6.0, &d).unwrap_err().field, "k2");
        let t = FiniteTimeTracker::spec_default(&d).unwrap();
        assert!((t.alpha1() - 0.9 / 1.1).abs() < 1e-15);
        assert!((t.u1_max_mps2() - 2.5).abs() < 1e-12 && (t.u2_max_mps2() - 1.7).abs() < 1e-12);
    }
}
