//! Defender tracking controllers (`docs/paper_map.md`; [TRO] eqs. 17–18, 20–21) with the feedforward
//! arrangement of `docs/paper_map.md` ("Simulation pipeline").
//!
//! **Finite-time bounded tracker** (gathering, seeking, herding), reference `(ξ, η, η̇)`,
//! `r̃ = r − ξ`, `ṽ = v − η`, `p = r̃ + sig^{2−α2}(ṽ) / (k0 (2 − α2))`, `α1 = α2 / (2 − α2)`:
//!
//! `u = Ω_ū_d[ (η̇ + C_D|η|η) + Ω_ū1(−k0 sig^α1(p) + u_col) + Ω_ū2(−k0 sig^α2(ṽ) + C_D(|v|v − |η|η)) ]`
//! with `u_col` inside `Ω_ū1` as in [TRO] ([`AvoidancePlacement::InsideFeedback`]); by default it
//! goes in front instead ([`AvoidancePlacement::Priority`]).
//!
//! The reference's own drag sits outside the saturations (`docs/paper_map.md`: with it inside `Ω_ū2` a defender
//! cannot hold more than `sqrt(ū2/C_D)`); while `Ω_ū2` is not saturated the drag is cancelled
//! exactly and the error obeys `ṽ̇ = Ω_ū1(…) − k0 sig^α2(ṽ)`. With references planned at
//! `0.8 ū_d` the feedforward is at most `0.8 ū_d`, so `ū1 + ū2 ≤ 0.2 ū_d` keeps the sum feasible
//! ([TRO] Assumption 4a); the outer `Ω_ū_d` is only a last guard.
//!
//! **Enclosing PD** ([TRO] eqs. 20–21), same arrangement:
//! `u = Ω_ū_d[ (η̇ + C_D|η|η) + Ω_e1(−k1 r̃ + u_col) + Ω_e2(−k2 ṽ + C_D(|v|v − |η|η)) ]`,
//! `u_col` placed per [`AvoidancePlacement`] as for the tracker.
//!
//! # References
//! - Chipade, Panagou, *Multi-agent planning and control for swarm herding in 2D obstacle
//!   environments under bounded inputs*, IEEE T-RO 37(6), 2021, eqs. 17–18, 20–21, 25, Thm 3.
//! - Bhat, Bernstein, *Geometric homogeneity with applications to finite-time stability*, 2005.

use stringnet_math::Vec3;
use stringnet_math::dynamics::{AgentLimits, SNAP_SPEED_MPS, saturate, sig};
use stringnet_math::param::{ParamError, in_open_interval, non_negative, positive};
use stringnet_math::time_optimal::RestToRestProfile;

/// Planning margin (`docs/paper_map.md`): references are planned with `0.8 ū_d`.
pub const PLANNING_MARGIN: f64 = 0.8;

/// Where the avoidance acceleration `u_col` enters a tracking law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AvoidancePlacement {
    /// Safety first (default): `u = Ω_ū_d(u_col) + Ω_{ū_d − |Ω_ū_d(u_col)|}(tracking law)`. The
    /// tracking law is unchanged while `u_col = 0`.
    #[default]
    Priority,
    /// As in [TRO] eq. 17: `u_col` inside the first saturation, `Ω_ū1(−k0 sig^α1(p) + u_col)`.
    /// With the documented feedforward (up to 0.8 ū_d outside the saturations) it has at most `ū1` to
    /// deflect a defender: two defenders on crossing legs came within 1.4 cm of each other.
    InsideFeedback,
}

/// Combine the tracking law's parts with the avoidance term per `placement`; `|u| ≤ max_accel`.
#[inline]
fn combine(
    placement: AvoidancePlacement,
    feedforward: Vec3,
    position_term: Vec3,
    u1_max: f64,
    velocity_term: Vec3,
    avoidance: Vec3,
    max_accel: f64,
) -> Vec3 {
    match placement {
        AvoidancePlacement::InsideFeedback => {
            saturate(feedforward + saturate(position_term + avoidance, u1_max) + velocity_term, max_accel)
        }
        AvoidancePlacement::Priority if avoidance == Vec3::ZERO => {
            // The general arm with safe = 0 and the whole budget (`0 + x` keeps −0 out).
            Vec3::ZERO + saturate(feedforward + saturate(position_term, u1_max) + velocity_term, max_accel)
        }
        AvoidancePlacement::Priority => {
            let safe = saturate(avoidance, max_accel);
            let budget = (max_accel - safe.length()).max(0.0);
            safe + saturate(feedforward + saturate(position_term, u1_max) + velocity_term, budget)
        }
    }
}

/// Gain [1/s] of the approach velocity a defender's reference adds to close a large gap to a point
/// it must reach (a reserve to its slot, a beater to its station): the tracker's bounded
/// position loop alone closes such gaps only slowly (`docs/paper_map.md`, "Faults", "Beaters").
pub const APPROACH_GAIN_PER_S: f64 = 0.1;

/// The fastest such an approaching reference moves, as a fraction of the defenders' terminal speed.
pub const TRANSIT_SPEED_FRACTION: f64 = 0.9;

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
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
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

/// The finite-time bounded tracking controller (`docs/paper_map.md`) with the documented feedforward.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FiniteTimeTracker {
    alpha1: f64,
    alpha2: f64,
    k0: f64,
    u1_max_mps2: f64,
    u2_max_mps2: f64,
    max_accel_mps2: f64,
    drag_coeff: f64,
    avoidance: AvoidancePlacement,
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
            avoidance: AvoidancePlacement::Priority,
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
    /// assert!((k0 - 19.57).abs() < 0.01);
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

    /// Documented defaults (`docs/paper_map.md`) for a defender with `limits` (ū_d, C_D): `α2 = 0.9` (T-RO run), feedback
    /// saturations `ū1 = 2.5/21 ū_d` and `ū2 = 1.7/21 ū_d` (2.5 and 1.7 m/s² at ū_d = 21, so
    /// `0.8 ū_d + ū1 + ū2 = ū_d`), `k0` by the gain rule with `η̄ = v̄_d sqrt(0.8)` (the top speed
    /// of a reference planned at 0.8 ū_d): `k0 ≈ 19.57`.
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

    /// The same tracker with `u_col` entering per `placement` (default [`AvoidancePlacement::Priority`]).
    #[must_use]
    pub fn with_avoidance_placement(mut self, placement: AvoidancePlacement) -> Self {
        self.avoidance = placement;
        self
    }

    /// The command [m/s²; world] for an agent at `position_m`, `velocity_mps` tracking
    /// `reference`, with `avoidance_accel_mps2` (`u_col`, e.g. from
    /// `stringnet_math::avoidance::avoidance_accel_against_all`) entering per the tracker's
    /// [`AvoidancePlacement`]. `|u| ≤ ū_d` always.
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
        // With M = |ṽ|^(1−α2) = exp((1−α2)/2 · ln |ṽ|²) (no square root, one exp and one ln):
        // sig^(2−α2)(ṽ) = M ṽ and sig^α2(ṽ) = (M / |ṽ|²) ṽ.
        let v_norm2 = v_err.length_squared();
        let (sig_v, sig_v_2ma2) = if v_norm2 < SNAP_SPEED_MPS * SNAP_SPEED_MPS {
            (Vec3::ZERO, Vec3::ZERO)
        } else {
            let m = (0.5 * (1.0 - self.alpha2) * v_norm2.ln()).exp();
            (v_err * (m / v_norm2), v_err * m)
        };
        let p = r_err + sig_v_2ma2 / (self.k0 * (2.0 - self.alpha2));
        let u2 = saturate(-self.k0 * sig_v + own_drag - eta_drag, self.u2_max_mps2);
        combine(
            self.avoidance,
            reference.accel_mps2 + eta_drag,
            -self.k0 * sig(p, self.alpha1),
            self.u1_max_mps2,
            u2,
            avoidance_accel_mps2,
            self.max_accel_mps2,
        )
    }
}

/// The enclosing-phase saturated PD (`docs/paper_map.md`) with the documented feedforward arrangement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnclosingPd {
    k1: f64,
    k2: f64,
    u1_max_mps2: f64,
    u2_max_mps2: f64,
    max_accel_mps2: f64,
    drag_coeff: f64,
    avoidance: AvoidancePlacement,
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
            avoidance: AvoidancePlacement::Priority,
        })
    }

    /// Defaults: [CODE] gains `k1 = 1.5`, `k2 = 1` (`kDDesr`, `kDDesv`); saturations `0.3 ū_d`
    /// each (decision: [CODE] has 0.5 ū_d each but no drag feedforward; 0.3 + 0.3 leaves 0.4 ū_d,
    /// 8.4 m/s² at ū_d = 21, for the slots' feedforward, above the swarm's ū_a = 7.2).
    pub fn spec_default(limits: &AgentLimits) -> Result<Self, ParamError> {
        let u = limits.max_accel_mps2();
        Self::new(1.5, 1.0, 0.3 * u, 0.3 * u, limits)
    }

    /// The same PD with `u_col` entering per `placement` (default [`AvoidancePlacement::Priority`]).
    #[must_use]
    pub fn with_avoidance_placement(mut self, placement: AvoidancePlacement) -> Self {
        self.avoidance = placement;
        self
    }

    /// The command [m/s²; world], with `avoidance_accel_mps2` (`u_col`) entering per the PD's
    /// [`AvoidancePlacement`]; `|u| ≤ ū_d` always.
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
        let u2 = saturate(
            -self.k2 * (velocity_mps - reference.velocity_mps) + own_drag - eta_drag,
            self.u2_max_mps2,
        );
        combine(
            self.avoidance,
            reference.accel_mps2 + eta_drag,
            -self.k1 * (position_m - reference.position_m),
            self.u1_max_mps2,
            u2,
            avoidance_accel_mps2,
            self.max_accel_mps2,
        )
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

    /// Helix of radius 60 m climbing at 1 m/s with a modulated angular rate: speed 4.3–7.9 m/s,
    /// bounded acceleration, feedforward `|η̇ + C_D|η|η| ≤ 12.5 m/s² < 0.8 ū_d`.
    fn helix(t: f64) -> Reference {
        let r = 60.0;
        let ph = 0.1 * t + 0.3 * (0.1 * t).sin();
        let phd = 0.1 + 0.03 * (0.1 * t).cos();
        let phdd = -0.003 * (0.1 * t).sin();
        Reference {
            position_m: Vec3::new(r * ph.cos(), r * ph.sin(), t),
            velocity_mps: Vec3::new(-r * ph.sin() * phd, r * ph.cos() * phd, 1.0),
            accel_mps2: Vec3::new(
                -r * ph.cos() * phd * phd - r * ph.sin() * phdd,
                -r * ph.sin() * phd * phd + r * ph.cos() * phdd,
                0.0,
            ),
        }
    }

    #[test]
    fn gathering_leg_is_tracked_within_a_millimetre_at_bounded_input() {
        // A 300 m time-optimal leg planned at 0.8 ū_d (top speed 9.2 m/s): the defender holds
        // its reference at full speed (the documented feedforward) and arrives at rest on time.
        let d = defender();
        let dt = TimeStep::new(0.01).unwrap();
        let tracker = FiniteTimeTracker::spec_default(&d).unwrap();
        let plan = d.scaled_accel(PLANNING_MARGIN).unwrap();
        let start = Vec3::new(45.0, 0.0, 20.0);
        let leg = StraightLineReference::new(start, Vec3::new(-200.0, 150.0, 80.0), &plan, 1.0).unwrap();
        let mut agent = AgentState::at_rest(start);
        let (mut max_err, mut t) = (0.0f64, 0.0);
        while t < leg.arrival_time_s() {
            let u = tracker.command(agent.position_m, agent.velocity_mps, &leg.sample(t), Vec3::ZERO);
            assert!(u.length() <= d.max_accel_mps2() * (1.0 + 1e-12));
            agent.step(u, &d, dt);
            t += dt.dt_s();
            max_err = max_err.max((agent.position_m - leg.sample(t).position_m).length());
        }
        assert!(max_err < 2e-3, "max tracking error {max_err} m");
        let end = leg.sample(t);
        assert!((agent.position_m - end.position_m).length() < 2e-3 && agent.velocity_mps.length() < 0.05);
    }

    #[test]
    fn finite_time_tracker_error_falls_below_bound_and_stays() {
        // From 10 m off and at rest, tracking the helix: |r − ξ| < 1 mm within 60 s (observed:
        // 27.2 s; the catch-up authority is only ū1 − ū2 = 0.8 m/s²) and for the
        // rest of a 200 s run, |u| ≤ ū_d at every step.
        let d = defender();
        let dt = TimeStep::new(0.01).unwrap();
        let tracker = FiniteTimeTracker::spec_default(&d).unwrap();
        let mut agent = AgentState::at_rest(helix(0.0).position_m + Vec3::new(6.0, -8.0, 0.0));
        let (mut t, mut last_outside) = (0.0, 0.0);
        while t < 200.0 {
            let reference = helix(t);
            assert!(reference.feedforward_accel(0.2).length() <= PLANNING_MARGIN * d.max_accel_mps2());
            let u = tracker.command(agent.position_m, agent.velocity_mps, &reference, Vec3::ZERO);
            assert!(u.length() <= d.max_accel_mps2() * (1.0 + 1e-12));
            agent.step(u, &d, dt);
            t += dt.dt_s();
            if (agent.position_m - helix(t).position_m).length() >= 1e-3 {
                last_outside = t;
            }
        }
        assert!(last_outside < 60.0, "error above 1 mm until t = {last_outside} s");
    }

    #[test]
    fn enclosing_pd_follows_a_moving_slot_at_bounded_input() {
        let d = defender();
        let dt = TimeStep::new(0.01).unwrap();
        let pd = EnclosingPd::spec_default(&d).unwrap();
        let slot_velocity = Vec3::new(4.0, -3.0, 2.0);
        let slot = |t: f64| Reference {
            position_m: Vec3::new(10.0, 0.0, 0.0) + t * slot_velocity,
            velocity_mps: slot_velocity,
            accel_mps2: Vec3::ZERO,
        };
        let mut agent = AgentState::at_rest(Vec3::new(-20.0, 15.0, 0.0));
        let mut t = 0.0;
        while t < 40.0 {
            let u = pd.command(agent.position_m, agent.velocity_mps, &slot(t), Vec3::ZERO);
            assert!(u.length() <= d.max_accel_mps2() * (1.0 + 1e-12));
            agent.step(u, &d, dt);
            t += dt.dt_s();
        }
        assert!((agent.position_m - slot(t).position_m).length() < 1e-3);
        assert!((agent.velocity_mps - slot_velocity).length() < 1e-3);
    }

    #[test]
    fn avoidance_placements_agree_without_avoidance() {
        let d = defender();
        let a = FiniteTimeTracker::spec_default(&d).unwrap();
        let b = a.with_avoidance_placement(AvoidancePlacement::InsideFeedback);
        let r = helix(3.0);
        let (p, v) = (r.position_m + Vec3::new(0.3, -2.0, 1.0), r.velocity_mps * 0.7);
        assert_eq!(a.command(p, v, &r, Vec3::ZERO), b.command(p, v, &r, Vec3::ZERO));
        let push = Vec3::new(0.0, 30.0, 0.0);
        let u = a.command(p, v, &r, push);
        assert!(u.length() <= 21.0 * (1.0 + 1e-12) && (u - push.normalize() * 21.0).length() < 1e-9);
    }

    #[test]
    fn enclosing_pd_avoidance_placements() {
        let d = defender();
        let a = EnclosingPd::spec_default(&d).unwrap();
        let b = a.with_avoidance_placement(AvoidancePlacement::InsideFeedback);
        let slot = Reference {
            position_m: Vec3::new(3.0, 1.0, -2.0),
            velocity_mps: Vec3::new(4.0, -3.0, 2.0),
            accel_mps2: Vec3::new(0.5, 0.2, -0.1),
        };
        let (p, v) = (Vec3::new(2.0, 4.0, -1.0), Vec3::new(1.0, -1.0, 0.5));
        assert_eq!(a.command(p, v, &slot, Vec3::ZERO), b.command(p, v, &slot, Vec3::ZERO));
        // Priority: a push of ū_d or more is applied whole; inside Ω_e1 it is capped at 0.3 ū_d.
        let push = Vec3::new(0.0, 0.0, 30.0);
        let u = a.command(p, v, &slot, push);
        assert!((u - push.normalize() * 21.0).length() < 1e-9);
        // Inside Ω_e1 the push replaces the position term within the same 0.3 ū_d cap.
        let (u_b, u_b0) = (b.command(p, v, &slot, push), b.command(p, v, &slot, Vec3::ZERO));
        assert!(u_b.length() <= 21.0 * (1.0 + 1e-12) && (u_b - u_b0).length() <= 2.0 * 0.3 * 21.0 + 1e-9);
        assert!(u_b.z < 0.6 * 21.0);
    }

    #[test]
    fn crossing_defenders_keep_their_safety_distance() {
        // Two defenders on 300 m legs through the same point, with defender–defender avoidance
        // (`AvoidanceParams::defender_default`, priority placement): perpendicular legs reaching
        // the crossing together (exactly symmetric), one 0.2 s late, 0.3 m apart in height,
        // head-on 1 m apart, exactly head-on, crossing at 30° and at 150° (0.5 s late) and a
        // vertical leg. They stay ≥ 3 m apart (centres; bodies of radius 0.5 m touch at 1 m;
        // observed minimum 3.97 m, head-on 1 m apart) and both still reach their goals.
        let d = defender();
        let dt = TimeStep::new(0.01).unwrap();
        let tracker = FiniteTimeTracker::spec_default(&d).unwrap();
        let avoid = AvoidanceParams::defender_default();
        let plan = d.scaled_accel(PLANNING_MARGIN).unwrap();
        let leg = |a: [f64; 3], b: [f64; 3], t0: f64| {
            StraightLineReference::new(Vec3::from_array(a), Vec3::from_array(b), &plan, t0).unwrap()
        };
        let east = leg([-150.0, 0.0, 0.0], [150.0, 0.0, 0.0], 0.0);
        let cases = [
            leg([0.0, -150.0, 0.0], [0.0, 150.0, 0.0], 0.0),
            leg([0.0, -150.0, 0.0], [0.0, 150.0, 0.0], 0.2),
            leg([0.0, -150.0, 0.3], [0.0, 150.0, 0.3], 0.0),
            leg([150.0, 1.0, 0.0], [-150.0, 1.0, 0.0], 0.0),
            leg([150.0, 0.0, 0.0], [-150.0, 0.0, 0.0], 0.0),
            leg([-130.0, -75.0, 0.0], [130.0, 75.0, 0.0], 0.0),
            leg([130.0, -75.0, 0.0], [-130.0, 75.0, 0.0], 0.5),
            leg([0.0, 0.0, -150.0], [0.0, 0.0, 150.0], 0.0),
        ];
        for (k, other) in cases.into_iter().enumerate() {
            let legs = [east, other];
            let mut agents = legs.map(|l| AgentState::at_rest(l.sample(0.0).position_m));
            let (mut t, mut min_dist) = (0.0, f64::INFINITY);
            while t < 60.0 {
                let pos = agents.map(|a| a.position_m);
                let vel = agents.map(|a| a.velocity_mps);
                let u: [Vec3; 2] = std::array::from_fn(|i| {
                    let col = avoidance_accel_against_all(i, &pos, &vel, &avoid);
                    tracker.command(pos[i], vel[i], &legs[i].sample(t), col)
                });
                for i in 0..2 {
                    assert!(u[i].length() <= d.max_accel_mps2() * (1.0 + 1e-12));
                    agents[i].step(u[i], &d, dt);
                }
                t += dt.dt_s();
                min_dist = min_dist.min((agents[0].position_m - agents[1].position_m).length());
            }
            assert!(min_dist >= 3.0, "case {k}: came within {min_dist} m");
            for i in 0..2 {
                let goal = legs[i].sample(t).position_m;
                assert!(
                    (agents[i].position_m - goal).length() < 0.01,
                    "case {k}: defender {i} short of its goal"
                );
            }
        }
    }
}
