//! Claim (design "Attackers"): an attacker never passes through an attached net face, judged in
//! the face's moving frame. A straight-to-goal attacker inside a closed 20-defender net of radius
//! 70 m is driven at full speed toward 50 goal directions; the net is static, or translating and
//! rotating (including faster than the attacker, so the trailing faces sweep over it). After every
//! RK4 step and contact resolution the attacker must still be inside the net, and it must have
//! touched the net.

use stringnet_math::dynamics::{AgentLimits, rk4_step};
use stringnet_math::geometry::point_inside_closed_net;
use stringnet_math::mesh::closed_net_from_hull;
use stringnet_math::{Quat, Vec3};
use stringnet_sim::attackers::{AttackerPolicy, AttackerView, StraightToGoal, StraightToGoalParams};
use stringnet_sim::net_contact::{NetContactParams, NetContactResolver, NetStep};

/// `n` quasi-uniform unit directions (Fibonacci sphere).
fn fibonacci_directions(n: usize) -> Vec<Vec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * k as f64;
            Vec3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

/// A rigid motion of the net: centre velocity and angular velocity about the moving centre.
#[derive(Clone, Copy)]
struct NetMotion {
    velocity_mps: Vec3,
    angular_velocity_rps: Vec3,
}

impl NetMotion {
    fn corners(&self, body: &[Vec3], centre0: Vec3, t_s: f64, pos: &mut [Vec3], vel: &mut [Vec3]) {
        let w = self.angular_velocity_rps;
        let rot = if w.length() > 0.0 {
            Quat::from_axis_angle(w.normalize(), w.length() * t_s)
        } else {
            Quat::IDENTITY
        };
        let centre = centre0 + self.velocity_mps * t_s;
        for ((p, v), b) in pos.iter_mut().zip(vel.iter_mut()).zip(body) {
            let arm = rot * *b;
            *p = centre + arm;
            *v = self.velocity_mps + w.cross(arm);
        }
    }
}

/// Runs one attacker for `steps` steps; returns the number of contacts.
fn run_one(goal_dir: Vec3, motion: NetMotion, start_offset: Vec3, steps: usize) -> usize {
    let dt = 0.01;
    let limits = AgentLimits::new(7.2, 0.2).expect("valid limits");
    let body: Vec<Vec3> = fibonacci_directions(20).into_iter().map(|d| 70.0 * d).collect();
    let net = closed_net_from_hull(&body).expect("closed net");
    assert_eq!(net.faces.len(), 36);
    let centre0 = Vec3::new(100.0, -50.0, 30.0);
    let mut policy = StraightToGoal::new(&StraightToGoalParams::default(), limits);
    let mut resolver = NetContactResolver::new(NetContactParams::default());
    let (mut c0, mut c1) = (vec![Vec3::ZERO; 20], vec![Vec3::ZERO; 20]);
    let (mut cv0, mut cv1) = (vec![Vec3::ZERO; 20], vec![Vec3::ZERO; 20]);
    motion.corners(&body, centre0, 0.0, &mut c0, &mut cv0);
    // Full speed toward the goal from the start.
    let mut r = [centre0 + start_offset];
    let mut v = [limits.max_speed_mps() * goal_dir];
    let mut u = [Vec3::ZERO];
    let mut events = Vec::new();
    let mut contacts = 0;
    for step in 0..steps {
        let t1 = (step + 1) as f64 * dt;
        // Goal far away along the direction, relative to the net's moving centre.
        let goal = centre0 + motion.velocity_mps * t1 + 1e4 * goal_dir;
        let view = AttackerView {
            positions_m: &r,
            velocities_mps: &v,
            defender_positions_m: &c0,
            defender_velocities_mps: &cv0,
            net_faces: &net.faces,
            protected_centre_m: goal,
            herding_started: true,
            time_s: 0.0,
        };
        policy.commands(&view, &mut u);
        let before = r;
        (r[0], v[0]) = rk4_step(r[0], v[0], u[0], limits.drag_coeff(), dt);
        motion.corners(&body, centre0, t1, &mut c1, &mut cv1);
        let step_net = NetStep {
            corners_before_m: &c0,
            corners_after_m: &c1,
            corner_velocities_after_mps: &cv1,
            faces: &net.faces,
        };
        events.clear();
        let summary = resolver.resolve(&step_net, &before, &mut r, &mut v, &mut events);
        assert_eq!(summary.unresolved, 0, "unresolved contact at step {step}");
        contacts += summary.contacts;
        assert!(
            point_inside_closed_net(r[0], &c1, &net.faces),
            "escaped at step {step}: dir {goal_dir}, position {}, centre {}",
            r[0],
            centre0 + motion.velocity_mps * t1
        );
        std::mem::swap(&mut c0, &mut c1);
        std::mem::swap(&mut cv0, &mut cv1);
    }
    contacts
}

#[test]
fn straight_to_goal_attacker_stays_inside_static_closed_net() {
    let still = NetMotion { velocity_mps: Vec3::ZERO, angular_velocity_rps: Vec3::ZERO };
    for dir in fibonacci_directions(50) {
        let contacts = run_one(dir, still, Vec3::ZERO, 3000);
        assert!(contacts > 0, "no contact toward {dir}");
    }
}

#[test]
fn straight_to_goal_attacker_stays_inside_translating_rotating_closed_net() {
    let slow = NetMotion {
        velocity_mps: Vec3::new(2.0, -1.0, 0.5),
        angular_velocity_rps: Vec3::new(0.0, 0.03, 0.04),
    };
    for (k, dir) in fibonacci_directions(50).into_iter().enumerate() {
        let offset = 20.0 * fibonacci_directions(7)[k % 7];
        let contacts = run_one(dir, slow, offset, 3000);
        assert!(contacts > 0, "no contact toward {dir}");
    }
}

#[test]
fn net_faster_than_attacker_sweeps_it_along_without_losing_it() {
    // The net moves at 9 m/s (> v̄_a = 6 m/s) and spins at 0.1 rad/s; attackers aiming anywhere,
    // in particular backwards, are caught by the trailing faces sweeping over them.
    let fast =
        NetMotion { velocity_mps: Vec3::new(0.0, 9.0, 0.0), angular_velocity_rps: Vec3::new(0.1, 0.0, 0.0) };
    for dir in fibonacci_directions(50) {
        let contacts = run_one(dir, fast, Vec3::ZERO, 2000);
        assert!(contacts > 0, "no contact toward {dir}");
    }
}
