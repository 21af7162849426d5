//! Thomson solver timings: N = 20 from a random start and from its stored configuration, the
//! stored N = 200 configuration (parse + polish), and the fallback search at N = 500. Each stored
//! configuration is checked to reach the best-known energy before it is timed.

// `criterion_group!` generates an undocumented `pub fn`.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stringnet_math::thomson::{ThomsonMethod, best_known, configuration, solve};

/// Best-known E(20) (published table).
const E20: f64 = 150.881568334;
/// Best-known E(200) (published table).
const E200: f64 = 18438.842717530;

/// Whether `energy` is within a relative 1e-9 of the best-known `published`.
fn reaches(energy: f64, published: f64) -> bool {
    (energy - published).abs() <= 1e-9 * published
}

fn bench_thomson(c: &mut Criterion) {
    // The first seed whose single L-BFGS run reaches the best-known E(20).
    let seed = (0..100)
        .find(|&s| solve(20, s, &ThomsonMethod::LocalLbfgs).is_ok_and(|r| reaches(r.energy, E20)))
        .unwrap_or(0);
    println!("N = 20: LocalLbfgs seed {seed} reaches the best-known energy");
    c.bench_function("solve_n20_local_lbfgs", |b| {
        b.iter(|| solve(black_box(20), black_box(seed), &ThomsonMethod::LocalLbfgs))
    });
    let hops = ThomsonMethod::BasinHopping { hops: 3 };
    let bh = solve(20, 0, &hops).map(|s| s.energy).unwrap_or(f64::NAN);
    println!("N = 20: BasinHopping{{hops: 3}} seed 0 gives E = {bh:.9} (best known {E20})");
    c.bench_function("solve_n20_basin_hopping_3", |b| b.iter(|| solve(black_box(20), black_box(0), &hops)));
    for (n, published) in [(20, E20), (200, E200)] {
        let e = best_known(n).map_or(f64::NAN, |s| s.energy);
        println!(
            "N = {n}: best_known gives E = {e:.9} (best known {published}, reached: {})",
            reaches(e, published)
        );
    }
    c.bench_function("best_known_20", |b| b.iter(|| best_known(black_box(20))));
    c.bench_function("best_known_200", |b| b.iter(|| best_known(black_box(200))));
    c.bench_function("configuration_500", |b| b.iter(|| configuration(black_box(500))));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench_thomson
}
criterion_main!(benches);
