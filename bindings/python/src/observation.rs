//! The learning agents' observation: a fixed-size `f32` vector per agent, all in SI units and the
//! world frame (docs/paper_map.md, "Python bindings (issue 13)"):
//!
//! | offset | size | content |
//! | --- | --- | --- |
//! | 0 | 3 | own position [m] |
//! | 3 | 3 | own velocity [m/s] |
//! | 6 | 3 | centre of `P` − own position [m] |
//! | 9 | 3 | centre of `S` − own position [m] |
//! | 12 | 7 · K | the K nearest agents of the own side within the sensing range: relative position [m], relative velocity [m/s], 1 (0-padded) |
//! | … | 7 · K | the same for the other side |
//! | … | 4 · F | closest points of the F nearest attached net faces − own position [m], 1 (0-padded) |

use stringnet_math::Vec3;
use stringnet_math::geometry::closest_point_on_triangle;

/// What the observation holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObservationLayout {
    /// Agents beyond this distance [m] are not sensed.
    pub sensing_radius_m: f64,
    /// K: sensed agents per side.
    pub max_neighbours: usize,
    /// F: nearest attached net faces.
    pub max_faces: usize,
}

/// Floats per sensed agent: relative position, relative velocity, presence flag.
const AGENT_SLOT: usize = 7;
/// Floats per net face: relative closest point, presence flag.
const FACE_SLOT: usize = 4;
/// Floats of the own state, `P` and `S`.
const OWN: usize = 12;

impl ObservationLayout {
    /// Floats per agent.
    pub fn dim(&self) -> usize {
        OWN + 2 * AGENT_SLOT * self.max_neighbours + FACE_SLOT * self.max_faces
    }
}

/// The world as the learning side sees it (positions [m; world], velocities [m/s; world]).
#[derive(Debug, Clone, Copy)]
pub struct SideView<'a> {
    /// The learning side's agents (position, velocity).
    pub own: &'a [(Vec3, Vec3)],
    /// The other side's agents.
    pub other: &'a [(Vec3, Vec3)],
    /// The net's corners (the defenders).
    pub net_corners_m: &'a [(Vec3, Vec3)],
    /// Attached faces by corner index (empty while no net is attached).
    pub net_faces: &'a [[usize; 3]],
    /// Centre of `P`.
    pub protected_centre_m: Vec3,
    /// Centre of `S`.
    pub safe_centre_m: Vec3,
}

/// Writes every own agent's observation into `out` (`own.len() × layout.dim()`; extra is untouched).
pub fn write_observation(layout: &ObservationLayout, view: &SideView<'_>, out: &mut [f32]) {
    let dim = layout.dim();
    let mut near: Vec<(f64, usize)> = Vec::new();
    for (i, (row, &(r, v))) in out.chunks_exact_mut(dim).zip(view.own).enumerate() {
        row.fill(0.0);
        put(&mut row[0..3], r);
        put(&mut row[3..6], v);
        put(&mut row[6..9], view.protected_centre_m - r);
        put(&mut row[9..12], view.safe_centre_m - r);
        let mut at = OWN;
        for (side, skip) in [(view.own, Some(i)), (view.other, None)] {
            nearest_agents(r, side, skip, layout.sensing_radius_m, &mut near);
            for (slot, &(_, j)) in row[at..at + AGENT_SLOT * layout.max_neighbours]
                .chunks_exact_mut(AGENT_SLOT)
                .zip(near.iter().take(layout.max_neighbours))
            {
                let (rj, vj) = side[j];
                put(&mut slot[0..3], rj - r);
                put(&mut slot[3..6], vj - v);
                slot[6] = 1.0;
            }
            at += AGENT_SLOT * layout.max_neighbours;
        }
        let mut faces: Vec<(f64, Vec3)> = view
            .net_faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|k| view.net_corners_m.get(k).map_or(Vec3::ZERO, |x| x.0));
                let (q, _) = closest_point_on_triangle(r, a, b, c);
                (q.distance_squared(r), q)
            })
            .collect();
        faces.sort_by(|x, y| x.0.total_cmp(&y.0));
        for (slot, (_, q)) in row[at..].chunks_exact_mut(FACE_SLOT).zip(faces.iter().take(layout.max_faces)) {
            put(&mut slot[0..3], *q - r);
            slot[3] = 1.0;
        }
    }
}

/// Indices of `agents` within `radius_m` of `r` (not `skip`), nearest first (ties by index).
fn nearest_agents(
    r: Vec3,
    agents: &[(Vec3, Vec3)],
    skip: Option<usize>,
    radius_m: f64,
    out: &mut Vec<(f64, usize)>,
) {
    out.clear();
    let r2 = radius_m * radius_m;
    out.extend(
        agents
            .iter()
            .enumerate()
            .filter(|(j, _)| Some(*j) != skip)
            .map(|(j, a)| (a.0.distance_squared(r), j))
            .filter(|(d2, _)| *d2 <= r2),
    );
    out.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
}

fn put(dst: &mut [f32], v: Vec3) {
    dst[0] = v.x as f32;
    dst[1] = v.y as f32;
    dst[2] = v.z as f32;
}
