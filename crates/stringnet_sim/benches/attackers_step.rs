//! Attacker sensing + policy step and attacker–net contact resolution, per attacker-step:
//! 6 leader–follower attackers inside a closed 20-defender net (36 faces, radius 73.56 m), and
//! the same with a second, out-of-range 200-defender net 1 km away (396 more faces), 100 attackers
//! inside a closed 200-defender net (396 faces, radius 150 m), and the same 100 attackers 1 km away
//! from that net.

// `criterion_group!` generates an undocumented `pub fn`.
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use stringnet_math::Vec3;
use stringnet_math::dynamics::AgentLimits;
use stringnet_math::mesh::closed_net_from_hull;
use stringnet_sim::attackers::{AttackerModel, AttackerView, LeaderFollowerParams, StraightToGoalParams};
use stringnet_sim::net_contact::{NetContactParams, NetContactResolver, NetStep};

fn fibonacci_sphere(n: usize, radius_m: f64) -> Vec<Vec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * k as f64;
            radius_m * Vec3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

struct Case {
    name: &'static str,
    attackers: Vec<Vec3>,
    attacker_vel: Vec<Vec3>,
    defenders: Vec<Vec3>,
    defender_vel: Vec<Vec3>,
    faces: Vec<[usize; 3]>,
}

fn random_in_ball(rng: &mut ChaCha8Rng, radius_m: f64) -> Vec3 {
    loop {
        let p =
            Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        if p.length_squared() <= 1.0 {
            return radius_m * p;
        }
    }
}

fn case(name: &'static str, n_att: usize, n_def: usize, net_radius_m: f64, swarm_radius_m: f64) -> Case {
    let centre = Vec3::new(-200.0, 50.0, 120.0);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let defenders: Vec<Vec3> =
        fibonacci_sphere(n_def, net_radius_m).into_iter().map(|p| p + centre).collect();
    let faces = closed_net_from_hull(&defenders).expect("closed net").faces;
    let attackers: Vec<Vec3> = if n_att == 6 {
        [Vec3::ZERO, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z, Vec3::X]
            .iter()
            .map(|d| centre + 25.0 * *d)
            .collect()
    } else {
        (0..n_att).map(|_| centre + random_in_ball(&mut rng, swarm_radius_m)).collect()
    };
    let attacker_vel = (0..n_att).map(|_| random_in_ball(&mut rng, 3.0)).collect();
    let defender_vel = (0..n_def).map(|_| Vec3::new(2.0, 1.0, 0.0) + random_in_ball(&mut rng, 0.5)).collect();
    Case { name, attackers, attacker_vel, defenders, defender_vel, faces }
}

fn bench_policies(c: &mut Criterion) {
    let limits = AgentLimits::new(7.2, 0.2).expect("limits");
    // The same 100 attackers 1 km away from the net: nothing is in range, so the cost per
    // attacker must not depend on the 396 faces.
    let mut far = case("100att_far_from_200def_396faces", 100, 200, 150.0, 100.0);
    far.attackers.iter_mut().for_each(|p| p.x += 1000.0);
    // The 6 attackers in their 20-defender net, plus a second 200-defender net (396 faces) 1 km
    // away: out of range, so the cost per attacker should stay that of the 36-face case.
    let mut plus_far = case("6att_20def_36faces_plus_396_far_faces", 6, 20, 73.56, 25.0);
    let other = case("other", 6, 200, 150.0, 25.0);
    let offset = plus_far.defenders.len();
    plus_far.defenders.extend(other.defenders.iter().map(|p| *p + Vec3::new(1000.0, 0.0, 0.0)));
    plus_far.defender_vel.extend(&other.defender_vel);
    plus_far.faces.extend(other.faces.iter().map(|f| f.map(|k| k + offset)));
    let cases = [
        case("6att_20def_36faces", 6, 20, 73.56, 25.0),
        plus_far,
        case("100att_200def_396faces", 100, 200, 150.0, 100.0),
        far,
    ];
    let mut group = c.benchmark_group("attackers_step");
    for cs in &cases {
        group.throughput(Throughput::Elements(cs.attackers.len() as u64));
        let view = AttackerView {
            positions_m: &cs.attackers,
            velocities_mps: &cs.attacker_vel,
            defender_positions_m: &cs.defenders,
            defender_velocities_mps: &cs.defender_vel,
            net_faces: &cs.faces,
            protected_centre_m: Vec3::ZERO,
            herding_started: false,
            time_s: 0.0,
        };
        for (label, model) in [
            ("leader_follower", AttackerModel::LeaderFollower(LeaderFollowerParams::default())),
            ("straight_to_goal", AttackerModel::StraightToGoal(StraightToGoalParams::default())),
        ] {
            let mut policy = model.check().expect("valid model").build(limits, &cs.attackers);
            let mut out = vec![Vec3::ZERO; cs.attackers.len()];
            group.bench_function(format!("{label}/{}", cs.name), |b| {
                b.iter(|| {
                    policy.commands(black_box(&view), &mut out);
                    black_box(&out);
                })
            });
        }
        // Contact resolution over one 0.01 s step with the net translating and the attackers
        // moving at their velocities (mostly no contact: the common case).
        let dt = 0.01;
        let after: Vec<Vec3> = cs.defenders.iter().zip(&cs.defender_vel).map(|(p, v)| *p + dt * *v).collect();
        let net = NetStep {
            corners_before_m: &cs.defenders,
            corners_after_m: &after,
            corner_velocities_after_mps: &cs.defender_vel,
            faces: &cs.faces,
        };
        let moved: Vec<Vec3> = cs.attackers.iter().zip(&cs.attacker_vel).map(|(p, v)| *p + dt * *v).collect();
        let mut resolver = NetContactResolver::new(NetContactParams::default());
        let mut events = Vec::new();
        group.bench_function(format!("net_contact/{}", cs.name), |b| {
            b.iter(|| {
                let mut pos = moved.clone();
                let mut vel = cs.attacker_vel.clone();
                events.clear();
                black_box(resolver.resolve(&net, &cs.attackers, &mut pos, &mut vel, &mut events));
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_policies);
criterion_main!(benches);
