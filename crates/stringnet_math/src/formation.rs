//! The three StringNet formations (paper §III-A, §III-B): the uniform sphere `F_sp`, the hemisphere
//! `F_hs` and the planar disk `F_pl`, with their nets and the mappings between them.
//!
//! In the paper frame a slot on the sphere of radius `ρ_sn` is
//! `ξ^{sp0} = ρ_sn [sin θ cos φ, sin θ sin φ, cos θ]` with `φ ∈ (−π, π]` (the Thomson points).
//! - **Sphere → hemisphere** (eq. 5): `θ_hs = θ`, `φ_hs = φ / 2`. The sphere is cut along the
//!   half-plane `φ = ±π` and opened onto `x ≥ 0`; kept edges can only shrink
//!   (`Δφ_hs = Δφ/2`, §III-B-1).
//! - **Hemisphere → plane** (eq. 6): with the hemisphere rotated so its apex lies on the polar axis,
//!   `ρ_pl = k_pl ρ_sn sin θ_hs'`, `φ_pl = φ_hs'`: an orthographic projection scaled by `k_pl`, so
//!   `L_pl ≤ k_pl L_hs` (eq. 7), and Lemma 1: Condition 1 holds on the plane for
//!   `0 < k_pl ≤ R̄_sb / R_hs^max`.
//!
//! **Body-frame placement (design, one fixed rotation for all three):** `slot_in_body = M ξ` with
//! `M = R_y(+90°)` (it sends `+x → −z` and `+z → +x`). Body `+z` is the orientation vector and
//! points at the attackers; the hemisphere's apex (paper `+x`) is at `−ρ_sn ẑ_body`, its rim opens
//! toward `+z_body`, and the sphere's cut (paper `−x`) lies on the far side, `+z_body`. The plane is
//! `k_pl (x, y, 0)` of the body-frame hemisphere. Slot `l` is the same defender in every formation.
//!
//! **Open net (decision, the paper leaves it open, design §B14.5):** an edge `(j, k)` crosses the cut
//! when `|φ_j − φ_k| > π` with both azimuths in `(−π, π]` — exactly when its chord passes over the
//! half-plane `φ = π` the short way round; a face crosses the cut when one of its edges does. The
//! open net is the closed net's faces minus those crossing the cut, and its edges are the edges of
//! the remaining faces.
//!
//! # References
//! - Zhang, Chipade, Panagou, *Herding an adversarial swarm in three-dimensional spaces*, ACC 2021,
//!   §III-A (eqs. 2–4), §III-B (eqs. 5–7, Lemma 1).
//! - Background design §B9 and §B14 items 3 and 5.

use std::f64::consts::PI;

use crate::mesh::{MeshError, NetTopology, closed_net_from_hull, max_edge_length, validate_open_net};
use crate::param::{ParamError, positive};
use crate::{Mat3, Vec3, thomson};

/// Why a formation could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FormationError {
    /// A parameter is out of range (number of defenders, radius, `k_pl`).
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The points do not give a valid closed or open net.
    #[error(transparent)]
    Mesh(#[from] MeshError),
}

/// The one fixed rotation from the paper frame of `ξ^{sp0}`, `ξ^{hs0}` to the body frame:
/// `M = R_y(+90°)`, which sends `+x → −z` and `+z → +x`.
///
/// ```
/// use stringnet_math::{formation::body_from_paper, Vec3};
/// assert!((body_from_paper() * Vec3::X - (-Vec3::Z)).length() < 1e-15);
/// ```
pub fn body_from_paper() -> Mat3 {
    Mat3::from_cols(Vec3::new(0.0, 0.0, -1.0), Vec3::Y, Vec3::X)
}

/// Polar angle `θ ∈ [0, π]` from `+z` and azimuth `φ ∈ (−π, π]` from `+x` of a non-zero point
/// (paper frame); a point on the `z` axis has `φ = 0`.
///
/// ```
/// use stringnet_math::{formation::polar_azimuth, Vec3};
/// let (theta, phi) = polar_azimuth(Vec3::new(-1.0, -0.0, 0.0));
/// assert_eq!((theta, phi), (std::f64::consts::FRAC_PI_2, std::f64::consts::PI));
/// ```
pub fn polar_azimuth(point: Vec3) -> (f64, f64) {
    let rho_xy = point.x.hypot(point.y);
    let theta = rho_xy.atan2(point.z);
    let phi = if rho_xy == 0.0 { 0.0 } else { point.y.atan2(point.x) };
    // atan2 gives −π for (x < 0, y = −0): fold it onto the half-open range (−π, π].
    (theta, if phi <= -PI { PI } else { phi })
}

/// The point at polar angle `θ`, azimuth `s φ` on the sphere through `point` (paper frame): the
/// azimuth scaling of the sphere→hemisphere morph, `s = 1` the sphere, `s = ½` the hemisphere.
///
/// ```
/// use stringnet_math::{formation::map_sphere_to_azimuth_scale, Vec3};
/// let p = map_sphere_to_azimuth_scale(Vec3::new(-2.0, 1e-300, 0.0), 0.5); // φ ≈ π → π/2
/// assert!((p - Vec3::new(0.0, 2.0, 0.0)).length() < 1e-12);
/// ```
pub fn map_sphere_to_azimuth_scale(point: Vec3, scale: f64) -> Vec3 {
    let r = point.length();
    let (theta, phi) = polar_azimuth(point);
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = (scale * phi).sin_cos();
    r * Vec3::new(st * cp, st * sp, ct)
}

/// Paper eq. 5, `m_sp^hs`: keep `ρ` and `θ`, halve `φ ∈ (−π, π]` (paper frame).
///
/// ```
/// use stringnet_math::{formation::map_sphere_to_hemisphere, Vec3};
/// let p = map_sphere_to_hemisphere(Vec3::new(0.0, -3.0, 0.0)); // φ = −π/2 → −π/4
/// assert!((p - 3.0 * Vec3::new(0.5f64.sqrt(), -0.5f64.sqrt(), 0.0)).length() < 1e-12);
/// ```
pub fn map_sphere_to_hemisphere(point: Vec3) -> Vec3 {
    map_sphere_to_azimuth_scale(point, 0.5)
}

/// Paper eq. 6, `m_hs'^pl`, for a hemisphere slot in the body frame (apex on the polar axis):
/// `ρ_pl = k_pl ρ_sn sin θ`, `φ_pl = φ`, i.e. `k_pl (x, y, 0)`.
///
/// ```
/// use stringnet_math::{formation::map_hemisphere_to_plane, Vec3};
/// assert_eq!(map_hemisphere_to_plane(Vec3::new(3.0, 4.0, -5.0), 1.5), Vec3::new(4.5, 6.0, 0.0));
/// ```
pub fn map_hemisphere_to_plane(point_in_body: Vec3, k_pl: f64) -> Vec3 {
    k_pl * Vec3::new(point_in_body.x, point_in_body.y, 0.0)
}

/// A slot on the way from the hemisphere (`x` = 0) back to the plane (`x` = 1), in the plane
/// body's frame (origin at the plane's centre, where the hemisphere's apex is: the hemisphere
/// slot `h`, about the sphere's centre, is `ρ_sn` further along `+z`):
/// `(1 − x)(h + ρ_sn ẑ) + x p` for the plane slot `p` of the same index. Every edge is then the
/// same blend of its two end states, so its length never exceeds the longer of the two (the
/// net unfolding after a failed close, `docs/paper_map.md`, "Re-seeking").
///
/// ```
/// use stringnet_math::{formation::unfold_hemisphere_to_plane, Vec3};
/// let (h, p) = (Vec3::new(3.0, 4.0, -5.0), Vec3::new(4.5, 6.0, 0.0));
/// assert_eq!(unfold_hemisphere_to_plane(h, p, 5.0, 0.0), Vec3::new(3.0, 4.0, 0.0));
/// assert_eq!(unfold_hemisphere_to_plane(h, p, 5.0, 1.0), p);
/// ```
pub fn unfold_hemisphere_to_plane(
    hemisphere_in_body: Vec3,
    plane_in_body: Vec3,
    rho_sn_m: f64,
    x: f64,
) -> Vec3 {
    (1.0 - x) * (hemisphere_in_body + rho_sn_m * Vec3::Z) + x * plane_in_body
}

/// Lemma 1's upper bound on the plane's scale, `k_pl ≤ R̄_sb / R_hs^max`, from the edge limit and
/// the hemisphere's longest open-net edge (both in m).
///
/// # Errors
/// Either length not finite and `> 0` (error naming it).
///
/// ```
/// use stringnet_math::formation::k_pl_upper_bound;
/// assert_eq!(k_pl_upper_bound(84.6, 60.0).unwrap(), 1.41);
/// ```
pub fn k_pl_upper_bound(max_edge_m: f64, hemisphere_max_edge_m: f64) -> Result<f64, ParamError> {
    Ok(positive("max_edge_m", max_edge_m)? / positive("hemisphere_max_edge_m", hemisphere_max_edge_m)?)
}

/// Whether the sphere→hemisphere cut `φ = ±π` separates two azimuths in `(−π, π]`.
fn crosses_cut(phi_j: f64, phi_k: f64) -> bool {
    (phi_j - phi_k).abs() > PI
}

/// The open net of a closed net on points with azimuths `phi` (paper frame): the faces that do not
/// cross the cut `φ = ±π`, with their edges.
pub fn open_net_from_closed(closed: &NetTopology, phi: &[f64]) -> NetTopology {
    let faces = closed
        .faces
        .iter()
        .copied()
        .filter(|f| (0..3).all(|r| !crosses_cut(phi[f[r]], phi[f[(r + 1) % 3]])))
        .collect();
    NetTopology::from_faces(faces)
}

/// Number of trial turns of the configuration about the apex axis when placing the cut.
const CUT_TURNS: usize = 360;

/// Distance of a unit point from the cut half-plane `{y = 0, x ≤ 0}` (paper frame).
fn cut_clearance(p: Vec3) -> f64 {
    if p.x <= 0.0 { p.y.abs() } else { p.x.hypot(p.y) }
}

/// Places the cut (decision, the paper is silent): the configuration keeps its apex direction
/// (paper `+x`) and is turned about it by the angle, among `CUT_TURNS` equally spaced ones, that
/// keeps every point farthest from the cut half-plane `φ = ±π`; if that cut does not leave a disk,
/// the next best turn is tried. Returns the turned points and their open net.
fn place_cut(unit: &[Vec3], closed: &NetTopology) -> Result<(Vec<Vec3>, NetTopology), MeshError> {
    let turn = |alpha: f64| Mat3::from_rotation_x(alpha);
    let mut candidates: Vec<(f64, usize)> = (0..CUT_TURNS)
        .map(|i| {
            let r = turn(2.0 * PI * i as f64 / CUT_TURNS as f64);
            (unit.iter().map(|p| cut_clearance(r * *p)).fold(f64::INFINITY, f64::min), i)
        })
        .collect();
    candidates.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let mut first_error = None;
    for (_, i) in candidates {
        let r = turn(2.0 * PI * i as f64 / CUT_TURNS as f64);
        let turned: Vec<Vec3> = unit.iter().map(|p| r * *p).collect();
        let phi: Vec<f64> = turned.iter().map(|p| polar_azimuth(*p).1).collect();
        let open = open_net_from_closed(closed, &phi);
        match validate_open_net(&open, unit.len()) {
            Ok(()) => return Ok((turned, open)),
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    Err(first_error.unwrap_or(MeshError::TooFewPoints { n: unit.len() }))
}

/// The three formations of `n` defenders with their nets (paper §III). All slots are in the body
/// frame (see the module docs); index `l` is the same defender everywhere.
#[derive(Debug, Clone, PartialEq)]
pub struct Formations {
    /// Number of defenders `N_d`.
    pub n: usize,
    /// Sphere radius `ρ_sn` [m].
    pub radius_m: f64,
    /// Plane scale `k_pl` (the disk's radius is `k_pl ρ_sn`).
    pub k_pl: f64,
    /// Sphere slots `M ξ^{sp0}_l` [m; body].
    pub sphere_in_body: Vec<Vec3>,
    /// Hemisphere slots `M ξ^{hs0}_l` [m; body]; apex toward `−z_body`.
    pub hemisphere_in_body: Vec<Vec3>,
    /// Planar slots `k_pl (x, y, 0)` of the hemisphere slots [m; body]; normal `+z_body`.
    pub plane_in_body: Vec<Vec3>,
    /// Closed net of the sphere (convex hull).
    pub closed_net: NetTopology,
    /// Open net of the hemisphere and the plane (the closed net minus what crosses the cut).
    pub open_net: NetTopology,
    /// Thomson energy `Σ_{i<j} 1/|x_i − x_j|` of the unit-sphere configuration.
    pub energy_unit: f64,
    /// Per slot `(sin θ, cos θ, φ)` in the paper frame, for the azimuth morph.
    angles: Vec<(f64, f64, f64)>,
}

/// The three formations of `n ≥ 4` defenders on a sphere of radius `radius_m`, the plane scaled by
/// `k_pl`, from the Thomson configuration `thomson::configuration(n)`.
///
/// # Errors
/// `n < 4`, a radius or `k_pl` not finite and `> 0` (errors naming the field), or a net that does
/// not validate.
///
/// ```
/// use stringnet_math::formation::formations;
/// let f = formations(20, 73.56, 1.0).unwrap();
/// assert_eq!((f.closed_net.edges.len(), f.closed_net.faces.len()), (54, 36));
/// assert!((f.sphere_max_edge_m() / 73.56 - 1.084).abs() < 2e-3);
/// ```
pub fn formations(n: usize, radius_m: f64, k_pl: f64) -> Result<Formations, FormationError> {
    if n < 4 {
        return Err(ParamError::new("n_defenders", n, ">= 4").into());
    }
    let solution = thomson::configuration(n)?;
    Formations::from_unit_sphere(&solution.points, radius_m, k_pl)
}

impl Formations {
    /// The formations built on given points on the unit sphere (paper frame), e.g. a Thomson
    /// configuration; points off the unit sphere are projected onto it.
    ///
    /// # Errors
    /// Fewer than 4 points, a radius or `k_pl` not finite and `> 0`, a zero point, or nets that do
    /// not validate (duplicate points, points not in convex position, a cut that is not a disk).
    pub fn from_unit_sphere(points: &[Vec3], radius_m: f64, k_pl: f64) -> Result<Self, FormationError> {
        let n = points.len();
        if n < 4 {
            return Err(ParamError::new("n_defenders", n, ">= 4").into());
        }
        let radius_m = positive("radius_m", radius_m)?;
        let k_pl = positive("k_pl", k_pl)?;
        if let Some(index) = points.iter().position(|p| !p.is_finite() || p.length() == 0.0) {
            return Err(MeshError::NonFinitePoint { index }.into());
        }
        let given: Vec<Vec3> = points.iter().map(|p| p.normalize()).collect();
        let closed_net = closed_net_from_hull(&given)?;
        let (unit, open_net) = place_cut(&given, &closed_net)?;
        let angles: Vec<(f64, f64, f64)> = unit
            .iter()
            .map(|p| {
                let (theta, phi) = polar_azimuth(*p);
                let (st, ct) = theta.sin_cos();
                (st, ct, phi)
            })
            .collect();
        let m = body_from_paper();
        let sphere_in_body = unit.iter().map(|p| m * (radius_m * *p)).collect();
        let mut f = Self {
            n,
            radius_m,
            k_pl,
            sphere_in_body,
            hemisphere_in_body: vec![Vec3::ZERO; n],
            plane_in_body: Vec::new(),
            closed_net,
            open_net,
            energy_unit: thomson::energy(&unit),
            angles,
        };
        let mut hemisphere = vec![Vec3::ZERO; n];
        f.write_slots_at_azimuth_scale(0.5, &mut hemisphere);
        f.plane_in_body = hemisphere.iter().map(|p| map_hemisphere_to_plane(*p, k_pl)).collect();
        f.hemisphere_in_body = hemisphere;
        Ok(f)
    }

    /// The same formations with the plane rescaled to `k_pl`.
    ///
    /// # Errors
    /// `k_pl` not finite and `> 0`.
    pub fn with_k_pl(mut self, k_pl: f64) -> Result<Self, ParamError> {
        self.k_pl = positive("k_pl", k_pl)?;
        self.plane_in_body =
            self.hemisphere_in_body.iter().map(|p| map_hemisphere_to_plane(*p, k_pl)).collect();
        Ok(self)
    }

    /// Slots of the sphere→hemisphere morph at azimuth scale `s` [m; body]: `M ρ_sn (θ, s φ)`;
    /// `s = ½` is the hemisphere, `s = 1` the sphere. `s` is clamped to `[½, 1]` (NaN → ½).
    pub fn slots_at_azimuth_scale(&self, s: f64) -> Vec<Vec3> {
        let mut out = vec![Vec3::ZERO; self.n];
        self.write_slots_at_azimuth_scale(s, &mut out);
        out
    }

    /// [`Self::slots_at_azimuth_scale`] into a buffer (no allocation); writes
    /// `min(out.len(), n)` slots.
    pub fn write_slots_at_azimuth_scale(&self, s: f64, out: &mut [Vec3]) {
        let s = if s.is_nan() { 0.5 } else { s.clamp(0.5, 1.0) };
        let m = body_from_paper();
        for (slot, &(st, ct, phi)) in out.iter_mut().zip(&self.angles) {
            let (sp, cp) = (s * phi).sin_cos();
            *slot = m * (self.radius_m * Vec3::new(st * cp, st * sp, ct));
        }
    }

    /// Longest closed-net edge of the sphere, `R_sb^max` [m].
    pub fn sphere_max_edge_m(&self) -> f64 {
        max_edge_length(&self.sphere_in_body, &self.closed_net.edges).unwrap_or(0.0)
    }

    /// Longest open-net edge of the hemisphere, `R_hs^max` [m].
    pub fn hemisphere_max_edge_m(&self) -> f64 {
        max_edge_length(&self.hemisphere_in_body, &self.open_net.edges).unwrap_or(0.0)
    }

    /// Longest open-net edge of the plane [m].
    pub fn plane_max_edge_m(&self) -> f64 {
        max_edge_length(&self.plane_in_body, &self.open_net.edges).unwrap_or(0.0)
    }

    /// The smallest distance between two slots of the same formation, over the plane, the
    /// hemisphere and the sphere [m]: two defenders sitting on their slots are never closer
    /// (`docs/paper_map.md`, "Geometry rules (issue 9)"). The plane's orthographic projection
    /// (eq. 6) compresses the hemisphere's rim (`dρ_pl = k_pl ρ_sn cos θ dθ`), so the plane
    /// usually holds the minimum. `f64::INFINITY` for fewer than two slots.
    pub fn min_slot_separation_m(&self) -> f64 {
        [&self.plane_in_body, &self.hemisphere_in_body, &self.sphere_in_body]
            .into_iter()
            .map(|slots| min_pair_distance_m(slots))
            .fold(f64::INFINITY, f64::min)
    }

    /// The longest attached edge over the hemisphere → sphere morph [m]: the maximum over
    /// `s ∈ [½, 1]` of the open-net edges at [`Self::slots_at_azimuth_scale`]`(s)` (the open net
    /// stays attached until the closed net attaches at the end of the morph).
    ///
    /// An edge `(j, k)` at azimuth scale `s` has `|ξ_j − ξ_k|² = ρ_sn² (2 − 2 (sin θ_j sin θ_k
    /// cos(s Δφ) + cos θ_j cos θ_k))`, which grows with `s` while `s |Δφ| ≤ π`; open-net edges
    /// never cross the cut, so `|Δφ| ≤ π` and every open-net edge is longest at `s = 1`. The
    /// maximum is therefore the longest open-net edge on the sphere slots, which is at most
    /// [`Self::sphere_max_edge_m`]: the morph path itself never exceeds the sphere's own longest
    /// edge (a test samples `s` to check it).
    pub fn max_edge_during_morph_m(&self) -> f64 {
        max_edge_length(&self.sphere_in_body, &self.open_net.edges).unwrap_or(0.0)
    }

    /// The fastest slot speed of the morph [m/s] when the azimuth scale follows the smoothstep
    /// `s(t) = ½ + ½ (3x² − 2x³)`, `x = t / morph_duration_s`: `|∂ξ/∂s| = ρ_sn sin θ |φ|` and
    /// `max ṡ = 0.75 / morph_duration_s`, so the peak is `0.75 ρ_sn max_l(sin θ_l |φ_l|) / T`.
    /// A defender slower than this lags its slot, and the attached edges then exceed the slots'
    /// own (`docs/paper_map.md`, "Geometry rules (issue 9)"). Infinite for a duration that is not
    /// `> 0`.
    pub fn max_slot_speed_during_morph_mps(&self, morph_duration_s: f64) -> f64 {
        if morph_duration_s.is_nan() || morph_duration_s <= 0.0 {
            return f64::INFINITY;
        }
        let reach = self.angles.iter().map(|&(st, _, phi)| st * phi.abs()).fold(0.0, f64::max);
        0.75 * self.radius_m * reach / morph_duration_s
    }

    /// The shortest smoothstep morph duration [s] whose fastest slot moves at no more than
    /// `max_slot_speed_mps` (the inverse of [`Self::max_slot_speed_during_morph_mps`]); infinite
    /// for a speed that is not `> 0`.
    pub fn morph_duration_for_slot_speed_s(&self, max_slot_speed_mps: f64) -> f64 {
        if max_slot_speed_mps.is_nan() || max_slot_speed_mps <= 0.0 {
            return f64::INFINITY;
        }
        self.max_slot_speed_during_morph_mps(1.0) / max_slot_speed_mps
    }

    /// Lemma 1's bound `R̄_sb / R_hs^max` on `k_pl` for the edge limit `max_edge_m`.
    ///
    /// # Errors
    /// `max_edge_m` not finite and `> 0`.
    pub fn k_pl_bound(&self, max_edge_m: f64) -> Result<f64, ParamError> {
        k_pl_upper_bound(max_edge_m, self.hemisphere_max_edge_m())
    }
}

/// The smallest distance between two of `points` [m]; `f64::INFINITY` for fewer than two.
fn min_pair_distance_m(points: &[Vec3]) -> f64 {
    let mut best_sq = f64::INFINITY;
    for (i, p) in points.iter().enumerate() {
        for q in &points[i + 1..] {
            best_sq = best_sq.min(p.distance_squared(*q));
        }
    }
    best_sq.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::validate_closed_net;
    use crate::test_support::random_unit_points;
    use proptest::prelude::*;

    fn edge_len(p: &[Vec3], [j, k]: [usize; 2]) -> f64 {
        p[j].distance(p[k])
    }

    #[test]
    fn body_placement_apex_at_minus_z_cut_at_plus_z() {
        let m = body_from_paper();
        assert!((m * Vec3::Z - Vec3::X).length() < 1e-15);
        assert!((m * -Vec3::X - Vec3::Z).length() < 1e-15);
        let f = formations(20, 73.56, 1.0).unwrap();
        // Hemisphere: every slot has z_body ≤ 0 (paper x ≥ 0), the lowest reaches toward −ρ_sn.
        assert!(f.hemisphere_in_body.iter().all(|p| p.z <= 1e-9));
        // Plane: z = 0, inside the disk of radius k_pl ρ_sn.
        assert!(f.plane_in_body.iter().all(|p| p.z == 0.0 && p.length() <= 73.56 + 1e-9));
        // Every edge the cut removes passes over the far-side half-plane {y = 0, z > 0} (body).
        for e in f.closed_net.edges.iter().filter(|e| f.open_net.edges.binary_search(e).is_err()) {
            let (a, b) = (f.sphere_in_body[e[0]], f.sphere_in_body[e[1]]);
            if a.y * b.y > 0.0 {
                continue; // an uncut edge of a face the cut removed
            }
            let t = a.y / (a.y - b.y);
            assert!(a.z + t * (b.z - a.z) > 0.0, "cut edge {e:?} crosses on the near side");
        }
    }

    #[test]
    fn morph_ends_are_hemisphere_and_sphere() {
        let f = formations(20, 50.0, 1.2).unwrap();
        let at_half = f.slots_at_azimuth_scale(0.5);
        let at_one = f.slots_at_azimuth_scale(1.0);
        // Bit for bit at s = ½: the enclosing phase reads the stored hemisphere before the morph.
        assert_eq!(at_half, f.hemisphere_in_body);
        for (l, one) in at_one.iter().enumerate() {
            assert!((*one - f.sphere_in_body[l]).length() < 1e-9);
            assert!(
                (f.plane_in_body[l] - map_hemisphere_to_plane(f.hemisphere_in_body[l], 1.2)).length() < 1e-12
            );
        }
        assert_eq!(f.slots_at_azimuth_scale(f64::NAN), at_half);
        assert_eq!(f.slots_at_azimuth_scale(2.0), at_one);
    }

    #[test]
    fn open_net_of_20_is_a_disk_and_keeps_most_of_the_sphere() {
        let f = formations(20, 73.56, 1.0).unwrap();
        validate_open_net(&f.open_net, 20).unwrap();
        let removed = f.closed_net.faces.len() - f.open_net.faces.len();
        assert!((2..=12).contains(&removed), "{removed} faces removed");
        // Open-net edges are closed-net edges (same indices).
        assert!(f.open_net.edges.iter().all(|e| f.closed_net.edges.binary_search(e).is_ok()));
    }

    #[test]
    fn nets_validate_for_every_n_from_4_to_60() {
        for n in 4..=60 {
            let f = formations(n, 1.0, 1.0).unwrap_or_else(|e| panic!("n = {n}: {e}"));
            validate_closed_net(&f.closed_net, n).unwrap();
            validate_open_net(&f.open_net, n).unwrap();
            assert_eq!(f.closed_net.edges.len(), 3 * n - 6);
        }
    }

    #[test]
    fn bad_parameters_are_rejected() {
        assert!(matches!(formations(3, 1.0, 1.0), Err(FormationError::Param(e)) if e.field == "n_defenders"));
        assert!(matches!(formations(8, -1.0, 1.0), Err(FormationError::Param(e)) if e.field == "radius_m"));
        assert!(matches!(formations(8, 1.0, f64::NAN), Err(FormationError::Param(e)) if e.field == "k_pl"));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        #[test]
        fn hemisphere_edges_not_longer_than_the_sphere_edges_they_come_from(n in 8usize..80, seed in any::<u64>()) {
            let Ok(f) = Formations::from_unit_sphere(&random_unit_points(n, seed), 10.0, 1.0) else {
                return Ok(()); // a random cut may not leave a disk; Thomson nets are tested above
            };
            for &e in &f.open_net.edges {
                prop_assert!(edge_len(&f.hemisphere_in_body, e) <= edge_len(&f.sphere_in_body, e) + 1e-9);
            }
            // The morph: each open-net edge shrinks monotonically from s = 1 to s = ½.
            let mid = f.slots_at_azimuth_scale(0.75);
            for &e in &f.open_net.edges {
                prop_assert!(edge_len(&mid, e) <= edge_len(&f.sphere_in_body, e) + 1e-9);
                prop_assert!(edge_len(&f.hemisphere_in_body, e) <= edge_len(&mid, e) + 1e-9);
            }
        }

        #[test]
        fn planar_edges_not_longer_than_k_pl_times_hemisphere_edges(n in 8usize..80, seed in any::<u64>(), k in 0.1f64..3.0) {
            let Ok(f) = Formations::from_unit_sphere(&random_unit_points(n, seed), 10.0, k) else { return Ok(()) };
            for &e in &f.open_net.edges {
                prop_assert!(edge_len(&f.plane_in_body, e) <= k * edge_len(&f.hemisphere_in_body, e) + 1e-9);
            }
        }

        #[test]
        fn lemma1_planar_edges_within_limit(n in 4usize..60, slack in 1.0001f64..1.5, frac in 0.01f64..1.0) {
            // Any R̄ the sphere satisfies: R̄ = slack · R_sb^max.
            let f = formations(n, 73.56, 1.0).unwrap();
            let max_edge_m = slack * f.sphere_max_edge_m();
            let bound = f.k_pl_bound(max_edge_m).unwrap();
            prop_assert!(bound > 1.0);
            let plane = f.with_k_pl(frac * bound).unwrap();
            prop_assert!(plane.plane_max_edge_m() < max_edge_m);
        }
    }
}
