//! Dominance-region timings (paper §V): `Dom_est` for 10⁴ directions and `Dom` (exact bottleneck
//! assignment) for 10³ directions, both with the default scenario's 20 defenders and its planar
//! formation, on all threads and on one thread.

// `criterion_group!` generates an undocumented `pub fn`.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stringnet_math::Vec3;
use stringnet_math::dominance::{
    DominanceConfig, DominanceParams, estimated_boundaries, fibonacci_directions, true_boundaries,
};
use stringnet_math::formation::formations;

/// The default scenario: 5 × 4 grid at z = 20 m, P at the origin; ρ_sn = 73.56 m, R̄_sb = 84.6 m,
/// simulation k_pl = (R̄_sb − 4 m)/R_hs^max.
fn setup() -> (Vec<Vec3>, Vec<Vec3>, DominanceParams) {
    let mut defenders = Vec::new();
    for x in [45.0, 60.0, 75.0, 90.0, 105.0] {
        for y in [-22.5, -7.5, 7.5, 22.5] {
            defenders.push(Vec3::new(x, y, 20.0));
        }
    }
    let rho_sn = 73.56;
    let f = formations(20, rho_sn, 1.0).expect("formation of 20");
    let k_pl = (84.6 - 4.0) / f.hemisphere_max_edge_m();
    let f = f.with_k_pl(k_pl).expect("k_pl");
    let params = DominanceParams::new(&DominanceConfig {
        delta: 8.0,
        gathering_lead_s: 16.0,
        swarm_radius_m: 45.0,
        attacker_max_speed_mps: 6.0,
        defender_planning_accel_mps2: 0.8 * 21.0,
        drag_coeff: 0.2,
        min_centre_distance_m: 40.0,
        plane_radius_m: k_pl * rho_sn,
        tolerance_m: 0.1,
    })
    .expect("params");
    (defenders, f.plane_in_body, params)
}

fn bench_dominance(c: &mut Criterion) {
    let (defenders, slots, params) = setup();
    let dirs_est = fibonacci_directions(10_000).expect("directions");
    let dirs_true = fibonacci_directions(1_000).expect("directions");
    let t = true_boundaries(&dirs_true, &defenders, &slots, &params).expect("true");
    let evals: usize = t.iter().map(|b| b.evaluations).sum();
    println!(
        "Dom: {} bottleneck assignments per direction on average, all certified: {}",
        evals as f64 / t.len() as f64,
        t.iter().all(|b| b.certified)
    );
    let single = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    let mut g = c.benchmark_group("dominance");
    g.sample_size(10);
    g.bench_function("estimate_10k_directions_20_defenders", |b| {
        b.iter(|| estimated_boundaries(black_box(&dirs_est), &defenders, &params))
    });
    g.bench_function("estimate_10k_directions_20_defenders_1_thread", |b| {
        b.iter(|| single.install(|| estimated_boundaries(black_box(&dirs_est), &defenders, &params)))
    });
    g.bench_function("true_1k_directions_20_defenders", |b| {
        b.iter(|| true_boundaries(black_box(&dirs_true), &defenders, &slots, &params))
    });
    g.bench_function("true_1k_directions_20_defenders_1_thread", |b| {
        b.iter(|| single.install(|| true_boundaries(black_box(&dirs_true), &defenders, &slots, &params)))
    });
    // Attackers faster than the defenders' planning speed (15 vs 9.17 m/s): the one-cone
    // certificate no longer settles R = ρ_p at once, so the branch and bound does real work
    // (about 11 assignments per direction instead of 1), although for this layout the best
    // centre still stays at R = ρ_p.
    let mut fast = *params.config();
    fast.attacker_max_speed_mps = 15.0;
    let fast = DominanceParams::new(&fast).expect("params");
    let t = true_boundaries(&dirs_true, &defenders, &slots, &fast).expect("true");
    println!(
        "Dom, v̄_a = 15 m/s: {} bottleneck assignments per direction on average, {} of {} witnesses inside",
        t.iter().map(|b| b.evaluations).sum::<usize>() as f64 / t.len() as f64,
        t.iter().filter(|b| b.centre_m > 40.0).count(),
        t.len()
    );
    g.bench_function("true_1k_directions_20_defenders_fast_attackers", |b| {
        b.iter(|| true_boundaries(black_box(&dirs_true), &defenders, &slots, &fast))
    });
    g.bench_function("estimate_10k_directions_20_defenders_fast_attackers", |b| {
        b.iter(|| estimated_boundaries(black_box(&dirs_est), &defenders, &fast))
    });
    g.finish();
}

criterion_group!(benches, bench_dominance);
criterion_main!(benches);
