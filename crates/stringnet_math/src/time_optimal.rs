//! Time-optimal rest-to-rest travel of the damped double integrator along a straight line
//! (paper eq. 12; derivation in the background digest §6).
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
//! # References
//! - Zhang, Chipade, Panagou, *Herding an adversarial swarm in three-dimensional spaces*, ACC 2021, eq. 12.
//! - Chipade, Panagou, *Approximate time-optimal trajectories for damped double integrator*, arXiv 2007.05155.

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
    let d = distance_m.max(0.0);
    let lambda0 = (max_accel_mps2 * drag_coeff).sqrt();
    let ratio = (drag_coeff * d).tanh().sqrt();
    (atanh_switch_ratio(d, drag_coeff) + ratio.atan()) / lambda0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_values() {
        // Digest §6 / §12: ū = 21.02, C_D = 0.2.
        for (d, t) in [(1.0, 0.4368), (10.0, 1.523), (50.0, 5.429)] {
            assert!((rest_to_rest_time_s(d, 21.02, 0.2) - t).abs() < 6e-4, "d = {d}");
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
    fn branch_switch_is_continuous() {
        let cd = 0.2;
        let d = 30.0 / (2.0 * cd);
        let a = rest_to_rest_time_s(d * (1.0 - 1e-12), 21.0, cd);
        let b = rest_to_rest_time_s(d * (1.0 + 1e-12), 21.0, cd);
        assert!((a - b).abs() < 1e-10);
    }
}
