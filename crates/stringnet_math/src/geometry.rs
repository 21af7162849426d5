//! Geometry kernels of the physical StringNet: closest points on segments and triangles, the
//! crossing of a triangle by a moving point (static and moving triangle), and point-in-closed-net.
//!
//! - Closest point on a triangle `abc`: `argmin_{x ∈ abc} |x − p|`, by Ericson's Voronoi-region
//!   method; it returns barycentric weights `(w_a, w_b, w_c)`, `x = w_a a + w_b b + w_c c`.
//! - Crossing of a static triangle by the segment `p(t) = p0 + t (p1 − p0)`, `t ∈ [0, 1]`: the
//!   signed plane distances `s(t) = n · (p(t) − a)`, `n = (b − a) × (c − a)`, change sign and the
//!   line meets the closed triangle. The in-triangle test uses the edge functions
//!   `E(u, v) = d · ((u − p0) × (v − p0))`, `d = p1 − p0`, which are exactly antisymmetric in
//!   floating point (`E(v, u) = −E(u, v)` bit for bit), so two faces that share an edge never both
//!   miss a segment through it: the test is watertight on a mesh.
//! - Crossing of a **moving** triangle (corners linear in `t` over the step) by a moving point:
//!   in the triangle's frame the point's path is not a straight segment, so the test solves the
//!   coplanarity cubic `f(t) = (p(t) − a(t)) · ((b(t) − a(t)) × (c(t) − a(t))) = 0` on `[0, 1]`,
//!   isolates its real roots between the critical points of `f` (roots of the quadratic `f'`),
//!   refines each sign change by bisection, and checks the barycentric weights of `p(t*)` in the
//!   triangle at `t*`. Barycentric weights are accepted down to `−1e−9` (a conservative test: a
//!   path that grazes an edge counts as a crossing).
//! - Point inside a closed net: the winding number `w(p) = (1/4π) Σ_faces Ω_f(p)`, with the signed
//!   solid angle of each face by Van Oosterom & Strackee,
//!   `tan(Ω/2) = det[a b c] / (|a||b||c| + (a·b)|c| + (a·c)|b| + (b·c)|a|)` (vertices relative to
//!   `p`). It is `±1` inside a closed, consistently oriented mesh and `0` outside; no ray is cast,
//!   so points near faces, edges and vertices are classified correctly down to round-off.
//!
//! Used by the attackers' perception of the net (design §B2.3: the nearest point of a net face is
//! the attacker's virtual "β-agent", design §B4.2) and by the impenetrable-net constraint (design
//! "Attackers": a net face is never crossed, judged in the face's moving frame).
//!
//! # References
//! - C. Ericson, *Real-Time Collision Detection*, Morgan Kaufmann 2005, §5.1.2 and §5.1.5.
//! - S. Woop, C. Benthin, I. Wald, *Watertight ray/triangle intersection*, JCGT 2(1), 2013.
//! - A. Van Oosterom, J. Strackee, *The solid angle of a plane triangle*, IEEE TBME 30(2), 1983.
//! - A. Jacobson, L. Kavan, O. Sorkine-Hornung, *Robust inside-outside segmentation using
//!   generalized winding numbers*, SIGGRAPH 2013.
//! - X. Provot, *Collision and self-collision handling in cloth model dedicated to design
//!   garments*, Graphics Interface 1997 (coplanarity cubic of a moving point and triangle).

use crate::Vec3;

/// Barycentric weights below `-BARY_TOLERANCE` put a point outside a triangle in the moving test.
const BARY_TOLERANCE: f64 = 1e-9;

/// Closest point on the segment `[a, b]` to `p`, and its parameter `t ∈ [0, 1]`
/// (`x = a + t (b − a)`). A degenerate segment (`a = b`) returns `(a, 0)`.
///
/// ```
/// use stringnet_math::{Vec3, geometry::closest_point_on_segment};
/// let (x, t) = closest_point_on_segment(Vec3::new(1.0, 1.0, 0.0), Vec3::ZERO, Vec3::new(4.0, 0.0, 0.0));
/// assert_eq!((x, t), (Vec3::new(1.0, 0.0, 0.0), 0.25));
/// ```
pub fn closest_point_on_segment(p: Vec3, a: Vec3, b: Vec3) -> (Vec3, f64) {
    let ab = b - a;
    let len2 = ab.length_squared();
    if len2 <= 0.0 || !len2.is_finite() {
        return (a, 0.0);
    }
    let t = ((p - a).dot(ab) / len2).clamp(0.0, 1.0);
    (a + t * ab, t)
}

/// Closest point on the closed triangle `abc` to `p`, with its barycentric weights
/// `[w_a, w_b, w_c]` (non-negative, summing to 1). Ericson's Voronoi-region method; a degenerate
/// (collinear) triangle falls back to the closest of its three edges.
///
/// ```
/// use stringnet_math::{Vec3, geometry::closest_point_on_triangle};
/// let (a, b, c) = (Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 2.0, 0.0));
/// // Above the interior: the foot of the perpendicular.
/// let (x, w) = closest_point_on_triangle(Vec3::new(0.5, 0.5, 3.0), a, b, c);
/// assert!((x - Vec3::new(0.5, 0.5, 0.0)).length() < 1e-12);
/// assert!((w[0] - 0.5).abs() < 1e-12 && (w[1] - 0.25).abs() < 1e-12);
/// // Beyond corner b.
/// assert_eq!(closest_point_on_triangle(Vec3::new(5.0, -1.0, 1.0), a, b, c), (b, [0.0, 1.0, 0.0]));
/// ```
pub fn closest_point_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> (Vec3, [f64; 3]) {
    let ab = b - a;
    let ac = c - a;
    let n2 = ab.cross(ac).length_squared();
    if n2 <= 1e-24 * ab.length_squared() * ac.length_squared() || !n2.is_finite() {
        return closest_point_on_degenerate_triangle(p, a, b, c);
    }
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, [1.0, 0.0, 0.0]);
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, [0.0, 1.0, 0.0]);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + v * ab, [1.0 - v, v, 0.0]);
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, [0.0, 0.0, 1.0]);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + w * ac, [1.0 - w, 0.0, w]);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + w * (c - b), [0.0, 1.0 - w, w]);
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (a + v * ab + w * ac, [1.0 - v - w, v, w])
}

/// The closest point on the three edges of a collinear (or point-like) triangle.
fn closest_point_on_degenerate_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> (Vec3, [f64; 3]) {
    let (xab, tab) = closest_point_on_segment(p, a, b);
    let (xbc, tbc) = closest_point_on_segment(p, b, c);
    let (xca, tca) = closest_point_on_segment(p, c, a);
    let candidates =
        [(xab, [1.0 - tab, tab, 0.0]), (xbc, [0.0, 1.0 - tbc, tbc]), (xca, [tca, 0.0, 1.0 - tca])];
    let mut best = candidates[0];
    for cand in &candidates[1..] {
        if (cand.0 - p).length_squared() < (best.0 - p).length_squared() {
            best = *cand;
        }
    }
    best
}

/// Where the segment `p0 → p1` crosses the static triangle `abc`: `Some((t, [w_a, w_b, w_c]))`
/// with the crossing point `p0 + t (p1 − p0) = w_a a + w_b b + w_c c`, else `None`.
///
/// How the boundary cases count:
/// - the segment must **start strictly off** the triangle's plane (a start on the plane has no
///   side) and **end on the plane or strictly beyond it**: reaching the face counts as crossing;
/// - the triangle is closed: a path through an edge or a corner crosses (`w` may be 0);
/// - a segment in the plane, a degenerate triangle (zero area) and a zero-length segment never
///   cross;
/// - the in-triangle test uses exactly antisymmetric edge functions, so a segment through an edge
///   shared by two faces of a mesh is counted by at least one of them (watertight).
///
/// ```
/// use stringnet_math::{Vec3, geometry::segment_crosses_triangle};
/// let (a, b, c) = (Vec3::ZERO, Vec3::new(4.0, 0.0, 0.0), Vec3::new(0.0, 4.0, 0.0));
/// let (t, w) = segment_crosses_triangle(Vec3::new(1.0, 1.0, 1.0), Vec3::new(1.0, 1.0, -3.0), a, b, c).unwrap();
/// assert!((t - 0.25).abs() < 1e-15);
/// assert!((w[0] - 0.5).abs() < 1e-15 && (w[1] - 0.25).abs() < 1e-15 && (w[2] - 0.25).abs() < 1e-15);
/// // Stopping short of the plane is not a crossing.
/// assert!(segment_crosses_triangle(Vec3::new(1.0, 1.0, 1.0), Vec3::new(1.0, 1.0, 0.1), a, b, c).is_none());
/// ```
pub fn segment_crosses_triangle(p0: Vec3, p1: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<(f64, [f64; 3])> {
    let n = (b - a).cross(c - a);
    let s0 = n.dot(p0 - a);
    let s1 = n.dot(p1 - a);
    if !(s0.is_finite() && s1.is_finite()) || s0 == 0.0 || (s1 != 0.0 && (s1 > 0.0) == (s0 > 0.0)) {
        return None;
    }
    let d = p1 - p0;
    let (ra, rb, rc) = (a - p0, b - p0, c - p0);
    let wa = edge_function(d, rb, rc);
    let wb = edge_function(d, rc, ra);
    let wc = edge_function(d, ra, rb);
    let all_pos = wa >= 0.0 && wb >= 0.0 && wc >= 0.0;
    let all_neg = wa <= 0.0 && wb <= 0.0 && wc <= 0.0;
    let sum = wa + wb + wc;
    if !(all_pos || all_neg) || sum == 0.0 || !sum.is_finite() {
        return None;
    }
    let t = (s0 / (s0 - s1)).clamp(0.0, 1.0);
    Some((t, [wa / sum, wb / sum, wc / sum]))
}

/// `d · (u × v)` with `u`, `v` relative to the segment's start: exactly antisymmetric in `(u, v)`.
fn edge_function(d: Vec3, u: Vec3, v: Vec3) -> f64 {
    d.dot(u.cross(v))
}

/// A crossing of a moving triangle by a moving point over one step (see
/// [`point_crosses_moving_triangle`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingCrossing {
    /// Fraction of the step at the crossing, in `(0, 1]`.
    pub t: f64,
    /// Barycentric weights `[w_a, w_b, w_c]` of the crossing point in the triangle at `t`
    /// (clamped to `≥ 0` and renormalised).
    pub bary: [f64; 3],
    /// The side the point came from: `+1.0` if it was on the side of the triangle's normal
    /// `(b − a) × (c − a)` just before the crossing, `−1.0` otherwise.
    pub from_side: f64,
}

/// The coplanarity cubic `f(t) = (p(t) − a(t)) · ((b(t) − a(t)) × (c(t) − a(t)))`, coefficients
/// `[c0, c1, c2, c3]` of `c0 + c1 t + c2 t² + c3 t³`, for linear motion of the point and corners.
fn coplanarity_cubic(p: [Vec3; 2], tri0: [Vec3; 3], tri1: [Vec3; 3]) -> [f64; 4] {
    let q0 = p[0] - tri0[0];
    let dq = (p[1] - tri1[0]) - q0;
    let e10 = tri0[1] - tri0[0];
    let de1 = (tri1[1] - tri1[0]) - e10;
    let e20 = tri0[2] - tri0[0];
    let de2 = (tri1[2] - tri1[0]) - e20;
    let n0 = e10.cross(e20);
    let n1 = e10.cross(de2) + de1.cross(e20);
    let n2 = de1.cross(de2);
    [q0.dot(n0), q0.dot(n1) + dq.dot(n0), q0.dot(n2) + dq.dot(n1), dq.dot(n2)]
}

/// Horner evaluation of the cubic `c0 + c1 t + c2 t² + c3 t³`.
fn eval_cubic(c: &[f64; 4], t: f64) -> f64 {
    ((c[3] * t + c[2]) * t + c[1]) * t + c[0]
}

/// The critical points of the cubic strictly inside `(0, 1)`, sorted, as `[0, r.., 1]` breakpoints.
fn monotone_breakpoints(c: &[f64; 4]) -> ([f64; 4], usize) {
    let (qa, qb, qc) = (3.0 * c[3], 2.0 * c[2], c[1]);
    let mut roots = [f64::NAN; 2];
    let mut n = 0;
    let scale = qa.abs().max(qb.abs()).max(qc.abs());
    if scale > 0.0 {
        if qa.abs() > 1e-14 * scale {
            let disc = qb * qb - 4.0 * qa * qc;
            if disc >= 0.0 {
                // Numerically stable quadratic roots.
                let sq = disc.sqrt();
                let qq = -0.5 * (qb + qb.signum() * sq);
                let r1 = if qq != 0.0 { qq / qa } else { -qb / (2.0 * qa) };
                let r2 = if qq != 0.0 { qc / qq } else { r1 };
                roots = [r1, r2];
                n = 2;
            }
        } else if qb != 0.0 {
            roots[0] = -qc / qb;
            n = 1;
        }
    }
    let mut inner = [0.0; 2];
    let mut m = 0;
    for r in &roots[..n] {
        if *r > 0.0 && *r < 1.0 && (m == 0 || *r != inner[0]) {
            inner[m] = *r;
            m += 1;
        }
    }
    if m == 2 && inner[1] < inner[0] {
        inner.swap(0, 1);
    }
    let mut out = [0.0, 1.0, 1.0, 1.0];
    out[1..=m].copy_from_slice(&inner[..m]);
    let k = m + 1;
    out[k] = 1.0;
    (out, k + 1)
}

/// Barycentric weights of `x` (assumed close to the plane) in the triangle `abc`, unnormalised
/// area form divided by `|n|²`; `None` for a degenerate triangle.
fn barycentric_in_plane(x: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<[f64; 3]> {
    let n = (b - a).cross(c - a);
    let n2 = n.length_squared();
    if n2 <= 0.0 || !n2.is_finite() {
        return None;
    }
    let (ra, rb, rc) = (a - x, b - x, c - x);
    Some([n.dot(rb.cross(rc)) / n2, n.dot(rc.cross(ra)) / n2, n.dot(ra.cross(rb)) / n2])
}

/// Linear interpolation of a triangle's corners at step fraction `t`.
fn lerp_triangle(tri0: [Vec3; 3], tri1: [Vec3; 3], t: f64) -> [Vec3; 3] {
    [tri0[0].lerp(tri1[0], t), tri0[1].lerp(tri1[1], t), tri0[2].lerp(tri1[2], t)]
}

/// The first crossing over one step of a moving triangle by a moving point, judged in the
/// triangle's moving frame (design "Attackers"): the point goes `p0 → p1` and the corners
/// `tri0 → tri1`, all linearly in the step fraction `t ∈ [0, 1]`.
///
/// Method: real roots of the coplanarity cubic on `(0, 1]` (isolated between the critical points
/// of the cubic, refined by bisection to machine precision), in time order; the first root at
/// which the point lies in the closed triangle (barycentric weights `≥ −1e−9`) is the crossing.
/// The point must start strictly off the plane (`f(0) ≠ 0`). A root where `f` only touches zero
/// without changing sign is not a crossing unless `f` is exactly 0 there. So a face that sweeps
/// over a still point counts, and a point that passes the plane outside the face and comes back
/// through the face counts (with `from_side` the side just before that second passage).
/// Degenerate (zero-area) triangles at the crossing time are never crossed.
///
/// ```
/// use stringnet_math::{Vec3, geometry::point_crosses_moving_triangle};
/// // A still point at z = 0.5; the face z = 0 moves up to z = 1 over the step: crossed at t = 0.5.
/// let p = Vec3::new(0.2, 0.2, 0.5);
/// let tri0 = [Vec3::ZERO, Vec3::X, Vec3::Y];
/// let tri1 = tri0.map(|v| v + Vec3::Z);
/// let hit = point_crosses_moving_triangle(p, p, tri0, tri1).unwrap();
/// assert!((hit.t - 0.5).abs() < 1e-12);
/// assert_eq!(hit.from_side, 1.0); // it was on the +z side of the face's normal X × Y = +Z
/// ```
pub fn point_crosses_moving_triangle(
    p0: Vec3,
    p1: Vec3,
    tri0: [Vec3; 3],
    tri1: [Vec3; 3],
) -> Option<MovingCrossing> {
    let cubic = coplanarity_cubic([p0, p1], tri0, tri1);
    if !cubic.iter().all(|c| c.is_finite()) {
        return None;
    }
    let f0 = cubic[0];
    if f0 == 0.0 {
        return None;
    }
    let (breaks, nb) = monotone_breakpoints(&cubic);
    let mut side = f0.signum();
    let mut lo = 0.0;
    for &hi in &breaks[1..nb] {
        if hi <= lo {
            continue;
        }
        let f_hi = eval_cubic(&cubic, hi);
        if f_hi == 0.0 || f_hi.signum() != side {
            let t = bisect_sign_change(&cubic, lo, hi, side);
            let p = p0.lerp(p1, t);
            let [a, b, c] = lerp_triangle(tri0, tri1, t);
            if let Some(w) = barycentric_in_plane(p, a, b, c)
                && w.iter().all(|wi| *wi >= -BARY_TOLERANCE)
            {
                let clamped = w.map(|wi| wi.max(0.0));
                let sum: f64 = clamped.iter().sum();
                return Some(MovingCrossing { t, bary: clamped.map(|wi| wi / sum), from_side: side });
            }
        }
        if f_hi != 0.0 {
            side = f_hi.signum();
        }
        lo = hi;
    }
    None
}

/// The smallest `t ∈ (lo, hi]` where the cubic (monotone on `[lo, hi]`, of sign `side` just after
/// `lo`) reaches zero, to machine precision.
fn bisect_sign_change(cubic: &[f64; 4], lo: f64, hi: f64, side: f64) -> f64 {
    let (mut a, mut b) = (lo, hi);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        let fm = eval_cubic(cubic, m);
        if fm != 0.0 && fm.signum() == side {
            a = m;
        } else {
            b = m;
        }
    }
    b
}

/// Signed solid angle (sr) of the triangle `abc` seen from `p` (Van Oosterom & Strackee): positive
/// when `p` is on the side opposite the normal `(b − a) × (c − a)`, i.e. behind the face. Zero when
/// `p` is on a corner.
///
/// ```
/// use stringnet_math::{Vec3, geometry::solid_angle_triangle};
/// // One face of the octant seen from the origin covers 1/8 of the sphere.
/// let w = solid_angle_triangle(Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z);
/// assert!((w - 4.0 * std::f64::consts::PI / 8.0).abs() < 1e-12);
/// ```
pub fn solid_angle_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> f64 {
    let (ra, rb, rc) = (a - p, b - p, c - p);
    let (la, lb, lc) = (ra.length(), rb.length(), rc.length());
    let num = ra.dot(rb.cross(rc));
    let den = la * lb * lc + ra.dot(rb) * lc + ra.dot(rc) * lb + rb.dot(rc) * la;
    2.0 * num.atan2(den)
}

/// Winding number of the triangle mesh `(vertices, faces)` around `p`: `(1/4π) Σ Ω_f(p)`. For a
/// closed, consistently oriented net it is `±1` inside (the sign is the orientation: `+1` when
/// the normals `(b − a) × (c − a)` point outwards) and `0` outside. Returns `None` when a face
/// names a vertex out of range.
///
/// ```
/// use stringnet_math::{Vec3, geometry::winding_number};
/// // A tetrahedron with outward normals.
/// let v = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
/// let f = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
/// assert!((winding_number(Vec3::splat(0.1), &v, &f).unwrap() - 1.0).abs() < 1e-12);
/// assert!(winding_number(Vec3::splat(2.0), &v, &f).unwrap().abs() < 1e-12);
/// ```
pub fn winding_number(p: Vec3, vertices: &[Vec3], faces: &[[usize; 3]]) -> Option<f64> {
    let mut total = 0.0;
    for &[i, j, k] in faces {
        let (a, b, c) = (vertices.get(i)?, vertices.get(j)?, vertices.get(k)?);
        total += solid_angle_triangle(p, *a, *b, *c);
    }
    Some(total / (4.0 * std::f64::consts::PI))
}

/// Whether `p` is inside the closed net `(vertices, faces)` (faces consistently oriented, either
/// way): `|winding number| > 1/2`. A point exactly on a face is ambiguous (its winding number is
/// ½ there). A face naming a vertex out of range makes the net invalid: `false`.
///
/// ```
/// use stringnet_math::{Vec3, geometry::point_inside_closed_net};
/// let v = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
/// let f = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]]; // inward normals work too
/// assert!(point_inside_closed_net(Vec3::new(0.2, 0.2, 1e-9), &v, &f));
/// assert!(!point_inside_closed_net(Vec3::new(0.2, 0.2, -1e-9), &v, &f));
/// ```
pub fn point_inside_closed_net(p: Vec3, vertices: &[Vec3], faces: &[[usize; 3]]) -> bool {
    winding_number(p, vertices, faces).is_some_and(|w| w.abs() > 0.5)
}

/// Broad phase for "which spheres can be within `r` of this point": a uniform grid over the
/// spheres' centres (each sphere in exactly one cell, so a query never reports one twice), stored
/// as a compressed cell → items table rebuilt in `O(n)` without reallocating once warm. Up to 64
/// spheres are not binned: a query scans them all with the exact sphere–ball test (cheaper than
/// rebuilding a grid every step for a 36-face net).
///
/// [`SphereGrid::for_each_near`] visits exactly the spheres that intersect the query ball, up to
/// round-off at a cell's boundary (the sphere–ball test `|c − p|² ≤ (r + r_c)²`), in both modes: with the grid, it tests the spheres
/// whose centre lies in a cell touched by the ball grown by the largest sphere radius (stored
/// with their centre and radius in cell order, so the test reads them contiguously); with the
/// scan, all of them. Cost per query with the grid: the cells touched (≤ 27 when the grown radius
/// is at most one cell) plus the items in them, independent of how many spheres are farther away;
/// with the scan, at most 64 distance tests.
///
/// ```
/// use stringnet_math::{Vec3, geometry::SphereGrid};
/// let spheres = [(Vec3::ZERO, 1.0), (Vec3::new(100.0, 0.0, 0.0), 1.0), (Vec3::new(3.0, 0.0, 0.0), 1.0)];
/// let mut grid = SphereGrid::default();
/// grid.rebuild(&spheres, 4.0);
/// let mut near = Vec::new();
/// grid.for_each_near(Vec3::new(1.0, 0.0, 0.0), 1.5, |i| near.push(i));
/// near.sort();
/// assert_eq!(near, vec![0, 2]);
/// ```
#[derive(Debug, Clone, Default)]
pub struct SphereGrid {
    origin: Vec3,
    cell_m: f64,
    dims: [usize; 3],
    max_radius_m: f64,
    starts: Vec<u32>,
    /// The binned spheres in cell order: (centre, radius, index).
    items: Vec<(Vec3, f64, u32)>,
    cell_of: Vec<u32>,
    /// For a few spheres a linear scan beats the grid: (centre, radius, index) of the valid ones.
    few: Vec<(Vec3, f64, u32)>,
}

/// Upper bound on grid cells per item (the cell size grows to respect it).
const MAX_CELLS_PER_ITEM: f64 = 8.0;

/// Up to this many spheres are scanned linearly (with an exact sphere–ball test) instead of gridded:
/// a 20-defender net's 36 faces cost less to scan than to bin every step.
const LINEAR_SCAN_MAX: usize = 64;

impl SphereGrid {
    /// Rebuild over `spheres` (centre, radius; a negative radius marks an item to skip, non-finite
    /// centres are skipped too) with cells of at least `cell_m` (grown if the grid would have more
    /// than 8 cells per item or more than 2²⁰ cells).
    pub fn rebuild(&mut self, spheres: &[(Vec3, f64)], cell_m: f64) {
        self.items.clear();
        self.starts.clear();
        self.cell_of.clear();
        self.few.clear();
        self.max_radius_m = 0.0;
        if spheres.len() <= LINEAR_SCAN_MAX {
            self.dims = [0; 3];
            for (i, (c, r)) in spheres.iter().enumerate() {
                if *r >= 0.0 && c.is_finite() {
                    self.few.push((*c, *r, i as u32));
                    self.max_radius_m = self.max_radius_m.max(*r);
                }
            }
            return;
        }
        let (mut lo, mut hi) = (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY));
        for (c, r) in spheres {
            if *r >= 0.0 && c.is_finite() {
                lo = lo.min(*c);
                hi = hi.max(*c);
                self.max_radius_m = self.max_radius_m.max(*r);
            }
        }
        if lo.x > hi.x {
            self.dims = [0; 3];
            return;
        }
        let extent = hi - lo;
        let n = spheres.len().max(1) as f64;
        let mut cell =
            if cell_m.is_finite() && cell_m > 0.0 { cell_m } else { extent.max_element().max(1.0) };
        let cells_for = |cell: f64| ((extent / cell).floor() + Vec3::ONE).to_array().iter().product::<f64>();
        while cells_for(cell) > (MAX_CELLS_PER_ITEM * n).min(1_048_576.0) {
            cell *= 1.5;
        }
        self.origin = lo;
        self.cell_m = cell;
        let d = (extent / cell).floor() + Vec3::ONE;
        self.dims = [d.x as usize, d.y as usize, d.z as usize];
        let total = self.dims.iter().product::<usize>();
        self.starts.resize(total + 1, 0);
        for (c, r) in spheres {
            let cell_index = if *r >= 0.0 && c.is_finite() { self.cell_index(*c) } else { u32::MAX };
            self.cell_of.push(cell_index);
            if cell_index != u32::MAX {
                self.starts[cell_index as usize + 1] += 1;
            }
        }
        for k in 0..total {
            self.starts[k + 1] += self.starts[k];
        }
        self.items.resize(self.starts[total] as usize, (Vec3::ZERO, 0.0, 0));
        // Fill each cell from its end backwards, using `starts[k + 1]` (the end of cell k) as the
        // cursor: afterwards `starts[k + 1]` holds the first item of cell k; shift back by one.
        for (i, cell_index) in self.cell_of.iter().enumerate().rev() {
            if *cell_index != u32::MAX {
                let slot = &mut self.starts[*cell_index as usize + 1];
                *slot -= 1;
                let (c, r) = spheres[i];
                self.items[*slot as usize] = (c, r, i as u32);
            }
        }
        self.starts.copy_within(1.., 0);
        self.starts[total] = self.items.len() as u32;
    }

    fn cell_coords(&self, p: Vec3) -> [i64; 3] {
        let q = ((p - self.origin) / self.cell_m).floor();
        [q.x as i64, q.y as i64, q.z as i64]
    }

    fn cell_index(&self, p: Vec3) -> u32 {
        let [x, y, z] = self.cell_coords(p);
        let clamp = |v: i64, n: usize| v.clamp(0, n as i64 - 1) as usize;
        let (x, y, z) = (clamp(x, self.dims[0]), clamp(y, self.dims[1]), clamp(z, self.dims[2]));
        ((z * self.dims[1] + y) * self.dims[0] + x) as u32
    }

    /// The largest sphere radius of the last rebuild, m.
    pub fn max_radius_m(&self) -> f64 {
        self.max_radius_m
    }

    /// Call `f(i)` for every sphere `i` that intersects the closed ball of radius `radius_m`
    /// around `p` (`|c_i − p|² ≤ (radius_m + r_i)²`; each once).
    pub fn for_each_near(&self, p: Vec3, radius_m: f64, mut f: impl FnMut(usize)) {
        if !p.is_finite() {
            return;
        }
        let radius_m = radius_m.max(0.0);
        let mut test = |(c, r, i): &(Vec3, f64, u32)| {
            let reach = radius_m + r;
            if c.distance_squared(p) <= reach * reach {
                f(*i as usize);
            }
        };
        self.few.iter().for_each(&mut test);
        if self.dims[0] == 0 {
            return;
        }
        let reach = Vec3::splat(radius_m + self.max_radius_m);
        let lo = self.cell_coords(p - reach);
        let hi = self.cell_coords(p + reach);
        let range = |k: usize| {
            let n = self.dims[k] as i64;
            (lo[k].max(0), hi[k].min(n - 1))
        };
        let ((x0, x1), (y0, y1), (z0, z1)) = (range(0), range(1), range(2));
        for z in z0..=z1 {
            for y in y0..=y1 {
                let row = (z as usize * self.dims[1] + y as usize) * self.dims[0];
                if x0 > x1 {
                    continue;
                }
                let (a, b) = (self.starts[row + x0 as usize], self.starts[row + x1 as usize + 1]);
                self.items[a as usize..b as usize].iter().for_each(&mut test);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::query::{PointQuery, Ray, RayCast};
    use parry3d_f64::shape::{Segment, TriMesh, TriMeshFlags, Triangle};
    use proptest::prelude::*;

    fn vec3(range: f64) -> impl Strategy<Value = Vec3> {
        (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    fn unit_vec() -> impl Strategy<Value = Vec3> {
        (-1.0..1.0f64, 0.0..std::f64::consts::TAU).prop_map(|(z, phi): (f64, f64)| {
            let r = (1.0 - z * z).sqrt();
            Vec3::new(r * phi.cos(), r * phi.sin(), z)
        })
    }

    /// A closed, outward-oriented convex hull of `n` random unit directions (from parry).
    fn hull(dirs: &[Vec3]) -> (Vec<Vec3>, Vec<[usize; 3]>) {
        let (v, f) = parry3d_f64::transformation::convex_hull(dirs);
        (v, f.into_iter().map(|t| t.map(|i| i as usize)).collect())
    }

    fn triangle_area2(a: Vec3, b: Vec3, c: Vec3) -> f64 {
        (b - a).cross(c - a).length()
    }

    proptest! {
        #[test]
        fn closest_point_on_triangle_matches_parry(p in vec3(100.0), a in vec3(50.0), b in vec3(50.0), c in vec3(50.0)) {
            let (x, w) = closest_point_on_triangle(p, a, b, c);
            let proj = Triangle::new(a, b, c).project_local_point(p, true);
            let scale = 1.0 + p.length() + a.length() + b.length() + c.length();
            prop_assert!((x - proj.point).length() < 1e-9 * scale, "{x} vs {}", proj.point);
            prop_assert!(w.iter().all(|wi| *wi >= -1e-12));
            prop_assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            prop_assert!((w[0] * a + w[1] * b + w[2] * c - x).length() < 1e-9 * scale);
        }

        #[test]
        fn closest_point_on_segment_matches_parry(p in vec3(100.0), a in vec3(50.0), b in vec3(50.0)) {
            let (x, t) = closest_point_on_segment(p, a, b);
            let proj = Segment::new(a, b).project_local_point(p, true);
            prop_assert!((x - proj.point).length() < 1e-9 * (1.0 + p.length() + a.length() + b.length()));
            prop_assert!((0.0..=1.0).contains(&t));
        }

        #[test]
        fn segment_crossing_matches_parry_ray_cast(p0 in vec3(20.0), p1 in vec3(20.0), a in vec3(15.0), b in vec3(15.0), c in vec3(15.0)) {
            let d = p1 - p0;
            prop_assume!(d.length() > 1e-3 && triangle_area2(a, b, c) > 1e-2);
            let ours = segment_crosses_triangle(p0, p1, a, b, c);
            let tri = Triangle::new(a, b, c);
            let parry = tri.cast_local_ray(&Ray::new(p0, d), 1.0, false);
            // Skip near-ties: hits within 1e-6 of an edge (in barycentric terms) or of the ends.
            let n = (b - a).cross(c - a).normalize();
            let (s0, s1) = (n.dot(p0 - a), n.dot(p1 - a));
            prop_assume!(s0.abs() > 1e-6 && s1.abs() > 1e-6);
            if s0.signum() != s1.signum() {
                let x = p0 + s0 / (s0 - s1) * d;
                let w = barycentric_in_plane(x, a, b, c).unwrap();
                prop_assume!(w.iter().all(|wi| wi.abs() > 1e-6));
            }
            match (ours, parry) {
                (Some((t, w)), Some(toi)) => {
                    prop_assert!((t - toi).abs() < 1e-9, "t {t} vs parry {toi}");
                    let x = p0 + t * d;
                    prop_assert!((w[0] * a + w[1] * b + w[2] * c - x).length() < 1e-8);
                }
                (None, None) => {}
                (o, q) => prop_assert!(false, "ours {o:?} vs parry {q:?}"),
            }
        }

        #[test]
        fn point_inside_closed_net_matches_parry_convex(dirs in prop::collection::vec(unit_vec(), 8..40), radius in 1.0..100.0f64, p in vec3(1.3)) {
            let (v, f) = hull(&dirs);
            prop_assume!(f.len() >= 4);
            let v: Vec<Vec3> = v.into_iter().map(|x| x * radius).collect();
            let p = p * radius;
            let idx: Vec<[u32; 3]> = f.iter().map(|t| t.map(|i| i as u32)).collect();
            let mesh = TriMesh::with_flags(v.clone(), idx, TriMeshFlags::ORIENTED).unwrap();
            let proj = mesh.project_local_point(p, false);
            prop_assume!((proj.point - p).length() > 1e-6 * radius);
            prop_assert_eq!(point_inside_closed_net(p, &v, &f), mesh.contains_local_point(p));
        }

        #[test]
        fn point_inside_closed_net_matches_parry_star_shaped(dirs in prop::collection::vec(unit_vec(), 8..40), radii in prop::collection::vec(0.6..1.4f64, 40), p in vec3(1.5)) {
            // Radially scaled hull of unit directions: closed, oriented, generally non-convex. It is
            // a valid (star-shaped) surface only when the origin is strictly inside the hull.
            let (v, f) = hull(&dirs);
            prop_assume!(f.len() >= 4);
            prop_assume!(f.iter().all(|[i, j, k]| {
                let n = (v[*j] - v[*i]).cross(v[*k] - v[*i]);
                n.length() > 1e-6 && n.normalize().dot(v[*i]) > 0.05
            }));
            let v: Vec<Vec3> = v.iter().zip(&radii).map(|(x, r)| *x * 70.0 * *r).collect();
            let p = p * 70.0;
            let idx: Vec<[u32; 3]> = f.iter().map(|t| t.map(|i| i as u32)).collect();
            let mesh = TriMesh::with_flags(v.clone(), idx, TriMeshFlags::ORIENTED).unwrap();
            let proj = mesh.project_local_point(p, false);
            prop_assume!((proj.point - p).length() > 1e-6);
            prop_assert_eq!(point_inside_closed_net(p, &v, &f), mesh.contains_local_point(p));
            let w = winding_number(p, &v, &f).unwrap();
            prop_assert!(w.abs() < 1e-9 || (w - 1.0).abs() < 1e-9, "winding {w}");
        }

        #[test]
        fn moving_crossing_under_translation_matches_static_segment_test(
            p0 in vec3(20.0), p1 in vec3(20.0), a in vec3(15.0), b in vec3(15.0), c in vec3(15.0), shift in vec3(20.0)
        ) {
            // A face that translates by `shift` sees the point move along p0 → p1 − shift: a straight
            // segment, where the static kernel (itself checked against parry) applies.
            prop_assume!(triangle_area2(a, b, c) > 1e-2);
            let n = (b - a).cross(c - a).normalize();
            let rel1 = p1 - shift;
            let (s0, s1) = (n.dot(p0 - a), n.dot(rel1 - a));
            prop_assume!(s0.abs() > 1e-6 && s1.abs() > 1e-6);
            if s0.signum() != s1.signum() {
                let x = p0 + s0 / (s0 - s1) * (rel1 - p0);
                let w = barycentric_in_plane(x, a, b, c).unwrap();
                prop_assume!(w.iter().all(|wi| wi.abs() > 1e-6));
            }
            let tri0 = [a, b, c];
            let tri1 = tri0.map(|x| x + shift);
            let moving = point_crosses_moving_triangle(p0, p1, tri0, tri1);
            let fixed = segment_crosses_triangle(p0, rel1, a, b, c);
            match (moving, fixed) {
                (Some(m), Some((t, w))) => {
                    prop_assert!((m.t - t).abs() < 1e-9, "{} vs {t}", m.t);
                    for (mk, wk) in m.bary.iter().zip(w) { prop_assert!((mk - wk).abs() < 1e-7); }
                    prop_assert_eq!(m.from_side, s0.signum());
                }
                (None, None) => {}
                (m, s) => prop_assert!(false, "moving {m:?} vs static {s:?}"),
            }
        }

        #[test]
        fn moving_crossing_agrees_with_fine_time_sampling(
            p0 in vec3(10.0), p1 in vec3(10.0), t0 in prop::array::uniform3(vec3(10.0)), t1 in prop::array::uniform3(vec3(10.0))
        ) {
            // Brute force: sample the step finely and look for a sign change of the plane distance
            // with the point inside the triangle. Where the sampling finds a clear crossing, the
            // cubic test must find one no later.
            let steps = 4000;
            let mut prev = None;
            let mut found = None;
            for k in 0..=steps {
                let t = k as f64 / steps as f64;
                let p = p0.lerp(p1, t);
                let [a, b, c] = lerp_triangle(t0, t1, t);
                let n = (b - a).cross(c - a);
                let s = n.dot(p - a);
                if let Some(sp) = prev && s.signum() != f64::signum(sp)
                    && let Some(w) = barycentric_in_plane(p, a, b, c)
                    && w.iter().all(|wi| *wi > 1e-3)
                {
                    found = Some(t);
                    break;
                }
                prev = Some(s);
            }
            if let Some(t_sample) = found {
                let m = point_crosses_moving_triangle(p0, p1, t0, t1);
                prop_assert!(m.is_some(), "sampling found a crossing at {t_sample}");
                prop_assert!(m.unwrap().t <= t_sample + 1e-9);
            }
        }
    }

    proptest! {
        #[test]
        fn sphere_grid_reports_exactly_the_spheres_within_reach(
            spheres in prop::collection::vec((vec3(200.0), 0.0..30.0f64), 0..300),
            queries in prop::collection::vec((vec3(250.0), 0.0..80.0f64), 1..20),
            cell in 1.0..120.0f64,
        ) {
            let mut grid = SphereGrid::default();
            grid.rebuild(&spheres, cell);
            for (p, r) in queries {
                let mut seen = vec![0u32; spheres.len()];
                grid.for_each_near(p, r, |i| seen[i] += 1);
                for (i, (c, rad)) in spheres.iter().enumerate() {
                    let intersects = c.distance_squared(p) <= (r + rad) * (r + rad);
                    prop_assert_eq!(seen[i], u32::from(intersects), "sphere {} at {}", i, c);
                }
            }
        }
    }

    #[test]
    fn segment_through_shared_edge_is_caught_watertight() {
        // Two faces sharing the edge (1,0,0)–(0,1,0), oriented consistently; segments through the
        // shared edge at many places must hit at least one of them.
        let (a, b, c, d) = (Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0));
        for k in 1..1000 {
            let s = k as f64 / 1000.0;
            let x = b.lerp(c, s);
            let p0 = x + Vec3::new(0.1, -0.3, 1.0) * 0.7;
            let p1 = x - Vec3::new(0.1, -0.3, 1.0) * 0.3;
            let h1 = segment_crosses_triangle(p0, p1, a, b, c);
            let h2 = segment_crosses_triangle(p0, p1, c, b, d);
            assert!(h1.is_some() || h2.is_some(), "missed at s = {s}");
        }
    }

    #[test]
    fn degenerate_inputs_give_none_not_nan() {
        let (a, b) = (Vec3::ZERO, Vec3::X);
        assert!(segment_crosses_triangle(Vec3::Z, -Vec3::Z, a, b, 2.0 * b).is_none());
        assert!(segment_crosses_triangle(Vec3::Z, Vec3::Z, a, b, Vec3::Y).is_none());
        let (x, w) = closest_point_on_triangle(Vec3::new(0.5, 1.0, 0.0), a, b, 2.0 * b);
        assert!((x - Vec3::new(0.5, 0.0, 0.0)).length() < 1e-15 && w.iter().all(|v| v.is_finite()));
        let (x, _) = closest_point_on_triangle(Vec3::ONE, a, a, a);
        assert_eq!(x, a);
        assert!(point_crosses_moving_triangle(Vec3::Z, -Vec3::Z, [a, a, a], [a, a, a]).is_none());
        assert_eq!(winding_number(Vec3::ZERO, &[a], &[[0, 0, 1]]), None);
    }

    #[test]
    fn sweeping_face_over_still_point_is_a_crossing_from_either_side() {
        let tri0 = [Vec3::new(-1.0, -1.0, 0.0), Vec3::new(2.0, -1.0, 0.0), Vec3::new(-1.0, 2.0, 0.0)];
        // Face rises through a point at z = 0.3 and rotates a little: crossing from the +z side.
        let tri1 = [Vec3::new(-1.0, -1.0, 0.9), Vec3::new(2.0, -1.0, 1.2), Vec3::new(-1.0, 2.0, 0.8)];
        let p = Vec3::new(0.0, 0.0, 0.3);
        let hit = point_crosses_moving_triangle(p, p, tri0, tri1).unwrap();
        assert_eq!(hit.from_side, 1.0);
        assert!(hit.t > 0.0 && hit.t < 1.0);
        // The reverse motion crosses from below.
        let hit = point_crosses_moving_triangle(p, p, tri1, tri0).unwrap();
        assert_eq!(hit.from_side, -1.0);
        // A face that stops just short does not.
        let short = tri0.map(|v| v + 0.29 * Vec3::Z);
        assert!(point_crosses_moving_triangle(p, p, tri0, short).is_none());
    }
}
