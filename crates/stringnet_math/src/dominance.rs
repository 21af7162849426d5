//! Dominance regions of the defenders (paper §V: Definition of `Dom`, eqs. 13–17, Lemma 2,
//! Theorem 3, Fig. 6), per direction from the protected area `P` (at the origin: defenders are
//! given relative to `r_p`).
//!
//! **Exact region.** Attackers whose centre starts at `r = R_ac û` are in `Dom` when some centre
//! `r_df = υ r`, `υ ∈ (ρ_p/|r|, 1 − ρ̄_ac/|r|)`, gives the defenders a lead
//! `T_a − T_d ≥ ΔT_g`, with `T_a = (|r − r_df| − ρ̄_ac)/v̄_a` and `T_d` the max time over
//! defenders under the best (bottleneck) assignment to the planar formation centred at `r_df` and
//! facing the attackers (body `+z = û`). With `R = υ R_ac` this reads
//!
//! `R_ac ≥ f_true(R) = ρ̄_ac + R + v̄_a (T_d(R û) + ΔT_g)` for some `R > ρ_p`,
//!
//! because `R < R_ac − ρ̄_ac` follows from `R_ac ≥ f_true(R)`. `T_d(R û)` does not depend on
//! `R_ac` (the formation faces along the ray either way), so the set of qualifying `R_ac` is
//! upward closed — an interval `[r_true, ∞)` — and `r_true = inf_{R > ρ_p} f_true(R)`.
//!
//! **The inner end `R_0` of the centres' range.** The paper's definition takes `R_0 = ρ_p`
//! (`υ > ρ_p/|r|`). This tool's gathering planner keeps its centre at least
//! `R_0 = ρ_p + k_pl ρ_sn + clearance` from `P` (the keep-out of [`crate::gathering`]), so the
//! region of that planner is the same definition with that `R_0`
//! ([`DominanceConfig::min_centre_distance_m`]; docs/paper_map.md, "Errors, validation and
//! dominance"). Below, `ρ_p` stands for `R_0`: the estimate and the exact search take the same
//! `R_0`, so Theorem 3 holds for either.
//!
//! **Estimate (eqs. 13–16).** `ϱ_j(R) = |R û − r_dj|`, the smooth max
//! `ϱ̃_δ = (Σ_j ϱ_j^δ)^{1/δ} ≥ max_j ϱ_j` (Proposition, δ ≥ 2), `ϱ̄_d = ϱ̃_δ + ρ_sn,p`
//! (`ρ_sn,p` = the planar formation's radius), `T̄_d = T(ϱ̄_d)` (eq. 12, [`rest_to_rest_time_s`]),
//!
//! `f(R) = ρ̄_ac + R + v̄_a (T̄_d(R) + ΔT_g)` (eq. 15), `R̲_ac = min_{R > ρ_p} f(R)` (eq. 16).
//!
//! Every defender is at most `ϱ_j + ρ_sn,p ≤ ϱ̄_d` from any slot, and `T` increases, so
//! `T_d ≤ T̄_d`, `f_true ≤ f` pointwise and `r_true ≤ R̲_ac`: that is Theorem 3
//! (`Dom_est ⊆ Dom`). Both use the same input bound (the planner's, `ū_d` times its margin).
//!
//! **Solving eq. 16.** `ϱ̃_δ` is convex in `R` with minimiser `R*` (found by a bracketed,
//! safeguarded Newton iteration on `Σ ϱ_j^{δ−2}(R − R_Λj) = 0`, the root lying in
//! `[min R_Λj, max R_Λj]`). For `R ≥ R*` both `R` and `T̄_d` increase, so the minimum of `f` lies in
//! `[ρ_p, max(ρ_p, R*)]`. On `[a, b]` inside it, `ϱ̃` decreases, `ϱ̃'` increases to 0 and `T'`
//! decreases, so `f' = 1 + v̄_a T'(ϱ̄_d) ϱ̃'` is at least `1 + v̄_a T'(ϱ̃(b) + ρ_sn,p) ϱ̃'(a)` (and at
//! most `1 + v̄_a T'(ϱ̃(a) + ρ_sn,p) ϱ̃'(b)`): when the lower bound is `≥ 0` on `[ρ_p, R*]`, `f`
//! increases there and the infimum is `f(ρ_p)`, certified with two evaluations (the common case:
//! `v̄_a T' |ϱ̃'| < 1`). Otherwise (attackers faster than the defenders' mean speed, or a bimodal
//! `f` when the plane radius is tiny and a defender is near the ray) the same slope bounds give a
//! lower bound of `f` on every sub-interval, and a branch and bound splits the interval of least
//! bound until the best value found is within `1e-10 m + 1e-13 f` of every bound: the global minimum,
//! not a local one, and every evaluation inside `[ρ_p, R*]`. Lemma 2 (local convexity of `f` at
//! `R*`) holds, and is tested, but the minimiser of `f` is not `R*` (there `f' = 1`), so nothing
//! here relies on descent from `R*`.
//!
//! **Searching `r_true`.** `D(R)`, the bottleneck max *distance* (the slots move rigidly with the
//! centre), is 1-Lipschitz in `R`, and `T_d = T(D)` since `T` is strictly increasing. A 1D
//! Lipschitz branch and bound over `R ∈ [ρ_p, R_hi]` (beyond `R_hi` even `ρ̄_ac + R + v̄_a ΔT_g`
//! exceeds the best value found) bounds `f_true` on each interval from below by the lower envelope
//! of the two cones `D(a) − (R − a)`, `D(b) − (b − R)`, and splits the interval of least bound
//! until the best value found is within `tolerance_m` of the least bound. The reported boundary
//! is attained (a witness centre exists) and certified: `r_true ≤ boundary_m ≤ r_true + tolerance_m`.
//!
//! Errata of eq. 17 (docs/paper_map.md §2): 17b lacks a factor 2 (it reads `4C_D²` for `2C_D²`), 17c
//! should have `ϱ̃_δ^{1−δ}` where it writes `ϱ̃_δ^{1/δ−1}`, and 17d lacks a `+` before the `1`.
//! The corrected derivatives are in [`smooth_max_distance_derivatives`].
//!
//! # References
//! - Zhang, Chipade, Panagou, *Herding an adversarial swarm in three-dimensional spaces*, ACC 2021,
//!   §V, eqs. 13–17, Lemma 2, Theorem 3, Fig. 6.
//! - D. M. Stipanović et al., *Monotone approximations of minimum and maximum functions and
//!   multi-objective problems*, Appl. Math. Optim. 66 (2012) (the smooth max).
//! - S. A. Piyavskii, *An algorithm for finding the absolute extremum of a function*, USSR Comput.
//!   Math. Math. Phys. 12 (1972) (Lipschitz branch and bound).

use crate::assignment::{AssignmentWorkspace, CostMatrix};
use crate::gathering::facing_attackers_world_from_body;
use crate::param::{ParamError, non_negative, positive};
use crate::time_optimal::{rest_to_rest_time_first_derivative, rest_to_rest_time_s};
use crate::{Quat, Vec3};
use rayon::prelude::*;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The parameters of both regions, as given (see [`DominanceParams::new`] for the checks).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DominanceConfig {
    /// Exponent δ of the smooth max (paper's Proposition; ≥ 2, default 8).
    pub delta: f64,
    /// Required lead ΔT_g of the defenders over the attackers \[s\] (default 16).
    pub gathering_lead_s: f64,
    /// Largest radius ρ̄_ac of the attackers' formation \[m\].
    pub swarm_radius_m: f64,
    /// Attackers' top speed v̄_a = sqrt(ū_a / C_D) \[m/s\].
    pub attacker_max_speed_mps: f64,
    /// Defenders' planning input bound: ū_d times the planner's margin (default 0.8) \[m/s²\].
    pub defender_planning_accel_mps2: f64,
    /// Quadratic drag coefficient C_D \[1/m\].
    pub drag_coeff: f64,
    /// `R_0` \[m\], the inner end of the gathering centres' range (centres lie farther than this
    /// from `P`): the protected radius ρ_p in the paper's definition, the planner's keep-out
    /// `ρ_p + k_pl ρ_sn + clearance` ([`crate::gathering::gathering_keep_out_m`]) for the region of
    /// this tool's own planner.
    pub min_centre_distance_m: f64,
    /// Radius ρ_sn,p = k_pl ρ_sn of the planar gathering formation \[m\]; every plane slot must lie
    /// within it.
    pub plane_radius_m: f64,
    /// Tolerance of the exact search for `r_true` \[m\] (default 0.1).
    pub tolerance_m: f64,
}

/// Checked [`DominanceConfig`]: every field finite and in range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DominanceParams {
    config: DominanceConfig,
}

impl DominanceParams {
    /// Checks `config`: `delta ≥ 2`; `gathering_lead_s`, `swarm_radius_m`, `min_centre_distance_m`,
    /// `plane_radius_m ≥ 0`; `attacker_max_speed_mps`, `defender_planning_accel_mps2`,
    /// `drag_coeff`, `tolerance_m > 0`. Errors name the field.
    ///
    /// ```
    /// use stringnet_math::dominance::{DominanceConfig, DominanceParams};
    /// let mut c = DominanceConfig {
    ///     delta: 8.0, gathering_lead_s: 16.0, swarm_radius_m: 45.0, attacker_max_speed_mps: 6.0,
    ///     defender_planning_accel_mps2: 16.8, drag_coeff: 0.2, min_centre_distance_m: 40.0,
    ///     plane_radius_m: 60.0, tolerance_m: 0.1,
    /// };
    /// assert!(DominanceParams::new(&c).is_ok());
    /// c.delta = 1.5;
    /// assert_eq!(DominanceParams::new(&c).unwrap_err().to_string(), "delta = 1.5: must be finite and >= 2");
    /// ```
    pub fn new(config: &DominanceConfig) -> Result<Self, ParamError> {
        let c = config;
        if !(c.delta.is_finite() && c.delta >= 2.0) {
            return Err(ParamError::new("delta", c.delta, "finite and >= 2"));
        }
        non_negative("gathering_lead_s", c.gathering_lead_s)?;
        non_negative("swarm_radius_m", c.swarm_radius_m)?;
        positive("attacker_max_speed_mps", c.attacker_max_speed_mps)?;
        positive("defender_planning_accel_mps2", c.defender_planning_accel_mps2)?;
        positive("drag_coeff", c.drag_coeff)?;
        non_negative("min_centre_distance_m", c.min_centre_distance_m)?;
        non_negative("plane_radius_m", c.plane_radius_m)?;
        positive("tolerance_m", c.tolerance_m)?;
        Ok(Self { config: *config })
    }

    /// The checked values.
    pub fn config(&self) -> &DominanceConfig {
        &self.config
    }

    /// `T(d)` with the planning input bound \[s\] (eq. 12).
    fn time_s(&self, distance_m: f64) -> f64 {
        rest_to_rest_time_s(distance_m, self.config.defender_planning_accel_mps2, self.config.drag_coeff)
    }

    /// The part of `f` that does not depend on the defenders: `ρ̄_ac + v̄_a ΔT_g` \[m\].
    fn offset_m(&self) -> f64 {
        self.config.swarm_radius_m + self.config.attacker_max_speed_mps * self.config.gathering_lead_s
    }
}

/// `x^e` with a fast path for small integer exponents (δ = 8 is the default).
#[derive(Debug, Clone, Copy)]
enum Power {
    Int(i32),
    Real(f64),
}

impl Power {
    fn new(exponent: f64) -> Self {
        if exponent.fract() == 0.0 && exponent.abs() <= 64.0 {
            // Exact: a whole number of magnitude ≤ 64.
            Self::Int(exponent as i32)
        } else {
            Self::Real(exponent)
        }
    }

    fn of(self, x: f64) -> f64 {
        match self {
            Self::Int(k) => x.powi(k),
            Self::Real(e) => x.powf(e),
        }
    }
}

/// Smooth max `(Σ_j q_j^{δ/2})^{1/δ}` of the distances whose squares are `squares`, scaled by the
/// largest square so that no power overflows; 0 when every distance is 0.
fn smooth_max_of_squares(squares: impl Iterator<Item = f64> + Clone, delta: f64, half_delta: Power) -> f64 {
    let max_sq = squares.clone().fold(0.0_f64, f64::max);
    if max_sq <= 0.0 {
        return 0.0;
    }
    let sum: f64 = squares.map(|q| half_delta.of(q / max_sq)).sum();
    max_sq.sqrt() * sum.powf(1.0 / delta)
}

/// Smooth max `ϱ̃_δ = (Σ_j ϱ_j^δ)^{1/δ}` of `distances_m` (paper's Proposition, after eq. 13):
/// `≥ max_j ϱ_j`, `≤ N^{1/δ} max_j ϱ_j`, and `→ max_j ϱ_j` as `δ → ∞`. Negative entries count by
/// magnitude; 0 for an empty list. Evaluated scaled by the largest entry, so it never overflows.
///
/// ```
/// use stringnet_math::dominance::smooth_max_distance_m;
/// assert!((smooth_max_distance_m(&[3.0, 4.0], 2.0) - 5.0).abs() < 1e-12);
/// let d = [100.0, 150.0, 140.0];
/// assert!(smooth_max_distance_m(&d, 8.0) >= 150.0);
/// assert!((smooth_max_distance_m(&d, 400.0) - 150.0).abs() < 1.0);
/// ```
pub fn smooth_max_distance_m(distances_m: &[f64], delta: f64) -> f64 {
    // Scaled first so that squaring cannot overflow either.
    let scale = distances_m.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
    if scale <= 0.0 {
        return 0.0;
    }
    scale
        * smooth_max_of_squares(
            distances_m.iter().map(|d| (d / scale).powi(2)),
            delta,
            Power::new(0.5 * delta),
        )
}

/// The defenders seen from one ray `R û`: `R_Λj = r_dj · û` and the squared distance of `r_dj`
/// from the ray's line, so that `ϱ_j² = (R − R_Λj)² + perp_j²`.
#[derive(Debug, Clone)]
struct RayGeometry {
    along_m: Vec<f64>,
    perp_sq_m2: Vec<f64>,
    delta: f64,
    half_delta: Power,
    half_delta_minus_one: Power,
}

impl RayGeometry {
    fn new(direction: Vec3, defenders: &[Vec3], delta: f64) -> Self {
        let along_m: Vec<f64> = defenders.iter().map(|d| d.dot(direction)).collect();
        let perp_sq_m2 =
            defenders.iter().zip(&along_m).map(|(d, a)| (d.length_squared() - a * a).max(0.0)).collect();
        Self {
            along_m,
            perp_sq_m2,
            delta,
            half_delta: Power::new(0.5 * delta),
            half_delta_minus_one: Power::new(0.5 * delta - 1.0),
        }
    }

    fn squares(&self, r_m: f64) -> impl Iterator<Item = f64> + Clone + '_ {
        self.along_m.iter().zip(&self.perp_sq_m2).map(move |(a, p)| (r_m - a) * (r_m - a) + p)
    }

    /// `ϱ̃_δ(R)`.
    fn smooth_max_m(&self, r_m: f64) -> f64 {
        smooth_max_of_squares(self.squares(r_m), self.delta, self.half_delta)
    }

    /// `(ϱ̃_δ, dϱ̃_δ/dR, d²ϱ̃_δ/dR²)` at `R` (eqs. 17c, 17d corrected); the derivatives are 0 when
    /// every `ϱ_j` is 0.
    fn smooth_max_derivatives(&self, r_m: f64) -> (f64, f64, f64) {
        let rho = self.smooth_max_m(r_m);
        if rho <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let rho_sq = rho * rho;
        let (mut first, mut second) = (0.0, 0.0);
        for (q, a) in self.squares(r_m).zip(&self.along_m) {
            // w_j = (ϱ_j / ϱ̃)^{δ−2}; the sum over j of w_j ≤ ... is bounded since ϱ_j ≤ ϱ̃.
            let w = self.half_delta_minus_one.of(q / rho_sq);
            let x = r_m - a;
            first += w * x;
            let cos_sq = if q > 0.0 { x * x / q } else { 1.0 };
            second += w * (1.0 + (self.delta - 2.0) * cos_sq);
        }
        let d1 = first / rho;
        let d2 = second / rho + (1.0 - self.delta) * d1 * d1 / rho;
        (rho, d1, d2)
    }

    /// `R* = argmin_R ϱ̃_δ(R)`: the root of the increasing `G(R) = Σ_j ϱ_j^{δ−2}(R − R_Λj)` in
    /// `[min R_Λj, max R_Λj]`, by Newton steps kept inside a shrinking bracket (bisection otherwise).
    fn smooth_max_minimiser_m(&self) -> f64 {
        let lo0 = self.along_m.iter().copied().fold(f64::INFINITY, f64::min);
        let hi0 = self.along_m.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (mut lo, mut hi) = (lo0, hi0);
        let scale = 1.0 + lo0.abs().max(hi0.abs());
        let mut r = 0.5 * (lo + hi);
        for _ in 0..200 {
            if hi - lo <= 1e-12 * scale {
                break;
            }
            // G and G' share the positive scale factor 1/max_j ϱ_j^{δ−2}, so their ratio is exact.
            let max_sq = self.squares(r).fold(0.0_f64, f64::max).max(f64::MIN_POSITIVE);
            let (mut g, mut dg) = (0.0, 0.0);
            for (q, a) in self.squares(r).zip(&self.along_m) {
                let w = self.half_delta_minus_one.of(q / max_sq);
                let x = r - a;
                g += w * x;
                let cos_sq = if q > 0.0 { x * x / q } else { 1.0 };
                dg += w * (1.0 + (self.delta - 2.0) * cos_sq);
            }
            if g == 0.0 {
                return r;
            }
            if g > 0.0 {
                hi = r;
            } else {
                lo = r;
            }
            let newton = if dg > 0.0 { r - g / dg } else { f64::NAN };
            r = if newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
        }
        r
    }
}

/// Checks the direction (finite, non-zero; returned normalised) and the defenders (at least one,
/// all finite).
fn checked_inputs(direction: Vec3, defenders: &[Vec3]) -> Result<Vec3, ParamError> {
    let len = direction.length();
    if !(len.is_finite() && len > 0.0) {
        return Err(ParamError::new("direction", format!("{direction:?}"), "finite and non-zero"));
    }
    check_defenders(defenders)?;
    Ok(direction / len)
}

fn check_defenders(defenders: &[Vec3]) -> Result<(), ParamError> {
    if defenders.is_empty() {
        return Err(ParamError::new("defenders", "[] (0 defenders)", "at least 1 defender"));
    }
    if let Some(j) = defenders.iter().position(|d| !d.is_finite()) {
        return Err(ParamError::new(format!("defenders[{j}]"), format!("{:?}", defenders[j]), "finite"));
    }
    Ok(())
}

/// `(ϱ̃_δ, dϱ̃_δ/dR, d²ϱ̃_δ/dR²)` at centre distance `centre_m` on the ray along `direction`
/// (eqs. 17c and 17d, corrected as in docs/paper_map.md §2), for `defenders` relative to `P`.
///
/// `dϱ̃/dR = ϱ̃^{1−δ} Σ_j ϱ_j^{δ−2}(R − R_Λj)`,
/// `d²ϱ̃/dR² = ϱ̃^{1−δ} Σ_j ϱ_j^{δ−2}[(1 − δ)(R − R_Λj) ϱ̃⁻¹ dϱ̃/dR + 1 + (δ − 2)ϱ_j⁻²(R − R_Λj)²]`.
///
/// ```
/// use stringnet_math::{Vec3, dominance::smooth_max_distance_derivatives};
/// // One defender 30 m off the ray at R_Λ = 40 m: ϱ̃ = ϱ, minimum 30 m at R = 40 m, ϱ̃'' = 1/30.
/// let d = [Vec3::new(40.0, 30.0, 0.0)];
/// let (rho, d1, d2) = smooth_max_distance_derivatives(Vec3::X, &d, 8.0, 40.0).unwrap();
/// assert!((rho - 30.0).abs() < 1e-12 && d1.abs() < 1e-12 && (d2 - 1.0 / 30.0).abs() < 1e-12);
/// ```
pub fn smooth_max_distance_derivatives(
    direction: Vec3,
    defenders: &[Vec3],
    delta: f64,
    centre_m: f64,
) -> Result<(f64, f64, f64), ParamError> {
    let u = checked_inputs(direction, defenders)?;
    if !(delta.is_finite() && delta >= 2.0) {
        return Err(ParamError::new("delta", delta, "finite and >= 2"));
    }
    Ok(RayGeometry::new(u, defenders, delta).smooth_max_derivatives(centre_m))
}

/// `f(R) = ρ̄_ac + R + v̄_a (T̄_d(R) + ΔT_g)` \[m\] (eq. 15): the attackers' start distance along
/// `direction` at which a centre at distance `centre_m` from `P` gives the bound-based lead
/// exactly `ΔT_g`. `T̄_d(R) = T(ϱ̃_δ(R) + ρ_sn,p)` (eq. 14).
///
/// ```
/// use stringnet_math::{Vec3, dominance::*, time_optimal::rest_to_rest_time_s};
/// let p = DominanceParams::new(&DominanceConfig {
///     delta: 8.0, gathering_lead_s: 0.0, swarm_radius_m: 0.0, attacker_max_speed_mps: 1.0,
///     defender_planning_accel_mps2: 21.02, drag_coeff: 0.2, min_centre_distance_m: 0.0,
///     plane_radius_m: 0.0, tolerance_m: 0.1,
/// }).unwrap();
/// // One defender at P, centre 10 m out: f = 10 + T(10) = 10 + 1.523.
/// let f = f_of_r(Vec3::Z, &[Vec3::ZERO], &p, 10.0).unwrap();
/// assert!((f - 11.523).abs() < 1e-3);
/// ```
pub fn f_of_r(
    direction: Vec3,
    defenders: &[Vec3],
    params: &DominanceParams,
    centre_m: f64,
) -> Result<f64, ParamError> {
    let u = checked_inputs(direction, defenders)?;
    let ray = RayGeometry::new(u, defenders, params.config.delta);
    Ok(f_on_ray(&ray, params, centre_m))
}

fn f_on_ray(ray: &RayGeometry, params: &DominanceParams, centre_m: f64) -> f64 {
    let c = &params.config;
    let bound_m = ray.smooth_max_m(centre_m) + c.plane_radius_m;
    params.offset_m() + centre_m + c.attacker_max_speed_mps * params.time_s(bound_m)
}

/// The estimated boundary along one direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatedBoundary {
    /// `R̲_ac = min_{R > ρ_p} f(R)` \[m\] (eq. 16): attackers starting at least this far from `P`
    /// along the direction are in `Dom_est`.
    pub boundary_m: f64,
    /// The minimising centre distance `R` \[m\] (`ρ_p` when the infimum is at the open end).
    pub centre_m: f64,
    /// `R* = argmin ϱ̃_δ` \[m\], the point of Lemma 2.
    pub smooth_max_minimiser_m: f64,
    /// Number of evaluations of `f` (1 or 2 in the common case that `f` increases on `(ρ_p, ∞)`;
    /// at most 400).
    pub evaluations: usize,
}

/// `∂Dom_est` along `direction` (eq. 16) for `defenders` relative to `P`. See the module docs for
/// the method; the minimum is certified to `1e-10 m + 1e-13 R̲_ac` in `f`.
///
/// ```
/// use stringnet_math::{Vec3, dominance::*, time_optimal::rest_to_rest_time_s};
/// let p = DominanceParams::new(&DominanceConfig {
///     delta: 8.0, gathering_lead_s: 16.0, swarm_radius_m: 45.0, attacker_max_speed_mps: 6.0,
///     defender_planning_accel_mps2: 16.8, drag_coeff: 0.2, min_centre_distance_m: 40.0,
///     plane_radius_m: 0.0, tolerance_m: 0.1,
/// }).unwrap();
/// // A single defender at P: f increases, so the infimum is at R = ρ_p.
/// let b = estimated_boundary(Vec3::X, &[Vec3::ZERO], &p).unwrap();
/// let expected = 45.0 + 40.0 + 6.0 * (rest_to_rest_time_s(40.0, 16.8, 0.2) + 16.0);
/// assert!((b.boundary_m - expected).abs() < 1e-9 && b.centre_m == 40.0);
/// ```
pub fn estimated_boundary(
    direction: Vec3,
    defenders: &[Vec3],
    params: &DominanceParams,
) -> Result<EstimatedBoundary, ParamError> {
    let u = checked_inputs(direction, defenders)?;
    Ok(estimate_on_ray(&RayGeometry::new(u, defenders, params.config.delta), params))
}

/// [`estimated_boundary`]'s `boundary_m` alone \[m\].
pub fn estimated_boundary_m(
    direction: Vec3,
    defenders: &[Vec3],
    params: &DominanceParams,
) -> Result<f64, ParamError> {
    estimated_boundary(direction, defenders, params).map(|b| b.boundary_m)
}

fn estimate_on_ray(ray: &RayGeometry, params: &DominanceParams) -> EstimatedBoundary {
    let c = &params.config;
    let rho_p = c.min_centre_distance_m;
    let r_star = ray.smooth_max_minimiser_m();
    if r_star <= rho_p {
        // f increases on [R*, ∞) ⊇ (ρ_p, ∞).
        let boundary_m = f_on_ray(ray, params, rho_p);
        return EstimatedBoundary {
            boundary_m,
            centre_m: rho_p,
            smooth_max_minimiser_m: r_star,
            evaluations: 1,
        };
    }
    let ((centre_m, boundary_m), evaluations) = minimise_f_below_r_star(ray, params, rho_p, r_star);
    EstimatedBoundary { boundary_m, centre_m, smooth_max_minimiser_m: r_star, evaluations }
}

/// `(R, f, ϱ̃, ϱ̃')` at one point of `[ρ_p, R*]`.
#[derive(Debug, Clone, Copy)]
struct FPoint {
    r_m: f64,
    f_m: f64,
    rho_m: f64,
    slope: f64,
}

/// An interval of the estimate's branch and bound, least lower bound first in the heap.
#[derive(Debug, Clone, Copy)]
struct FInterval {
    lower_m: f64,
    a: FPoint,
    b: FPoint,
}

impl PartialEq for FInterval {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for FInterval {}

impl PartialOrd for FInterval {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for FInterval {
    fn cmp(&self, other: &Self) -> Ordering {
        other.lower_m.total_cmp(&self.lower_m).then_with(|| other.a.r_m.total_cmp(&self.a.r_m))
    }
}

/// Most evaluations of `f` the estimate's branch and bound may spend on one direction.
const MAX_F_EVALUATIONS: usize = 400;

/// `min f` on `[ρ_p, R*]` (with `R* > ρ_p`) by a certified branch and bound: returns the best
/// `(R, f(R))` found and the number of evaluations. On `[a, b]` there, `ϱ̃` decreases, `ϱ̃'`
/// increases to 0 and `T'` decreases, so `f' = 1 + v̄_a T'(ϱ̃ + ρ_sn,p) ϱ̃'` lies in `[L, U]` with
/// `L = 1 + v̄_a T'(ϱ̃(b) + ρ_sn,p) ϱ̃'(a)` and `U = 1 + v̄_a T'(ϱ̃(a) + ρ_sn,p) ϱ̃'(b)`; then
/// `f ≥ max(f(a) + L (R − a), f(b) − U (b − R))` on `[a, b]`. The interval of least bound is split
/// at its midpoint until the best value is within `1e-10 m + 1e-13 f` of every bound.
fn minimise_f_below_r_star(
    ray: &RayGeometry,
    params: &DominanceParams,
    rho_p: f64,
    r_star: f64,
) -> ((f64, f64), usize) {
    let c = &params.config;
    let speed = c.attacker_max_speed_mps;
    let at = |r_m: f64, derivative: bool| {
        let (rho_m, slope) = if derivative {
            let (rho, d1, _) = ray.smooth_max_derivatives(r_m);
            (rho, d1)
        } else {
            (ray.smooth_max_m(r_m), 0.0)
        };
        let f_m = params.offset_m() + r_m + speed * params.time_s(rho_m + c.plane_radius_m);
        FPoint { r_m, f_m, rho_m, slope }
    };
    let t_prime = |bound_m: f64| {
        rest_to_rest_time_first_derivative(bound_m, c.defender_planning_accel_mps2, c.drag_coeff)
    };
    let lower = |a: FPoint, b: FPoint| {
        let w = b.r_m - a.r_m;
        // T'(0) = ∞ (all defenders at one point on the ray, no plane): a side without a bound.
        let l = 1.0 + speed * t_prime(b.rho_m + c.plane_radius_m) * a.slope;
        let u = 1.0 + speed * t_prime(a.rho_m + c.plane_radius_m) * b.slope;
        let (l, u) =
            (if l.is_nan() { f64::NEG_INFINITY } else { l }, if u.is_nan() { f64::INFINITY } else { u });
        if l >= 0.0 {
            a.f_m
        } else if u <= 0.0 {
            b.f_m
        } else if !l.is_finite() || !u.is_finite() {
            let from_a = if l.is_finite() { a.f_m + l * w } else { f64::NEG_INFINITY };
            let from_b = if u.is_finite() { b.f_m - u * w } else { f64::NEG_INFINITY };
            from_a.max(from_b).min(a.f_m).min(b.f_m)
        } else {
            // The two lines meet at a + x.
            let x = ((a.f_m - b.f_m + u * w) / (u - l)).clamp(0.0, w);
            (a.f_m + l * x).min(a.f_m).min(b.f_m)
        }
    };
    let (lo, hi) = (at(rho_p, true), at(r_star, false));
    let mut best = if hi.f_m < lo.f_m { hi } else { lo };
    let mut evaluations = 2;
    let tol = |f: f64| 1e-10 + 1e-13 * f.abs();
    let mut heap = BinaryHeap::from([FInterval { lower_m: lower(lo, hi), a: lo, b: hi }]);
    while let Some(iv) = heap.pop() {
        if iv.lower_m >= best.f_m - tol(best.f_m) || evaluations >= MAX_F_EVALUATIONS {
            break;
        }
        let m = at(0.5 * (iv.a.r_m + iv.b.r_m), true);
        evaluations += 1;
        if m.f_m < best.f_m {
            best = m;
        }
        for (a, b) in [(iv.a, m), (m, iv.b)] {
            let child = FInterval { lower_m: lower(a, b), a, b };
            if child.lower_m < best.f_m - tol(best.f_m) && b.r_m - a.r_m > 1e-12 * (1.0 + b.r_m.abs()) {
                heap.push(child);
            }
        }
    }
    ((best.r_m, best.f_m), evaluations)
}

/// The exact boundary along one direction, with its certificate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrueBoundary {
    /// The boundary reported \[m\]: `f_true` at a witness centre, so attackers starting this far out
    /// are in `Dom`; `r_true ≤ boundary_m ≤ lower_bound_m + tolerance_m` when `certified`.
    pub boundary_m: f64,
    /// A certified lower bound on `r_true` \[m\]: no start distance below it is in `Dom`.
    pub lower_bound_m: f64,
    /// The witness centre distance `R` from `P` \[m\].
    pub centre_m: f64,
    /// The defenders' exact time `T_d` to the formation at the witness centre \[s\].
    pub defenders_time_s: f64,
    /// Number of bottleneck assignments solved.
    pub evaluations: usize,
    /// Whether `boundary_m − lower_bound_m ≤ tolerance_m` was reached (else the evaluation cap,
    /// 4000, stopped the search).
    pub certified: bool,
}

/// Evaluates `D(R)`, the bottleneck max distance from the defenders to the plane's slots centred
/// at `R û`, reusing its matrix and workspace.
struct BottleneckOnRay<'a> {
    direction: Vec3,
    defenders: &'a [Vec3],
    slot_offsets_m: Vec<Vec3>,
    cost: CostMatrix,
    workspace: AssignmentWorkspace,
    evaluations: usize,
}

impl<'a> BottleneckOnRay<'a> {
    /// Needs `defenders.len() ≤ plane_slots_in_body.len()` and finite inputs (checked by the
    /// caller; the error is kept for completeness).
    fn new(direction: Vec3, defenders: &'a [Vec3], plane_slots_in_body: &[Vec3]) -> Result<Self, ParamError> {
        // The gathering planner's attitude: body +z at the attackers, here along the ray.
        let world_from_body =
            facing_attackers_world_from_body(Vec3::ZERO, direction).unwrap_or(Quat::IDENTITY);
        let (n, m) = (defenders.len(), plane_slots_in_body.len());
        let cost = CostMatrix::from_fn(n, m, |_, _| 0.0)
            .map_err(|e| ParamError::new("plane_slots_in_body", format!("{m} slots"), e.to_string()))?;
        Ok(Self {
            direction,
            defenders,
            slot_offsets_m: plane_slots_in_body.iter().map(|s| world_from_body * *s).collect(),
            cost,
            workspace: AssignmentWorkspace::new(),
            evaluations: 0,
        })
    }

    /// `D(R)` \[m\]; `+∞` if no assignment exists (cannot happen with finite inputs).
    fn distance_m(&mut self, centre_m: f64) -> f64 {
        self.evaluations += 1;
        let centre = self.direction * centre_m;
        let (defenders, offsets) = (self.defenders, &self.slot_offsets_m);
        // Bottleneck of the squared distances (same minimiser, no square roots), as the planner does.
        let filled = self.cost.refill(defenders.len(), offsets.len(), |j, l| {
            (defenders[j] - centre - offsets[l]).length_squared()
        });
        match filled {
            Ok(()) => self.workspace.bottleneck_value(&self.cost).map_or(f64::INFINITY, f64::sqrt),
            Err(_) => f64::INFINITY,
        }
    }
}

/// An interval of the branch and bound, ordered by its lower bound (least first in the heap).
#[derive(Debug, Clone, Copy)]
struct Interval {
    lower_m: f64,
    a_m: f64,
    b_m: f64,
    dist_a_m: f64,
    dist_b_m: f64,
}

impl PartialEq for Interval {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Interval {}

impl PartialOrd for Interval {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Interval {
    fn cmp(&self, other: &Self) -> Ordering {
        // Reversed: BinaryHeap is a max-heap. Ties by position keep the order deterministic.
        other.lower_m.total_cmp(&self.lower_m).then_with(|| other.a_m.total_cmp(&self.a_m))
    }
}

/// `∂Dom` along `direction` (the Definition of `Dom`, exact `T_d`), for `defenders` relative to
/// `P` and the planar formation's slots `plane_slots_in_body` (at least as many as defenders, all
/// within `plane_radius_m` of the centre; body `+z` faces the attackers, with the gathering
/// planner's attitude [`facing_attackers_world_from_body`]). Method and certificate: see the
/// module docs.
///
/// ```
/// use stringnet_math::{Vec3, dominance::*};
/// let p = DominanceParams::new(&DominanceConfig {
///     delta: 8.0, gathering_lead_s: 16.0, swarm_radius_m: 45.0, attacker_max_speed_mps: 6.0,
///     defender_planning_accel_mps2: 16.8, drag_coeff: 0.2, min_centre_distance_m: 40.0,
///     plane_radius_m: 30.0, tolerance_m: 0.1,
/// }).unwrap();
/// let defenders = [Vec3::new(50.0, 0.0, 0.0), Vec3::new(-50.0, 0.0, 0.0)];
/// let slots = [Vec3::new(30.0, 0.0, 0.0), Vec3::new(-30.0, 0.0, 0.0)];
/// let t = true_boundary(Vec3::Y, &defenders, &slots, &p).unwrap();
/// let e = estimated_boundary(Vec3::Y, &defenders, &p).unwrap();
/// assert!(t.certified && t.boundary_m <= e.boundary_m); // Theorem 3
/// ```
pub fn true_boundary(
    direction: Vec3,
    defenders: &[Vec3],
    plane_slots_in_body: &[Vec3],
    params: &DominanceParams,
) -> Result<TrueBoundary, ParamError> {
    let u = checked_inputs(direction, defenders)?;
    check_slots(defenders, plane_slots_in_body, params)?;
    Ok(search_on_ray(BottleneckOnRay::new(u, defenders, plane_slots_in_body)?, params))
}

/// [`true_boundary`]'s `boundary_m` alone \[m\].
pub fn true_boundary_m(
    direction: Vec3,
    defenders: &[Vec3],
    plane_slots_in_body: &[Vec3],
    params: &DominanceParams,
) -> Result<f64, ParamError> {
    true_boundary(direction, defenders, plane_slots_in_body, params).map(|b| b.boundary_m)
}

fn check_slots(defenders: &[Vec3], slots: &[Vec3], params: &DominanceParams) -> Result<(), ParamError> {
    if slots.len() < defenders.len() {
        return Err(ParamError::new(
            "plane_slots_in_body",
            format!("{} slots", slots.len()),
            format!("at least as many as the {} defenders", defenders.len()),
        ));
    }
    let radius = params.config.plane_radius_m;
    if let Some(l) =
        slots.iter().position(|s| !(s.is_finite() && s.length() <= radius * (1.0 + 1e-12) + 1e-12))
    {
        return Err(ParamError::new(
            format!("plane_slots_in_body[{l}]"),
            format!("{:?}", slots[l]),
            format!("finite and within plane_radius_m = {radius} of the centre"),
        ));
    }
    Ok(())
}

/// Most bottleneck assignments one direction may spend before reporting an uncertified result.
const MAX_EVALUATIONS: usize = 4000;

fn search_on_ray(mut d: BottleneckOnRay<'_>, params: &DominanceParams) -> TrueBoundary {
    let c = &params.config;
    let (offset, speed, tol) = (params.offset_m(), c.attacker_max_speed_mps, c.tolerance_m);
    let value = |r: f64, dist: f64| offset + r + speed * params.time_s(dist);
    // Lower envelope of f_true on [a, b] from the cones D(a) − (R − a), D(b) − (b − R) (D is
    // 1-Lipschitz); on each piece it is concave in R, so its minimum is at a breakpoint.
    let lower = |a: f64, da: f64, b: f64, db: f64| {
        let w = b - a;
        let at_a = a + speed * params.time_s(da);
        let inner = if da + db >= w {
            let r_x = (a + 0.5 * (da - db + w)).clamp(a, b);
            r_x + speed * params.time_s(0.5 * (da + db - w))
        } else {
            a + da + speed * params.time_s(0.0)
        };
        offset + at_a.min(inner)
    };

    let lo = c.min_centre_distance_m;
    let d_lo = d.distance_m(lo);
    let mut best = (lo, value(lo, d_lo), d_lo);
    // Beyond R_hi, f_true(R) > offset + R > best.
    let hi = best.1 - offset;
    // The one cone D(ρ_p) − (R − ρ_p) bounds f_true on all of [ρ_p, ∞) by
    // offset + min(ρ_p + v̄_a T(D(ρ_p)), ρ_p + D(ρ_p)) (concave, then linear): when the defenders'
    // mean speed D/T(D) reaches v̄_a, the centre at ρ_p is certified best with one assignment.
    let least_overall = offset + lo + d_lo.min(speed * params.time_s(d_lo));
    let mut least_pruned = f64::INFINITY;
    let mut heap = BinaryHeap::new();
    if least_overall >= best.1 - tol {
        least_pruned = least_overall;
    } else if hi > lo {
        let d_hi = d.distance_m(hi);
        if value(hi, d_hi) < best.1 {
            best = (hi, value(hi, d_hi), d_hi);
        }
        heap.push(Interval {
            lower_m: lower(lo, d_lo, hi, d_hi),
            a_m: lo,
            b_m: hi,
            dist_a_m: d_lo,
            dist_b_m: d_hi,
        });
    }
    let mut certified = true;
    while let Some(iv) = heap.pop() {
        if iv.lower_m >= best.1 - tol {
            least_pruned = least_pruned.min(iv.lower_m);
            break;
        }
        if d.evaluations >= MAX_EVALUATIONS {
            least_pruned = least_pruned.min(iv.lower_m);
            certified = false;
            break;
        }
        let m = 0.5 * (iv.a_m + iv.b_m);
        let d_m = d.distance_m(m);
        let f_m = value(m, d_m);
        if f_m < best.1 {
            best = (m, f_m, d_m);
        }
        for child in [
            Interval {
                lower_m: lower(iv.a_m, iv.dist_a_m, m, d_m),
                a_m: iv.a_m,
                b_m: m,
                dist_a_m: iv.dist_a_m,
                dist_b_m: d_m,
            },
            Interval {
                lower_m: lower(m, d_m, iv.b_m, iv.dist_b_m),
                a_m: m,
                b_m: iv.b_m,
                dist_a_m: d_m,
                dist_b_m: iv.dist_b_m,
            },
        ] {
            if child.lower_m >= best.1 - tol {
                least_pruned = least_pruned.min(child.lower_m);
            } else {
                heap.push(child);
            }
        }
    }
    let lower_bound_m = least_pruned.min(best.1);
    TrueBoundary {
        boundary_m: best.1,
        lower_bound_m,
        centre_m: best.0,
        defenders_time_s: params.time_s(best.2),
        evaluations: d.evaluations,
        certified: certified && best.1 - lower_bound_m <= tol * (1.0 + 1e-12),
    }
}

/// `count` near-uniform unit directions (a Fibonacci sphere: `z_i = 1 − (2i + 1)/count`, azimuth
/// `i` times the golden angle). Deterministic; `count = 1` gives `+x`. Error naming `directions`
/// when `count = 0`.
///
/// ```
/// use stringnet_math::dominance::fibonacci_directions;
/// let d = fibonacci_directions(100).unwrap();
/// assert_eq!(d.len(), 100);
/// assert!(d.iter().all(|u| (u.length() - 1.0).abs() < 1e-12));
/// assert!(fibonacci_directions(0).is_err());
/// ```
pub fn fibonacci_directions(count: usize) -> Result<Vec<Vec3>, ParamError> {
    if count == 0 {
        return Err(ParamError::new("directions", 0, "at least 1"));
    }
    let golden_angle = std::f64::consts::PI * (3.0 - 5.0_f64.sqrt());
    Ok((0..count)
        .map(|i| {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / count as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden_angle * i as f64;
            Vec3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect())
}

/// `(theta, phi)` \[rad\] of a direction: polar angle from `+z` in `[0, π]` and azimuth
/// `atan2(y, x)` in `(−π, π]`. `(0, 0)` for the zero vector.
///
/// ```
/// use stringnet_math::{Vec3, dominance::direction_angles_rad};
/// let (theta, phi) = direction_angles_rad(Vec3::new(0.0, 1.0, 0.0));
/// assert!((theta - std::f64::consts::FRAC_PI_2).abs() < 1e-12 && (phi - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
/// ```
pub fn direction_angles_rad(direction: Vec3) -> (f64, f64) {
    let len = direction.length();
    if len.is_nan() || len <= 0.0 {
        return (0.0, 0.0);
    }
    let theta = (direction.z / len).clamp(-1.0, 1.0).acos();
    (theta, direction.y.atan2(direction.x))
}

/// [`estimated_boundary`] for each of `directions`, in order (in parallel; the result does not
/// depend on the number of threads).
pub fn estimated_boundaries(
    directions: &[Vec3],
    defenders: &[Vec3],
    params: &DominanceParams,
) -> Result<Vec<EstimatedBoundary>, ParamError> {
    check_defenders(defenders)?;
    directions.par_iter().map(|&u| estimated_boundary(u, defenders, params)).collect()
}

/// [`true_boundary`] for each of `directions`, in order (in parallel; the result does not depend
/// on the number of threads).
pub fn true_boundaries(
    directions: &[Vec3],
    defenders: &[Vec3],
    plane_slots_in_body: &[Vec3],
    params: &DominanceParams,
) -> Result<Vec<TrueBoundary>, ParamError> {
    check_defenders(defenders)?;
    check_slots(defenders, plane_slots_in_body, params)?;
    directions.par_iter().map(|&u| true_boundary(u, defenders, plane_slots_in_body, params)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::time_optimal::rest_to_rest_time_second_derivative;
    use proptest::prelude::*;

    fn config(plane_radius_m: f64) -> DominanceConfig {
        DominanceConfig {
            delta: 8.0,
            gathering_lead_s: 16.0,
            swarm_radius_m: 45.0,
            attacker_max_speed_mps: 6.0,
            defender_planning_accel_mps2: 0.8 * 21.0,
            drag_coeff: 0.2,
            min_centre_distance_m: 40.0,
            plane_radius_m,
            tolerance_m: 0.1,
        }
    }

    fn params(plane_radius_m: f64) -> DominanceParams {
        DominanceParams::new(&config(plane_radius_m)).unwrap()
    }

    /// The default scenario's 5 × 4 grid, relative to P at the origin.
    fn default_defenders() -> Vec<Vec3> {
        let mut d = Vec::new();
        for x in [45.0, 60.0, 75.0, 90.0, 105.0] {
            for y in [-22.5, -7.5, 7.5, 22.5] {
                d.push(Vec3::new(x, y, 20.0));
            }
        }
        d
    }

    /// `n` slots on a ring of radius `r` in the body x–y plane.
    fn ring(n: usize, r: f64) -> Vec<Vec3> {
        (0..n)
            .map(|l| {
                let a = std::f64::consts::TAU * l as f64 / n as f64;
                Vec3::new(r * a.cos(), r * a.sin(), 0.0)
            })
            .collect()
    }

    fn unit_vector() -> impl Strategy<Value = Vec3> {
        (-1.0..1.0f64, -std::f64::consts::PI..std::f64::consts::PI).prop_map(|(z, phi)| {
            let r = (1.0 - z * z).sqrt();
            Vec3::new(r * phi.cos(), r * phi.sin(), z)
        })
    }

    fn layout(n: std::ops::RangeInclusive<usize>) -> impl Strategy<Value = Vec<Vec3>> {
        proptest::collection::vec((-300.0..300.0f64, -300.0..300.0f64, -300.0..300.0f64), n)
            .prop_map(|v| v.into_iter().map(|(x, y, z)| Vec3::new(x, y, z)).collect())
    }

    /// Random slots in the disk of radius `r` (body x–y plane), as many as `n`.
    fn disk_slots(n: usize, r: f64, seed: u64) -> Vec<Vec3> {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                let (a, s): (f64, f64) = (rng.random_range(0.0..std::f64::consts::TAU), rng.random());
                Vec3::new(r * s.sqrt() * a.cos(), r * s.sqrt() * a.sin(), 0.0)
            })
            .collect()
    }

    #[test]
    fn proposition_smooth_max_brackets_the_max() {
        let d = [10.0, 80.0, 79.0, 3.0, 50.0];
        for delta in [2.0, 3.5, 8.0, 40.0, 1000.0] {
            let s = smooth_max_distance_m(&d, delta);
            assert!(s >= 80.0 && s <= 80.0 * 5f64.powf(1.0 / delta) * (1.0 + 1e-12), "δ = {delta}: {s}");
        }
        assert!((smooth_max_distance_m(&d, 5000.0) - 80.0).abs() < 0.05);
        assert_eq!(smooth_max_distance_m(&[], 8.0), 0.0);
        assert_eq!(smooth_max_distance_m(&[0.0, 0.0], 8.0), 0.0);
        // No overflow for large distances and exponents.
        assert!((smooth_max_distance_m(&[1e200, 1e200], 8.0) / 1e200 - 2f64.powf(0.125)).abs() < 1e-12);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Eqs. 17c and 17d (corrected) against central differences of ϱ̃_δ.
        #[test]
        fn eq17cd_derivatives_match_finite_differences(
            defenders in layout(1..=25), u in unit_vector(), r in 0.0..400.0f64, delta in 2.0..12.0f64,
        ) {
            let ray = RayGeometry::new(u, &defenders, delta);
            let (rho, d1, d2) = ray.smooth_max_derivatives(r);
            prop_assume!(rho > 1.0);
            let h = 1e-4 * rho;
            let (fp, fm) = (ray.smooth_max_m(r + h), ray.smooth_max_m(r - h));
            let fd1 = (fp - fm) / (2.0 * h);
            let fd2 = (fp - 2.0 * rho + fm) / (h * h);
            prop_assert!((d1 - fd1).abs() < 1e-6, "ϱ̃' = {d1} vs {fd1}");
            prop_assert!((d2 - fd2).abs() < 1e-4 * (1.0 + d2.abs()) + 1e-6, "ϱ̃'' = {d2} vs {fd2}");
            // ℓ_δ of 1-Lipschitz functions: |ϱ̃'| ≤ N^{1/δ}.
            prop_assert!(d1.abs() <= (defenders.len() as f64).powf(1.0 / delta) + 1e-9);
        }

        /// Lemma 2: at R* = argmin ϱ̃_δ, f'' = v̄_a (T'' ϱ̃'² + T' ϱ̃'') > 0 (eq. 17 corrected), and
        /// f is convex on a neighbourhood of R* (positive second differences).
        #[test]
        fn lemma2_f_locally_convex_at_smooth_max_minimiser(
            defenders in layout(2..=25), u in unit_vector(), delta in 2.0..16.0f64, plane in 0.0..80.0f64,
        ) {
            let mut c = config(plane);
            c.delta = delta;
            let p = DominanceParams::new(&c).unwrap();
            let ray = RayGeometry::new(u, &defenders, delta);
            let r_star = ray.smooth_max_minimiser_m();
            let (rho, d1, d2) = ray.smooth_max_derivatives(r_star);
            prop_assert!(d1.abs() < 1e-9 * (1.0 + d2.abs() * rho), "ϱ̃'(R*) = {d1}");
            prop_assert!(d2 > 0.0);
            let bound = rho + plane;
            let (ua, cd) = (c.defender_planning_accel_mps2, c.drag_coeff);
            let f2 = c.attacker_max_speed_mps
                * (rest_to_rest_time_second_derivative(bound, ua, cd) * d1 * d1
                    + rest_to_rest_time_first_derivative(bound, ua, cd) * d2);
            prop_assert!(f2 > 0.0, "f''(R*) = {f2}");
            let h = 1e-3 * rho;
            for x in [r_star - 0.5 * h, r_star, r_star + 0.5 * h] {
                let second = f_on_ray(&ray, &p, x - h) - 2.0 * f_on_ray(&ray, &p, x) + f_on_ray(&ray, &p, x + h);
                prop_assert!(second > -1e-10, "second difference {second} at R = {x}, R* = {r_star}");
            }
        }

        /// Eq. 16 against brute force: the minimum of f over a fine grid of R ∈ [ρ_p, R_hi].
        #[test]
        fn eq16_minimum_matches_brute_force_grid(
            defenders in layout(1..=25), u in unit_vector(), delta in 2.0..16.0f64, plane in 10.0..80.0f64,
            attacker_speed in 1.0..30.0f64,
        ) {
            let mut c = config(plane);
            c.delta = delta;
            c.attacker_max_speed_mps = attacker_speed;
            let p = DominanceParams::new(&c).unwrap();
            let e = estimated_boundary(u, &defenders, &p).unwrap();
            let ray = RayGeometry::new(u, &defenders, delta);
            let lo = c.min_centre_distance_m;
            let hi = f_on_ray(&ray, &p, lo) - p.offset_m();
            let n = 20_000;
            let h = (hi - lo) / n as f64;
            let grid_min = (0..=n).map(|i| f_on_ray(&ray, &p, lo + h * i as f64)).fold(f64::INFINITY, f64::min);
            prop_assert!(e.boundary_m <= grid_min + 1e-9, "estimate {} above grid min {grid_min}", e.boundary_m);
            // |f'| ≤ 1 + v̄_a T'(ρ_pl) N^{1/δ}: the grid is within slope·h of the true minimum.
            let slope = 1.0 + c.attacker_max_speed_mps
                * rest_to_rest_time_first_derivative(plane, c.defender_planning_accel_mps2, c.drag_coeff)
                * (defenders.len() as f64).powf(1.0 / delta);
            prop_assert!(e.boundary_m >= grid_min - slope * h - 1e-9, "estimate {} far below grid {grid_min}", e.boundary_m);
            prop_assert!((f_on_ray(&ray, &p, e.centre_m) - e.boundary_m).abs() < 1e-9);
            prop_assert!(e.centre_m >= lo);
        }

        /// Theorem 3: Dom_est ⊆ Dom, i.e. r_true ≤ R̲_ac, on random layouts of 5–25 defenders,
        /// random directions and random plane slots within the plane radius, for the paper's
        /// range of centres (`R_0 = ρ_p`) and the planner's (`R_0` = its keep-out).
        #[test]
        fn theorem3_estimate_inside_true_region(
            defenders in layout(5..=25), u in unit_vector(), plane in 5.0..80.0f64, seed in 0u64..1000,
            delta in 2.0..16.0f64, attacker_speed in 1.0..30.0f64, planner in any::<bool>(),
        ) {
            // Attackers faster than the defenders too: then the best centre is often inside the
            // range rather than at R = ρ_p, and the search has work to do.
            let mut c = config(plane);
            c.delta = delta;
            c.attacker_max_speed_mps = attacker_speed;
            if planner {
                c.min_centre_distance_m = crate::gathering::gathering_keep_out_m(40.0, plane, 10.0);
            }
            let p = DominanceParams::new(&c).unwrap();
            let slots = disk_slots(defenders.len(), plane, seed);
            let t = true_boundary(u, &defenders, &slots, &p).unwrap();
            let e = estimated_boundary(u, &defenders, &p).unwrap();
            prop_assert!(t.certified, "{t:?}");
            prop_assert!(t.lower_bound_m <= t.boundary_m && t.boundary_m - t.lower_bound_m <= c.tolerance_m * 1.000_001);
            // The certified lower bound on r_true never exceeds the estimate (exact Theorem 3),
            // and the reported boundary exceeds it by at most the tolerance.
            prop_assert!(t.lower_bound_m <= e.boundary_m + 1e-9, "true ≥ {} > est {}", t.lower_bound_m, e.boundary_m);
            prop_assert!(t.boundary_m <= e.boundary_m + c.tolerance_m, "true {} > est {}", t.boundary_m, e.boundary_m);
            prop_assert!(t.centre_m >= c.min_centre_distance_m && e.centre_m >= c.min_centre_distance_m);
        }
    }

    /// The branch and bound against brute force over a fine grid of centres.
    #[test]
    fn true_search_matches_brute_force_grid() {
        let slots = ring(20, 50.0);
        let mut interior = 0;
        let near = default_defenders();
        // The same grid 250 m farther out along +x: centres farther out then save the defenders time.
        let far: Vec<Vec3> = near.iter().map(|d| *d + Vec3::new(250.0, 0.0, 0.0)).collect();
        let dirs = fibonacci_directions(12)
            .unwrap()
            .into_iter()
            .chain([Vec3::X, Vec3::new(1.0, 0.3, 0.1).normalize()]);
        for (k, (u, defenders)) in dirs.flat_map(|u| [(u, &near), (u, &far)]).enumerate() {
            // Attackers slower than the planning speed v̄_d = 9.17 m/s (the best centre is then at
            // R = ρ_p) and faster (it moves out along the ray).
            let mut c = config(50.0);
            c.attacker_max_speed_mps = [6.0, 15.0, 25.0][(k / 2) % 3];
            let p = DominanceParams::new(&c).unwrap();
            let t = true_boundary(u, defenders, &slots, &p).unwrap();
            let mut d = BottleneckOnRay::new(u, defenders, &slots).unwrap();
            let lo = 40.0;
            let hi = t.boundary_m - p.offset_m();
            let n = 4000;
            let h = (hi - lo) / n as f64;
            let grid_min = (0..=n)
                .map(|i| {
                    let r = lo + h * i as f64;
                    p.offset_m() + r + c.attacker_max_speed_mps * p.time_s(d.distance_m(r))
                })
                .fold(f64::INFINITY, f64::min);
            assert!(t.certified);
            assert!(t.lower_bound_m <= grid_min + 1e-9, "k {k} u {u:?} {t:?} vs grid {grid_min}");
            assert!(t.boundary_m <= grid_min + p.config.tolerance_m, "{t:?} vs grid {grid_min}");
            let e = estimated_boundary(u, defenders, &p).unwrap();
            assert!(t.boundary_m <= e.boundary_m + 1e-9);
            interior += usize::from(t.centre_m > lo + 1.0);
        }
        assert!(interior >= 2, "only {interior} searches left R = ρ_p");
    }

    /// Eq. 16 where `f` has two local minima (no plane radius, one defender 1 m off the ray at
    /// 50–55 m, attackers a little slower than the defenders): `f` rises from `ρ_p`, falls near
    /// `R*` and rises again, and the interior minimum is the lower one. A scan of 9 points followed
    /// by a local refinement next to the best one reported `f(ρ_p)` here, 0.05–0.13 m too far out.
    #[test]
    fn eq16_global_minimum_when_f_is_bimodal() {
        for (along_m, off_m, speed) in [(50.0, 1.0, 8.0), (55.0, 1.0, 8.4), (50.0, 0.5, 7.3)] {
            let mut c = config(0.0);
            c.attacker_max_speed_mps = speed;
            let p = DominanceParams::new(&c).unwrap();
            let d = [Vec3::new(along_m, off_m, 0.0)];
            let e = estimated_boundary(Vec3::X, &d, &p).unwrap();
            let ray = RayGeometry::new(Vec3::X, &d, c.delta);
            let n = 100_000;
            let h = (along_m - 40.0) / n as f64;
            let f_lo = f_on_ray(&ray, &p, 40.0);
            let grid_min =
                (0..=n).map(|i| f_on_ray(&ray, &p, 40.0 + h * i as f64)).fold(f64::INFINITY, f64::min);
            assert!(grid_min < f_lo - 0.03, "not bimodal: {grid_min} vs f(ρ_p) = {f_lo}");
            assert!(e.boundary_m <= grid_min + 1e-9, "{e:?} vs grid {grid_min}");
            assert!(e.boundary_m >= grid_min - 1e-3 && e.centre_m > along_m - 1.5, "{e:?}");
            assert!(e.evaluations < MAX_F_EVALUATIONS, "{e:?}");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// Eq. 16 against a fine grid where `f` is least regular: 1–4 defenders within 5 m of the
        /// ray, plane radius 0–5 m (so `T'` varies fast), attackers slower or faster.
        #[test]
        fn eq16_minimum_matches_grid_near_the_ray(
            pts in proptest::collection::vec((40.0..200.0f64, -5.0..5.0f64, -5.0..5.0f64), 1..=4),
            plane in 0.0..5.0f64, speed in 1.0..30.0f64, delta in 2.0..16.0f64,
        ) {
            let defenders: Vec<Vec3> = pts.iter().map(|&(x, y, z)| Vec3::new(x, y, z)).collect();
            let mut c = config(plane);
            c.delta = delta;
            c.attacker_max_speed_mps = speed;
            let p = DominanceParams::new(&c).unwrap();
            let e = estimated_boundary(Vec3::X, &defenders, &p).unwrap();
            let ray = RayGeometry::new(Vec3::X, &defenders, delta);
            let hi = e.smooth_max_minimiser_m.max(40.0);
            let n = 20_000;
            let h = (hi - 40.0) / n as f64;
            let grid_min = (0..=n).map(|i| f_on_ray(&ray, &p, 40.0 + h * i as f64)).fold(f64::INFINITY, f64::min);
            prop_assert!(e.boundary_m <= grid_min + 1e-9, "{e:?} vs grid {grid_min}");
            prop_assert!((f_on_ray(&ray, &p, e.centre_m) - e.boundary_m).abs() < 1e-9);
        }
    }

    /// Eq. 16 for large and non-integer δ (the `powf` path) against a brute-force grid, and the
    /// estimate tightens toward the exact boundary as δ grows (the smooth max decreases in δ).
    #[test]
    fn eq16_large_delta_matches_brute_force_and_tightens() {
        let d = default_defenders();
        for u in fibonacci_directions(8).unwrap() {
            let mut previous = f64::INFINITY;
            for delta in [2.0, 2.5, 8.0, 64.0, 65.5, 200.0, 1000.0] {
                let mut c = config(50.0);
                c.delta = delta;
                let p = DominanceParams::new(&c).unwrap();
                let e = estimated_boundary(u, &d, &p).unwrap();
                let ray = RayGeometry::new(u, &d, delta);
                let hi = f_on_ray(&ray, &p, 40.0) - p.offset_m();
                let h = (hi - 40.0) / 20_000.0;
                let grid_min = (0..=20_000)
                    .map(|i| f_on_ray(&ray, &p, 40.0 + h * i as f64))
                    .fold(f64::INFINITY, f64::min);
                assert!(e.boundary_m <= grid_min + 1e-9 && e.boundary_m >= grid_min - 3.0 * h, "δ = {delta}");
                assert!(e.boundary_m <= previous + 1e-9, "δ = {delta}: {} > {previous}", e.boundary_m);
                previous = e.boundary_m;
            }
        }
    }

    /// The default layout seen from +x (the defenders' side) is dominated closer to P than from
    /// −x, for both regions (the paper's remark on Fig. 6).
    #[test]
    fn fig6_dense_side_is_dominated_closer() {
        let p = params(50.0);
        let (d, s) = (default_defenders(), ring(20, 50.0));
        let est = |u| estimated_boundary_m(u, &d, &p).unwrap();
        let tru = |u| true_boundary_m(u, &d, &s, &p).unwrap();
        assert!(est(Vec3::X) < est(-Vec3::X));
        assert!(tru(Vec3::X) < tru(-Vec3::X));
        assert!(tru(Vec3::X) <= est(Vec3::X) && tru(-Vec3::X) <= est(-Vec3::X));
        // The common case: f increases on (ρ_p, ∞), certified with at most two evaluations.
        for u in fibonacci_directions(200).unwrap() {
            let e = estimated_boundary(u, &d, &p).unwrap();
            assert!(e.evaluations <= 2 && e.centre_m == 40.0, "{u:?}: {e:?}");
        }
    }

    #[test]
    fn bad_input_names_the_field() {
        let mut c = config(50.0);
        c.delta = 1.9;
        assert!(DominanceParams::new(&c).unwrap_err().to_string().starts_with("delta = 1.9"));
        c.delta = f64::NAN;
        assert_eq!(DominanceParams::new(&c).unwrap_err().field, "delta");
        let mut c = config(50.0);
        c.tolerance_m = 0.0;
        assert_eq!(DominanceParams::new(&c).unwrap_err().field, "tolerance_m");
        assert_eq!(fibonacci_directions(0).unwrap_err().field, "directions");
        let p = params(50.0);
        assert_eq!(estimated_boundary(Vec3::X, &[], &p).unwrap_err().field, "defenders");
        assert_eq!(estimated_boundaries(&[Vec3::X], &[], &p).unwrap_err().field, "defenders");
        assert_eq!(true_boundary(Vec3::X, &[], &[], &p).unwrap_err().field, "defenders");
        assert_eq!(estimated_boundary(Vec3::ZERO, &[Vec3::X], &p).unwrap_err().field, "direction");
        let d = [Vec3::X, Vec3::Y];
        assert_eq!(true_boundary(Vec3::X, &d, &ring(1, 10.0), &p).unwrap_err().field, "plane_slots_in_body");
        assert_eq!(
            true_boundary(Vec3::X, &d, &ring(2, 60.0), &p).unwrap_err().field,
            "plane_slots_in_body[0]"
        );
        let bad = [Vec3::X, Vec3::new(f64::NAN, 0.0, 0.0)];
        assert_eq!(estimated_boundary(Vec3::X, &bad, &p).unwrap_err().field, "defenders[1]");
    }

    #[test]
    fn batches_match_single_calls_for_any_thread_count() {
        let p = params(50.0);
        let (d, s) = (default_defenders(), ring(20, 50.0));
        let dirs = fibonacci_directions(40).unwrap();
        let run = |threads| {
            rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| {
                (estimated_boundaries(&dirs, &d, &p).unwrap(), true_boundaries(&dirs, &d, &s, &p).unwrap())
            })
        };
        let (one, two) = (run(1), run(3));
        assert_eq!(one, two);
        for (k, u) in dirs.iter().enumerate() {
            assert_eq!(one.0[k], estimated_boundary(*u, &d, &p).unwrap());
            assert_eq!(one.1[k], true_boundary(*u, &d, &s, &p).unwrap());
        }
    }

    #[test]
    fn fibonacci_directions_are_near_uniform() {
        let dirs = fibonacci_directions(500).unwrap();
        let mean = dirs.iter().copied().sum::<Vec3>() / 500.0;
        assert!(mean.length() < 1e-2);
        // Every cap of angular radius 0.15 rad (area fraction ≈ 0.56 %) holds about 2.8 points.
        for probe in fibonacci_directions(37).unwrap() {
            let count = dirs.iter().filter(|u| u.dot(probe) > 0.15f64.cos()).count();
            assert!((1..=6).contains(&count), "{count} points near {probe:?}");
        }
        assert_eq!(fibonacci_directions(1).unwrap(), vec![Vec3::X]);
        for u in &dirs {
            let (theta, phi) = direction_angles_rad(*u);
            let (st, ct) = theta.sin_cos();
            assert!((Vec3::new(st * phi.cos(), st * phi.sin(), ct) - *u).length() < 1e-12);
        }
    }

    #[test]
    fn plane_faces_the_attackers_for_every_direction() {
        for u in fibonacci_directions(50).unwrap().into_iter().chain([Vec3::Z, -Vec3::Z]) {
            let q = facing_attackers_world_from_body(Vec3::ZERO, u).unwrap();
            assert!((q * Vec3::Z - u).length() < 1e-12, "{u:?}");
        }
    }

    /// Every bijection of `0..n` (Heap's algorithm), for brute-force assignments.
    fn permutations(n: usize) -> Vec<Vec<usize>> {
        fn heap(k: usize, a: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
            if k <= 1 {
                out.push(a.clone());
                return;
            }
            for i in 0..k {
                heap(k - 1, a, out);
                let j = if k.is_multiple_of(2) { i } else { 0 };
                a.swap(j, k - 1);
            }
        }
        let mut out = Vec::new();
        heap(n, &mut (0..n).collect(), &mut out);
        out
    }

    /// Membership in `Dom` straight from its Definition, independently of the search: the
    /// attackers' centre at `r`, a grid of `υ` over the open range, the planar formation at `υ r`
    /// facing the attackers at `r`, `T_d` = the best max time over every bijection.
    fn in_dom_by_definition(
        r: Vec3,
        defenders: &[Vec3],
        slots: &[Vec3],
        p: &DominanceParams,
        perms: &[Vec<usize>],
    ) -> bool {
        let c = p.config();
        let (lo, hi) = (c.min_centre_distance_m / r.length(), 1.0 - c.swarm_radius_m / r.length());
        let n = 3000;
        (1..n).any(|i| {
            let upsilon = lo + (hi - lo) * i as f64 / n as f64;
            let centre = r * upsilon;
            let q = facing_attackers_world_from_body(centre, r).unwrap();
            let t_d = perms
                .iter()
                .map(|perm| {
                    (0..defenders.len())
                        .map(|j| p.time_s((defenders[j] - centre - q * slots[perm[j]]).length()))
                        .fold(0.0, f64::max)
                })
                .fold(f64::INFINITY, f64::min);
            let t_a = ((r - centre).length() - c.swarm_radius_m) / c.attacker_max_speed_mps;
            t_a - t_d >= c.gathering_lead_s
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        /// The module's claim that the start distances in `Dom` along a ray form the interval
        /// `[r_true, ∞)` (so that `r_true = inf_R f_true(R)`), checked against the Definition of
        /// `Dom` itself (grid over υ, brute-force assignment, attitude from the actual attackers'
        /// position): starts a little beyond the reported boundary and far beyond are in `Dom`,
        /// starts a little short of the certified lower bound are not.
        #[test]
        fn dom_along_a_ray_is_the_interval_beyond_r_true(
            defenders in layout(2..=5), u in unit_vector(), plane in 5.0..80.0f64, seed in 0u64..1000,
            attacker_speed in 1.0..30.0f64,
        ) {
            let mut c = config(plane);
            c.attacker_max_speed_mps = attacker_speed;
            let p = DominanceParams::new(&c).unwrap();
            let slots = disk_slots(defenders.len(), plane, seed);
            let perms = permutations(defenders.len());
            let t = true_boundary(u, &defenders, &slots, &p).unwrap();
            prop_assert!(t.certified);
            // The υ grid's step in R is at most |r|/3000; f_true moves at most (1 + v̄_a T'(0+)) per
            // metre of R near a witness, so a margin of a few grid steps is plenty away from R → 0.
            let margin = |r: f64| 0.5 + 3.0 * (1.0 + attacker_speed / 9.0) * r / 3000.0;
            for extra in [margin(t.boundary_m), 10.0, 100.0, 1000.0, 5000.0] {
                let r = t.boundary_m + extra;
                prop_assert!(in_dom_by_definition(u * r, &defenders, &slots, &p, &perms), "{r} m not in Dom, {t:?}");
            }
            for short in [margin(t.lower_bound_m), 10.0, 50.0] {
                let r = t.lower_bound_m - short;
                if r > c.min_centre_distance_m + c.swarm_radius_m {
                    prop_assert!(!in_dom_by_definition(u * r, &defenders, &slots, &p, &perms), "{r} m in Dom, {t:?}");
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// The search's `T(D(R))` is the gathering planner's exact `T_d` at the centre `R û`.
        #[test]
        fn exact_time_matches_gathering_defenders_time(
            defenders in layout(1..=25), u in unit_vector(), r in 0.0..500.0f64, plane in 1.0..80.0f64, seed in 0u64..1000,
        ) {
            let p = params(plane);
            let slots = disk_slots(defenders.len() + (seed % 3) as usize, plane, seed);
            let mut d = BottleneckOnRay::new(u, &defenders, &slots).unwrap();
            let ours = p.time_s(d.distance_m(r));
            let q = facing_attackers_world_from_body(u * r, u * (r + 100.0)).unwrap();
            let theirs = crate::gathering::defenders_time_to_formation_s(
                &defenders, &slots, u * r, q, p.config.defender_planning_accel_mps2, p.config.drag_coeff,
            ).unwrap();
            prop_assert!((ours - theirs).abs() < 1e-9 * (1.0 + theirs), "{ours} vs {theirs}");
        }
    }
}
