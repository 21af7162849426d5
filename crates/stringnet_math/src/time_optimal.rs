//! Time-optimal rest-to-rest travel of the damped double integrator along a straight line
//! (paper eq. 12; derivation in design §B6).
//!
//! Dynamics `ẋ = v, v̇ = u − C_D |v| v, |u| ≤ ū`. The optimal input is bang–bang: `+ū` up to the
//! switch speed, then `−ū` to rest. With `λ0 = sqrt(ū C_D)`, `v̄ = sqrt(ū / C_D)`, `λ = e^{2 C_D d}`
//! and `v_sw = v̄ sqrt((λ − 1)/(λ + 1))`,
//!
//! `T(d) = (atanh(v_sw / v̄) + atan(v_sw / v̄)) / λ0`.
//!
//! Written literally this overflows: `v_sw / v̄` rounds to 1 from `d ≈ 92 m` at `C_D = 0.2`.
//! Everything here is evaluated in the stable form `atanh(v_sw/v̄) = asinh(sqrt((λ − 1)/2))`
//! with `λ − 1 = expm1(2 C_D d)`, and `v_sw / v̄ = sqrt(tanh(C_D d))` (since
//! `(λ − 1)/(λ + 1) = tanh(C_D d)`).
//!
//! The switch point, the reference profile `(s, ṡ, s̈)(t)` and the first two derivatives of `T`
//! (the paper's eq. 17b is off by a factor 2, design §B6) use the same stable forms.
//!
//! # References
//! - Zhang, Chipade, Panagou, *Herding an adversarial swarm in three-dimensional spaces*, ACC 2021, eq. 12.
//! - Chipade, Panagou, *Approximate time-optimal trajectories for damped double integrator*, arXiv 2007.05155.

use crate::param::{ParamError, non_negative, positive};

/// A negative distance is travelled in no time; NaN stays NaN (`f64::max` would turn it into 0 and
/// hide the bad input behind a zero travel time).
fn clamp_distance(distance_m: f64) -> f64 {
    if distance_m < 0.0 { 0.0 } else { distance_m }
}

/// `atanh(v_sw / v̄)` for distance `d`, in the stable form `asinh(sqrt(expm1(2 C_D d) / 2))`;
/// for `2 C_D d > 30` it is `(2 C_D d + ln 2) / 2` to within 1e-13.
fn atanh_switch_ratio(distance_m: f64, drag_coeff: f64) -> f64 {
    let two_cd_d = 2.0 * drag_coeff * distance_m;
    if two_cd_d > 30.0 {
        0.5 * (two_cd_d + std::f64::consts::LN_2)
    } else {
        (0.5 * two_cd_d.exp_m1()).sqrt().asinh()
    }
}

/// Minimum time in s to travel `distance_m` (≥ 0) from rest to rest along a straight line with
/// input bound `max_accel_mps2` (ū) and quadratic drag `drag_coeff` (C_D), paper eq. 12.
///
/// ```
/// use stringnet_math::time_optimal::rest_to_rest_time_s;
/// let t = rest_to_rest_time_s(10.0, 21.02, 0.2);
/// assert!((t - 1.523).abs() < 1e-3);
/// // Finite and accurate far beyond the ~92 m where the literal formula overflows.
/// assert!(rest_to_rest_time_s(2000.0, 21.02, 0.2).is_finite());
/// ```
pub fn rest_to_rest_time_s(distance_m: f64, max_accel_mps2: f64, drag_coeff: f64) -> f64 {
    let d = clamp_distance(distance_m);
    let lambda0 = (max_accel_mps2 * drag_coeff).sqrt();
    let ratio = (drag_coeff * d).tanh().sqrt();
    (atanh_switch_ratio(d, drag_coeff) + ratio.atan()) / lambda0
}

/// Where the bang–bang input of a rest-to-rest move flips from `+ū` to `−ū` (design §B6).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SwitchPoint {
    /// Time from the start, s: `atanh(v_sw / v̄) / λ0`.
    pub time_s: f64,
    /// Distance travelled from the start, m: `ln(ū / (ū − C_D v_sw²)) / (2 C_D)`.
    pub distance_m: f64,
    /// Speed at the switch, m/s: `v_sw = v̄ sqrt(tanh(C_D d))`.
    pub speed_mps: f64,
}

/// Switch point of the time-optimal rest-to-rest move over `distance_m` (≥ 0), stable form:
/// the braking distance `ln(1 + tanh(C_D d)) / (2 C_D)` is subtracted from `d`, so nothing
/// overflows for long moves.
///
/// ```
/// use stringnet_math::time_optimal::{rest_to_rest_switch_point, rest_to_rest_time_s};
/// let sw = rest_to_rest_switch_point(300.0, 21.0, 0.2);
/// // A long move brakes over ln 2 / (2 C_D) = 1.733 m from (almost) v̄ = 10.247 m/s.
/// assert!((300.0 - sw.distance_m - 2f64.ln() / 0.4).abs() < 1e-9);
/// assert!((sw.speed_mps - (21.0f64 / 0.2).sqrt()).abs() < 1e-9);
/// assert!(sw.time_s < rest_to_rest_time_s(300.0, 21.0, 0.2));
/// ```
pub fn rest_to_rest_switch_point(distance_m: f64, max_accel_mps2: f64, drag_coeff: f64) -> SwitchPoint {
    let d = clamp_distance(distance_m);
    let lambda0 = (max_accel_mps2 * drag_coeff).sqrt();
    let vbar = (max_accel_mps2 / drag_coeff).sqrt();
    let tanh_y = (drag_coeff * d).tanh();
    let braking_m = tanh_y.ln_1p() / (2.0 * drag_coeff);
    SwitchPoint {
        time_s: atanh_switch_ratio(d, drag_coeff) / lambda0,
        distance_m: (d - braking_m).max(0.0),
        speed_mps: vbar * tanh_y.sqrt(),
    }
}

/// `∂T/∂d` in s/m (paper eq. 17a): `(C_D / λ0) sqrt((λ + 1)/(λ − 1)) = (C_D / λ0) / sqrt(tanh(C_D d))`.
/// Infinite at `d = 0` (there `T ≈ 2 sqrt(d / ū)`), tends to `1 / v̄` for long moves.
///
/// ```
/// use stringnet_math::time_optimal::rest_to_rest_time_first_derivative;
/// let slope = rest_to_rest_time_first_derivative(500.0, 21.0, 0.2);
/// assert!((slope - (0.2f64 / 21.0).sqrt()).abs() < 1e-15);
/// ```
pub fn rest_to_rest_time_first_derivative(distance_m: f64, max_accel_mps2: f64, drag_coeff: f64) -> f64 {
    let lambda0 = (max_accel_mps2 * drag_coeff).sqrt();
    drag_coeff / (lambda0 * (drag_coeff * clamp_distance(distance_m)).tanh().sqrt())
}

/// `∂²T/∂d²` in s/m² (design §B6; the paper's eq. 17b is twice this):
/// `(1/λ0) · 2 C_D² λ/(1 − λ²) · sqrt((λ + 1)/(λ − 1)) = −(C_D²/λ0) / (sinh(2 C_D d) sqrt(tanh(C_D d)))`,
/// always `≤ 0` (T is concave in d); `−∞` at `d = 0`, and `−0` once `sinh` overflows.
///
/// ```
/// use stringnet_math::time_optimal::rest_to_rest_time_second_derivative;
/// let c = rest_to_rest_time_second_derivative(10.0, 21.0, 0.2);
/// // λ = e^4: (1/λ0) 2 C_D² λ / (1 − λ²) sqrt((λ+1)/(λ−1))
/// let (l0, lam) = ((21.0f64 * 0.2).sqrt(), 4f64.exp());
/// let literal = 2.0 * 0.04 * lam / (1.0 - lam * lam) * ((lam + 1.0) / (lam - 1.0)).sqrt() / l0;
/// assert!((c - literal).abs() < 1e-15);
/// ```
pub fn rest_to_rest_time_second_derivative(distance_m: f64, max_accel_mps2: f64, drag_coeff: f64) -> f64 {
    let lambda0 = (max_accel_mps2 * drag_coeff).sqrt();
    let y = drag_coeff * clamp_distance(distance_m);
    -(drag_coeff * drag_coeff / lambda0) / ((2.0 * y).sinh() * y.tanh().sqrt())
}

/// `ln cosh x` for `x ≥ 0` without overflow or cancellation.
fn ln_cosh(x: f64) -> f64 {
    if x < 1.0 {
        let s = (0.5 * x).sinh();
        (2.0 * s * s).ln_1p()
    } else {
        x + (-2.0 * x).exp().ln_1p() - std::f64::consts::LN_2
    }
}

/// `sech² x` for `x ≥ 0` without overflow: `4 e^{−2x} / (1 + e^{−2x})²`.
fn sech_squared(x: f64) -> f64 {
    let e = (-2.0 * x).exp();
    4.0 * e / ((1.0 + e) * (1.0 + e))
}

/// The time-optimal rest-to-rest reference along a straight line of length `distance_m`:
/// `+ū` from rest until the switch point, then `−ū` to rest at `T(d)`. Built for the input bound
/// it is given: apply the planning margin (design default 0.8 ū_d) before calling [`Self::new`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RestToRestProfile {
    distance_m: f64,
    max_accel_mps2: f64,
    drag_coeff: f64,
    switch: SwitchPoint,
    duration_s: f64,
}

impl RestToRestProfile {
    /// Checked profile: `distance_m` finite and `≥ 0`, `max_accel_mps2` (the planning ū) and
    /// `drag_coeff` finite and `> 0`.
    ///
    /// ```
    /// use stringnet_math::time_optimal::RestToRestProfile;
    /// let p = RestToRestProfile::new(50.0, 21.02, 0.2).unwrap();
    /// assert!((p.duration_s() - 5.429).abs() < 6e-4);
    /// let (s, v, a) = p.sample(p.duration_s() + 1.0);
    /// assert_eq!((s, v, a), (50.0, 0.0, 0.0));
    /// assert!(RestToRestProfile::new(-1.0, 21.0, 0.2).is_err());
    /// ```
    pub fn new(distance_m: f64, max_accel_mps2: f64, drag_coeff: f64) -> Result<Self, ParamError> {
        let distance_m = non_negative("distance_m", distance_m)?;
        let max_accel_mps2 = positive("max_accel_mps2", max_accel_mps2)?;
        let drag_coeff = positive("drag_coeff", drag_coeff)?;
        Ok(Self {
            distance_m,
            max_accel_mps2,
            drag_coeff,
            switch: rest_to_rest_switch_point(distance_m, max_accel_mps2, drag_coeff),
            duration_s: rest_to_rest_time_s(distance_m, max_accel_mps2, drag_coeff),
        })
    }

    /// Length of the move, m.
    pub fn distance_m(&self) -> f64 {
        self.distance_m
    }

    /// The input bound the profile was planned with, m/s² (`|η̇ + C_D|η|η| = ū` throughout the move).
    pub fn max_accel_mps2(&self) -> f64 {
        self.max_accel_mps2
    }

    /// The switch point.
    pub fn switch_point(&self) -> SwitchPoint {
        self.switch
    }

    /// `T(d)`, s.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// `(s, ṡ, s̈)` at time `t_s` after the start: distance along the line (m), speed (m/s) and
    /// acceleration `s̈ = u − C_D ṡ²` (m/s²). At rest at 0 before the start and at `d` after `T`.
    /// The accelerating arc is `s = ln cosh(λ0 t)/C_D`, `ṡ = v̄ tanh(λ0 t)`; the braking arc, with
    /// `ψ = T − t`, is `s = d + ln cos(λ0 ψ)/C_D`, `ṡ = v̄ tan(λ0 ψ)` (`λ0 ψ < π/4`).
    pub fn sample(&self, t_s: f64) -> (f64, f64, f64) {
        let lambda0 = (self.max_accel_mps2 * self.drag_coeff).sqrt();
        let vbar = (self.max_accel_mps2 / self.drag_coeff).sqrt();
        if t_s.is_nan() || t_s < 0.0 || self.duration_s <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        if t_s >= self.duration_s {
            return (self.distance_m, 0.0, 0.0);
        }
        if t_s < self.switch.time_s {
            let x = lambda0 * t_s;
            (ln_cosh(x) / self.drag_coeff, vbar * x.tanh(), self.max_accel_mps2 * sech_squared(x))
        } else {
            let phi = lambda0 * (self.duration_s - t_s);
            let c = phi.cos();
            (
                (self.distance_m + c.ln() / self.drag_coeff).min(self.distance_m),
                vbar * phi.tan(),
                -self.max_accel_mps2 / (c * c),
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_values() {
        // Digest §6 / §12: ū = 21.02, C_D = 0.2; within half a unit of the last published digit.
        for (d, t, half_ulp) in [(1.0, 0.4368, 5e-5), (10.0, 1.523, 5e-4), (50.0, 5.429, 5e-4)] {
            assert!((rest_to_rest_time_s(d, 21.02, 0.2) - t).abs() < half_ulp, "d = {d}");
        }
    }

    #[test]
    fn stable_form_matches_literal_where_literal_is_accurate() {
        let (u, cd) = (21.02_f64, 0.2_f64);
        let (l0, vbar) = ((u * cd).sqrt(), (u / cd).sqrt());
        for d in [0.01, 0.5, 3.0, 20.0, 40.0] {
            let lam = (2.0 * cd * d).exp();
            let vsw = ((lam - 1.0) * u / ((lam + 1.0) * cd)).sqrt();
            let literal = ((vsw / vbar).atanh() + (vsw / vbar).atan()) / l0;
            let stable = rest_to_rest_time_s(d, u, cd);
            assert!((literal - stable).abs() < 1e-9 * literal.max(1.0), "d = {d}: {literal} vs {stable}");
        }
    }

    #[test]
    fn negative_distance_takes_no_time_and_nan_is_not_hidden() {
        assert_eq!(rest_to_rest_time_s(-3.0, 21.0, 0.2), 0.0);
        assert!(rest_to_rest_time_s(f64::NAN, 21.0, 0.2).is_nan());
        assert!(rest_to_rest_switch_point(f64::NAN, 21.0, 0.2).time_s.is_nan());
    }

    #[test]
    fn branch_switch_is_continuous() {
        let cd = 0.2;
        let d = 30.0 / (2.0 * cd);
        let a = rest_to_rest_time_s(d * (1.0 - 1e-12), 21.0, cd);
        let b = rest_to_rest_time_s(d * (1.0 + 1e-12), 21.0, cd);
        assert!((a - b).abs() < 1e-10);
    }

    /// RK4 (ZOH) integration of `ẍ = u − C_D |ẋ| ẋ`, `u = ±ū`, from `t0` to `t1` in steps ≤ `dt`;
    /// `check` sees every intermediate state.
    fn integrate(
        (mut x, mut v): (f64, f64),
        u: f64,
        cd: f64,
        (t0, t1): (f64, f64),
        dt: f64,
        check: &mut dyn FnMut(f64, f64, f64),
    ) -> (f64, f64) {
        let f = |v: f64| u - cd * v.abs() * v;
        let mut t = t0;
        while t < t1 {
            let h = dt.min(t1 - t);
            let (k1, k2) = (f(v), f(v + 0.5 * h * f(v)));
            let k3 = f(v + 0.5 * h * k2);
            let k4 = f(v + h * k3);
            let v2 = v + 0.5 * h * k1;
            let v3 = v + 0.5 * h * k2;
            let v4 = v + h * k3;
            x += h / 6.0 * (v + 2.0 * (v2 + v3) + v4);
            v += h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4);
            t += h;
            check(t, x, v);
        }
        (x, v)
    }

    #[test]
    fn bang_bang_integration_reaches_d_at_rest_at_t() {
        // Independent check of T(d), the switch point and the profile: integrate +ū until the
        // switch time and −ū until T with RK4 at dt = 0.01 s (steps split at the switch). The
        // RK4 error is O(dt⁴) ≈ 4e-8 m here (observed, every d); the tolerance is 100 dt⁴ =
        // 1e-6 m and m/s.
        let (u, cd, dt) = (21.02, 0.2, 0.01_f64);
        let tol = 100.0 * dt.powi(4);
        for d in [1.0, 50.0, 92.0, 95.0, 300.0, 2000.0] {
            let p = RestToRestProfile::new(d, u, cd).unwrap();
            let sw = p.switch_point();
            let t_end = p.duration_s();
            assert!(t_end.is_finite() && sw.time_s < t_end, "d = {d}");
            let mut worst = 0.0f64;
            let mut check = |t: f64, x: f64, v: f64| {
                let (s, sv, _) = p.sample(t);
                worst = worst.max((s - x).abs()).max((sv - v).abs());
            };
            let (x, v) = integrate((0.0, 0.0), u, cd, (0.0, sw.time_s), dt, &mut check);
            assert!((x - sw.distance_m).abs() < tol && (v - sw.speed_mps).abs() < tol, "d = {d}");
            let (x, v) = integrate((x, v), -u, cd, (sw.time_s, t_end), dt, &mut check);
            assert!((x - d).abs() < tol, "d = {d}: reached {x}");
            assert!(v.abs() < tol, "d = {d}: v(T) = {v}");
            assert!(worst < tol, "d = {d}: profile off the integrated trajectory by {worst}");
        }
    }

    #[test]
    fn profile_acceleration_is_the_derivative_of_its_speed() {
        let p = RestToRestProfile::new(95.0, 16.8, 0.2).unwrap();
        let h = 1e-5;
        let mut t = 0.013;
        while t < p.duration_s() - 0.01 {
            let (_, v0, a) = p.sample(t);
            let (s_m, v_m, _) = p.sample(t - h);
            let (s_p, v_p, _) = p.sample(t + h);
            assert!(((v_p - v_m) / (2.0 * h) - a).abs() < 1e-5, "t = {t}");
            assert!(((s_p - s_m) / (2.0 * h) - v0).abs() < 1e-5, "t = {t}");
            // The feedforward of a bang–bang reference is exactly ±ū.
            assert!(((a + 0.2 * v0 * v0).abs() - 16.8).abs() < 1e-9, "t = {t}");
            t += 0.1;
        }
        // Continuous across the switch.
        let ts = p.switch_point().time_s;
        let (a, b) = (p.sample(ts - 1e-12), p.sample(ts + 1e-12));
        assert!((a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9);
    }

    #[test]
    fn zero_distance_profile_stays_at_rest() {
        let p = RestToRestProfile::new(0.0, 21.0, 0.2).unwrap();
        assert_eq!(p.duration_s(), 0.0);
        assert_eq!(p.sample(0.0), (0.0, 0.0, 0.0));
        assert_eq!(p.sample(3.0), (0.0, 0.0, 0.0));
    }

    #[test]
    fn bad_profile_parameters_are_rejected_by_name() {
        let e = |r: Result<RestToRestProfile, ParamError>| r.unwrap_err().field;
        assert_eq!(e(RestToRestProfile::new(f64::NAN, 21.0, 0.2)), "distance_m");
        assert_eq!(e(RestToRestProfile::new(1.0, 0.0, 0.2)), "max_accel_mps2");
        assert_eq!(e(RestToRestProfile::new(1.0, 21.0, -0.2)), "drag_coeff");
    }

    #[test]
    fn time_derivatives_match_finite_differences() {
        let (u, cd) = (21.02, 0.2);
        for d in [0.5, 5.0, 50.0, 92.0, 95.0, 300.0, 2000.0] {
            let h = 1e-4 * d;
            let fd1 = (rest_to_rest_time_s(d + h, u, cd) - rest_to_rest_time_s(d - h, u, cd)) / (2.0 * h);
            let d1 = rest_to_rest_time_first_derivative(d, u, cd);
            assert!((fd1 - d1).abs() < 1e-6 * d1, "d = {d}: {fd1} vs {d1}");
            let fd2 = (rest_to_rest_time_first_derivative(d + h, u, cd)
                - rest_to_rest_time_first_derivative(d - h, u, cd))
                / (2.0 * h);
            let d2 = rest_to_rest_time_second_derivative(d, u, cd);
            assert!(d2 <= 0.0);
            assert!((fd2 - d2).abs() < 1e-6 * d2.abs() + 1e-15, "d = {d}: {fd2} vs {d2}");
        }
    }

    #[test]
    fn paper_eq_17b_is_twice_the_true_second_derivative() {
        // Digest §6: the paper writes (2 C_D)² where 2 C_D² is right.
        let (u, cd, d) = (21.02f64, 0.2f64, 7.0f64);
        let (l0, lam) = ((u * cd).sqrt(), (2.0 * cd * d).exp());
        let paper = (2.0 * cd).powi(2) * lam / (1.0 - lam * lam) * ((lam + 1.0) / (lam - 1.0)).sqrt() / l0;
        let ours = rest_to_rest_time_second_derivative(d, u, cd);
        assert!((paper / ours - 2.0).abs() < 1e-12);
    }
}
