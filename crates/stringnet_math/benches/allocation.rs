//! One re-plan of the closed-loop defence at 60 attackers and 100 defenders: cluster the sensed
//! attackers, keep the cluster ids, size each team by Algorithm 1 for its cluster radius, and
//! allocate the teams exactly (bottleneck over the gathering time, ties by the sum). Target: under
//! 1 ms per re-plan (issue 10).

// `criterion_group!` generates an undocumented `pub fn`.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use stringnet_math::Vec3;
use stringnet_math::allocation::{AvailableDefender, TeamDemand, allocate_teams, team_size};
use stringnet_math::clusters::{Cluster, ClusterId, ClusterParams, cluster_attackers, track_clusters};
use stringnet_math::min_defenders::RadiusRule;
use stringnet_math::time_optimal::rest_to_rest_time_s;

/// Six groups of ten attackers 400–600 m from `P`, and 100 defenders within 150 m of `P`.
fn world(seed: u64) -> (Vec<Vec3>, Vec<AvailableDefender>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut attackers = Vec::new();
    for g in 0..6 {
        let az = std::f64::consts::TAU * g as f64 / 6.0;
        let centre = Vec3::new(az.cos(), az.sin(), 0.3) * rng.random_range(400.0..600.0);
        for _ in 0..10 {
            let offset = Vec3::new(
                rng.random_range(-20.0..20.0),
                rng.random_range(-20.0..20.0),
                rng.random_range(-20.0..20.0),
            );
            attackers.push(centre + offset);
        }
    }
    let defenders = (0..100)
        .map(|id| AvailableDefender {
            id,
            position_m: Vec3::new(
                rng.random_range(-150.0..150.0),
                rng.random_range(-150.0..150.0),
                rng.random_range(10.0..60.0),
            ),
        })
        .collect();
    (attackers, defenders)
}

/// One re-plan.
fn replan(attackers: &[Vec3], ids: &[usize], defenders: &[AvailableDefender], previous: &[Cluster]) -> f64 {
    let params = ClusterParams::new(40.0, 45.0).unwrap_or_else(|e| panic!("{e}"));
    let tracking = track_clusters(previous, ClusterId(100), cluster_attackers(ids, attackers, params));
    let demands: Vec<TeamDemand> = tracking
        .clusters
        .iter()
        .map(|c| TeamDemand {
            cluster: c.id,
            gathering_point_m: c.shape.ball_centre_m * 0.4,
            team_size: team_size(c.shape.radius_m, 10.0, 84.6, RadiusRule::Conservative).unwrap_or(12),
            time_to_protected_s: c.shape.ball_centre_m.length() / 6.0,
        })
        .collect();
    let a = allocate_teams(defenders, &demands, |d| rest_to_rest_time_s(d, 16.8, 0.2))
        .unwrap_or_else(|e| panic!("{e}"));
    a.latest_gathering_s
}

fn bench_allocation(c: &mut Criterion) {
    let (attackers, defenders) = world(7);
    let ids: Vec<usize> = (0..attackers.len()).collect();
    let params = ClusterParams::new(40.0, 45.0).unwrap_or_else(|e| panic!("{e}"));
    let previous = track_clusters(&[], ClusterId(0), cluster_attackers(&ids, &attackers, params)).clusters;
    assert_eq!(previous.len(), 6, "the bench world has six clusters");
    c.bench_function("replan_60_attackers_100_defenders", |b| {
        b.iter(|| replan(black_box(&attackers), &ids, black_box(&defenders), &previous))
    });
    c.bench_function("cluster_60_attackers", |b| {
        b.iter(|| cluster_attackers(&ids, black_box(&attackers), params))
    });
}

criterion_group!(benches, bench_allocation);
criterion_main!(benches);
