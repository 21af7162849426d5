//! The authors' leader–follower attacker model (design §B4.2, [CODE] `controlAttacker4.m`) in 3D.
//!
//! For attacker `i` (the leader is `i = 0`), everything is summed and saturated:
//!
//! `u_i = Ω_ū_a( u_goal + u_form + Σ_{j sensed} σ u_p(i, D_j) + Σ_{k nearest faces} σ u_p(i, β_k) + C_D |v_i| v_i )`
//!
//! 1. **Goal / leader–follower** (dropped once herding starts, as [CODE]'s `flagHerd`):
//!    leader `u_goal = −(k_ap (r_0 − r_p) + k_av v_0)`; follower
//!    `u_goal = −(k_fp (r_i − r_0 − δ_i) + k_fv (v_i − v_0)) + a_0`, with `δ_i` its initial offset
//!    to the leader and `a_0 = u_0 − C_D|v_0|v_0` the leader's acceleration at the previous step
//!    (the feedforward; [CODE] feeds the leader's previous input).
//! 2. **Formation** over a fixed neighbour graph: pairs whose initial distance `d_ij` is at most
//!    `neighbour_radius_m` attract/repel toward `d_ij` through the potential gradient
//!    (`stringnet_math::avoidance`, minimum at `d_ij`, singular at `formation_min_distance_m`), plus
//!    velocity consensus `−k_c (v_i − v_j)`; other pairs only repel (blended
//!    `separation_blend_*`).
//! 3. **Defenders** within `sensing_radius_m`: purely repulsive blended potential (desired
//!    distance beyond the blending range), with damping of the closing speed.
//! 4. **Net**: only the `net_faces_considered` nearest attached faces within `net_sensing_radius_m`
//!    act, each through its closest point `β` (the "β-agent", design §B2.3) whose velocity is the
//!    barycentric interpolation of the corner defenders' velocities. Summing over every face
//!    swamps the goal term (design "Attackers").
//! 5. **Drag compensation** `+C_D |v| v`, then saturation at `ū_a`.
//!
//! Culling: a defender or face farther than its term's reach (`min(sensing radius, blending
//! outer radius)`) contributes exactly 0 and is skipped: defenders first, once per step, by
//! their position against the attackers' box grown by the reach, then by squared distance; faces
//! first by their corner box against the attackers' box grown by the reach (a few comparisons per
//! face and step, so faces out of every attacker's reach cost almost nothing), then through a
//! uniform grid over the remaining faces' bounding spheres (`SphereGrid`), then by sphere and
//! plane lower bounds against the k-th nearest found so far, so closest points are computed for
//! few faces.
//!
//! Not ported (decisions): [CODE]'s herding-phase simplification (repulsion of the swarm centre
//! from the two nearest strings), the leader's extra short-range repulsion from defenders
//! `2..N_d`, the `0.9 ū_a` cap during enclosing, and the connectivity term it leaves commented out.
//!
//! # References
//! - Chipade, Panagou, IEEE T-RO 37(6), 2021, §II-C, eqs. 5, 7, 8; [CODE] `controlAttacker4.m`,
//!   `config/AllParameters.m` (gains), design §§B2, B4.2, B11.2.

use serde::{Deserialize, Serialize};
use stringnet_math::Vec3;
use stringnet_math::avoidance::{AvoidanceParams, PotentialShape, avoidance_accel};
use stringnet_math::dynamics::{AgentLimits, drag_accel, saturate};
use stringnet_math::geometry::{SphereGrid, closest_point_on_triangle};
use stringnet_math::param::{ParamError, non_negative, positive};

use super::{AttackerPolicy, AttackerView};

/// Largest allowed `net_faces_considered`.
pub const MAX_NET_FACES_CONSIDERED: usize = 8;

/// Parameters of the leader–follower model; defaults from [CODE] `AllParameters.m` (design §B4.2
/// and §11.2) unless a field says otherwise. Gains in m/s² per unit of their argument.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LeaderFollowerParams {
    /// `k_ap` [1/s²]: leader's attraction to `P`. Default 0.003.
    pub leader_goal_gain: f64,
    /// `k_av` [1/s]: leader's velocity damping. Default 0.1.
    pub leader_damping_gain: f64,
    /// Followers' gain on the offset error to the leader [1/s²]. Default 0.03 (10× the leader's).
    pub follower_position_gain: f64,
    /// Followers' gain on the velocity error to the leader [1/s]. Default 1.0.
    pub follower_velocity_gain: f64,
    /// Whether followers feed forward the leader's acceleration. Default true.
    pub follower_feedforward: bool,
    /// Neighbour graph: attackers initially at most this far apart are neighbours [m]. Default
    /// 40 m (decision: [CODE]'s ring graph does not fit the 3D cross formation; 40 m links the
    /// leader to every follower (25 m) and adjacent followers (35.4 m), not opposite ones (50 m)).
    pub neighbour_radius_m: f64,
    /// Formation potential gain μ [m²/s²]. Default 10 (`kAFr`).
    pub formation_gain: f64,
    /// Velocity consensus gain between neighbours [1/s]. Default 0.1.
    pub formation_velocity_gain: f64,
    /// Singular (minimum) distance of the attacker–attacker potential [m]. Default 6.02 (`R_m_AA`).
    pub formation_min_distance_m: f64,
    /// Non-neighbours repel at full strength below this distance [m]. Default 19.05.
    pub separation_blend_inner_m: f64,
    /// Non-neighbours do not interact beyond this distance [m]. Default 22.55.
    pub separation_blend_outer_m: f64,
    /// Repulsion gain μ from defenders [m²/s²]. Default 0.5.
    pub defender_gain: f64,
    /// Damping of the closing speed to a defender [1/s]. Default 0.5 (decision: linear, where
    /// [CODE] uses `0.5 sig^0.5`; the shared avoidance term is linear in the closing speed).
    pub defender_damping: f64,
    /// Singular distance of the attacker–defender potential [m]. Default 8.37 (`R_m_AD`).
    pub defender_min_distance_m: f64,
    /// Defenders repel at full strength below this distance [m]. Default 61.2.
    pub defender_blend_inner_m: f64,
    /// Defenders are ignored beyond this distance [m]. Default 66.2.
    pub defender_blend_outer_m: f64,
    /// Repulsion gain μ from the nearest net faces [m²/s²]. Default 0.5 (as for strings in [CODE]).
    pub net_gain: f64,
    /// Damping of the closing speed to a face's closest point [1/s]. Default 0.5.
    pub net_damping: f64,
    /// Singular distance of the attacker–face potential [m]. Default 8.37.
    pub net_min_distance_m: f64,
    /// Faces repel at full strength below this distance [m]. Default 61.2.
    pub net_blend_inner_m: f64,
    /// Faces are ignored beyond this distance [m]. Default 66.2.
    pub net_blend_outer_m: f64,
    /// How many of the nearest attached faces act (1..=8). Default 1 (design "Attackers").
    pub net_faces_considered: usize,
    /// Attackers' sensing radius ϱ_a for defenders [m]; > 0. Default 150 (`rho_c_A`).
    pub sensing_radius_m: f64,
    /// Sensing radius for net faces [m]; > 0. Default 300 (`2 rho_c_A`, as [CODE] for strings).
    pub net_sensing_radius_m: f64,
    /// Clip ν of the potential gradient [1/m]; > 0. Default 100 (decision: with μ = 0.5 the clipped
    /// repulsion 50 m/s² saturates `ū_a`, like [CODE]'s `largeP`).
    pub potential_clip: f64,
    /// The swarm decides every this many seconds and holds its commands in between (zero-order
    /// hold; [`AttackerPolicy::decision_period_s`]); ≥ 0, 0 = every step. Default 0.1 (10 Hz;
    /// decision: a sensing and planning layer slower than the integrator, `docs/paper_map.md`
    /// "Attackers decide at 10 Hz"; [CODE] decides at its integration step).
    pub decision_period_s: f64,
}

impl Default for LeaderFollowerParams {
    fn default() -> Self {
        Self {
            leader_goal_gain: 0.003,
            leader_damping_gain: 0.1,
            follower_position_gain: 0.03,
            follower_velocity_gain: 1.0,
            follower_feedforward: true,
            neighbour_radius_m: 40.0,
            formation_gain: 10.0,
            formation_velocity_gain: 0.1,
            formation_min_distance_m: 6.02,
            separation_blend_inner_m: 19.05,
            separation_blend_outer_m: 22.55,
            defender_gain: 0.5,
            defender_damping: 0.5,
            defender_min_distance_m: 8.37,
            defender_blend_inner_m: 61.2,
            defender_blend_outer_m: 66.2,
            net_gain: 0.5,
            net_damping: 0.5,
            net_min_distance_m: 8.37,
            net_blend_inner_m: 61.2,
            net_blend_outer_m: 66.2,
            net_faces_considered: 1,
            sensing_radius_m: 150.0,
            net_sensing_radius_m: 300.0,
            potential_clip: 100.0,
            decision_period_s: 0.1,
        }
    }
}

/// A purely repulsive blended avoidance term: singular at `min_m`, desired distance `2 outer`
/// (beyond the blending range, so `∂W/∂R < 0` wherever `σ > 0`), upper singularity `4 outer`.
/// Fields are named `<prefix>_…` in errors.
#[allow(clippy::too_many_arguments)]
fn repulsive_term(
    prefix: &str,
    min_m: f64,
    inner_m: f64,
    outer_m: f64,
    gain: f64,
    damping: f64,
    clip: f64,
) -> Result<AvoidanceParams, ParamError> {
    let min_field = if prefix == "separation" {
        "formation_min_distance_m".to_string()
    } else {
        format!("{prefix}_min_distance_m")
    };
    let min_m = non_negative(&min_field, min_m)?;
    let inner_m = non_negative(&format!("{prefix}_blend_inner_m"), inner_m)?;
    let outer_m = positive(&format!("{prefix}_blend_outer_m"), outer_m)?;
    if outer_m <= inner_m || outer_m <= min_m {
        return Err(ParamError::new(
            format!("{prefix}_blend_outer_m"),
            outer_m,
            format!("> {prefix}_blend_inner_m ({inner_m}) and > the minimum distance ({min_m})"),
        ));
    }
    let shape = PotentialShape::new(min_m, 2.0 * outer_m, 4.0 * outer_m).map_err(|e| e.within(prefix))?;
    AvoidanceParams::new(inner_m, outer_m, shape, gain, damping, clip).map_err(|e| e.within(prefix))
}

/// Validated, prepared leader–follower parameters (from [`LeaderFollowerParams::check`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LeaderFollowerChecked {
    raw: LeaderFollowerParams,
    defender: AvoidanceParams,
    net: AvoidanceParams,
    separation: AvoidanceParams,
}

impl LeaderFollowerParams {
    /// Validate (gains and the decision period `≥ 0`, radii `> 0`, each blending range ordered, `1 ≤
    /// net_faces_considered ≤ 8`); the error names the field.
    pub fn check(&self) -> Result<LeaderFollowerChecked, ParamError> {
        let p = self;
        for (name, value) in [
            ("leader_goal_gain", p.leader_goal_gain),
            ("leader_damping_gain", p.leader_damping_gain),
            ("follower_position_gain", p.follower_position_gain),
            ("follower_velocity_gain", p.follower_velocity_gain),
            ("formation_gain", p.formation_gain),
            ("formation_velocity_gain", p.formation_velocity_gain),
            ("defender_gain", p.defender_gain),
            ("defender_damping", p.defender_damping),
            ("net_gain", p.net_gain),
            ("net_damping", p.net_damping),
            ("formation_min_distance_m", p.formation_min_distance_m),
            ("decision_period_s", p.decision_period_s),
        ] {
            non_negative(name, value)?;
        }
        for (name, value) in [
            ("neighbour_radius_m", p.neighbour_radius_m),
            ("sensing_radius_m", p.sensing_radius_m),
            ("net_sensing_radius_m", p.net_sensing_radius_m),
            ("potential_clip", p.potential_clip),
        ] {
            positive(name, value)?;
        }
        if !(1..=MAX_NET_FACES_CONSIDERED).contains(&p.net_faces_considered) {
            return Err(ParamError::new(
                "net_faces_considered",
                p.net_faces_considered,
                format!("in 1..={MAX_NET_FACES_CONSIDERED}"),
            ));
        }
        let clip = p.potential_clip;
        Ok(LeaderFollowerChecked {
            raw: *p,
            defender: repulsive_term(
                "defender",
                p.defender_min_distance_m,
                p.defender_blend_inner_m,
                p.defender_blend_outer_m,
                p.defender_gain,
                p.defender_damping,
                clip,
            )?,
            net: repulsive_term(
                "net",
                p.net_min_distance_m,
                p.net_blend_inner_m,
                p.net_blend_outer_m,
                p.net_gain,
                p.net_damping,
                clip,
            )?,
            separation: repulsive_term(
                "separation",
                p.formation_min_distance_m,
                p.separation_blend_inner_m,
                p.separation_blend_outer_m,
                p.formation_gain,
                0.0,
                clip,
            )?,
        })
    }
}

/// The plane `n̂ · x = plane_offset_m` [world] of one attached face within reach of the swarm and
/// the face's index in [`AttackerView::net_faces`]; its bounding sphere is at the same index of
/// `LeaderFollower::face_spheres`.
#[derive(Debug, Clone, Copy)]
struct FacePlane {
    face: usize,
    normal: Vec3,
    plane_offset_m: f64,
}

/// Insert `(key, value)` into `slots` (sorted by ascending key) if its key is below the last
/// slot's key, which is dropped: it goes after the slots with an equal key, so the slots hold
/// the `slots.len()` smallest keys offered, equal keys in the order offered (a stable sort's
/// first elements; property test `insert_k_smallest_is_a_stable_sort_prefix`). A NaN key is
/// never inserted.
fn insert_k_smallest<T: Copy>(slots: &mut [(f64, T)], key: f64, value: T) {
    let k = slots.len();
    // Most keys offered lose to the last slot: one comparison (`!(x < y)` also rejects NaN).
    if !slots.last().is_some_and(|last| key < last.0) {
        return;
    }
    let mut slot = k;
    while slot > 0 && slots[slot - 1].0 > key {
        if slot < k {
            slots[slot] = slots[slot - 1];
        }
        slot -= 1;
    }
    if slot < k {
        slots[slot] = (key, value);
    }
}

/// A neighbour link of the formation graph.
#[derive(Debug, Clone)]
struct Link {
    other: usize,
    term: AvoidanceParams,
}

/// The leader–follower policy: fixed formation graph and offsets, and the leader's previous
/// acceleration (the followers' feedforward).
#[derive(Debug, Clone)]
pub struct LeaderFollower {
    params: LeaderFollowerChecked,
    limits: AgentLimits,
    offsets_m: Vec<Vec3>,
    links: Vec<Vec<Link>>,
    leader_accel_mps2: Vec3,
    /// Per step, shared by every attacker: the planes of the faces within reach of the swarm.
    face_planes: Vec<FacePlane>,
    /// Per step, by the index of `face_planes`: their bounding spheres (centre [m; world],
    /// radius [m]), and the grid over them.
    face_spheres: Vec<(Vec3, f64)>,
    face_grid: SphereGrid,
    /// Scratch of [`Self::net_term`]: (plane distance [m], face plane index) per candidate face,
    /// the first [`Self::collect_candidates`] entries.
    candidates: Vec<(f64, usize)>,
    net_scratch: NetTermScratch,
    /// Per step: [`Self::select_defenders_in_reach`]'s (position [m; world], id).
    defenders_in_reach: Vec<(Vec3, usize)>,
    /// Scratch of [`Self::formation_terms`]: each attacker's formation term [m/s²; world].
    formation_mps2: Vec<Vec3>,
}

impl LeaderFollower {
    /// The policy for a swarm starting at `initial_positions_m` (index 0 is the leader).
    pub fn new(params: &LeaderFollowerChecked, limits: AgentLimits, initial_positions_m: &[Vec3]) -> Self {
        let p = &params.raw;
        let leader = initial_positions_m.first().copied().unwrap_or(Vec3::ZERO);
        let offsets_m = initial_positions_m.iter().map(|r| *r - leader).collect();
        let n = initial_positions_m.len();
        let mut links = vec![Vec::new(); n];
        for i in 0..n {
            for j in 0..n {
                let d = initial_positions_m[i].distance(initial_positions_m[j]);
                if i == j || d > p.neighbour_radius_m {
                    continue;
                }
                // Minimum at the initial distance (at least 1 m beyond the singularity); σ = 1
                // wherever the potential is defined (up to 10 d).
                let desired = d.max(p.formation_min_distance_m + 1.0);
                let upper = 10.0 * desired;
                if let Ok(shape) = PotentialShape::new(p.formation_min_distance_m, desired, upper)
                    && let Ok(term) = AvoidanceParams::new(
                        upper,
                        upper + 1.0,
                        shape,
                        p.formation_gain,
                        0.0,
                        p.potential_clip,
                    )
                {
                    links[i].push(Link { other: j, term });
                }
            }
        }
        Self {
            params: params.clone(),
            limits,
            offsets_m,
            links,
            leader_accel_mps2: Vec3::ZERO,
            face_planes: Vec::new(),
            face_spheres: Vec::new(),
            face_grid: SphereGrid::default(),
            candidates: Vec::new(),
            net_scratch: NetTermScratch::default(),
            defenders_in_reach: Vec::new(),
            formation_mps2: Vec::new(),
        }
    }

    /// `u_goal` of attacker `i` (0 during herding).
    fn goal_term(&self, view: &AttackerView<'_>, i: usize) -> Vec3 {
        let p = &self.params.raw;
        if view.herding_started {
            return Vec3::ZERO;
        }
        let (r0, v0) = (view.positions_m[0], view.velocities_mps[0]);
        if i == 0 {
            return -(p.leader_goal_gain * (r0 - view.protected_centre_m) + p.leader_damping_gain * v0);
        }
        let offset = self.offsets_m.get(i).copied().unwrap_or(Vec3::ZERO);
        let (ri, vi) = (view.positions_m[i], view.velocities_mps[i]);
        let ff = if p.follower_feedforward { self.leader_accel_mps2 } else { Vec3::ZERO };
        -(p.follower_position_gain * (ri - r0 - offset) + p.follower_velocity_gain * (vi - v0)) + ff
    }

    /// Formation cohesion/separation and velocity consensus of every attacker, into
    /// `self.formation_mps2` (by attacker id): each pair once. `u_p(j, i)` is `−u_p(i, j)` to the
    /// last bit, up to the sign of zeros, which cannot change a sum started at +0 (every
    /// operation is odd in `r_i − r_j` and `v_i − v_j`; a link's term is built
    /// from the symmetric initial distance, so both ends hold the same one), and attacker `i`
    /// accumulates its terms in ascending `j`, each the avoidance term then the consensus term:
    /// the per-attacker sum's order, so the result is that sum bit for bit (the property test
    /// `pairwise_formation_equals_per_attacker_sum`).
    fn formation_terms(&mut self, view: &AttackerView<'_>) {
        let (positions, velocities) = (view.positions_m, view.velocities_mps);
        let n = positions.len().min(velocities.len());
        let consensus = self.params.raw.formation_velocity_gain;
        let out = &mut self.formation_mps2;
        out.clear();
        out.resize(n, Vec3::ZERO);
        for i in 0..n {
            let (ri, vi) = (positions[i], velocities[i]);
            // Links are sorted by `other` (built in index order): walk them with a cursor.
            let links = self.links.get(i).map_or(&[][..], Vec::as_slice);
            let mut next = links.iter().skip_while(|l| l.other <= i).peekable();
            let (head, tail) = out.split_at_mut(i + 1);
            let mut u = head[i];
            for (k, out_j) in tail.iter_mut().enumerate() {
                let j = i + 1 + k;
                let (rj, vj) = (positions[j], velocities[j]);
                if let Some(link) = next.next_if(|l| l.other == j) {
                    let a = avoidance_accel(ri, vi, rj, vj, &link.term);
                    u += a;
                    u -= consensus * (vi - vj);
                    *out_j -= a;
                    *out_j -= consensus * (vj - vi);
                } else {
                    let a = avoidance_accel(ri, vi, rj, vj, &self.params.separation);
                    u += a;
                    *out_j -= a;
                }
            }
            head[i] = u;
        }
    }

    /// Repulsion of attacker `i` from the defenders it senses: those within
    /// [`Self::defender_range_m`] (squared distance below its square), in ascending id, among
    /// [`Self::select_defenders_in_reach`]'s.
    fn defender_term(&self, view: &AttackerView<'_>, i: usize) -> Vec3 {
        let (ri, vi) = (view.positions_m[i], view.velocities_mps[i]);
        let range = self.defender_range_m();
        let mut u = Vec3::ZERO;
        for &(rj, j) in &self.defenders_in_reach {
            if ri.distance_squared(rj) < range * range {
                u += avoidance_accel(ri, vi, rj, view.defender_velocities_mps[j], &self.params.defender);
            }
        }
        u
    }

    /// Reach of the defender term: defenders at or beyond it contribute nothing.
    fn defender_range_m(&self) -> f64 {
        self.params.raw.sensing_radius_m.min(self.params.defender.blend_outer_m)
    }

    /// The defenders that may be within [`Self::defender_range_m`] of some attacker (position
    /// [m; world], id), in ascending id, into `self.defenders_in_reach` (once per step, for every
    /// attacker). A defender farther along some axis than the reach plus a round-off margin (1e-9
    /// of the reach and the coordinates, far above one rounding) from the attackers' box (`swarm_box`,
    /// given) is at
    /// least the reach from every attacker along that axis, in floating point too (rounding is
    /// monotone), so its squared distance is at least the reach's square and
    /// [`Self::defender_term`] would skip it: the term is unchanged (property test
    /// `defender_term_equals_every_defender_sum`).
    fn select_defenders_in_reach(&mut self, view: &AttackerView<'_>, (lo, hi): (Vec3, Vec3)) {
        let range = self.defender_range_m();
        let grow = Vec3::splat(range + 1e-9 * (1.0 + range + lo.abs().max(hi.abs()).max_element()));
        let (lo, hi) = (lo - grow, hi + grow);
        let n = view.defender_positions_m.len().min(view.defender_velocities_mps.len());
        self.defenders_in_reach.clear();
        self.defenders_in_reach.extend(
            view.defender_positions_m[..n]
                .iter()
                .enumerate()
                .filter(|(_, r)| !(r.cmplt(lo) | r.cmpgt(hi)).any())
                .map(|(j, r)| (*r, j)),
        );
    }

    /// Reach of the net term: faces farther than this from an attacker contribute exactly 0.
    fn net_range_m(&self) -> f64 {
        self.params.raw.net_sensing_radius_m.min(self.params.net.blend_outer_m)
    }

    /// Bounds (bounding sphere and plane) of the attached faces that may be within reach of some
    /// attacker, and the grid over them. A face whose corner box misses the attackers' box
    /// (`swarm_box`, given) grown by the reach is out of every attacker's reach (its closest point
    /// would lie in both boxes); faces naming a defender out of range are skipped.
    fn build_face_bounds(&mut self, view: &AttackerView<'_>, (lo, hi): (Vec3, Vec3)) {
        let reach = Vec3::splat(self.net_range_m());
        let (lo, hi) = (lo - reach, hi + reach);
        // Written by index into room for every face, then cut to the count: no growth check (and
        // its register spills) per face.
        let n_faces = view.net_faces.len();
        self.face_planes.resize(n_faces, FacePlane { face: 0, normal: Vec3::ZERO, plane_offset_m: 0.0 });
        self.face_spheres.resize(n_faces, (Vec3::ZERO, 0.0));
        let mut count = 0;
        let mut max_radius = 0.0f64;
        for (f, face) in view.net_faces.iter().enumerate() {
            let Some([a, b, c]) = face_corners(view, *face) else { continue };
            if a.min(b).min(c).cmpgt(hi).any() || a.max(b).max(c).cmplt(lo).any() {
                continue;
            }
            let centre = (a + b + c) / 3.0;
            let radius = centre.distance(a).max(centre.distance(b)).max(centre.distance(c));
            let normal = unit_or_zero((b - a).cross(c - a));
            self.face_planes[count] = FacePlane { face: f, normal, plane_offset_m: normal.dot(a) };
            self.face_spheres[count] = (centre, radius);
            count += 1;
            max_radius = max_radius.max(radius);
        }
        self.face_planes.truncate(count);
        self.face_spheres.truncate(count);
        self.face_grid.rebuild(&self.face_spheres, (2.0 * max_radius).max(1.0));
    }

    /// The candidate faces of attacker position `ri` for a reach of `range`, in the grid's
    /// visiting order, each with its plane distance `|n̂ · ri − plane_offset|` (the lower bound
    /// both passes of [`Self::net_term`] test, evaluated once), into the first entries of
    /// `self.candidates` (returns how many), and
    /// the k candidates with the nearest planes into `net_scratch.nearest` (`(∞, usize::MAX)`
    /// where there are fewer), picked in the same pass, the first visited of equal planes first.
    fn collect_candidates(&mut self, ri: Vec3, range: f64) -> usize {
        let k = self.params.raw.net_faces_considered;
        let nearest = &mut self.net_scratch.nearest[..k];
        nearest.fill((f64::INFINITY, usize::MAX));
        let (planes, candidates) = (&self.face_planes, &mut self.candidates);
        // Room for every face (the grid visits each at most once), written by index: no growth
        // check per candidate.
        if candidates.len() < planes.len() {
            candidates.resize(planes.len(), (0.0, 0));
        }
        let mut count = 0;
        self.face_grid.for_each_near(ri, range, |m| {
            let fp = &planes[m];
            let plane = (fp.normal.dot(ri) - fp.plane_offset_m).abs();
            candidates[count] = (plane, m);
            count += 1;
            insert_k_smallest(nearest, plane, m);
        });
        count
    }

    /// An upper bound [m] of the k-th smallest distance from `ri` to a face within `range`: the
    /// largest exact distance to the k candidates whose planes are nearest, `net_scratch.nearest`
    /// (`+∞` with fewer than k candidates; for an attacker inside a closed convex net the nearest
    /// plane is the nearest face's). Only prunes: a face farther than it is not among the k
    /// nearest, so the net term is unchanged, but the scan then computes few closest points
    /// (`docs/performance.md`). The seeds' closest points (face plane index, point, weights) are
    /// kept in `net_scratch.seeds` for the scan to reuse (the same function of the same inputs).
    fn k_nearest_upper_bound(&mut self, view: &AttackerView<'_>, ri: Vec3) -> f64 {
        let k = self.params.raw.net_faces_considered;
        let NetTermScratch { nearest, seeds, .. } = &mut self.net_scratch;
        seeds[..k].fill(SeedPoint::NONE);
        let planes = &self.face_planes;
        nearest[..k]
            .iter()
            .zip(seeds[..k].iter_mut())
            .try_fold(0.0f64, |upper, (&(_, m), seed)| {
                let face = view.net_faces[planes.get(m)?.face];
                let [a, b, c] = face_corners(view, face)?;
                let (x, w) = closest_point_on_triangle(ri, a, b, c);
                *seed = SeedPoint { bound: m, point: x, weights: w };
                Some(upper.max(ri.distance(x)))
            })
            .unwrap_or(f64::INFINITY)
    }

    /// Repulsion of attacker `i` from the nearest attached faces through their closest points.
    fn net_term(&mut self, view: &AttackerView<'_>, i: usize) -> Vec3 {
        let (ri, vi) = (view.positions_m[i], view.velocities_mps[i]);
        let k = self.params.raw.net_faces_considered;
        let range = self.net_range_m();
        let n_candidates = self.collect_candidates(ri, range);
        let upper = self.k_nearest_upper_bound(view, ri);
        // The plane's lower bound first (no square root): beyond `upper` the face is beaten by k
        // others (1e-9 relative and absolute slack for round-off), at or beyond the limit it fails.
        let beaten = upper * (1.0 + 1e-9) + 1e-9;
        let NetTermScratch { seeds, best, .. } = &mut self.net_scratch;
        let (seeds, best) = (&seeds[..k], &mut best[..k]);
        best.fill((f64::INFINITY, Vec3::ZERO, Vec3::ZERO));
        let mut count = 0;
        for &(plane, m) in &self.candidates[..n_candidates] {
            let limit = range.min(best[k - 1].0);
            if plane > beaten || plane >= limit {
                continue;
            }
            let (centre, radius) = self.face_spheres[m];
            if ri.distance(centre) - radius >= limit {
                continue;
            }
            let face = view.net_faces[self.face_planes[m].face];
            let Some([a, b, c]) = face_corners(view, face) else { continue };
            let (x, w) = match seeds.iter().find(|s| s.bound == m) {
                Some(seed) => (seed.point, seed.weights),
                None => closest_point_on_triangle(ri, a, b, c),
            };
            let d = ri.distance(x);
            if d >= range || d >= best[k - 1].0 {
                continue;
            }
            let v = |m: usize| view.defender_velocities_mps.get(m).copied().unwrap_or(Vec3::ZERO);
            let vx = w[0] * v(face[0]) + w[1] * v(face[1]) + w[2] * v(face[2]);
            let mut slot = k - 1;
            while slot > 0 && best[slot - 1].0 > d {
                best[slot] = best[slot - 1];
                slot -= 1;
            }
            best[slot] = (d, x, vx);
            count = (count + 1).min(k);
        }
        best[..count]
            .iter()
            .fold(Vec3::ZERO, |acc, (_, x, vx)| acc + avoidance_accel(ri, vi, *x, *vx, &self.params.net))
    }
}

/// A closest point computed for the upper bound: the face bound's index (`usize::MAX`: none),
/// the point [m; world] and its barycentric weights.
#[derive(Debug, Clone, Copy)]
struct SeedPoint {
    bound: usize,
    point: Vec3,
    weights: [f64; 3],
}

impl SeedPoint {
    const NONE: Self = Self { bound: usize::MAX, point: Vec3::ZERO, weights: [0.0; 3] };
}

/// Scratch of [`LeaderFollower::net_term`], kept between attackers so that each resets only its
/// first k entries (k = `net_faces_considered`).
#[derive(Debug, Clone)]
struct NetTermScratch {
    /// The k candidates with the nearest planes: (plane distance [m], face plane index).
    nearest: [(f64, usize); MAX_NET_FACES_CONSIDERED],
    /// The upper bound's closest points.
    seeds: [SeedPoint; MAX_NET_FACES_CONSIDERED],
    /// The k nearest faces: (distance [m], β position [m; world], β velocity [m/s; world]),
    /// sorted by distance.
    best: [(f64, Vec3, Vec3); MAX_NET_FACES_CONSIDERED],
}

impl Default for NetTermScratch {
    fn default() -> Self {
        Self {
            nearest: [(f64::INFINITY, usize::MAX); MAX_NET_FACES_CONSIDERED],
            seeds: [SeedPoint::NONE; MAX_NET_FACES_CONSIDERED],
            best: [(f64::INFINITY, Vec3::ZERO, Vec3::ZERO); MAX_NET_FACES_CONSIDERED],
        }
    }
}

/// The bounding box `(lo, hi)` [m; world] of the attackers at finite positions (an attacker
/// elsewhere senses no face and no defender: its distances are not finite); none gives
/// `(+∞, −∞)`. (glam's `min`/`max` keep a NaN operand on one side, so it must not reach them.)
fn swarm_box(positions_m: &[Vec3]) -> (Vec3, Vec3) {
    let (mut lo, mut hi) = (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY));
    for r in positions_m.iter().filter(|r| r.is_finite()) {
        lo = lo.min(*r);
        hi = hi.max(*r);
    }
    (lo, hi)
}

/// `v / |v|`, or zero where that is not finite or not positive: glam's `normalize_or_zero`, bit
/// for bit (`v × (1/|v|)` when `0 < 1/|v| < ∞`; property test
/// `unit_or_zero_is_glams_normalize_or_zero`), its finiteness test as two comparisons.
fn unit_or_zero(v: Vec3) -> Vec3 {
    let rcp = 1.0 / v.length();
    if rcp > 0.0 && rcp < f64::INFINITY { v * rcp } else { Vec3::ZERO }
}

/// A face's corner positions, `None` if an index is out of range.
fn face_corners(view: &AttackerView<'_>, [j, k, l]: [usize; 3]) -> Option<[Vec3; 3]> {
    let d = view.defender_positions_m;
    Some([*d.get(j)?, *d.get(k)?, *d.get(l)?])
}

impl AttackerPolicy for LeaderFollower {
    fn commands(&mut self, view: &AttackerView<'_>, out: &mut [Vec3]) {
        let n = view.positions_m.len().min(view.velocities_mps.len()).min(out.len());
        if n == 0 {
            return;
        }
        let swarm = swarm_box(view.positions_m);
        self.build_face_bounds(view, swarm);
        self.select_defenders_in_reach(view, swarm);
        self.formation_terms(view);
        let (cd, u_max) = (self.limits.drag_coeff(), self.limits.max_accel_mps2());
        for (i, u_out) in out.iter_mut().enumerate().take(n) {
            let u = self.goal_term(view, i)
                + self.formation_mps2[i]
                + self.defender_term(view, i)
                + self.net_term(view, i)
                - drag_accel(view.velocities_mps[i], cd);
            *u_out = saturate(u, u_max);
        }
        // The leader's acceleration, fed forward to the followers at the next step.
        self.leader_accel_mps2 = out[0] + drag_accel(view.velocities_mps[0], cd);
    }

    fn decision_period_s(&self) -> f64 {
        self.params.raw.decision_period_s
    }

    fn memory(&self) -> serde_json::Value {
        serde_json::json!({ "leader_accel_mps2": self.leader_accel_mps2.to_array() })
    }

    fn restore_memory(&mut self, memory: &serde_json::Value) -> Result<(), String> {
        let accel: [f64; 3] = serde_json::from_value(memory["leader_accel_mps2"].clone())
            .map_err(|e| format!("leader_accel_mps2: {e}"))?;
        self.leader_accel_mps2 = Vec3::from_array(accel);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use stringnet_math::dynamics::rk4_step;

    fn limits() -> AgentLimits {
        AgentLimits::new(7.2, 0.2).unwrap()
    }

    /// The default scenario's swarm: leader and five followers at 25 m along ±y, ±z, +x.
    fn swarm() -> Vec<Vec3> {
        let l = Vec3::new(-450.0, 100.0, 150.0);
        [Vec3::ZERO, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z, Vec3::X].iter().map(|d| l + 25.0 * *d).collect()
    }

    fn view<'a>(
        r: &'a [Vec3],
        v: &'a [Vec3],
        d: &'a [Vec3],
        dv: &'a [Vec3],
        faces: &'a [[usize; 3]],
        herding: bool,
    ) -> AttackerView<'a> {
        AttackerView {
            positions_m: r,
            velocities_mps: v,
            defender_positions_m: d,
            defender_velocities_mps: dv,
            net_faces: faces,
            protected_centre_m: Vec3::ZERO,
            herding_started: herding,
            time_s: 0.0,
        }
    }

    #[test]
    fn leader_heads_for_p_and_followers_keep_their_offsets_with_bounded_input() {
        let checked = LeaderFollowerParams::default().check().unwrap();
        let mut r = swarm();
        let mut pol = LeaderFollower::new(&checked, limits(), &r);
        let offsets: Vec<Vec3> = r.iter().map(|x| *x - r[0]).collect();
        let mut v = vec![Vec3::ZERO; r.len()];
        let mut u = vec![Vec3::ZERO; r.len()];
        let d0 = r[0].length();
        let mut max_offset_err: f64 = 0.0;
        for _ in 0..6000 {
            pol.commands(&view(&r, &v, &[], &[], &[], false), &mut u);
            for k in 0..r.len() {
                assert!(u[k].length() <= 7.2 + 1e-12);
                (r[k], v[k]) = rk4_step(r[k], v[k], u[k], 0.2, 0.01);
            }
            for k in 1..r.len() {
                max_offset_err = max_offset_err.max((r[k] - r[0] - offsets[k]).length());
            }
        }
        // 60 s later the leader is much closer to P, heading at it, and the formation held.
        assert!(r[0].length() < d0 - 150.0, "leader at {}", r[0].length());
        assert!(v[0].normalize().dot(-r[0].normalize()) > 0.99);
        assert!(max_offset_err < 5.0, "offset error {max_offset_err}");
    }

    #[test]
    fn defenders_and_the_nearest_face_push_away_and_herding_drops_the_goal() {
        let checked = LeaderFollowerParams::default().check().unwrap();
        let r = vec![Vec3::new(0.0, 0.0, 300.0)];
        let v = vec![Vec3::ZERO];
        let mut pol = LeaderFollower::new(&checked, limits(), &r);
        let mut u = vec![Vec3::ZERO];
        // A face 12 m below the attacker, moving up at 1 m/s.
        let corners =
            [Vec3::new(-30.0, -30.0, 288.0), Vec3::new(30.0, -30.0, 288.0), Vec3::new(0.0, 40.0, 288.0)];
        let cv = [Vec3::Z; 3];
        let faces = [[0, 1, 2]];
        pol.commands(&view(&r, &v, &corners, &cv, &faces, true), &mut u);
        let with_net = u[0];
        assert!(with_net.z > 0.0 && with_net.x.abs() < 1e-9, "{with_net}");
        // Without the net and with herding started, nothing acts on a lone attacker at rest.
        pol.commands(&view(&r, &v, &corners, &cv, &[], true), &mut u);
        assert!(u[0].length() > 0.0, "the corners are defenders 12–50 m away and repel");
        pol.commands(&view(&r, &v, &[], &[], &[], true), &mut u);
        assert_eq!(u[0], Vec3::ZERO);
        // Before herding the goal pulls it toward P (down).
        pol.commands(&view(&r, &v, &[], &[], &[], false), &mut u);
        assert!(u[0].z < 0.0);
        // A defender 20 m away on +x pushes it along −x; one beyond the sensing radius does not.
        let d = [Vec3::new(20.0, 0.0, 300.0)];
        pol.commands(&view(&r, &v, &d, &[Vec3::ZERO], &[], true), &mut u);
        assert!(u[0].x < 0.0);
        let d = [Vec3::new(200.0, 0.0, 300.0)];
        pol.commands(&view(&r, &v, &d, &[Vec3::ZERO], &[], true), &mut u);
        assert_eq!(u[0], Vec3::ZERO);
    }

    /// The formation term of attacker `i` by its own sum over every other attacker (the form
    /// [`LeaderFollower::formation_terms`] reproduces pair by pair).
    fn formation_term_per_attacker(pol: &LeaderFollower, view: &AttackerView<'_>, i: usize) -> Vec3 {
        let (ri, vi) = (view.positions_m[i], view.velocities_mps[i]);
        // Links are sorted by `other` (built in index order): walk them with a cursor.
        let links = pol.links.get(i).map_or(&[][..], Vec::as_slice);
        let mut next = links.iter().peekable();
        let mut u = Vec3::ZERO;
        for (j, (rj, vj)) in view.positions_m.iter().zip(view.velocities_mps).enumerate() {
            if j == i {
                continue;
            }
            if let Some(link) = next.next_if(|l| l.other == j) {
                u += avoidance_accel(ri, vi, *rj, *vj, &link.term);
                u -= pol.params.raw.formation_velocity_gain * (vi - *vj);
            } else {
                u += avoidance_accel(ri, vi, *rj, *vj, &pol.params.separation);
            }
        }
        u
    }

    /// The defender term over every defender, in id order (the form before
    /// [`LeaderFollower::select_defenders_in_reach`]).
    fn defender_term_every_defender(pol: &LeaderFollower, view: &AttackerView<'_>, i: usize) -> Vec3 {
        let (ri, vi) = (view.positions_m[i], view.velocities_mps[i]);
        let range = pol.defender_range_m();
        let mut u = Vec3::ZERO;
        for (rj, vj) in view.defender_positions_m.iter().zip(view.defender_velocities_mps) {
            if ri.distance_squared(*rj) < range * range {
                u += avoidance_accel(ri, vi, *rj, *vj, &pol.params.defender);
            }
        }
        u
    }

    /// The net term by brute force: every face's closest point, the k nearest within reach.
    fn net_term_brute_force(pol: &LeaderFollower, view: &AttackerView<'_>, i: usize) -> Vec3 {
        let (ri, vi) = (view.positions_m[i], view.velocities_mps[i]);
        let mut hits: Vec<(f64, Vec3, Vec3)> = view
            .net_faces
            .iter()
            .map(|face| {
                let [a, b, c] = face_corners(view, *face).unwrap();
                let (x, w) = closest_point_on_triangle(ri, a, b, c);
                let dv = view.defender_velocities_mps;
                (ri.distance(x), x, w[0] * dv[face[0]] + w[1] * dv[face[1]] + w[2] * dv[face[2]])
            })
            .filter(|h| h.0 < pol.net_range_m())
            .collect();
        hits.sort_by(|a, b| a.0.total_cmp(&b.0));
        hits.truncate(pol.params.raw.net_faces_considered);
        hits.iter()
            .fold(Vec3::ZERO, |acc, (_, x, vx)| acc + avoidance_accel(ri, vi, *x, *vx, &pol.params.net))
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]
        /// Claim (each pair once is exact): the pairwise formation terms equal every attacker's own
        /// sum over the others bit for bit, for swarms whose neighbour graph links some pairs and
        /// not others, moved and at any velocities (coincident attackers included).
        #[test]
        fn pairwise_formation_equals_per_attacker_sum(
            initial in proptest::collection::vec((-60.0..60.0f64, -60.0..60.0f64, -60.0..60.0f64), 1..24),
            moves in proptest::collection::vec((-30.0..30.0f64, -30.0..30.0f64, -30.0..30.0f64), 24),
            speeds in proptest::collection::vec((-8.0..8.0f64, -8.0..8.0f64, -8.0..8.0f64), 24),
        ) {
            let v3 = |(x, y, z): (f64, f64, f64)| Vec3::new(x, y, z);
            let r0: Vec<Vec3> = initial.iter().copied().map(v3).collect();
            let mut r: Vec<Vec3> = r0.iter().zip(&moves).map(|(p, d)| *p + v3(*d)).collect();
            if r.len() > 2 {
                r[2] = r[1];
            }
            let v: Vec<Vec3> = speeds.iter().copied().map(v3).take(r.len()).collect();
            let mut pol = LeaderFollower::new(&LeaderFollowerParams::default().check().unwrap(), limits(), &r0);
            let view = view(&r, &v, &[], &[], &[], false);
            pol.formation_terms(&view);
            for i in 0..r.len() {
                let slow = formation_term_per_attacker(&pol, &view, i);
                proptest::prop_assert_eq!(pol.formation_mps2[i].to_array().map(f64::to_bits), slow.to_array().map(f64::to_bits), "attacker {}", i);
            }
        }

        /// Claim: `unit_or_zero` is glam's `normalize_or_zero` bit for bit, for vectors of any
        /// scale (tiny, huge, zero, infinite or NaN components included).
        #[test]
        fn unit_or_zero_is_glams_normalize_or_zero(
            xyz in proptest::array::uniform3(proptest::prop_oneof![
                -1e3..1e3f64,
                proptest::strategy::Strategy::prop_map(-330..330i32, |e| 10f64.powi(e)),
                proptest::strategy::Just(0.0),
                proptest::strategy::Just(-0.0),
                proptest::strategy::Just(f64::INFINITY),
                proptest::strategy::Just(f64::NAN),
                proptest::strategy::Just(f64::MIN_POSITIVE),
            ]),
        ) {
            let v = Vec3::from_array(xyz);
            proptest::prop_assert_eq!(
                unit_or_zero(v).to_array().map(f64::to_bits),
                v.normalize_or_zero().to_array().map(f64::to_bits)
            );
        }

        /// Claim (`insert_k_smallest` keeps the k smallest, stably): offering keys one by one
        /// (repeats and NaN among them) leaves the first k of a stable sort of the non-NaN keys,
        /// each with the position it was offered at, and `(∞, usize::MAX)` beyond them.
        #[test]
        fn insert_k_smallest_is_a_stable_sort_prefix(
            keys in proptest::collection::vec(proptest::prop_oneof![
                proptest::strategy::Strategy::prop_map(0..6u8, f64::from),
                -1e3..1e3f64,
                proptest::strategy::Just(f64::NAN),
                proptest::strategy::Just(f64::INFINITY),
            ], 0..40),
            k in 1..=MAX_NET_FACES_CONSIDERED,
        ) {
            let mut slots = [(f64::INFINITY, usize::MAX); MAX_NET_FACES_CONSIDERED];
            for (m, key) in keys.iter().enumerate() {
                insert_k_smallest(&mut slots[..k], *key, m);
            }
            let mut sorted: Vec<(f64, usize)> =
                keys.iter().copied().enumerate().filter(|(_, x)| !x.is_nan()).map(|(m, x)| (x, m)).collect();
            sorted.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal));
            // An infinite key offered to a slot still holding the initial (∞, usize::MAX) is not
            // below it: such slots keep the initial value.
            sorted.retain(|x| x.0 < f64::INFINITY);
            sorted.resize(sorted.len().max(k), (f64::INFINITY, usize::MAX));
            proptest::prop_assert_eq!(&slots[..k], &sorted[..k]);
        }

        /// Claim (the per-step defender selection is exact): the defender term over the selected
        /// defenders equals the sum over every defender bit for bit, for defenders anywhere, at
        /// the reach from an attacker along an axis give or take a few ulps (the box's edge), or
        /// NaN; attackers spread or together, one of them possibly NaN.
        #[test]
        fn defender_term_equals_every_defender_sum(
            attackers in proptest::collection::vec((-100.0..100.0f64, -100.0..100.0f64, -100.0..100.0f64), 1..8),
            defenders in proptest::collection::vec((0..8usize, 0..3usize, -4i64..=4, -300.0..300.0f64, 0..10u8), 0..30),
            nan_attacker in proptest::bool::ANY,
        ) {
            let mut r: Vec<Vec3> = attackers.iter().map(|(x, y, z)| Vec3::new(*x, *y, *z)).collect();
            let v: Vec<Vec3> = (0..r.len()).map(|j| Vec3::new(1.0, (j % 3) as f64, -0.5)).collect();
            let mut pol = LeaderFollower::new(&LeaderFollowerParams::default().check().unwrap(), limits(), &r);
            let range = pol.defender_range_m();
            let d: Vec<Vec3> = defenders.iter().map(|&(a, axis, ulps, free, kind)| {
                let base = r[a % r.len()];
                match kind {
                    0 => Vec3::NAN,
                    1..=3 => Vec3::new(free, -free, 0.5 * free),
                    _ => {
                        // At the reach along one axis (a few ulps in or out), the others at the attacker's.
                        let mut p = base.to_array();
                        let edge = if kind % 2 == 0 { p[axis] + range } else { p[axis] - range };
                        p[axis] = f64::from_bits((edge.to_bits() as i64 + ulps) as u64);
                        Vec3::from_array(p)
                    }
                }
            }).collect();
            let dv: Vec<Vec3> = (0..d.len()).map(|j| Vec3::new(-1.0, 0.5 * (j % 4) as f64, 2.0)).collect();
            if nan_attacker && r.len() > 1 {
                r[1] = Vec3::new(f64::NAN, 0.0, 0.0);
            }
            let view = view(&r, &v, &d, &dv, &[], true);
            pol.select_defenders_in_reach(&view, swarm_box(&r));
            for i in 0..r.len() {
                let fast = pol.defender_term(&view, i);
                let slow = defender_term_every_defender(&pol, &view, i);
                proptest::prop_assert_eq!(fast.to_array().map(f64::to_bits), slow.to_array().map(f64::to_bits), "attacker {}", i);
            }
        }

        /// Claim (culling is exact): with faces culled by the swarm box, the grid and the distance
        /// bounds, the net term equals the brute-force k-nearest-faces sum, for a net near the
        /// swarm (in and out of reach) plus a second net far away, each attacker on its own.
        #[test]
        fn culled_net_term_equals_brute_force(
            offsets in proptest::collection::vec((-150.0..150.0f64, -150.0..150.0f64, -150.0..150.0f64), 1..12),
            k in 1..=3usize,
            far_m in 100.0..2000.0f64,
        ) {
            let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
            let sphere = |n: usize, radius: f64, centre: Vec3| -> Vec<Vec3> {
                (0..n).map(|j| {
                    let z = 1.0 - 2.0 * (j as f64 + 0.5) / n as f64;
                    let rho = (1.0 - z * z).sqrt();
                    centre + radius * Vec3::new(rho * (golden * j as f64).cos(), rho * (golden * j as f64).sin(), z)
                }).collect()
            };
            let mut d = sphere(20, 70.0, Vec3::ZERO);
            let mut faces = stringnet_math::mesh::closed_net_from_hull(&d).unwrap().faces;
            let far = sphere(80, 100.0, Vec3::new(far_m + 170.0, 0.0, 0.0));
            let far_faces = stringnet_math::mesh::closed_net_from_hull(&far).unwrap().faces;
            faces.extend(far_faces.iter().map(|f| f.map(|m| m + d.len())));
            d.extend(far);
            let dv: Vec<Vec3> = (0..d.len()).map(|j| Vec3::new((j % 3) as f64, -1.0, 0.5 * (j % 5) as f64)).collect();
            let r: Vec<Vec3> = offsets.iter().map(|(x, y, z)| Vec3::new(*x, *y, *z)).collect();
            let v: Vec<Vec3> = (0..r.len()).map(|j| Vec3::new(1.0, (j % 4) as f64, -2.0)).collect();
            let p = LeaderFollowerParams { net_faces_considered: k, ..LeaderFollowerParams::default() };
            let mut pol = LeaderFollower::new(&p.check().unwrap(), limits(), &r);
            let view = view(&r, &v, &d, &dv, &faces, true);
            pol.build_face_bounds(&view, swarm_box(&r));
            for i in 0..r.len() {
                let fast = pol.net_term(&view, i);
                let slow = net_term_brute_force(&pol, &view, i);
                proptest::prop_assert!((fast - slow).length() <= 1e-12 * (1.0 + slow.length()), "{fast} vs {slow}");
            }
        }
    }

    #[test]
    fn nothing_beyond_the_sensing_radii_is_felt() {
        // Sensing radii below the blending range (66.2 m): they, not the blending, cut off.
        let p =
            LeaderFollowerParams { sensing_radius_m: 30.0, net_sensing_radius_m: 30.0, ..Default::default() };
        let r = vec![Vec3::ZERO];
        let v = vec![Vec3::ZERO];
        let mut pol = LeaderFollower::new(&p.check().unwrap(), limits(), &r);
        let mut u = vec![Vec3::ZERO];
        let push = |pol: &mut LeaderFollower, d: &[Vec3], faces: &[[usize; 3]], u: &mut Vec<Vec3>| {
            pol.commands(&view(&r, &v, d, &vec![Vec3::ZERO; d.len()], faces, true), u);
            u[0]
        };
        assert!(push(&mut pol, &[Vec3::new(25.0, 0.0, 0.0)], &[], &mut u).x < 0.0);
        assert_eq!(push(&mut pol, &[Vec3::new(35.0, 0.0, 0.0)], &[], &mut u), Vec3::ZERO);
        // A large face 25 m / 35 m below, its corners (defenders) 100 m away.
        let face =
            |z: f64| [Vec3::new(-100.0, -60.0, z), Vec3::new(100.0, -60.0, z), Vec3::new(0.0, 100.0, z)];
        assert!(push(&mut pol, &face(-25.0), &[[0, 1, 2]], &mut u).z > 0.0);
        assert_eq!(push(&mut pol, &face(-35.0), &[[0, 1, 2]], &mut u), Vec3::ZERO);
    }

    #[test]
    fn only_the_nearest_face_acts_by_default() {
        let checked = LeaderFollowerParams::default().check().unwrap();
        let r = vec![Vec3::ZERO];
        let v = vec![Vec3::ZERO];
        let mut pol = LeaderFollower::new(&checked, limits(), &r);
        let mut u = vec![Vec3::ZERO];
        // Faces 20 m below and 30 m above: the nearer (below) wins, the push is up.
        let c = [
            Vec3::new(-50.0, -50.0, -20.0),
            Vec3::new(50.0, -50.0, -20.0),
            Vec3::new(0.0, 50.0, -20.0),
            Vec3::new(-50.0, -50.0, 30.0),
            Vec3::new(50.0, -50.0, 30.0),
            Vec3::new(0.0, 50.0, 30.0),
        ];
        let faces = [[3, 4, 5], [0, 1, 2]];
        // Isolate the net term: place the corners beyond the defender range is impossible here,
        // so compare against the defender term alone.
        pol.build_face_bounds(&view(&r, &v, &c, &[Vec3::ZERO; 6], &faces, true), swarm_box(&r));
        let net = pol.net_term(&view(&r, &v, &c, &[Vec3::ZERO; 6], &faces, true), 0);
        assert!(net.z > 0.0 && net.x.abs() < 1e-12 && net.y.abs() < 1e-12, "{net}");
        let p2 = LeaderFollowerParams { net_faces_considered: 2, ..LeaderFollowerParams::default() };
        let mut pol2 = LeaderFollower::new(&p2.check().unwrap(), limits(), &r);
        pol2.build_face_bounds(&view(&r, &v, &c, &[Vec3::ZERO; 6], &faces, true), swarm_box(&r));
        let both = pol2.net_term(&view(&r, &v, &c, &[Vec3::ZERO; 6], &faces, true), 0);
        assert!(both.z < net.z && both.z > 0.0, "{both} vs {net}");
        pol.commands(&view(&r, &v, &c, &[Vec3::ZERO; 6], &faces, true), &mut u);
        assert!(u[0].length() <= 7.2 + 1e-12);
    }
}
