//! Impenetrable nets: attacker–net contacts resolved over one integration step (design "Attackers",
//! ARCHITECTURE step 5 "Constrain").
//!
//! An attached net face is never crossed. "Crossed" is judged in the face's moving frame: with
//! the attacker going `p0 → p1` and the face's corners (defenders) `a0,b0,c0 → a1,b1,c1` over the
//! step, all linearly in the step fraction `t`, the attacker must not pass through the triangle
//! (`stringnet_math::geometry::point_crosses_moving_triangle`, the coplanarity cubic). So a face
//! that sweeps over a slow attacker is a crossing too.
//!
//! Resolution of a crossing of face `f` with barycentric weights `w` at `t*`: the component of the
//! attacker's velocity relative to the face point (`v_f = Σ w_k v_k(1)`, barycentric interpolation
//! of the corner velocities) along the face normal `n̂1` is removed when it points into the face,
//! and the position matches that velocity (`docs/paper_map.md`, "Geometry rules (issue 9)"): the
//! attacker rides the face point from `t*` to the end of the step, `x1 = Σ w_k c_k(1)`, keeps the
//! tangential part of its motion relative to the face over the rest of the step,
//! `(1 − t*) (d_rel − (d_rel·n̂1) n̂1)` with `d_rel = (p1 − p0) − (x1 − Σ w_k c_k(0))`, and is put
//! `skin_m` off the face toward the side it came from. So over the step its displacement is its
//! own minus the normal part of its relative motion after `t*`, the same change its velocity gets:
//! a sliding attacker no longer loses its tangential motion while keeping its tangential velocity.
//! Only the first pass slides: a re-test means the slide met a neighbouring face, which stops it.
//! The new motion `p0 → p1` is tested again (up to [`MAX_PASSES`] times), so a resolution next to
//! an edge cannot push the attacker through the neighbouring face. If crossings remain after the
//! last pass (never seen in the tests), the attacker is carried with the face point it was nearest
//! at the start of the step and the case is counted in [`ContactSummary::unresolved`].
//!
//! Edges are the borders of the faces: the crossing test counts a path through an edge or a
//! corner of a face (closed triangle). A string edge that borders no face is not a barrier for a
//! point attacker (it is crossed only on a set of measure zero).
//!
//! Culling: a bounding sphere for the whole net; a box per face (its six corner positions over the
//! step) against the box of every attacker path, grown by what [`MAX_PASSES`] resolutions can add
//! (each moves an attacker onto a face that met the previous box, so by at most the largest face
//! box plus the skin), so faces out of every attacker's reach cost a few comparisons; for the
//! rest, a bounding sphere per face and per attacker path (the segment `p0 p1`), a uniform grid
//! over the face spheres (`SphereGrid`), and a plane test (a face farther from the path's start
//! than the step's largest motion cannot be reached); only the remaining pairs solve the cubic.
//! The cost does not grow with faces out of reach beyond those few comparisons.
//!
//! # References
//! - Zhang, Chipade, Panagou, ACC 2021, Definition 1 (the StringNet as a physical barrier).
//! - X. Provot, *Collision and self-collision handling in cloth model dedicated to design
//!   garments*, Graphics Interface 1997 (continuous point–triangle collision).

use stringnet_math::Vec3;
use stringnet_math::geometry::{
    MovingCrossing, SphereGrid, closest_point_on_triangle, point_crosses_moving_triangle,
    point_inside_closed_net,
};
use stringnet_math::param::{ParamError, positive};

use crate::net_clearance::NetClearance;

/// How many times one attacker's corrected motion is re-tested within a step.
pub const MAX_PASSES: usize = 4;

/// How far, in skins, the wedge fallback moves an attacker from the corner it is wedged in
/// toward the inside of its closed net.
pub const WEDGE_STEP_SKINS: f64 = 20.0;

/// The attached net over one step: corner (defender) positions at both ends of the step, corner
/// velocities at the end, and the attached faces (indices into the corner arrays).
#[derive(Debug, Clone, Copy)]
pub struct NetStep<'a> {
    /// Corner positions [m; world] at the start of the step.
    pub corners_before_m: &'a [Vec3],
    /// Corner positions [m; world] at the end of the step.
    pub corners_after_m: &'a [Vec3],
    /// Corner velocities [m/s; world] at the end of the step.
    pub corner_velocities_after_mps: &'a [Vec3],
    /// Attached faces `[j, k, l]` by corner index.
    pub faces: &'a [[usize; 3]],
}

/// One resolved contact (time-free; the caller knows the step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactEvent {
    /// Attacker index.
    pub attacker: usize,
    /// Index of the face in [`NetStep::faces`].
    pub face: usize,
    /// Where the attacker was put [m; world], `skin_m` off the face.
    pub point_m: Vec3,
    /// `true` when this attacker had no contact in the previous `onset_gap_steps` steps: the
    /// start of a contact episode (an attacker pushing on the net touches it every few steps).
    pub onset: bool,
}

/// Totals of one call to [`NetContactResolver::resolve`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ContactSummary {
    /// Number of resolved contacts (events pushed).
    pub contacts: usize,
    /// Contacts that started an episode (`onset`).
    pub onsets: usize,
    /// Attackers whose motion still crossed a face after [`MAX_PASSES`] passes and were carried
    /// with the net instead.
    pub unresolved: usize,
}

/// Checked parameters of the contact resolver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NetContactParams {
    skin_m: f64,
    onset_gap_steps: u32,
}

impl NetContactParams {
    /// `skin_m` (> 0, m): how far off a face a stopped attacker is put, on the side it came from
    /// (default 1e-3 m, far below any physical scale yet far above round-off at 1 km);
    /// `onset_gap_steps`: contact-free steps that separate two contact episodes (default 10).
    pub fn new(skin_m: f64, onset_gap_steps: u32) -> Result<Self, ParamError> {
        Ok(Self { skin_m: positive("skin_m", skin_m)?, onset_gap_steps })
    }

    /// Offset of a stopped attacker from the face, m.
    pub fn skin_m(&self) -> f64 {
        self.skin_m
    }
}

impl Default for NetContactParams {
    fn default() -> Self {
        Self { skin_m: 1e-3, onset_gap_steps: 10 }
    }
}

/// Resolves attacker–net contacts step after step; holds scratch memory (face bounding spheres)
/// and, per attacker, the steps since its last contact (for [`ContactEvent::onset`]).
#[derive(Debug, Clone, Default)]
pub struct NetContactResolver {
    params: NetContactParams,
    faces: Vec<FaceCache>,
    face_boxes: Vec<Option<(Vec3, Vec3)>>,
    spheres: Vec<(Vec3, f64)>,
    grid: SphereGrid,
    path_boxes: Vec<(Vec3, Vec3)>,
    /// Per corner, the box (min, max) [m; world] of its positions at both ends of the step.
    corner_boxes: Vec<(Vec3, Vec3)>,
    /// Per corner, the sides of the paths' grown union box that its box lies wholly beyond
    /// (bits 0–2: below in x, y, z; bits 3–5: above).
    corner_outcodes: Vec<u32>,
    steps_since_contact: Vec<u32>,
    /// The last contact-free step's clearance (scratch: with none the full test runs).
    clearance: NetClearance,
}

impl NetContactResolver {
    /// A resolver with the given parameters.
    pub fn new(params: NetContactParams) -> Self {
        Self {
            params,
            faces: Vec::new(),
            face_boxes: Vec::new(),
            spheres: Vec::new(),
            grid: SphereGrid::default(),
            path_boxes: Vec::new(),
            corner_boxes: Vec::new(),
            corner_outcodes: Vec::new(),
            steps_since_contact: Vec::new(),
            clearance: NetClearance::default(),
        }
    }

    /// Resolve the contacts of one step. `attackers_before_m` are the attackers' positions at the
    /// start of the step; `positions_m` and `velocities_mps` hold their integrated states at the
    /// end and are corrected in place. Events are appended to `events` (in attacker order). Faces
    /// naming a corner out of range are ignored.
    ///
    /// First the clearance certificate of an earlier step ([`NetClearance`]): when it proves that
    /// no path comes near a face, nothing else is tested; otherwise the full test, after which
    /// the end of the step may be certified.
    pub fn resolve(
        &mut self,
        net: &NetStep<'_>,
        attackers_before_m: &[Vec3],
        positions_m: &mut [Vec3],
        velocities_mps: &mut [Vec3],
        events: &mut Vec<ContactEvent>,
    ) -> ContactSummary {
        let n_att = attackers_before_m.len().min(positions_m.len()).min(velocities_mps.len());
        if self.steps_since_contact.len() != n_att {
            self.steps_since_contact = vec![u32::MAX; n_att];
        }
        if self.clearance.proves_no_contact(
            net.faces,
            net.corners_before_m,
            net.corners_after_m,
            &attackers_before_m[..n_att],
            &positions_m[..n_att],
        ) {
            self.count_a_step_without_contact();
            return ContactSummary::default();
        }
        let summary =
            self.resolve_full(net, &attackers_before_m[..n_att], positions_m, velocities_mps, events);
        let skin_m = self.params.skin_m;
        self.clearance.after_full_test(
            net.faces,
            net.corners_after_m,
            &positions_m[..n_att],
            skin_m,
            summary.contacts == 0,
        );
        summary
    }

    /// Every attacker's steps since its last contact, one more.
    fn count_a_step_without_contact(&mut self) {
        for s in &mut self.steps_since_contact {
            *s = s.saturating_add(1);
        }
    }

    /// The full test of one step (see [`Self::resolve`]): the culls, then every attacker's passes.
    fn resolve_full(
        &mut self,
        net: &NetStep<'_>,
        attackers_before_m: &[Vec3],
        positions_m: &mut [Vec3],
        velocities_mps: &mut [Vec3],
        events: &mut Vec<ContactEvent>,
    ) -> ContactSummary {
        let n_att = attackers_before_m.len();
        let (positions_m, velocities_mps) = (&mut positions_m[..n_att], &mut velocities_mps[..n_att]);
        let mut summary = ContactSummary::default();
        // Two culls, each proving that the step has no contact: the face boxes first (a swarm
        // inside a closed net is near the net's bounding sphere at every step, so the sphere
        // would not cull it), then the bounding sphere of every corner over the step. The face
        // cache is built only when some attacker path comes near both (cost O(corners + faces +
        // attackers) otherwise).
        let meets_a_face_box = self.some_face_box_meets_a_path(net, attackers_before_m, positions_m);
        let net_sphere = if meets_a_face_box {
            bounding_sphere(net.corners_before_m.iter().chain(net.corners_after_m))
        } else {
            None
        };
        let near = |(c, r): (Vec3, f64), p0: Vec3, p1: Vec3| {
            (0.5 * (p0 + p1)).distance(c) <= r + 0.5 * p0.distance(p1) + self.params.skin_m
        };
        let any_near = net_sphere.is_some_and(|sphere| {
            attackers_before_m.iter().zip(positions_m.iter()).any(|(p0, p1)| near(sphere, *p0, *p1))
        });
        if !any_near {
            self.count_a_step_without_contact();
            return summary;
        }
        self.build_face_cache(net, attackers_before_m, positions_m);
        for (i, p0) in attackers_before_m.iter().enumerate() {
            let hits_before = summary.contacts;
            self.resolve_one(net, net_sphere, i, *p0, positions_m, velocities_mps, events, &mut summary);
            let s = &mut self.steps_since_contact[i];
            *s = if summary.contacts > hits_before { 0 } else { s.saturating_add(1) };
        }
        summary
    }

    /// Whether some face's box over the step meets some attacker path's box, both grown by the
    /// skin and a round-off margin (relative 1e-6 of the face's box, far above the crossing test's
    /// barycentric tolerance of 1e-9, plus 1e-9 of the coordinates). A first-pass crossing lies in
    /// both boxes, so when none meet there is no contact this step: the exact fast path of an
    /// attacker inside a closed net away from its faces (`docs/performance.md`). A face's box is
    /// the box of its three corners' boxes over the step (each corner's once: corners are shared
    /// by several faces), the same bounds as over its six positions when all are finite; with a
    /// non-finite corner the full path decides (as for a non-finite attacker).
    fn some_face_box_meets_a_path(&mut self, net: &NetStep<'_>, before_m: &[Vec3], after_m: &[Vec3]) -> bool {
        if before_m.iter().chain(after_m).any(|p| !p.is_finite()) {
            return true; // the full path decides (glam's `min`/`max` would drop a NaN)
        }
        self.corner_boxes.clear();
        // The sum of the corners' moves is finite only if every corner is (or it overflows: then
        // the full path decides too, which is always exact).
        let mut moves_sum = Vec3::ZERO;
        self.corner_boxes.extend(net.corners_before_m.iter().zip(net.corners_after_m).map(|(p0, p1)| {
            moves_sum += *p1 - *p0;
            (p0.min(*p1), p0.max(*p1))
        }));
        if !moves_sum.is_finite() {
            return true;
        }
        self.path_boxes.clear();
        self.path_boxes.extend(before_m.iter().zip(after_m).map(|(p0, p1)| (p0.min(*p1), p0.max(*p1))));
        // The union of the (finite) path boxes: a face box that misses it misses every path box,
        // so most faces cost one box test instead of one per attacker.
        let (mut all_lo, mut all_hi) = (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY));
        for (p_lo, p_hi) in &self.path_boxes {
            all_lo = all_lo.min(*p_lo);
            all_hi = all_hi.max(*p_hi);
        }
        let skin = self.params.skin_m;
        // Outcodes (Cohen–Sutherland) against the union box grown by twice the largest face margin
        // (`grown_box`'s over the whole net's box: the skin, 1e-6 of the net's size, 1e-9 of its
        // coordinates, so at least every face's, with room to spare for the comparisons'
        // round-off): a face whose three corners lie beyond one side has its grown box beyond that
        // side of the union box, so the test below would reject it; a few bit operations reject
        // it first. An overflowing margin rejects nothing.
        let (net_lo, net_hi) =
            self.corner_boxes.iter().fold(
                (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY)),
                |(lo, hi), (c_lo, c_hi)| (lo.min(*c_lo), hi.max(*c_hi)),
            );
        let (_, net_grown_hi) = grown_box(net_lo, net_hi, skin);
        let margin = Vec3::splat(2.0 * (net_grown_hi - net_hi).max_element());
        let (out_lo, out_hi) = (all_lo - margin, all_hi + margin);
        self.corner_outcodes.clear();
        self.corner_outcodes.extend(
            self.corner_boxes
                .iter()
                .map(|(lo, hi)| hi.cmplt(out_lo).bitmask() | lo.cmpgt(out_hi).bitmask() << 3),
        );
        let outcodes = &self.corner_outcodes;
        net.faces.iter().any(|face| {
            if let [Some(a), Some(b), Some(c)] = face.map(|j| outcodes.get(j))
                && a & b & c != 0
            {
                return false;
            }
            let Some((lo, hi)) = grown_face_box(&self.corner_boxes, *face, skin) else { return false };
            !(all_lo.cmpgt(hi).any() || all_hi.cmplt(lo).any())
                && self.path_boxes.iter().any(|(p_lo, p_hi)| !(p_lo.cmpgt(hi).any() || p_hi.cmplt(lo).any()))
        })
    }

    /// Bounds over the step of the faces that some attacker path may cross within the step's
    /// passes, and the grid over them (faces naming a corner out of range are skipped).
    fn build_face_cache(&mut self, net: &NetStep<'_>, before_m: &[Vec3], after_m: &[Vec3]) {
        self.faces.clear();
        self.face_boxes.clear();
        let mut largest_box_m: f64 = 0.0;
        for face in net.faces {
            let bounds = face_corners(net, *face).map(|([a0, b0, c0], [a1, b1, c1])| {
                // Written out (not a chained fold): this runs for every face on every step a net is near.
                let lo = a0.min(b0).min(c0).min(a1.min(b1).min(c1));
                let hi = a0.max(b0).max(c0).max(a1.max(b1).max(c1));
                largest_box_m = largest_box_m.max((hi - lo).max_element());
                (lo, hi)
            });
            self.face_boxes.push(bounds);
        }
        // A crossing point lies in both the path's box and the face's box; a resolution puts the
        // attacker within `skin` of a face that met the box of that pass. So every path tested
        // over the passes lies in the box of the original paths grown by passes × (largest face
        // box + skin). The round-off margin is relative to the coordinates.
        let (mut lo, mut hi) = (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY));
        for p in before_m.iter().chain(after_m) {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let margin = 1e-9 * (1.0 + lo.abs().max(hi.abs()).max_element());
        let grow = Vec3::splat((MAX_PASSES + 1) as f64 * (largest_box_m + self.params.skin_m) + margin);
        let (lo, hi) = (lo - grow, hi + grow);
        for (f, face) in net.faces.iter().enumerate() {
            let Some((face_lo, face_hi)) = self.face_boxes[f] else { continue };
            if face_lo.cmpgt(hi).any() || face_hi.cmplt(lo).any() {
                continue;
            }
            let Some((tri0, tri1)) = face_corners(net, *face) else { continue };
            let centre = (tri0[0] + tri0[1] + tri0[2] + tri1[0] + tri1[1] + tri1[2]) / 6.0;
            let radius =
                tri0.iter().chain(&tri1).map(|v| v.distance_squared(centre)).fold(0.0, f64::max).sqrt();
            let normal = (tri0[1] - tri0[0]).cross(tri0[2] - tri0[0]).normalize_or_zero();
            let max_disp = (0..3).map(|k| tri0[k].distance_squared(tri1[k])).fold(0.0, f64::max).sqrt();
            self.faces.push(FaceCache {
                face: f,
                centre,
                radius,
                normal,
                plane_offset: normal.dot(tri0[0]),
                max_disp,
            });
        }
        self.spheres.clear();
        self.spheres.extend(self.faces.iter().map(|f| (f.centre, f.radius)));
        let max_radius = self.spheres.iter().map(|s| s.1).fold(0.0, f64::max);
        self.grid.rebuild(&self.spheres, (2.0 * max_radius).max(1.0));
    }

    #[allow(clippy::too_many_arguments)]
    fn resolve_one(
        &self,
        net: &NetStep<'_>,
        net_sphere: Option<(Vec3, f64)>,
        i: usize,
        p0: Vec3,
        positions_m: &mut [Vec3],
        velocities_mps: &mut [Vec3],
        events: &mut Vec<ContactEvent>,
        summary: &mut ContactSummary,
    ) {
        let Some((net_c, net_r)) = net_sphere else { return };
        let skin = self.params.skin_m;
        let mut last_face = None;
        for pass in 0..MAX_PASSES {
            let p1 = positions_m[i];
            let seg_c = 0.5 * (p0 + p1);
            let seg_r = 0.5 * p0.distance(p1) + skin;
            if seg_c.distance(net_c) > seg_r + net_r {
                return;
            }
            let Some((f, hit)) = self.earliest_crossing(net, p0, p1, seg_c, seg_r) else {
                return;
            };
            let Some((tri0, tri1)) = face_corners(net, net.faces[f]) else { return };
            let [j, k, l] = net.faces[f];
            let w = hit.bary;
            let x0 = w[0] * tri0[0] + w[1] * tri0[1] + w[2] * tri0[2];
            let x1 = w[0] * tri1[0] + w[1] * tri1[1] + w[2] * tri1[2];
            let n = (tri1[1] - tri1[0]).cross(tri1[2] - tri1[0]);
            let n_hat = if n.length_squared() > 0.0 { n.normalize() } else { Vec3::ZERO };
            let v_face = velocity_at(net, [j, k, l], w);
            // Tangential motion relative to the face continues after t* (first pass only: a
            // re-test means the slide met a neighbouring face, which then stops it).
            let d_rel = (p1 - p0) - (x1 - x0);
            let rest = if pass == 0 { (1.0 - hit.t).clamp(0.0, 1.0) } else { 0.0 };
            let p_new = x1 + rest * (d_rel - d_rel.dot(n_hat) * n_hat) + hit.from_side * skin * n_hat;
            let mut v_new = velocities_mps[i];
            let rel_n = (v_new - v_face).dot(n_hat);
            if rel_n * hit.from_side < 0.0 {
                v_new -= rel_n * n_hat;
            }
            positions_m[i] = p_new;
            velocities_mps[i] = v_new;
            let onset = self.steps_since_contact.get(i).is_none_or(|s| *s > self.params.onset_gap_steps)
                && last_face.is_none();
            events.push(ContactEvent { attacker: i, face: f, point_m: positions_m[i], onset });
            summary.contacts += 1;
            summary.onsets += usize::from(onset);
            last_face = Some(f);
        }
        // Still crossing after the last pass: carry the attacker with the face point it was
        // nearest at the start of the step.
        let p1 = positions_m[i];
        let seg_c = 0.5 * (p0 + p1);
        let seg_r = 0.5 * p0.distance(p1) + skin;
        if self.earliest_crossing(net, p0, p1, seg_c, seg_r).is_none() {
            return;
        }
        if let Some((p, v)) = self.toward_closed_net_centre(net, p0) {
            // Wedged where faces of a closed net meet: resolved inward.
            positions_m[i] = p;
            velocities_mps[i] = v;
            return;
        }
        if let Some(f) = last_face
            && let Some((tri0, tri1)) = face_corners(net, net.faces[f])
        {
            let (x0, w) = closest_point_on_triangle(p0, tri0[0], tri0[1], tri0[2]);
            let x1 = w[0] * tri1[0] + w[1] * tri1[1] + w[2] * tri1[2];
            positions_m[i] = x1 + (p0 - x0);
            velocities_mps[i] = velocity_at(net, net.faces[f], w);
        }
        summary.unresolved += 1;
    }

    /// The fallback for an attacker that started the step inside the closed net and whose
    /// corrected motion still crosses a face after [`MAX_PASSES`] (wedged where three or more
    /// faces meet, in a corner of a small net: the passes resolve one face at a time): it moves
    /// with the net's corner nearest to it, with that corner's velocity, and [`WEDGE_STEP_SKINS`]
    /// skins from there toward the centroid of the faces' corners, into the net. `None` when it
    /// was not inside at the start, or that path crosses a face too.
    fn toward_closed_net_centre(&self, net: &NetStep<'_>, p0: Vec3) -> Option<(Vec3, Vec3)> {
        if !point_inside_closed_net(p0, net.corners_before_m, net.faces) {
            return None;
        }
        let (mut centroid_m, mut nearest) = (Vec3::ZERO, None::<(usize, f64)>);
        for face in net.faces {
            let (tri0, tri1) = face_corners(net, *face)?;
            for k in 0..3 {
                centroid_m += tri1[k];
                let d = tri0[k].distance_squared(p0);
                if nearest.is_none_or(|(_, best)| d < best) {
                    nearest = Some((face[k], d));
                }
            }
        }
        let corner = nearest?.0;
        let centroid_m = centroid_m / (3.0 * net.faces.len() as f64);
        let carried = p0 + (net.corners_after_m[corner] - net.corners_before_m[corner]);
        let inward = (centroid_m - carried).normalize_or_zero();
        let p = carried + WEDGE_STEP_SKINS * self.params.skin_m * inward;
        let (seg_c, seg_r) = (0.5 * (p0 + p), 0.5 * p0.distance(p) + self.params.skin_m);
        let v = net.corner_velocities_after_mps.get(corner).copied().unwrap_or(Vec3::ZERO);
        self.earliest_crossing(net, p0, p, seg_c, seg_r).is_none().then_some((p, v))
    }

    /// The earliest crossing of the attacker path `p0 → p1` among faces whose bounding sphere
    /// overlaps the path's.
    fn earliest_crossing(
        &self,
        net: &NetStep<'_>,
        p0: Vec3,
        p1: Vec3,
        seg_c: Vec3,
        seg_r: f64,
    ) -> Option<(usize, MovingCrossing)> {
        let mut best: Option<(usize, MovingCrossing)> = None;
        let travel = p0.distance(p1);
        let margin = 1e-9 * (1.0 + p0.length());
        // The grid reports exactly the faces whose sphere overlaps the path's (`seg_r ≥ 0`).
        self.grid.for_each_near(seg_c, seg_r, |m| {
            let fc = &self.faces[m];
            let f = fc.face;
            // Every point of the face moves at most `max_disp` and the attacker `travel` over the
            // step, so a start farther than their sum from the face's plane cannot reach it.
            if (fc.normal.dot(p0) - fc.plane_offset).abs() > travel + fc.max_disp + margin {
                return;
            }
            let Some((tri0, tri1)) = face_corners(net, net.faces[f]) else { return };
            if let Some(hit) = point_crosses_moving_triangle(p0, p1, tri0, tri1)
                && best.is_none_or(|(_, b)| hit.t < b.t)
            {
                best = Some((f, hit));
            }
        });
        best
    }
}

/// Per-face bounds over one step: the face's index in [`NetStep::faces`], bounding sphere of the
/// six corner positions, unit normal and plane offset at the start (`n̂ · x = plane_offset`; zero
/// normal for a degenerate face), and the largest corner displacement.
#[derive(Debug, Clone, Copy)]
struct FaceCache {
    face: usize,
    centre: Vec3,
    radius: f64,
    normal: Vec3,
    plane_offset: f64,
    max_disp: f64,
}

/// Centre and radius of the axis-aligned box around `points` (a bounding sphere); `None` if empty.
fn bounding_sphere<'a>(points: impl Iterator<Item = &'a Vec3>) -> Option<(Vec3, f64)> {
    let (mut lo, mut hi) = (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY));
    for p in points {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    (lo.x <= hi.x).then(|| (0.5 * (lo + hi), 0.5 * (hi - lo).length()))
}

/// The box of `face`'s corners at both ends of the step (from the corners' boxes over the step,
/// `corner_boxes`), grown by `skin_m` and a round-off margin (1e-6 of its size and 1e-9 of its
/// coordinates); `None` when a corner is out of range. For finite corners it is the grown box of
/// the six positions bit for bit (property test `grown_face_box_is_the_six_positions_box`).
fn grown_face_box(corner_boxes: &[(Vec3, Vec3)], [j, k, l]: [usize; 3], skin_m: f64) -> Option<(Vec3, Vec3)> {
    let ((a_lo, a_hi), (b_lo, b_hi), (c_lo, c_hi)) =
        (corner_boxes.get(j)?, corner_boxes.get(k)?, corner_boxes.get(l)?);
    Some(grown_box(a_lo.min(*b_lo).min(*c_lo), a_hi.max(*b_hi).max(*c_hi), skin_m))
}

/// The box `lo..hi` grown by `skin_m` and a round-off margin (1e-6 of its size and 1e-9 of its
/// coordinates).
fn grown_box(lo: Vec3, hi: Vec3, skin_m: f64) -> (Vec3, Vec3) {
    let margin =
        skin_m + 1e-6 * (hi - lo).max_element() + 1e-9 * (1.0 + lo.abs().max(hi.abs()).max_element());
    (lo - Vec3::splat(margin), hi + Vec3::splat(margin))
}

/// A face's corners at the start and at the end of the step; `None` if an index is out of range.
fn face_corners(net: &NetStep<'_>, [j, k, l]: [usize; 3]) -> Option<([Vec3; 3], [Vec3; 3])> {
    let b = net.corners_before_m;
    let a = net.corners_after_m;
    Some(([*b.get(j)?, *b.get(k)?, *b.get(l)?], [*a.get(j)?, *a.get(k)?, *a.get(l)?]))
}

/// Barycentric interpolation of the corner velocities at the end of the step (0 if out of range).
fn velocity_at(net: &NetStep<'_>, [j, k, l]: [usize; 3], w: [f64; 3]) -> Vec3 {
    let v = |m: usize| net.corner_velocities_after_mps.get(m).copied().unwrap_or(Vec3::ZERO);
    w[0] * v(j) + w[1] * v(k) + w[2] * v(l)
}

impl NetContactResolver {
    /// Per attacker, the steps since its last contact (what decides a contact's onset): the
    /// state a checkpoint keeps.
    pub fn contact_history(&self) -> &[u32] {
        &self.steps_since_contact
    }

    /// Restores a history written by [`NetContactResolver::contact_history`].
    pub fn restore_contact_history(&mut self, steps_since_contact: Vec<u32>) {
        self.steps_since_contact = steps_since_contact;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn square_net() -> (Vec<Vec3>, Vec<[usize; 3]>) {
        let v = vec![
            Vec3::new(-10.0, -10.0, 0.0),
            Vec3::new(10.0, -10.0, 0.0),
            Vec3::new(10.0, 10.0, 0.0),
            Vec3::new(-10.0, 10.0, 0.0),
        ];
        (v, vec![[0, 1, 2], [0, 2, 3]])
    }

    #[test]
    fn attacker_through_static_face_is_stopped_and_loses_normal_velocity() {
        let (v, f) = square_net();
        let vel = vec![Vec3::ZERO; 4];
        let net = NetStep {
            corners_before_m: &v,
            corners_after_m: &v,
            corner_velocities_after_mps: &vel,
            faces: &f,
        };
        let mut r = NetContactResolver::new(NetContactParams::default());
        let before = [Vec3::new(1.0, 2.0, 0.05)];
        let mut pos = [Vec3::new(1.1, 2.0, -0.01)];
        let mut velo = [Vec3::new(6.0, 0.0, -6.0)];
        let mut ev = Vec::new();
        let s = r.resolve(&net, &before, &mut pos, &mut velo, &mut ev);
        assert_eq!((s.contacts, s.onsets, s.unresolved), (1, 1, 0));
        assert!((pos[0].z - 1e-3).abs() < 1e-12, "{}", pos[0]);
        assert_eq!(velo[0], Vec3::new(6.0, 0.0, 0.0));
        assert_eq!(ev[0].attacker, 0);
        // Pressing again right away is a contact but not a new episode.
        let before = pos;
        pos[0].z -= 0.01;
        let s = r.resolve(&net, &before, &mut pos, &mut velo, &mut ev);
        assert_eq!((s.contacts, s.onsets), (1, 0));
    }

    #[test]
    fn face_sweeping_over_still_attacker_carries_it() {
        let (v0, f) = square_net();
        let v1: Vec<Vec3> = v0.iter().map(|x| *x + Vec3::new(0.0, 0.0, 0.5)).collect();
        let vel = vec![Vec3::new(0.0, 0.0, 50.0); 4];
        let net = NetStep {
            corners_before_m: &v0,
            corners_after_m: &v1,
            corner_velocities_after_mps: &vel,
            faces: &f,
        };
        let mut r = NetContactResolver::new(NetContactParams::default());
        let before = [Vec3::new(3.0, -4.0, 0.2)];
        let mut pos = before;
        let mut velo = [Vec3::ZERO];
        let mut ev = Vec::new();
        let s = r.resolve(&net, &before, &mut pos, &mut velo, &mut ev);
        assert_eq!(s.contacts, 1);
        assert!((pos[0] - Vec3::new(3.0, -4.0, 0.501)).length() < 1e-9, "{}", pos[0]);
        assert!((velo[0] - Vec3::new(0.0, 0.0, 50.0)).length() < 1e-9);
    }

    #[test]
    fn far_attackers_and_moving_away_are_untouched() {
        let (v, f) = square_net();
        let vel = vec![Vec3::ZERO; 4];
        let net = NetStep {
            corners_before_m: &v,
            corners_after_m: &v,
            corner_velocities_after_mps: &vel,
            faces: &f,
        };
        let mut r = NetContactResolver::new(NetContactParams::default());
        let before = [Vec3::new(100.0, 0.0, 1.0), Vec3::new(0.0, 0.0, 0.5), Vec3::new(11.0, 0.0, 0.5)];
        let mut pos = [Vec3::new(100.0, 0.0, -1.0), Vec3::new(0.0, 0.0, 1.5), Vec3::new(11.0, 0.0, -0.5)];
        let expect = pos;
        let mut velo = [Vec3::ONE; 3];
        let mut ev = Vec::new();
        let s = r.resolve(&net, &before, &mut pos, &mut velo, &mut ev);
        assert_eq!(s, ContactSummary::default());
        assert_eq!(pos, expect);
    }

    #[test]
    fn through_shared_edge_is_stopped() {
        let (v, f) = square_net();
        let vel = vec![Vec3::ZERO; 4];
        let net = NetStep {
            corners_before_m: &v,
            corners_after_m: &v,
            corner_velocities_after_mps: &vel,
            faces: &f,
        };
        let mut r = NetContactResolver::new(NetContactParams::default());
        // Exactly through the diagonal (shared edge 0–2) and through corner 0.
        let before = [Vec3::new(2.0, 2.0, 1.0), Vec3::new(-10.0, -10.0, 1.0)];
        let mut pos = [Vec3::new(2.0, 2.0, -1.0), Vec3::new(-10.0, -10.0, -1.0)];
        let mut velo = [Vec3::new(0.0, 0.0, -1.0); 2];
        let mut ev = Vec::new();
        let s = r.resolve(&net, &before, &mut pos, &mut velo, &mut ev);
        assert_eq!(s.contacts, 2);
        assert!(pos.iter().all(|p| p.z > 0.0));
    }

    /// 20 quasi-uniform points on a sphere of radius 70 m.
    fn sphere_net() -> (Vec<Vec3>, Vec<[usize; 3]>) {
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let v: Vec<Vec3> = (0..20)
            .map(|k| {
                let z = 1.0 - 2.0 * (k as f64 + 0.5) / 20.0;
                let r = (1.0 - z * z).sqrt();
                70.0 * Vec3::new(r * (golden * k as f64).cos(), r * (golden * k as f64).sin(), z)
            })
            .collect();
        let faces = stringnet_math::mesh::closed_net_from_hull(&v).unwrap().faces;
        (v, faces)
    }

    fn small_vec(m: f64) -> impl Strategy<Value = Vec3> {
        (-m..m, -m..m, -m..m).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    /// Runs the closed net `faces` (corners from `c0`, moved by `corner_moves` each step) against
    /// attackers at `pos` that `push` moves each step (`push(step, i, p, corners)`), and asserts
    /// after every step: no contact unresolved, no face crossed in its moving frame, every attacker
    /// inside the closed net. Returns the number of contacts.
    fn pressed_on_a_closed_net(
        mut c0: Vec<Vec3>,
        faces: &[[usize; 3]],
        mut pos: Vec<Vec3>,
        corner_moves: &[Vec<Vec3>],
        push: impl Fn(usize, usize, Vec3, &[Vec3]) -> Vec3,
    ) -> Result<usize, TestCaseError> {
        let mut resolver = NetContactResolver::new(NetContactParams::default());
        let mut vel = vec![Vec3::ZERO; pos.len()];
        let mut events = Vec::new();
        let mut total = 0;
        for (step, moves) in corner_moves.iter().enumerate() {
            let c1: Vec<Vec3> = c0.iter().zip(moves).map(|(c, m)| *c + *m).collect();
            let cv: Vec<Vec3> = moves.iter().map(|m| *m * 100.0).collect();
            let before = pos.clone();
            for (i, p) in pos.iter_mut().enumerate() {
                *p += push(step, i, *p, &c0);
            }
            let net = NetStep {
                corners_before_m: &c0,
                corners_after_m: &c1,
                corner_velocities_after_mps: &cv,
                faces,
            };
            let summary = resolver.resolve(&net, &before, &mut pos, &mut vel, &mut events);
            prop_assert_eq!(summary.unresolved, 0, "step {}", step);
            total += summary.contacts;
            for (p0, p1) in before.iter().zip(&pos) {
                for [j, k, l] in faces {
                    let hit = point_crosses_moving_triangle(
                        *p0,
                        *p1,
                        [c0[*j], c0[*k], c0[*l]],
                        [c1[*j], c1[*k], c1[*l]],
                    );
                    prop_assert!(hit.is_none(), "crossing left at step {}: {:?}", step, hit);
                }
                prop_assert!(stringnet_math::geometry::point_inside_closed_net(*p1, &c1, faces));
            }
            c0 = c1;
        }
        Ok(total)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Claim (design "Attackers"): after resolution no attacker path crosses any attached face in
        /// the face's moving frame, even when the net deforms (every corner moves independently)
        /// and attackers hug the net; and attackers stay inside the closed net.
        #[test]
        fn resolved_paths_never_cross_a_deforming_net(
            starts in prop::collection::vec((small_vec(1.0), 40.0..69.0f64), 1..8),
            corner_moves in prop::collection::vec(prop::collection::vec(small_vec(0.4), 20), 40),
            attacker_moves in prop::collection::vec(small_vec(1.5), 40),
        ) {
            let (c0, faces) = sphere_net();
            let pos: Vec<Vec3> = starts
                .iter()
                .map(|(d, r)| if d.length() > 1e-3 { d.normalize() * *r * 0.8 } else { Vec3::ZERO })
                .collect();
            // Push outward plus a per-step wobble: attackers keep pressing on the net. The push
            // (2 m a step) reaches the net from 32 m even when the wobble pulls back.
            let total = pressed_on_a_closed_net(c0, &faces, pos, &corner_moves, |step, i, p, _| {
                2.0 * p.normalize_or_zero() + attacker_moves[(step + i) % attacker_moves.len()]
            })?;
            prop_assert!(total > 0);
        }
    }

    /// The bits of every coordinate.
    fn bits(v: &[Vec3]) -> Vec<[u64; 3]> {
        v.iter().map(|p| p.to_array().map(f64::to_bits)).collect()
    }

    /// The resolver's full test alone, as `resolve` ran it before the clearance certificates.
    fn resolve_without_clearance(
        r: &mut NetContactResolver,
        net: &NetStep<'_>,
        before: &[Vec3],
        pos: &mut [Vec3],
        vel: &mut [Vec3],
        events: &mut Vec<ContactEvent>,
    ) -> ContactSummary {
        let n = before.len().min(pos.len()).min(vel.len());
        if r.steps_since_contact.len() != n {
            r.steps_since_contact = vec![u32::MAX; n];
        }
        r.resolve_full(net, &before[..n], pos, vel, events)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        /// Claim (the clearance certificates are exact): along a deforming closed net with
        /// attackers that come and go from its faces, `resolve` (certificates on) and the full
        /// test alone give the same positions, velocities, events, summaries and contact
        /// histories bit for bit, and the certificates do skip steps.
        #[test]
        fn clearance_certificates_change_nothing(
            starts in prop::collection::vec((small_vec(1.0), 0.0..50.0f64), 1..7),
            corner_moves in prop::collection::vec(prop::collection::vec(small_vec(0.1), 20), 30),
            wobble in prop::collection::vec(small_vec(0.1), 30),
            period in 40usize..80,
        ) {
            let (mut corners, faces) = sphere_net();
            let mut pos: Vec<Vec3> =
                starts.iter().map(|(d, r)| d.normalize_or_zero() * *r).collect();
            let mut pos_full = pos.clone();
            let (mut vel, mut vel_full) = (vec![Vec3::ZERO; pos.len()], vec![Vec3::ZERO; pos.len()]);
            let corner_vel = vec![Vec3::ZERO; corners.len()];
            let (mut with, mut without) = (NetContactResolver::default(), NetContactResolver::default());
            let mut skipped = 0;
            for step in 0..300 {
                let after: Vec<Vec3> =
                    corners.iter().zip(&corner_moves[step % corner_moves.len()]).map(|(c, d)| *c + *d).collect();
                let net = NetStep { corners_before_m: &corners, corners_after_m: &after, corner_velocities_after_mps: &corner_vel, faces: &faces };
                // Outward for half a period (onto the net), inward for the other half: 0.3 m a
                // step, an attacker at 30 m/s, a face corner at up to 17 m/s.
                let out = if (step / period) % 2 == 0 { 0.3 } else { -0.3 };
                let before = pos.clone();
                prop_assert_eq!(&before, &pos_full);
                for (k, p) in pos.iter_mut().enumerate() {
                    *p += out * p.normalize_or(Vec3::X) + wobble[(step + k) % wobble.len()];
                }
                pos_full.clone_from(&pos);
                let (mut ev, mut ev_full) = (Vec::new(), Vec::new());
                let held = with.clearance.is_held();
                let s = with.resolve(&net, &before, &mut pos, &mut vel, &mut ev);
                let s_full = resolve_without_clearance(&mut without, &net, &before, &mut pos_full, &mut vel_full, &mut ev_full);
                skipped += usize::from(held && with.clearance.is_held());
                prop_assert_eq!(s, s_full);
                prop_assert_eq!(&ev, &ev_full);
                prop_assert_eq!(bits(&pos), bits(&pos_full));
                prop_assert_eq!(bits(&vel), bits(&vel_full));
                prop_assert_eq!(with.contact_history(), without.contact_history());
                corners = after;
            }
            prop_assert!(skipped > 0, "no step skipped");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Claim (the inward fallback): attackers pushed into the corners of a small closed net (a
        /// four-defender tetrahedron, the net of a lone attacker), where three faces meet and the
        /// passes resolve one face at a time, are resolved, cross no face and stay inside, while the
        /// corners move.
        #[test]
        fn attackers_wedged_in_a_tetrahedrons_corners_stay_inside(
            targets in prop::collection::vec(0..4usize, 1..5),
            corner_moves in prop::collection::vec(prop::collection::vec(small_vec(0.1), 4), 60),
            wobble in prop::collection::vec(small_vec(0.02), 60),
        ) {
            let c0 = vec![
                Vec3::new(0.0, 0.0, 40.0),
                Vec3::new(37.7, 0.0, -13.3),
                Vec3::new(-18.9, 32.7, -13.3),
                Vec3::new(-18.9, -32.7, -13.3),
            ];
            let faces = [[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]];
            // Each attacker starts 1 m from its corner, on the way from the centre, and flies 6 cm a
            // step (6 m/s at 0.01 s) straight at the corner, past it.
            let pos: Vec<Vec3> = targets.iter().map(|&v| c0[v] * (1.0 - 1.0 / c0[v].length())).collect();
            let total = pressed_on_a_closed_net(c0, &faces, pos, &corner_moves, |step, i, p, corners| {
                0.06 * (corners[targets[i]] - p).normalize_or_zero() + wobble[(step + i) % wobble.len()]
            })?;
            prop_assert!(total > 0);
        }
    }

    /// A flat, gently waving net of `n × n` squares of 2 m (two faces each) around the origin,
    /// in z = `z_m` plus a wave.
    fn wavy_sheet(n: usize, z_m: f64, phase: f64) -> Vec<Vec3> {
        let mut v = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let (x, y) = (2.0 * i as f64 - n as f64, 2.0 * j as f64 - n as f64);
                v.push(Vec3::new(x, y, z_m + 0.3 * (0.2 * x + phase).sin() * (0.15 * y).cos()));
            }
        }
        v
    }

    fn sheet_faces(n: usize) -> Vec<[usize; 3]> {
        let id = |i: usize, j: usize| j * (n + 1) + i;
        (0..n)
            .flat_map(|j| {
                (0..n).flat_map(move |i| {
                    [[id(i, j), id(i + 1, j), id(i + 1, j + 1)], [id(i, j), id(i + 1, j + 1), id(i, j + 1)]]
                })
            })
            .collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        /// Claim (culling is conservative): on a large net of which most faces are far from every
        /// attacker (and so skipped before any bound is built), resolved paths still cross no face
        /// of the whole net (checked against every face), and each attacker heading through is
        /// stopped.
        #[test]
        fn culling_far_faces_never_lets_a_crossing_through(
            xy in prop::collection::vec((-35.0..35.0f64, -35.0..35.0f64), 1..6),
            drop_m in 1.0..3.0f64,
            lift_m in 0.0..1.5f64,
            side in -1.0..1.0f64,
        ) {
            let n = 40;
            let faces = sheet_faces(n);
            let c0 = wavy_sheet(n, 0.0, 0.0);
            let c1 = wavy_sheet(n, lift_m, 0.3);
            let cv: Vec<Vec3> = c0.iter().zip(&c1).map(|(a, b)| (*b - *a) * 100.0).collect();
            let net = NetStep { corners_before_m: &c0, corners_after_m: &c1, corner_velocities_after_mps: &cv, faces: &faces };
            // Clustered attackers (the box is small next to the 80 m sheet) just above the sheet.
            let base = Vec3::new(side * 20.0, -side * 15.0, 0.0);
            let before: Vec<Vec3> = xy.iter().map(|(x, y)| base + Vec3::new(0.1 * x, 0.1 * y, 0.5)).collect();
            let mut pos: Vec<Vec3> = before.iter().map(|p| *p - Vec3::new(0.3, 0.1, drop_m)).collect();
            let mut vel = vec![Vec3::new(-30.0, -10.0, -100.0 * drop_m); before.len()];
            let mut events = Vec::new();
            let mut resolver = NetContactResolver::new(NetContactParams::default());
            let summary = resolver.resolve(&net, &before, &mut pos, &mut vel, &mut events);
            prop_assert_eq!(summary.unresolved, 0);
            prop_assert!(summary.contacts >= before.len());
            for (p0, p1) in before.iter().zip(&pos) {
                for [j, k, l] in &faces {
                    let hit = point_crosses_moving_triangle(*p0, *p1, [c0[*j], c0[*k], c0[*l]], [c1[*j], c1[*k], c1[*l]]);
                    prop_assert!(hit.is_none(), "crossing left: {:?}", hit);
                }
            }
            prop_assert!(resolver.faces.len() < faces.len() / 4, "{} of {} faces kept", resolver.faces.len(), faces.len());
        }
    }

    /// A face's box over its six positions (the two triangles), grown as [`grown_face_box`].
    fn six_positions_grown_box(net: &NetStep<'_>, face: [usize; 3], skin_m: f64) -> Option<(Vec3, Vec3)> {
        let ([a0, b0, c0], [a1, b1, c1]) = face_corners(net, face)?;
        let lo = a0.min(b0).min(c0).min(a1.min(b1).min(c1));
        let hi = a0.max(b0).max(c0).max(a1.max(b1).max(c1));
        Some(grown_box(lo, hi, skin_m))
    }

    /// The face-box test with every path box tested against every face's six-position box (and
    /// the full path for any non-finite attacker or corner).
    fn face_box_meets_a_path_per_pair(
        net: &NetStep<'_>,
        before_m: &[Vec3],
        after_m: &[Vec3],
        skin: f64,
    ) -> bool {
        if before_m
            .iter()
            .chain(after_m)
            .chain(net.corners_before_m)
            .chain(net.corners_after_m)
            .any(|p| !p.is_finite())
        {
            return true;
        }
        net.faces.iter().any(|face| {
            let Some((lo, hi)) = six_positions_grown_box(net, *face, skin) else { return false };
            before_m.iter().zip(after_m).any(|(p0, p1)| {
                let (p_lo, p_hi) = (p0.min(*p1), p0.max(*p1));
                !(p_lo.cmpgt(hi).any() || p_hi.cmplt(lo).any())
            })
        })
    }

    proptest! {
        /// Claim: a face's grown box from its corners' boxes over the step is the grown box of its
        /// six positions bit for bit, for finite corners anywhere (zeros of either sign and
        /// repeated coordinates included) and any skin.
        #[test]
        fn grown_face_box_is_the_six_positions_box(
            corners in prop::collection::vec((small_vec(200.0), small_vec(3.0), 0..4usize), 6),
            skin in 0.0..2.0f64,
        ) {
            // Some coordinates exactly ±0 or equal between the two ends (ties in min/max).
            let at = |(p, d, kind): &(Vec3, Vec3, usize)| match kind {
                0 => (Vec3::new(0.0, -0.0, p.z), Vec3::new(-0.0, 0.0, p.z)),
                1 => (*p, *p),
                _ => (*p, *p + *d),
            };
            let (c0, c1): (Vec<Vec3>, Vec<Vec3>) = corners.iter().map(at).unzip();
            let cv = vec![Vec3::ZERO; c0.len()];
            let faces = [[0, 1, 2], [3, 4, 5], [2, 3, 4], [5, 0, 0]];
            let net = NetStep { corners_before_m: &c0, corners_after_m: &c1, corner_velocities_after_mps: &cv, faces: &faces };
            let boxes: Vec<(Vec3, Vec3)> = c0.iter().zip(&c1).map(|(p0, p1)| (p0.min(*p1), p0.max(*p1))).collect();
            for face in faces {
                let bits = |b: Option<(Vec3, Vec3)>| b.map(|(lo, hi)| (lo.to_array().map(f64::to_bits), hi.to_array().map(f64::to_bits)));
                prop_assert_eq!(bits(grown_face_box(&boxes, face, skin)), bits(six_positions_grown_box(&net, face, skin)));
            }
        }

        /// Claim (the union box only culls, the corners' boxes are the faces'): the face-box test
        /// with the paths' union box first and the face boxes from the corners' boxes decides as
        /// the test of every path box against every face's six-position box, for nets near and
        /// far from the attackers, corners out of range and a NaN corner.
        #[test]
        fn union_box_decides_as_every_path_box(
            moves in prop::collection::vec(small_vec(3.0), 20),
            shift in small_vec(80.0),
            attackers in prop::collection::vec((small_vec(75.0), small_vec(4.0)), 1..6),
            special in 0..3usize,
        ) {
            let (c0, mut faces) = sphere_net();
            let c0: Vec<Vec3> = c0.iter().map(|c| *c + shift).collect();
            let mut c1: Vec<Vec3> = c0.iter().zip(&moves).map(|(c, d)| *c + *d).collect();
            match special {
                1 => c1[3] = Vec3::new(f64::NAN, 0.0, 0.0),
                2 => faces.push([0, 1, 25]),
                _ => {}
            }
            let cv = vec![Vec3::ZERO; c1.len()];
            let net = NetStep { corners_before_m: &c0, corners_after_m: &c1, corner_velocities_after_mps: &cv, faces: &faces };
            let before: Vec<Vec3> = attackers.iter().map(|(p, _)| *p).collect();
            let after: Vec<Vec3> = attackers.iter().map(|(p, d)| *p + *d).collect();
            let mut resolver = NetContactResolver::new(NetContactParams::default());
            let fast = resolver.some_face_box_meets_a_path(&net, &before, &after);
            let slow = face_box_meets_a_path_per_pair(&net, &before, &after, NetContactParams::default().skin_m());
            prop_assert_eq!(fast, slow);
        }
    }

    /// A square sheet of two faces in `z = z_m`, half-width 2 km.
    fn big_sheet(z_m: f64) -> Vec<Vec3> {
        square_net().0.iter().map(|c| 200.0 * *c + Vec3::new(0.0, 0.0, z_m)).collect()
    }

    /// An attacker (ū_a = 7.2 m/s², C_D = 0.2) thrusting into a sheet that moves along `+z` at
    /// `sheet_speed_mps`, sliding along it, integrated with RK4 at 0.01 s and resolved each step.
    /// Returns, per 0.1 s sample, `|Δp − 0.1 (v_a + v_b)/2|` (recorded motion against recorded
    /// velocity) for the samples without a contact onset, and the final velocity.
    fn sliding_disagreement(sheet_speed_mps: f64, resolver: &mut NetContactResolver) -> (Vec<f64>, Vec3) {
        let (dt, u_max, drag) = (0.01, 7.2, 0.2);
        let faces = square_net().1;
        let thrust = u_max * Vec3::new(1.0, 0.3, -1.0).normalize();
        let (mut p, mut v) = (Vec3::new(0.0, 0.0, 0.5), Vec3::ZERO);
        let (mut sample_p, mut sample_v, mut onset_in_sample) = (p, v, false);
        let mut out = Vec::new();
        let mut events = Vec::new();
        for step in 1..=2000 {
            let t0 = (step - 1) as f64 * dt;
            let (c0, c1) = (big_sheet(sheet_speed_mps * t0), big_sheet(sheet_speed_mps * (t0 + dt)));
            let cv = vec![Vec3::new(0.0, 0.0, sheet_speed_mps); 4];
            let before = [p];
            let (p1, v1) = stringnet_math::dynamics::rk4_step(p, v, thrust, drag, dt);
            let (mut pos, mut vel) = ([p1], [v1]);
            let net = NetStep {
                corners_before_m: &c0,
                corners_after_m: &c1,
                corner_velocities_after_mps: &cv,
                faces: &faces,
            };
            events.clear();
            resolver.resolve(&net, &before, &mut pos, &mut vel, &mut events);
            onset_in_sample |= events.iter().any(|e| e.onset);
            (p, v) = (pos[0], vel[0]);
            assert!(p.z > sheet_speed_mps * (t0 + dt), "below the sheet at step {step}");
            if step % 10 == 0 {
                if !onset_in_sample {
                    out.push((p - sample_p - 0.1 * 0.5 * (v + sample_v)).length());
                }
                (sample_p, sample_v, onset_in_sample) = (p, v, false);
            }
        }
        (out, v)
    }

    /// Claim (contacts keep the state consistent): while an attacker slides on a face, at rest
    /// or carrying it, its recorded motion and recorded velocity agree per 0.1 s sample within
    /// the motion one step of bounded acceleration can add, `ū_a dt²` per step (7.2 mm per sample;
    /// before the fix a sliding attacker lost 0.1–0.4 m per sample). Samples with a contact
    /// onset (an impact, where the contact itself changes the velocity) are left out, and there is
    /// one of them.
    #[test]
    fn sliding_contact_keeps_position_and_velocity_consistent() {
        for sheet_speed_mps in [0.0, 2.0] {
            let mut resolver = NetContactResolver::new(NetContactParams::default());
            let (errors, v_end) = sliding_disagreement(sheet_speed_mps, &mut resolver);
            assert_eq!(errors.len(), 199, "one onset sample");
            let worst = errors.iter().copied().fold(0.0, f64::max);
            assert!(worst <= 10.0 * 7.2 * 0.01 * 0.01, "sheet {sheet_speed_mps} m/s: {worst} m per sample");
            // Carried: the face's normal velocity (up to one step of thrust into it, between
            // contacts); sliding near the tangential terminal speed.
            assert!((v_end.z - sheet_speed_mps).abs() <= 7.2 * 0.01, "{v_end}");
            assert!(v_end.x > 4.0, "{v_end}");
        }
    }

    #[test]
    fn bad_skin_is_rejected_naming_the_field() {
        assert!(NetContactParams::new(0.0, 10).unwrap_err().to_string().starts_with("skin_m"));
        assert!(NetContactParams::new(-1.0, 10).is_err());
    }
}
