//! `press`: straight at `P`; once inside a closed net, every member pushes at full thrust at one
//! `target`: `"edge"` (the midpoint of the longest attached edge, default), `"vertex"` (the net
//! corner nearest `P`) or `"goal"` (`P` itself) (design "An adversarial swarm and a closed-loop
//! defence").
//!
//! Outside a net it flies as `straight_to_goal`. "Inside a closed net": some attacker is inside
//! (`|winding number| > ½`, [`stringnet_math::geometry::point_inside_closed_net`]) the attached
//! net, the net is closed (every edge shared by exactly two faces) and every corner is sensed.
//! Pushing is `u_i = ū_a (r_t − r_i)/|r_t − r_i|`, exactly the bound. `docs/paper_map.md`,
//! "Adversarial attackers, clusters, allocation (issue 10)".

use serde::{Deserialize, Serialize};
use stringnet_math::Vec3;
use stringnet_math::dynamics::AgentLimits;
use stringnet_math::geometry::point_inside_closed_net;
use stringnet_math::param::{ParamError, positive};

use super::steer::{sensed_defenders, velocity_command};
use super::{AttackerPolicy, AttackerView};

/// What a pressing swarm pushes at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PressTarget {
    /// The midpoint of the longest attached edge.
    #[default]
    Edge,
    /// The net corner nearest `P`.
    Vertex,
    /// `P` itself.
    Goal,
}

/// Parameters of the `press` model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PressParams {
    /// Sensing radius [m]; > 0. Default 400.
    pub sensing_radius_m: f64,
    /// `"edge"` (default), `"vertex"` or `"goal"`.
    pub target: PressTarget,
    /// Gain `k_v` [1/s] of the velocity loop toward `P` before pressing; > 0. Default 2.
    pub velocity_gain_per_s: f64,
}

impl Default for PressParams {
    fn default() -> Self {
        Self { sensing_radius_m: 400.0, target: PressTarget::Edge, velocity_gain_per_s: 2.0 }
    }
}

impl PressParams {
    /// Validate; the error names the field.
    pub fn check(&self) -> Result<(), ParamError> {
        positive("sensing_radius_m", self.sensing_radius_m)?;
        positive("velocity_gain_per_s", self.velocity_gain_per_s)?;
        Ok(())
    }
}

/// Whether every undirected edge of `faces` is shared by exactly two faces (a closed surface).
pub fn net_is_closed(faces: &[[usize; 3]]) -> bool {
    if faces.is_empty() {
        return false;
    }
    let mut edges: Vec<(usize, usize)> = faces
        .iter()
        .flat_map(|f| [(f[0], f[1]), (f[1], f[2]), (f[2], f[0])])
        .map(|(a, b)| (a.min(b), a.max(b)))
        .collect();
    edges.sort_unstable();
    edges.chunk_by(|a, b| a == b).all(|c| c.len() == 2)
}

/// The point [m; world] a pressing swarm pushes at.
pub fn press_point_m(target: PressTarget, defenders_m: &[Vec3], faces: &[[usize; 3]], goal_m: Vec3) -> Vec3 {
    match target {
        PressTarget::Goal => goal_m,
        PressTarget::Vertex => faces
            .iter()
            .flatten()
            .map(|&j| defenders_m[j])
            .min_by(|a, b| a.distance(goal_m).total_cmp(&b.distance(goal_m)))
            .unwrap_or(goal_m),
        PressTarget::Edge => faces
            .iter()
            .flat_map(|f| [(f[0], f[1]), (f[1], f[2]), (f[2], f[0])])
            .map(|(a, b)| (defenders_m[a], defenders_m[b]))
            .max_by(|x, y| x.0.distance(x.1).total_cmp(&y.0.distance(y.1)))
            .map_or(goal_m, |(a, b)| (a + b) * 0.5),
    }
}

/// The `press` policy (stateless but for scratch memory).
#[derive(Debug, Clone)]
pub struct Press {
    params: PressParams,
    limits: AgentLimits,
    sensed: Vec<usize>,
}

impl Press {
    /// The policy with the attackers' limits.
    pub fn new(params: &PressParams, limits: AgentLimits) -> Self {
        Self { params: *params, limits, sensed: Vec::new() }
    }

    /// Whether the swarm is inside a closed, fully sensed net.
    fn inside_closed_net(&mut self, view: &AttackerView<'_>) -> bool {
        let faces = view.net_faces;
        if !net_is_closed(faces) || faces.iter().flatten().any(|&j| j >= view.defender_positions_m.len()) {
            return false;
        }
        sensed_defenders(view, self.params.sensing_radius_m, &mut self.sensed);
        let sensed = &self.sensed;
        faces.iter().flatten().all(|j| sensed.binary_search(j).is_ok())
            && view.positions_m.iter().any(|r| point_inside_closed_net(*r, view.defender_positions_m, faces))
    }
}

impl AttackerPolicy for Press {
    fn commands(&mut self, view: &AttackerView<'_>, out: &mut [Vec3]) {
        if self.inside_closed_net(view) {
            let target = press_point_m(
                self.params.target,
                view.defender_positions_m,
                view.net_faces,
                view.protected_centre_m,
            );
            for (u, r) in out.iter_mut().zip(view.positions_m) {
                *u = (target - *r).normalize_or_zero() * self.limits.max_accel_mps2();
            }
        } else {
            for ((u, r), v) in out.iter_mut().zip(view.positions_m).zip(view.velocities_mps) {
                let heading = (view.protected_centre_m - *r).normalize_or_zero();
                *u = velocity_command(self.limits, self.params.velocity_gain_per_s, *v, heading);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tetrahedron net around the origin: corners and outward faces.
    fn tetra() -> (Vec<Vec3>, Vec<[usize; 3]>) {
        let v = vec![
            Vec3::new(50.0, 50.0, 50.0),
            Vec3::new(50.0, -50.0, -50.0),
            Vec3::new(-50.0, 50.0, -50.0),
            Vec3::new(-90.0, -70.0, 85.0),
        ];
        (v, vec![[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
    }

    #[test]
    fn press_pushes_at_its_target_only_inside_a_closed_net() {
        let limits = AgentLimits::new(7.2, 0.2).unwrap();
        let (corners, faces) = tetra();
        let goal = Vec3::new(500.0, 0.0, 0.0);
        let inside = [Vec3::new(1.0, 2.0, 3.0)];
        let vel = [Vec3::ZERO];
        let dvel = vec![Vec3::ZERO; 4];
        for (target, expected) in [
            (PressTarget::Goal, goal),
            // Corners 0 and 1 are equally near the goal; the first one wins.
            (PressTarget::Vertex, corners[0]),
            // The longest edge is 1–3.
            (PressTarget::Edge, (corners[1] + corners[3]) * 0.5),
        ] {
            let mut pol = Press::new(&PressParams { target, ..PressParams::default() }, limits);
            let mut u = [Vec3::ZERO];
            let v = AttackerView {
                positions_m: &inside,
                velocities_mps: &vel,
                defender_positions_m: &corners,
                defender_velocities_mps: &dvel,
                net_faces: &faces,
                protected_centre_m: goal,
                herding_started: false,
                time_s: 0.0,
            };
            pol.commands(&v, &mut u);
            assert!((u[0].length() - 7.2).abs() < 1e-12);
            assert!((u[0].normalize() - (expected - inside[0]).normalize()).length() < 1e-12, "{target:?}");
            // An open net (one face missing) or an attacker outside: straight at the goal.
            let open = &faces[..3];
            let v_open = AttackerView { net_faces: open, ..v };
            pol.commands(&v_open, &mut u);
            assert!(u[0].normalize().dot((goal - inside[0]).normalize()) > 1.0 - 1e-9);
            let outside = [Vec3::new(300.0, 0.0, 0.0)];
            let v_out = AttackerView { positions_m: &outside, ..v };
            pol.commands(&v_out, &mut u);
            assert!(u[0].normalize().dot((goal - outside[0]).normalize()) > 1.0 - 1e-9);
        }
        assert!(net_is_closed(&faces) && !net_is_closed(&faces[..3]) && !net_is_closed(&[]));
    }
}
