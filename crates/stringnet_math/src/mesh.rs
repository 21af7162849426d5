//! The StringNet graph `G_sn = (V_sn, E_sn, F_sn)` (paper §III, Definition 1): defenders as vertices,
//! string edges, and triangular net faces whose union is a single-component, orientable triangle
//! mesh of genus zero — a closed sphere-like mesh (closed net, `V − E + F = 2`) or a disk (open net,
//! `V − E + F = 1`).
//!
//! The closed net of a formation on a sphere is the convex hull of its points (design §B9.1; the
//! paper leaves the edge and face sets unspecified). For `N` points in convex position with no four
//! coplanar the hull has `3N − 6` edges and `2N − 4` faces; a coplanar quad (cube, square
//! antiprism) is split by its shorter diagonal, which keeps those counts.
//!
//! # References
//! - Zhang, Chipade, Panagou, *Herding an adversarial swarm in three-dimensional spaces*, ACC 2021,
//!   §III, Definition 1 and Condition 1.
//! - Background design §B9.1 and §B14 item 5 (edge and face sets from the convex hull).

use std::collections::{BTreeMap, BTreeSet, HashMap};

use crate::Vec3;

/// Edges (`[j, k]` with `j < k`, sorted) and triangular faces (outward-oriented: `(b − a) × (c − a)`
/// points away from the centroid for a closed net) by defender / slot index.
#[derive(Debug, Clone, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct NetTopology {
    /// Undirected edges `[j, k]`, `j < k`, sorted lexicographically, no duplicates.
    pub edges: Vec<[usize; 2]>,
    /// Triangular faces by vertex index, counter-clockwise seen from outside.
    pub faces: Vec<[usize; 3]>,
}

impl NetTopology {
    /// A net from faces alone: its edges are exactly the edges of the faces.
    pub fn from_faces(faces: Vec<[usize; 3]>) -> Self {
        Self { edges: edges_of_faces(&faces), faces }
    }
}

/// Why a point set has no closed net, or why a net is not a valid StringNet.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MeshError {
    /// Fewer than four points: no closed net exists.
    #[error("a closed net needs at least 4 points, got {n}")]
    TooFewPoints {
        /// Number of points given.
        n: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("point {index} is not finite")]
    NonFinitePoint {
        /// Index of the offending point.
        index: usize,
    },
    /// Two points coincide (within 1e-12 of the point set's radius).
    #[error("points {first} and {second} coincide")]
    DuplicatePoint {
        /// The lower index.
        first: usize,
        /// The higher index.
        second: usize,
    },
    /// All points lie in one plane (or on one line): the hull has no interior.
    #[error("the points are coplanar: no closed hull")]
    FlatPointSet,
    /// A point lies strictly inside the hull of the others, so it cannot be a net vertex.
    #[error("point {index} is not a vertex of the convex hull")]
    NotOnHull {
        /// Index of the interior point.
        index: usize,
    },
    /// The hull computation failed (degenerate or ill-conditioned input).
    #[error("convex hull failed: {reason}")]
    HullFailed {
        /// The hull library's reason.
        reason: String,
    },
    /// A face refers to a vertex outside `0..n_vertices`, or repeats a vertex.
    #[error("face {face} is invalid (index out of range or repeated vertex)")]
    BadFace {
        /// Index of the face in `faces`.
        face: usize,
    },
    /// The same edge is traversed twice in the same direction, or belongs to the wrong number of
    /// faces (two for every edge of a closed net; one or two for an open net).
    #[error("edge [{}, {}] is in {count} faces with {same_direction} of them in the same direction", edge[0], edge[1])]
    NonManifoldEdge {
        /// The edge.
        edge: [usize; 2],
        /// How many faces contain it.
        count: usize,
        /// How many of them traverse it in the same direction as the first one (1 = consistent).
        same_direction: usize,
    },
    /// The faces around a vertex do not form one fan (a cycle for an interior vertex, a path for a
    /// boundary vertex), or the vertex is in no face.
    #[error("vertex {vertex} is not a manifold vertex")]
    NonManifoldVertex {
        /// The vertex.
        vertex: usize,
    },
    /// The edge list is not exactly the set of face edges (sorted, `j < k`).
    #[error("the edge list differs from the edges of the faces")]
    EdgesMismatch,
    /// The net has more than one connected component.
    #[error("the net has {components} components, expected 1")]
    Disconnected {
        /// Number of components.
        components: usize,
    },
    /// An open net does not have exactly one boundary loop.
    #[error("the open net has {loops} boundary loops, expected 1")]
    BoundaryLoops {
        /// Number of boundary loops.
        loops: usize,
    },
    /// `V − E + F` differs from 2 (closed) or 1 (open).
    #[error("Euler characteristic V - E + F = {got}, expected {expected}")]
    EulerCharacteristic {
        /// The value found.
        got: i64,
        /// The value required.
        expected: i64,
    },
}

/// Relative tolerance (of the point set's radius) under which a point counts as lying on a face's
/// plane; used when re-inserting a point the hull library dropped.
const ON_PLANE_REL_TOL: f64 = 1e-9;
/// Relative tolerance under which the four points of two adjacent faces count as coplanar, so the
/// quad may take its shorter diagonal.
const COPLANAR_QUAD_REL_TOL: f64 = 1e-7;

/// The sorted, deduplicated edges `[j, k]`, `j < k`, of a list of triangles.
///
/// ```
/// use stringnet_math::mesh::edges_of_faces;
/// assert_eq!(edges_of_faces(&[[0, 1, 2], [2, 1, 3]]), vec![[0, 1], [0, 2], [1, 2], [1, 3], [2, 3]]);
/// ```
pub fn edges_of_faces(faces: &[[usize; 3]]) -> Vec<[usize; 2]> {
    let set: BTreeSet<[usize; 2]> = faces
        .iter()
        .flat_map(|f| [[f[0], f[1]], [f[1], f[2]], [f[2], f[0]]])
        .map(|[a, b]| if a < b { [a, b] } else { [b, a] })
        .collect();
    set.into_iter().collect()
}

/// Length of the longest edge, `max_{(j,k) ∈ E} |p_j − p_k|`; `None` for an empty edge list or an
/// index out of range.
///
/// ```
/// use stringnet_math::{mesh::max_edge_length, Vec3};
/// let p = [Vec3::ZERO, Vec3::X, Vec3::new(0.0, 2.0, 0.0)];
/// assert_eq!(max_edge_length(&p, &[[0, 1], [0, 2]]), Some(2.0));
/// ```
pub fn max_edge_length(points: &[Vec3], edges: &[[usize; 2]]) -> Option<f64> {
    edge_lengths(points, edges)?.into_iter().reduce(f64::max)
}

/// Mean edge length over `edges`; `None` for an empty edge list or an index out of range.
///
/// ```
/// use stringnet_math::{mesh::mean_edge_length, Vec3};
/// let p = [Vec3::ZERO, Vec3::X, Vec3::new(0.0, 2.0, 0.0)];
/// assert_eq!(mean_edge_length(&p, &[[0, 1], [0, 2]]), Some(1.5));
/// ```
pub fn mean_edge_length(points: &[Vec3], edges: &[[usize; 2]]) -> Option<f64> {
    let lengths = edge_lengths(points, edges)?;
    if lengths.is_empty() {
        return None;
    }
    Some(lengths.iter().sum::<f64>() / lengths.len() as f64)
}

fn edge_lengths(points: &[Vec3], edges: &[[usize; 2]]) -> Option<Vec<f64>> {
    edges.iter().map(|&[j, k]| Some(points.get(j)?.distance(*points.get(k)?))).collect()
}

/// The closed net of points in convex position: the triangles of their convex hull (computed with
/// `parry3d_f64::transformation::try_convex_hull`), by input index and oriented outward. Every
/// point must be a hull vertex. Points the hull library drops as coplanar are re-inserted, and
/// coplanar quads (relative tolerance 1e-7) take their shorter diagonal, so the result is a valid
/// closed, orientable, genus-0 mesh with `3N − 6` edges and `2N − 4` faces.
///
/// ```
/// use stringnet_math::{mesh::closed_net_from_hull, Vec3};
/// let octahedron = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
/// let net = closed_net_from_hull(&octahedron).unwrap();
/// assert_eq!((net.edges.len(), net.faces.len()), (12, 8));
/// ```
pub fn closed_net_from_hull(points: &[Vec3]) -> Result<NetTopology, MeshError> {
    let n = points.len();
    if n < 4 {
        return Err(MeshError::TooFewPoints { n });
    }
    if let Some(index) = points.iter().position(|p| !p.is_finite()) {
        return Err(MeshError::NonFinitePoint { index });
    }
    let centroid = points.iter().copied().sum::<Vec3>() / n as f64;
    let scale = points.iter().map(|p| p.distance(centroid)).fold(0.0, f64::max);
    if scale <= 0.0 {
        return Err(MeshError::FlatPointSet);
    }
    for j in 0..n {
        for k in j + 1..n {
            if points[j].distance(points[k]) <= 1e-12 * scale {
                return Err(MeshError::DuplicatePoint { first: j, second: k });
            }
        }
    }
    if is_flat(points, centroid, scale) {
        return Err(MeshError::FlatPointSet);
    }

    let (hull_points, hull_faces) = parry3d_f64::transformation::try_convex_hull(points)
        .map_err(|e| MeshError::HullFailed { reason: format!("{e:?}") })?;
    // parry returns a compacted copy of the input points: map them back by exact coordinates.
    let by_bits: HashMap<[u64; 3], usize> = points.iter().enumerate().map(|(i, p)| (bits(*p), i)).collect();
    let to_input: Vec<usize> =
        hull_points.iter().map(|p| by_bits.get(&bits(*p)).copied()).collect::<Option<_>>().ok_or_else(
            || MeshError::HullFailed { reason: "hull vertex not among the input points".into() },
        )?;
    let mut faces: Vec<[usize; 3]> = Vec::with_capacity(2 * n);
    for f in &hull_faces {
        let mut face = [0; 3];
        for (slot, &v) in face.iter_mut().zip(f) {
            *slot = *to_input
                .get(v as usize)
                .ok_or_else(|| MeshError::HullFailed { reason: "face index out of range".into() })?;
        }
        if face[0] != face[1] && face[1] != face[2] && face[0] != face[2] {
            faces.push(orient_outward(points, face, centroid));
        }
    }

    let mut used = vec![false; n];
    for f in &faces {
        for &v in f {
            used[v] = true;
        }
    }
    for index in (0..n).filter(|&i| !used[i]) {
        insert_on_hull(points, &mut faces, index, centroid, scale)?;
    }
    flip_coplanar_quads_to_shorter_diagonal(points, &mut faces, scale);
    faces.sort_unstable();
    let net = NetTopology::from_faces(faces);
    validate_closed_net(&net, n)?;
    Ok(net)
}

fn bits(p: Vec3) -> [u64; 3] {
    [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]
}

/// Whether all points lie within `1e-12 · scale` of one plane.
fn is_flat(points: &[Vec3], centroid: Vec3, scale: f64) -> bool {
    let far = points
        .iter()
        .copied()
        .fold(centroid, |a, p| if p.distance(centroid) > a.distance(centroid) { p } else { a });
    let dir = (far - centroid).normalize_or_zero();
    let second = points.iter().copied().map(|p| (p - centroid).reject_from_normalized(dir)).fold(
        Vec3::ZERO,
        |a, r| {
            if r.length() > a.length() { r } else { a }
        },
    );
    let normal = dir.cross(second).normalize_or_zero();
    if normal == Vec3::ZERO {
        return true;
    }
    points.iter().all(|p| (*p - centroid).dot(normal).abs() <= 1e-12 * scale)
}

fn face_normal(points: &[Vec3], f: [usize; 3]) -> Vec3 {
    (points[f[1]] - points[f[0]]).cross(points[f[2]] - points[f[0]])
}

fn orient_outward(points: &[Vec3], f: [usize; 3], centroid: Vec3) -> [usize; 3] {
    if face_normal(points, f).dot(points[f[0]] - centroid) < 0.0 { [f[0], f[2], f[1]] } else { f }
}

/// Incremental-hull insertion of a point the hull library dropped: remove the faces that see it (or
/// have it on their plane) and join their boundary to it.
fn insert_on_hull(
    points: &[Vec3],
    faces: &mut Vec<[usize; 3]>,
    index: usize,
    centroid: Vec3,
    scale: f64,
) -> Result<(), MeshError> {
    let p = points[index];
    let tol = ON_PLANE_REL_TOL * scale;
    let sees = |f: &[usize; 3]| {
        let normal = face_normal(points, *f).normalize_or_zero();
        normal.dot(p - points[f[0]]) > -tol
    };
    let (visible, kept): (Vec<[usize; 3]>, Vec<[usize; 3]>) = faces.iter().partition(|f| sees(f));
    if visible.is_empty() {
        return Err(MeshError::NotOnHull { index });
    }
    let directed: BTreeSet<[usize; 2]> =
        visible.iter().flat_map(|f| [[f[0], f[1]], [f[1], f[2]], [f[2], f[0]]]).collect();
    let horizon: Vec<[usize; 2]> =
        directed.iter().filter(|[a, b]| !directed.contains(&[*b, *a])).copied().collect();
    *faces = kept;
    faces.extend(horizon.into_iter().map(|[a, b]| orient_outward(points, [a, b, index], centroid)));
    Ok(())
}

/// Where two adjacent faces are coplanar (a quad), use the quad's shorter diagonal. Each flip
/// shortens the total edge length, so this terminates; the choice is deterministic whatever side of
/// the exact plane rounding put the fourth point.
fn flip_coplanar_quads_to_shorter_diagonal(points: &[Vec3], faces: &mut [[usize; 3]], scale: f64) {
    let tol = COPLANAR_QUAD_REL_TOL * scale;
    let max_passes = 4 * faces.len() + 4;
    for _ in 0..max_passes {
        let mut face_of_directed: BTreeMap<[usize; 2], usize> = BTreeMap::new();
        for (i, f) in faces.iter().enumerate() {
            for e in [[f[0], f[1]], [f[1], f[2]], [f[2], f[0]]] {
                face_of_directed.insert(e, i);
            }
        }
        let mut flipped = false;
        for (&[a, b], &i) in &face_of_directed {
            let Some(&j) = face_of_directed.get(&[b, a]) else { continue };
            // Face i holds a→b with opposite vertex c, face j holds b→a with opposite vertex d.
            let c = third_vertex(faces[i], a, b);
            let d = third_vertex(faces[j], b, a);
            if c == d {
                continue;
            }
            let normal = face_normal(points, faces[i]).normalize_or_zero();
            if normal.dot(points[d] - points[a]).abs() > tol {
                continue;
            }
            if points[c].distance(points[d]) >= points[a].distance(points[b]) {
                continue;
            }
            // The quad a→d→b→c: the new faces (a, d, c) and (d, b, c) must keep the orientation.
            let (f1, f2) = ([a, d, c], [d, b, c]);
            if face_normal(points, f1).dot(normal) <= 0.0 || face_normal(points, f2).dot(normal) <= 0.0 {
                continue;
            }
            if face_of_directed.contains_key(&[c, d]) || face_of_directed.contains_key(&[d, c]) {
                continue;
            }
            faces[i] = f1;
            faces[j] = f2;
            flipped = true;
            break;
        }
        if !flipped {
            return;
        }
    }
}

fn third_vertex(f: [usize; 3], a: usize, b: usize) -> usize {
    f.into_iter().find(|&v| v != a && v != b).unwrap_or(a)
}

/// Checks the structure common to both nets and returns, per undirected edge, how many faces hold it.
fn check_faces_and_edges(
    net: &NetTopology,
    n_vertices: usize,
) -> Result<BTreeMap<[usize; 2], usize>, MeshError> {
    let mut directed: BTreeSet<[usize; 2]> = BTreeSet::new();
    let mut count: BTreeMap<[usize; 2], usize> = BTreeMap::new();
    for (face, f) in net.faces.iter().enumerate() {
        if f.iter().any(|&v| v >= n_vertices) || f[0] == f[1] || f[1] == f[2] || f[0] == f[2] {
            return Err(MeshError::BadFace { face });
        }
        for [a, b] in [[f[0], f[1]], [f[1], f[2]], [f[2], f[0]]] {
            let key = if a < b { [a, b] } else { [b, a] };
            let c = count.entry(key).or_insert(0);
            *c += 1;
            if !directed.insert([a, b]) {
                return Err(MeshError::NonManifoldEdge { edge: key, count: *c, same_direction: 2 });
            }
        }
    }
    if let Some((&edge, &c)) = count.iter().find(|(_, c)| **c > 2) {
        return Err(MeshError::NonManifoldEdge { edge, count: c, same_direction: 1 });
    }
    let face_edges: Vec<[usize; 2]> = count.keys().copied().collect();
    if face_edges != net.edges {
        return Err(MeshError::EdgesMismatch);
    }
    Ok(count)
}

/// For each vertex, whether the faces around it form one fan: `Some(true)` a closed cycle,
/// `Some(false)` an open path; an error when it is in no face or in several fans.
fn check_vertex_fans(net: &NetTopology, n_vertices: usize) -> Result<Vec<bool>, MeshError> {
    // For vertex v in face (v, a, b) (rotated so v is first), the link has the arc a → b.
    let mut link: Vec<Vec<[usize; 2]>> = vec![Vec::new(); n_vertices];
    for f in &net.faces {
        for r in 0..3 {
            link[f[r]].push([f[(r + 1) % 3], f[(r + 2) % 3]]);
        }
    }
    let mut interior = Vec::with_capacity(n_vertices);
    for (vertex, arcs) in link.iter().enumerate() {
        if arcs.is_empty() {
            return Err(MeshError::NonManifoldVertex { vertex });
        }
        let next: BTreeMap<usize, usize> = arcs.iter().map(|&[a, b]| (a, b)).collect();
        let targets: BTreeSet<usize> = arcs.iter().map(|&[_, b]| b).collect();
        if next.len() != arcs.len() || targets.len() != arcs.len() {
            return Err(MeshError::NonManifoldVertex { vertex });
        }
        let starts: Vec<usize> = next.keys().copied().filter(|a| !targets.contains(a)).collect();
        let (start, closed) = match starts.as_slice() {
            [] => (arcs[0][0], true),
            [s] => (*s, false),
            _ => return Err(MeshError::NonManifoldVertex { vertex }),
        };
        let mut steps = 0;
        let mut at = start;
        while let Some(&b) = next.get(&at) {
            steps += 1;
            at = b;
            if at == start || steps > arcs.len() {
                break;
            }
        }
        if steps != arcs.len() {
            return Err(MeshError::NonManifoldVertex { vertex });
        }
        interior.push(closed);
    }
    Ok(interior)
}

fn components(edges: &[[usize; 2]], n_vertices: usize) -> usize {
    let mut parent: Vec<usize> = (0..n_vertices).collect();
    fn root(parent: &mut [usize], mut v: usize) -> usize {
        while parent[v] != v {
            parent[v] = parent[parent[v]];
            v = parent[v];
        }
        v
    }
    let mut count = n_vertices;
    for &[a, b] in edges {
        let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
        if ra != rb {
            parent[ra] = rb;
            count -= 1;
        }
    }
    count
}

fn check_euler(net: &NetTopology, n_vertices: usize, expected: i64) -> Result<(), MeshError> {
    let got = n_vertices as i64 - net.edges.len() as i64 + net.faces.len() as i64;
    if got == expected { Ok(()) } else { Err(MeshError::EulerCharacteristic { got, expected }) }
}

/// Checks a closed net (Definition 1, closed case): every edge in exactly two faces, traversed once
/// in each direction (consistent orientation), every vertex `0..n_vertices` a manifold vertex
/// (its faces form one cycle), one component, `V − E + F = 2`, and `edges` equal to the faces' edges.
///
/// ```
/// use stringnet_math::mesh::{validate_closed_net, NetTopology};
/// let tetra = NetTopology::from_faces(vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]]);
/// assert!(validate_closed_net(&tetra, 4).is_ok());
/// let open = NetTopology::from_faces(vec![[0, 2, 1], [0, 1, 3], [1, 2, 3]]);
/// assert!(validate_closed_net(&open, 4).is_err());
/// ```
pub fn validate_closed_net(net: &NetTopology, n_vertices: usize) -> Result<(), MeshError> {
    let count = check_faces_and_edges(net, n_vertices)?;
    if let Some((&edge, &c)) = count.iter().find(|(_, c)| **c != 2) {
        return Err(MeshError::NonManifoldEdge { edge, count: c, same_direction: 1 });
    }
    let interior = check_vertex_fans(net, n_vertices)?;
    if let Some(vertex) = interior.iter().position(|closed| !closed) {
        return Err(MeshError::NonManifoldVertex { vertex });
    }
    let c = components(&net.edges, n_vertices);
    if c != 1 {
        return Err(MeshError::Disconnected { components: c });
    }
    check_euler(net, n_vertices, 2)
}

/// Checks an open net (Definition 1, open case): a disk — every edge in one or two faces with a
/// consistent orientation, every vertex `0..n_vertices` a manifold vertex, one component, exactly one
/// boundary loop, `V − E + F = 1`, and `edges` equal to the faces' edges.
///
/// ```
/// use stringnet_math::mesh::{validate_open_net, NetTopology};
/// let fan = NetTopology::from_faces(vec![[0, 1, 2], [0, 2, 3]]);
/// assert!(validate_open_net(&fan, 4).is_ok());
/// ```
pub fn validate_open_net(net: &NetTopology, n_vertices: usize) -> Result<(), MeshError> {
    let count = check_faces_and_edges(net, n_vertices)?;
    check_vertex_fans(net, n_vertices)?;
    let c = components(&net.edges, n_vertices);
    if c != 1 {
        return Err(MeshError::Disconnected { components: c });
    }
    // Boundary edges, directed as their one face traverses them; each boundary vertex has exactly
    // one outgoing boundary edge because its fan is a single path.
    let mut next: BTreeMap<usize, usize> = BTreeMap::new();
    for f in &net.faces {
        for [a, b] in [[f[0], f[1]], [f[1], f[2]], [f[2], f[0]]] {
            let key = if a < b { [a, b] } else { [b, a] };
            if count.get(&key) == Some(&1) {
                next.insert(a, b);
            }
        }
    }
    let mut unvisited: BTreeSet<usize> = next.keys().copied().collect();
    let mut loops = 0;
    while let Some(&start) = unvisited.iter().next() {
        loops += 1;
        let mut at = start;
        while unvisited.remove(&at) {
            match next.get(&at) {
                Some(&b) => at = b,
                None => break,
            }
        }
    }
    if loops != 1 {
        return Err(MeshError::BoundaryLoops { loops });
    }
    check_euler(net, n_vertices, 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::random_unit_points;
    use proptest::prelude::*;

    fn cube() -> Vec<Vec3> {
        let mut p = Vec::new();
        for x in [-1.0, 1.0] {
            for y in [-1.0, 1.0] {
                for z in [-1.0, 1.0] {
                    p.push(Vec3::new(x, y, z));
                }
            }
        }
        p
    }

    fn icosahedron() -> Vec<Vec3> {
        let g = (1.0 + 5f64.sqrt()) / 2.0;
        let mut p = Vec::new();
        for s in [-1.0, 1.0] {
            for t in [-1.0, 1.0] {
                p.push(Vec3::new(0.0, s, t * g));
                p.push(Vec3::new(s, t * g, 0.0));
                p.push(Vec3::new(t * g, 0.0, s));
            }
        }
        p
    }

    /// Square antiprism (the N = 8 Thomson shape): two squares, each a coplanar quad of the hull.
    fn square_antiprism() -> Vec<Vec3> {
        let h = 0.5;
        (0..8)
            .map(|i| {
                let top = i < 4;
                let a = std::f64::consts::FRAC_PI_2 * i as f64
                    + if top { 0.0 } else { std::f64::consts::FRAC_PI_4 };
                let r: f64 = 1.0 - h * h;
                Vec3::new(r.sqrt() * a.cos(), r.sqrt() * a.sin(), if top { h } else { -h })
            })
            .collect()
    }

    fn assert_outward(points: &[Vec3], net: &NetTopology) {
        let c = points.iter().copied().sum::<Vec3>() / points.len() as f64;
        for f in &net.faces {
            assert!(face_normal(points, *f).dot(points[f[0]] - c) > 0.0, "face {f:?} points inward");
        }
    }

    #[test]
    fn regular_polyhedra_have_euler_counts() {
        let oct = vec![Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
        for points in [icosahedron(), oct] {
            let n = points.len();
            let net = closed_net_from_hull(&points).unwrap();
            assert_eq!(net.edges.len(), 3 * n - 6);
            assert_eq!(net.faces.len(), 2 * n - 4);
            assert_outward(&points, &net);
            let (lo, hi) = (
                net.edges.iter().map(|&[a, b]| points[a].distance(points[b])).fold(f64::MAX, f64::min),
                max_edge_length(&points, &net.edges).unwrap(),
            );
            assert!((hi - lo).abs() < 1e-12, "regular polyhedron edges differ: {lo} {hi}");
        }
    }

    #[test]
    fn cube_quads_are_triangulated_into_a_valid_closed_net() {
        let points = cube();
        let net = closed_net_from_hull(&points).unwrap();
        assert_eq!(net.edges.len(), 18);
        assert_eq!(net.faces.len(), 12);
        assert_outward(&points, &net);
        // Each square face gets exactly one diagonal (length 2√2).
        let diagonals =
            net.edges.iter().filter(|&&[a, b]| (points[a].distance(points[b]) - 8f64.sqrt()).abs() < 1e-9);
        assert_eq!(diagonals.count(), 6);
    }

    #[test]
    fn points_the_hull_library_drops_are_reinserted() {
        // parry3d returns only the 8 corners for a cube with its 6 face centres (coplanar with the
        // faces); every input point must still be a net vertex.
        let mut points = cube();
        points.extend([Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z]);
        let (hull_points, _) = parry3d_f64::transformation::try_convex_hull(&points).unwrap();
        assert!(hull_points.len() < points.len(), "parry no longer drops coplanar points");
        let net = closed_net_from_hull(&points).unwrap();
        assert_eq!((net.edges.len(), net.faces.len()), (3 * 14 - 6, 2 * 14 - 4));
        assert_outward(&points, &net);
    }

    #[test]
    fn coplanar_quads_take_the_shorter_diagonal() {
        let points = square_antiprism();
        let net = closed_net_from_hull(&points).unwrap();
        assert_eq!((net.edges.len(), net.faces.len()), (18, 12));
        assert_outward(&points, &net);
        // Square side √(2·0.75) ≈ 1.22, diagonal √3 ≈ 1.73; a square's two diagonals are equal, so
        // the longest edge is the diagonal of a square: check it is one diagonal per square.
        let diag = 3f64.sqrt();
        let count =
            net.edges.iter().filter(|&&[a, b]| (points[a].distance(points[b]) - diag).abs() < 1e-9).count();
        assert_eq!(count, 2);
        // A rectangle (not a square) in a plane: the shorter diagonal of two coplanar faces wins.
        let rect = vec![
            Vec3::new(-2.0, -1.0, 0.0),
            Vec3::new(2.0, -1.0, 0.0),
            Vec3::new(2.2, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
            Vec3::new(0.0, 0.0, 3.0),
        ];
        let net = closed_net_from_hull(&rect).unwrap();
        validate_closed_net(&net, 5).unwrap();
        // Diagonals 0–2 (≈ 4.6) and 1–3 (≈ 3.6): the net uses 1–3.
        assert!(net.edges.contains(&[1, 3]) && !net.edges.contains(&[0, 2]));
    }

    #[test]
    fn random_sphere_points_give_valid_closed_nets() {
        for (seed, n) in (4..120).enumerate() {
            let points = random_unit_points(n, seed as u64);
            let net = closed_net_from_hull(&points).unwrap();
            assert_eq!(net.edges.len(), 3 * n - 6, "n = {n}");
            assert_eq!(net.faces.len(), 2 * n - 4, "n = {n}");
            assert_outward(&points, &net);
        }
    }

    #[test]
    fn bad_point_sets_are_rejected() {
        assert_eq!(closed_net_from_hull(&[Vec3::X, Vec3::Y, Vec3::Z]), Err(MeshError::TooFewPoints { n: 3 }));
        let flat = [Vec3::X, Vec3::Y, -Vec3::X, -Vec3::Y];
        assert_eq!(closed_net_from_hull(&flat), Err(MeshError::FlatPointSet));
        let dup = [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::Z, Vec3::Y];
        assert_eq!(closed_net_from_hull(&dup), Err(MeshError::DuplicatePoint { first: 1, second: 4 }));
        let interior = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z, Vec3::splat(0.1)];
        assert_eq!(closed_net_from_hull(&interior), Err(MeshError::NotOnHull { index: 6 }));
        let nan = [Vec3::X, -Vec3::X, Vec3::Y, Vec3::new(f64::NAN, 0.0, 0.0)];
        assert_eq!(closed_net_from_hull(&nan), Err(MeshError::NonFinitePoint { index: 3 }));
    }

    #[test]
    fn validator_rejects_a_removed_face() {
        let mut net = closed_net_from_hull(&icosahedron()).unwrap();
        net.faces.pop();
        assert!(validate_closed_net(&net, 12).is_err());
        // Without that face the net is a disk.
        net.edges = edges_of_faces(&net.faces);
        assert!(validate_open_net(&net, 12).is_ok());
    }

    #[test]
    fn validator_rejects_a_flipped_face() {
        let mut net = closed_net_from_hull(&icosahedron()).unwrap();
        net.faces[3].swap(0, 1);
        assert!(matches!(validate_closed_net(&net, 12), Err(MeshError::NonManifoldEdge { .. })));
        let mut open = NetTopology::from_faces(vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
        assert!(validate_open_net(&open, 5).is_ok());
        open.faces[1].swap(0, 1);
        assert!(validate_open_net(&open, 5).is_err());
    }

    #[test]
    fn validator_rejects_two_components() {
        let tetra = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];
        let mut faces = tetra.to_vec();
        faces.extend(tetra.iter().map(|f| f.map(|v| v + 4)));
        let two = NetTopology::from_faces(faces);
        assert!(validate_closed_net(&two, 8).is_err());
        let disks = NetTopology::from_faces(vec![[0, 1, 2], [3, 4, 5]]);
        assert_eq!(validate_open_net(&disks, 6), Err(MeshError::Disconnected { components: 2 }));
    }

    #[test]
    fn validator_rejects_other_broken_nets() {
        let tetra = NetTopology::from_faces(vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]]);
        // An unused vertex.
        assert!(validate_closed_net(&tetra, 5).is_err());
        // A wrong edge list.
        let mut extra = tetra.clone();
        extra.edges.pop();
        assert_eq!(validate_closed_net(&extra, 4), Err(MeshError::EdgesMismatch));
        // Two fans meeting at a vertex (bow tie): not a disk.
        let bow = NetTopology::from_faces(vec![[0, 1, 2], [0, 3, 4]]);
        assert_eq!(validate_open_net(&bow, 5), Err(MeshError::NonManifoldVertex { vertex: 0 }));
        // An annulus: one component, but two boundary loops.
        let ring: Vec<[usize; 3]> =
            (0..4).flat_map(|i| [[i, (i + 1) % 4, 4 + i], [(i + 1) % 4, 4 + (i + 1) % 4, 4 + i]]).collect();
        let annulus = NetTopology::from_faces(ring);
        assert_eq!(validate_open_net(&annulus, 8), Err(MeshError::BoundaryLoops { loops: 2 }));
        // An out-of-range index.
        let bad = NetTopology::from_faces(vec![[0, 1, 9]]);
        assert_eq!(validate_open_net(&bad, 3), Err(MeshError::BadFace { face: 0 }));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn hull_of_points_on_a_sphere_is_a_genus0_closed_net(n in 4usize..200, seed in any::<u64>()) {
            let points = random_unit_points(n, seed);
            let net = closed_net_from_hull(&points).unwrap();
            prop_assert_eq!(net.edges.len(), 3 * n - 6);
            prop_assert_eq!(net.faces.len(), 2 * n - 4);
            prop_assert!(validate_closed_net(&net, n).is_ok());
        }
    }
}
