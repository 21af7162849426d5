//! Blending function, avoidance potential and pairwise avoidance acceleration (design §B2; [TRO]
//! eqs. 5, 7, 8).
//!
//! Blending (C¹ bump), with `Δ = R̄ − R̲`:
//! `σ(R) = 1` for `R ≤ R̲`, `A3 R³ + A2 R² + A1 R + A0` on `[R̲, R̄]`, `0` for `R ≥ R̄`, where
//! `A3 = 2/Δ³`, `A2 = −3(R̄ + R̲)/Δ³`, `A1 = 6 R̄ R̲/Δ³`, `A0 = R̄²(R̄ − 3R̲)/Δ³`.
//!
//! Potential with singular distances `w0 = R̲^∞ < R̆ < R̄^∞` (`R̆` the desired distance),
//! `w1 = (R̆ − w0)/(R̄^∞ − R̆)`, `w2 = w1 R̄^∞`, `x = (w1 R − w2)/(R − w0)`:
//! `W(R) = ln |x + 1/x|` (the argument read as an absolute value: `x < 0` inside `(w0, R̄^∞)`),
//! `∂W/∂R = −(w2 − w1 w0) K1 / ((w0 − R)(w1 R − w2) K2)`,
//! `K1 = (w1 R − w2)² − (R − w0)²`, `K2 = (w1 R − w2)² + (R − w0)²`.
//! `∂W/∂R` is 0 at `R̆`, negative (repulsive) below and positive above; it rises monotonically
//! from `−∞` at `w0` to `+∞` at `R̄^∞`, so the clip of design §B2.2 at the distances where it equals `∓ν`
//! is the clamp of `∂W/∂R` to `[−ν, ν]` (and `∓ν` outside `(w0, R̄^∞)`).
//!
//! Pairwise acceleration of agent `i` with respect to object `j` at distance `R = |r_i − r_j|`:
//! `u_p = −ζ (v_i − v_j)_closing − μ (r_i − r_j)/R · clip_ν(∂W/∂R)`, blended as `σ(R) u_p`.
//! Decision: the damping acts only on the radial closing component of the relative velocity
//! (continuous, and it never resists the sideways motion that resolves a crossing); [CODE]
//! likewise damps only closing pairs.
//! Decision ("keep right"): while the radial term `a_rad = −ζ (v_rel·n̂)_closing − μ clip(∂W/∂R)`
//! is repulsive it gets a sideways companion `s · a_rad · (n̂ × ẑ)` (swirl ratio `s`). It is
//! antisymmetric in the pair, so two agents in an exactly symmetric encounter (head-on, or
//! perpendicular legs reaching the crossing together) circle past each other instead of stalling
//! in the symmetric equilibrium; it vanishes for vertically stacked pairs.
//!
//! # References
//! - Chipade, Panagou, *Multi-agent planning and control for swarm herding in 2D obstacle
//!   environments under bounded inputs*, IEEE T-RO 37(6), 2021, eqs. 5, 7, 8.
//! - Chipade, Panagou, *Herding an adversarial swarm in an obstacle environment*, CDC 2019, eq. 1.

use crate::Vec3;
use crate::param::{ParamError, non_negative, positive};

/// Coefficients `[A0, A1, A2, A3]` of the blending cubic on `[inner_m, outer_m]` (design §B2.1).
///
/// ```
/// use stringnet_math::avoidance::blend_coefficients;
/// let [a0, a1, a2, a3] = blend_coefficients(1.0, 3.0);
/// assert_eq!([a0, a1, a2, a3], [0.0, 2.25, -1.5, 0.25]);
/// ```
pub fn blend_coefficients(inner_m: f64, outer_m: f64) -> [f64; 4] {
    let delta3 = (outer_m - inner_m).powi(3);
    [
        outer_m * outer_m * (outer_m - 3.0 * inner_m) / delta3,
        6.0 * outer_m * inner_m / delta3,
        -3.0 * (outer_m + inner_m) / delta3,
        2.0 / delta3,
    ]
}

/// Blending function `σ(R)` (design §B2.1): 1 up to `inner_m`, 0 from `outer_m`, the C¹ cubic
/// between (evaluated as `1 − 3s² + 2s³`, `s = (R − R̲)/Δ`, which equals the `A`-polynomial).
/// Requires `inner_m < outer_m`.
///
/// ```
/// use stringnet_math::avoidance::blend_sigma;
/// assert_eq!(blend_sigma(0.5, 1.0, 3.0), 1.0);
/// assert_eq!(blend_sigma(2.0, 1.0, 3.0), 0.5);
/// assert_eq!(blend_sigma(3.5, 1.0, 3.0), 0.0);
/// ```
#[inline]
pub fn blend_sigma(distance_m: f64, inner_m: f64, outer_m: f64) -> f64 {
    if distance_m <= inner_m {
        1.0
    } else if distance_m >= outer_m {
        0.0
    } else {
        let s = (distance_m - inner_m) / (outer_m - inner_m);
        1.0 - s * s * (3.0 - 2.0 * s)
    }
}

/// The potential's three distances: singular at `lower_singular_m` (`w0`) and
/// `upper_singular_m` (`R̄^∞`), minimal at `desired_m` (`R̆`). Validated
/// `0 ≤ w0 < R̆ < R̄^∞`, all finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PotentialShape {
    lower_singular_m: f64,
    desired_m: f64,
    upper_singular_m: f64,
    /// `w1`, `w2` and `w2 − w1 w0`, derived once from the three distances (the gradient's
    /// invariant factors, in the same expressions as the gradient's).
    w1: f64,
    w2: f64,
    w2_minus_w1_w0: f64,
}

impl PotentialShape {
    /// Checked shape; the error names the parameter out of order.
    ///
    /// ```
    /// use stringnet_math::avoidance::PotentialShape;
    /// assert!(PotentialShape::new(1.0, 20.0, 40.0).is_ok());
    /// assert_eq!(PotentialShape::new(1.0, 50.0, 40.0).unwrap_err().field, "desired_m");
    /// ```
    pub fn new(lower_singular_m: f64, desired_m: f64, upper_singular_m: f64) -> Result<Self, ParamError> {
        let w0 = non_negative("lower_singular_m", lower_singular_m)?;
        let desired = positive("desired_m", desired_m)?;
        let upper = positive("upper_singular_m", upper_singular_m)?;
        if desired <= w0 || desired >= upper {
            return Err(ParamError::new(
                "desired_m",
                desired,
                format!("in (lower_singular_m, upper_singular_m) = ({w0}, {upper})"),
            ));
        }
        Ok(Self::from_ordered(w0, desired, upper))
    }

    /// The shape of distances already known to be ordered, with its derived factors.
    fn from_ordered(lower_singular_m: f64, desired_m: f64, upper_singular_m: f64) -> Self {
        let w1 = (desired_m - lower_singular_m) / (upper_singular_m - desired_m);
        let w2 = w1 * upper_singular_m;
        Self {
            lower_singular_m,
            desired_m,
            upper_singular_m,
            w1,
            w2,
            w2_minus_w1_w0: w2 - w1 * lower_singular_m,
        }
    }

    /// `w0 = R̲^∞`, m.
    pub fn lower_singular_m(&self) -> f64 {
        self.lower_singular_m
    }

    /// `R̆`, m.
    pub fn desired_m(&self) -> f64 {
        self.desired_m
    }

    /// `R̄^∞`, m.
    pub fn upper_singular_m(&self) -> f64 {
        self.upper_singular_m
    }

    fn w1_w2(&self) -> (f64, f64) {
        (self.w1, self.w2)
    }
}

/// Potential `W(R) = ln |x + 1/x|` (design §B2.2); `None` outside the open interval
/// `(w0, R̄^∞)` where it is singular. Its minimum is `ln 2` at `R̆`.
///
/// ```
/// use stringnet_math::avoidance::{PotentialShape, potential_w};
/// let shape = PotentialShape::new(1.0, 20.0, 40.0).unwrap();
/// assert!((potential_w(20.0, &shape).unwrap() - 2f64.ln()).abs() < 1e-15);
/// assert_eq!(potential_w(0.5, &shape), None);
/// ```
pub fn potential_w(distance_m: f64, shape: &PotentialShape) -> Option<f64> {
    let (w0, upper) = (shape.lower_singular_m, shape.upper_singular_m);
    if !(distance_m > w0 && distance_m < upper) {
        return None;
    }
    let (w1, w2) = shape.w1_w2();
    let x = (w1 * distance_m - w2) / (distance_m - w0);
    Some((x + 1.0 / x).abs().ln())
}

/// `∂W/∂R` (design §B2.2); `None` outside `(w0, R̄^∞)`.
///
/// ```
/// use stringnet_math::avoidance::{PotentialShape, potential_gradient};
/// let shape = PotentialShape::new(1.0, 20.0, 40.0).unwrap();
/// assert!(potential_gradient(20.0, &shape).unwrap().abs() < 1e-15);
/// assert!(potential_gradient(5.0, &shape).unwrap() < 0.0); // repulsive below R̆
/// ```
pub fn potential_gradient(distance_m: f64, shape: &PotentialShape) -> Option<f64> {
    let w0 = shape.lower_singular_m;
    if !(distance_m > w0 && distance_m < shape.upper_singular_m) {
        return None;
    }
    let (w1, w2) = shape.w1_w2();
    let a = w1 * distance_m - w2;
    let b = distance_m - w0;
    let k1 = a * a - b * b;
    let k2 = a * a + b * b;
    Some(-shape.w2_minus_w1_w0 * k1 / ((w0 - distance_m) * a * k2))
}

/// `∂W/∂R` clipped to `[−ν, ν]`, `−ν` at or below `w0` and `+ν` at or beyond `R̄^∞` (design §B2.2).
///
/// ```
/// use stringnet_math::avoidance::{PotentialShape, potential_gradient_clipped};
/// let shape = PotentialShape::new(1.0, 20.0, 40.0).unwrap();
/// assert_eq!(potential_gradient_clipped(0.0, &shape, 100.0), -100.0);
/// assert_eq!(potential_gradient_clipped(1.0 + 1e-9, &shape, 100.0), -100.0);
/// assert_eq!(potential_gradient_clipped(45.0, &shape, 100.0), 100.0);
/// ```
#[inline]
pub fn potential_gradient_clipped(distance_m: f64, shape: &PotentialShape, clip_nu: f64) -> f64 {
    if distance_m <= shape.lower_singular_m {
        -clip_nu
    } else if distance_m >= shape.upper_singular_m {
        clip_nu
    } else {
        potential_gradient(distance_m, shape).map_or(-clip_nu, |g| g.clamp(-clip_nu, clip_nu))
    }
}

/// Parameters of the blended pairwise avoidance `σ(R) u_p` (design §B2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AvoidanceParams {
    /// `R̲` of the blending function, m: full strength at or below.
    pub blend_inner_m: f64,
    /// `R̄` of the blending function, m: no effect at or beyond.
    pub blend_outer_m: f64,
    /// The potential's distances.
    pub shape: PotentialShape,
    /// Potential gain μ, (m/s²) per unit of `∂W/∂R` (1/m).
    pub gain_mu: f64,
    /// Damping ζ of the radial closing speed, 1/s.
    pub damping_zeta: f64,
    /// Clip ν of `∂W/∂R`, 1/m.
    pub clip_nu: f64,
    /// "Keep right" ratio `s ≥ 0` of the sideways term to the radial repulsion (0 disables it).
    pub swirl_ratio: f64,
}

impl AvoidanceParams {
    /// Checked parameters: `0 ≤ blend_inner_m < blend_outer_m`, `gain_mu ≥ 0`, `damping_zeta ≥ 0`,
    /// `clip_nu > 0`; no "keep right" term (see [`Self::with_swirl_ratio`]).
    pub fn new(
        blend_inner_m: f64,
        blend_outer_m: f64,
        shape: PotentialShape,
        gain_mu: f64,
        damping_zeta: f64,
        clip_nu: f64,
    ) -> Result<Self, ParamError> {
        let inner = non_negative("blend_inner_m", blend_inner_m)?;
        let outer = positive("blend_outer_m", blend_outer_m)?;
        if outer <= inner {
            return Err(ParamError::new("blend_outer_m", outer, format!("> blend_inner_m = {inner}")));
        }
        Ok(Self {
            blend_inner_m: inner,
            blend_outer_m: outer,
            shape,
            gain_mu: non_negative("gain_mu", gain_mu)?,
            damping_zeta: non_negative("damping_zeta", damping_zeta)?,
            clip_nu: positive("clip_nu", clip_nu)?,
            swirl_ratio: 0.0,
        })
    }

    /// The same parameters with the "keep right" ratio `swirl_ratio ≥ 0` (module docs).
    pub fn with_swirl_ratio(self, swirl_ratio: f64) -> Result<Self, ParamError> {
        Ok(Self { swirl_ratio: non_negative("swirl_ratio", swirl_ratio)?, ..self })
    }

    /// Defender–defender defaults (decision, no source gives them): blending 6 → 15 m, potential
    /// singular at 1 m (two 0.5 m bodies touching) and 60 m, desired 30 m (beyond the blending
    /// range, so the term is purely repulsive wherever it acts), μ = 20 m²/s², ζ = 1 1/s,
    /// ν = 10 1/m, swirl ratio 0.5. Formation neighbours sit well beyond 15 m, so it is silent in
    /// formation.
    pub fn defender_default() -> Self {
        Self {
            blend_inner_m: 6.0,
            blend_outer_m: 15.0,
            shape: PotentialShape::from_ordered(1.0, 30.0, 60.0),
            gain_mu: 20.0,
            damping_zeta: 1.0,
            clip_nu: 10.0,
            swirl_ratio: 0.5,
        }
    }
}

/// Radius of one defender's body [m]: the potential's lower singular distance `w0` of
/// [`AvoidanceParams::defender_default`] is two bodies touching.
pub const DEFENDER_BODY_RADIUS_M: f64 = 0.5;

/// The physical minimum distance between two defenders [m]: two bodies
/// (`2 × DEFENDER_BODY_RADIUS_M`) plus a 1 m margin (decision, `docs/paper_map.md`, "Geometry
/// rules (issue 9)").
pub const DEFENDER_MIN_SEPARATION_M: f64 = 2.0 * DEFENDER_BODY_RADIUS_M + 1.0;

impl AvoidanceParams {
    /// Defender–defender avoidance fitted to a formation whose slots are at least
    /// `min_slot_separation_m` apart (e.g. `Formations::min_slot_separation_m`): the
    /// [`Self::defender_default`] parameters with the blending range shrunk so that it ends at
    /// or before the closest two slots, `R̄ = min(15 m, min_slot_separation_m)`, and
    /// `R̲ = min(6 m, R_min + ½ (R̄ − R_min))` with `R_min` = [`DEFENDER_MIN_SEPARATION_M`].
    /// Two defenders sitting at any two slots then feel no repulsion (`σ(R ≥ R̄) = 0`), so no
    /// slot is held off by its neighbour (the gathering deadlock, `docs/paper_map.md`), while the
    /// repulsion keeps full strength at and below `R̲ ≥ R_min`. The potential is unchanged
    /// (purely repulsive: its desired distance, 30 m, lies beyond every blending range).
    /// A short range also weakens the avoidance of defenders crossing at speed mid-flight, so
    /// fitting each pair to its own two slots' distance keeps the default range for every pair
    /// whose slots are at least 15 m apart.
    ///
    /// # Errors
    /// `min_slot_separation_m` not `> R_min` (NaN included): slots closer than two defenders may
    /// sit. Growing `ρ_sn` does not help the plane: with `k_pl = (R̄_sb − margin)/R_hs^max` its
    /// slot spacing is `(R̄_sb − margin)` times a number that depends only on `N`; only a larger
    /// edge limit (or a smaller team) spreads it.
    ///
    /// ```
    /// use stringnet_math::avoidance::AvoidanceParams;
    /// let p = AvoidanceParams::fitted_to_slots(6.9).unwrap();
    /// assert!((p.blend_inner_m - 4.45).abs() < 1e-12 && p.blend_outer_m == 6.9);
    /// assert_eq!(AvoidanceParams::fitted_to_slots(40.0).unwrap(), AvoidanceParams::defender_default());
    /// assert!(AvoidanceParams::fitted_to_slots(1.5).is_err());
    /// ```
    pub fn fitted_to_slots(min_slot_separation_m: f64) -> Result<Self, ParamError> {
        let defaults = Self::defender_default();
        if min_slot_separation_m.is_nan() || min_slot_separation_m <= DEFENDER_MIN_SEPARATION_M {
            return Err(ParamError::new(
                "min_slot_separation_m",
                min_slot_separation_m,
                format!("> {DEFENDER_MIN_SEPARATION_M} m (the physical minimum between two defenders)"),
            ));
        }
        let outer = defaults.blend_outer_m.min(min_slot_separation_m);
        let inner =
            defaults.blend_inner_m.min(DEFENDER_MIN_SEPARATION_M + 0.5 * (outer - DEFENDER_MIN_SEPARATION_M));
        Ok(Self { blend_inner_m: inner, blend_outer_m: outer, ..defaults })
    }
}

/// Unblended avoidance acceleration `u_p` of agent `i` (at `r_i`, `v_i`) with respect to object
/// `j` (design §B2.2, eq. 8), radial closing damping only, plus the "keep right" term (module
/// docs). Zero when the two coincide.
///
/// ```
/// use stringnet_math::{Vec3, avoidance::{AvoidanceParams, avoidance_accel_unblended}};
/// let p = AvoidanceParams::defender_default();
/// let u = avoidance_accel_unblended(Vec3::ZERO, Vec3::ZERO, Vec3::new(5.0, 0.0, 0.0), Vec3::ZERO, &p);
/// assert!(u.x < 0.0 && u.z == 0.0); // pushed away from j (and a little to its right: +y)
/// assert!(u.y > 0.0);
/// ```
#[inline]
pub fn avoidance_accel_unblended(
    r_i_m: Vec3,
    v_i_mps: Vec3,
    r_j_m: Vec3,
    v_j_mps: Vec3,
    params: &AvoidanceParams,
) -> Vec3 {
    let d = r_i_m - r_j_m;
    let distance = d.length();
    if distance <= 0.0 {
        return Vec3::ZERO;
    }
    unblended_at(d / distance, distance, v_i_mps - v_j_mps, params)
}

#[inline]
fn unblended_at(n: Vec3, distance_m: f64, v_rel: Vec3, params: &AvoidanceParams) -> Vec3 {
    let closing = v_rel.dot(n).min(0.0);
    let g = potential_gradient_clipped(distance_m, &params.shape, params.clip_nu);
    let radial = -params.damping_zeta * closing - params.gain_mu * g;
    let sideways = params.swirl_ratio * radial.max(0.0) * Vec3::new(n.y, -n.x, 0.0);
    radial * n + sideways
}

/// Blended avoidance acceleration `σ(R) u_p` of agent `i` with respect to object `j`.
///
/// ```
/// use stringnet_math::{Vec3, avoidance::{AvoidanceParams, avoidance_accel}};
/// let p = AvoidanceParams::defender_default();
/// let far = avoidance_accel(Vec3::ZERO, Vec3::ZERO, Vec3::new(20.0, 0.0, 0.0), Vec3::ZERO, &p);
/// assert_eq!(far, Vec3::ZERO); // beyond the blending range
/// ```
#[inline]
pub fn avoidance_accel(
    r_i_m: Vec3,
    v_i_mps: Vec3,
    r_j_m: Vec3,
    v_j_mps: Vec3,
    params: &AvoidanceParams,
) -> Vec3 {
    let d = r_i_m - r_j_m;
    let d2 = d.length_squared();
    if d2 >= params.blend_outer_m * params.blend_outer_m || d2 <= 0.0 {
        return Vec3::ZERO;
    }
    let distance = d2.sqrt();
    let sigma = blend_sigma(distance, params.blend_inner_m, params.blend_outer_m);
    sigma * unblended_at(d / distance, distance, v_i_mps - v_j_mps, params)
}

/// `Σ_j σ(R_ij) u_p(i, j)` over every other agent `j ≠ own_index` of `positions_m` /
/// `velocities_mps` (same length) within the blending range: the defender–defender term of
/// `u_col`. Agents beyond `blend_outer_m` are culled on the squared distance.
///
/// ```
/// use stringnet_math::{Vec3, avoidance::{AvoidanceParams, avoidance_accel_against_all}};
/// let p = AvoidanceParams::defender_default();
/// let pos = [Vec3::ZERO, Vec3::new(3.0, 0.0, 0.0), Vec3::new(-3.0, 0.0, 0.0)];
/// let vel = [Vec3::ZERO; 3];
/// // Pushed equally from both sides: no net push.
/// assert!(avoidance_accel_against_all(0, &pos, &vel, &p).length() < 1e-12);
/// ```
pub fn avoidance_accel_against_all(
    own_index: usize,
    positions_m: &[Vec3],
    velocities_mps: &[Vec3],
    params: &AvoidanceParams,
) -> Vec3 {
    let (Some(&r_i), Some(&v_i)) = (positions_m.get(own_index), velocities_mps.get(own_index)) else {
        return Vec3::ZERO;
    };
    positions_m
        .iter()
        .zip(velocities_mps)
        .enumerate()
        .filter(|&(j, _)| j != own_index)
        .fold(Vec3::ZERO, |acc, (_, (&r_j, &v_j))| acc + avoidance_accel(r_i, v_i, r_j, v_j, params))
}

/// Every agent's defender–defender term at once: `out_mps2[i]` =
/// [`avoidance_accel_against_all`]`(i, …)` to the last bit, for every `i` at a finite position
/// (`out_mps2` is resized to the agent count), given `pairs`: ascending pairs `(i, j)`, `i < j`, a superset of those
/// within `blend_outer_m` (a [`PairList`](crate::pair_list::PairList)'s). Each pair within the
/// blending range is evaluated once: `u_p(j, i)` is `−u_p(i, j)` exactly (every operation is odd
/// in `r_i − r_j` and `v_i − v_j`, up to the sign of zeros, which a sum starting at `+0` cannot
/// see); the pairs are culled here on the squared distance as [`avoidance_accel`] culls them, so
/// agent `i` accumulates exactly its terms, in ascending `j`: the brute-force order
/// (`docs/performance.md`). Pairs at a NaN or infinite distance are skipped (the brute-force sum
/// lets a NaN through its cull); pairs naming an agent out of range are skipped.
///
/// ```
/// use stringnet_math::{Vec3, avoidance::{AvoidanceParams, avoidance_accel_against_all, avoidance_accels_over_pairs}};
/// use stringnet_math::pair_list::PairList;
/// let p = AvoidanceParams::defender_default();
/// let pos = [Vec3::ZERO, Vec3::new(3.0, 0.0, 0.0), Vec3::new(-4.0, 1.0, 0.0)];
/// let vel = [Vec3::X, Vec3::ZERO, Vec3::Y];
/// let (mut list, mut out) = (PairList::default(), Vec::new());
/// let pairs = list.pairs(&pos, p.blend_outer_m, 5.0);
/// avoidance_accels_over_pairs(&pos, &vel, &p, pairs, &mut out);
/// for i in 0..3 {
///     assert_eq!(out[i], avoidance_accel_against_all(i, &pos, &vel, &p));
/// }
/// ```
pub fn avoidance_accels_over_pairs(
    positions_m: &[Vec3],
    velocities_mps: &[Vec3],
    params: &AvoidanceParams,
    pairs: &[(usize, usize)],
    out_mps2: &mut Vec<Vec3>,
) {
    let n = positions_m.len().min(velocities_mps.len());
    out_mps2.clear();
    out_mps2.resize(positions_m.len(), Vec3::ZERO);
    let outer_sq = params.blend_outer_m * params.blend_outer_m;
    for &(i, j) in pairs.iter().filter(|&&(i, j)| i < n && j < n) {
        let (r_i, r_j) = (positions_m[i], positions_m[j]);
        // The cull of `avoidance_accel`, as in the brute-force sum.
        let d2 = r_i.distance_squared(r_j);
        if d2 < outer_sq && d2 > 0.0 {
            let u = avoidance_accel(r_i, velocities_mps[i], r_j, velocities_mps[j], params);
            out_mps2[i] += u;
            out_mps2[j] -= u;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pair_list::PairList;
    use proptest::prelude::*;

    #[test]
    fn blend_matches_its_coefficients_and_is_c1() {
        let (lo, hi) = (6.0, 15.0);
        let [a0, a1, a2, a3] = blend_coefficients(lo, hi);
        for k in 0..=100 {
            let r = lo + (hi - lo) * f64::from(k) / 100.0;
            let poly = ((a3 * r + a2) * r + a1) * r + a0;
            assert!((poly - blend_sigma(r, lo, hi)).abs() < 1e-12, "R = {r}");
        }
        // Zero slope at both ends.
        let h = 1e-6;
        assert!((blend_sigma(lo + h, lo, hi) - 1.0).abs() < 1e-10);
        assert!(blend_sigma(hi - h, lo, hi).abs() < 1e-10);
    }

    #[test]
    fn potential_gradient_matches_finite_differences_and_is_monotone() {
        let shape = PotentialShape::new(1.0, 30.0, 60.0).unwrap();
        let mut previous = f64::NEG_INFINITY;
        for k in 1..600 {
            let r = 1.0 + 59.0 * f64::from(k) / 600.0;
            let g = potential_gradient(r, &shape).unwrap();
            let h = 1e-6 * r;
            let fd = (potential_w(r + h, &shape).unwrap() - potential_w(r - h, &shape).unwrap()) / (2.0 * h);
            assert!((fd - g).abs() < 1e-5 * g.abs().max(1e-3), "R = {r}: {fd} vs {g}");
            assert!(g > previous, "∂W/∂R not increasing at R = {r}");
            previous = g;
        }
    }

    #[test]
    fn bad_avoidance_parameters_are_rejected_by_name() {
        let s = PotentialShape::new(1.0, 30.0, 60.0).unwrap();
        assert_eq!(AvoidanceParams::new(5.0, 4.0, s, 1.0, 1.0, 1.0).unwrap_err().field, "blend_outer_m");
        assert_eq!(AvoidanceParams::new(1.0, 4.0, s, -1.0, 1.0, 1.0).unwrap_err().field, "gain_mu");
        assert_eq!(AvoidanceParams::new(1.0, 4.0, s, 1.0, 1.0, 0.0).unwrap_err().field, "clip_nu");
        let ok = AvoidanceParams::new(1.0, 4.0, s, 1.0, 1.0, 1.0).unwrap();
        assert_eq!(ok.with_swirl_ratio(-0.5).unwrap_err().field, "swirl_ratio");
        assert_eq!(PotentialShape::new(-1.0, 30.0, 60.0).unwrap_err().field, "lower_singular_m");
        let d = AvoidanceParams::defender_default();
        let rebuilt = AvoidanceParams::new(
            d.blend_inner_m,
            d.blend_outer_m,
            PotentialShape::new(1.0, 30.0, 60.0).unwrap(),
            d.gain_mu,
            d.damping_zeta,
            d.clip_nu,
        )
        .unwrap()
        .with_swirl_ratio(d.swirl_ratio)
        .unwrap();
        assert_eq!(rebuilt, d);
    }

    proptest! {
        /// Claim: the pairwise evaluation (pair list built by the sweep or the grid, then kept
        /// while the agents move up to 0.1 s at their speeds, then rebuilt) equals the per-agent
        /// brute-force sum bit for bit, with clusters inside the blending range and coincident
        /// agents.
        #[test]
        fn pairwise_avoidance_equals_per_agent_sums_bitwise(
            spread in prop::collection::vec((-60.0..60.0f64, -60.0..60.0f64, -20.0..20.0f64), 1..60),
            cluster in prop::collection::vec((-5.0..5.0f64, -5.0..5.0f64, -5.0..5.0f64), 0..20),
            speeds in prop::collection::vec((-10.0..10.0f64, -10.0..10.0f64, -10.0..10.0f64), 80),
        ) {
            let mut pos: Vec<Vec3> = spread.iter().chain(&cluster).map(|&(x, y, z)| Vec3::new(x, y, z)).collect();
            pos.push(pos[0]);
            let vel: Vec<Vec3> = pos.iter().zip(&speeds).map(|(_, &(x, y, z))| Vec3::new(x, y, z)).collect();
            let p = AvoidanceParams::defender_default();
            for grid_above in [0, usize::MAX] {
                let (mut list, mut out) = (PairList::with_grid_above(grid_above), Vec::new());
                for dt_s in [0.0, 0.05, 0.1, 1.0] {
                    let moved: Vec<Vec3> = pos.iter().zip(&vel).map(|(r, v)| *r + dt_s * *v).collect();
                    let pairs = list.pairs(&moved, p.blend_outer_m, 5.0);
                    avoidance_accels_over_pairs(&moved, &vel, &p, pairs, &mut out);
                    for (i, u) in out.iter().enumerate() {
                        let brute = avoidance_accel_against_all(i, &moved, &vel, &p);
                        prop_assert_eq!(u.to_array().map(f64::to_bits), brute.to_array().map(f64::to_bits), "agent {}", i);
                    }
                }
            }
        }

        /// Claim (the shape's cached factors are exact): `∂W/∂R` equals the design §B2.2 formula
        /// with `w1`, `w2` and `w2 − w1 w0` evaluated at every call, bit for bit.
        #[test]
        fn cached_shape_factors_give_the_gradient_bit_for_bit(
            w0 in 0.0..20.0f64,
            gap in 0.1..50.0f64,
            above in 0.1..200.0f64,
            t in 0.0..1.0f64,
        ) {
            let (desired, upper) = (w0 + gap, w0 + gap + above);
            let shape = PotentialShape::new(w0, desired, upper).unwrap();
            let r = w0 + t * (upper - w0);
            prop_assume!(r > w0 && r < upper);
            let w1 = (desired - w0) / (upper - desired);
            let w2 = w1 * upper;
            let (a, b) = (w1 * r - w2, r - w0);
            let (k1, k2) = (a * a - b * b, a * a + b * b);
            let formula = -(w2 - w1 * w0) * k1 / ((w0 - r) * a * k2);
            prop_assert_eq!(potential_gradient(r, &shape).unwrap().to_bits(), formula.to_bits());
        }

        /// Digest §2.2: within the blending range the defender term is purely repulsive, and the
        /// pair's terms are equal and opposite (Newton's third law for symmetric parameters).
        #[test]
        fn pairwise_avoidance_is_repulsive_and_antisymmetric(
            d in (-14.0..14.0f64, -14.0..14.0f64, -14.0..14.0f64),
            vi in (-10.0..10.0f64, -10.0..10.0f64, -10.0..10.0f64),
            vj in (-10.0..10.0f64, -10.0..10.0f64, -10.0..10.0f64),
        ) {
            let p = AvoidanceParams::defender_default();
            let (ri, rj) = (Vec3::new(d.0, d.1, d.2), Vec3::ZERO);
            let (vi, vj) = (Vec3::new(vi.0, vi.1, vi.2), Vec3::new(vj.0, vj.1, vj.2));
            let u_ij = avoidance_accel(ri, vi, rj, vj, &p);
            let u_ji = avoidance_accel(rj, vj, ri, vi, &p);
            prop_assert!(u_ij.dot(ri - rj) >= 0.0);
            prop_assert!((u_ij + u_ji).length() < 1e-9 * (1.0 + u_ij.length()));
            prop_assert!(u_ij.is_finite());
        }
    }
}
