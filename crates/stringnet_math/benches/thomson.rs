//! Thomson solver timings: a small N from a random start, the stored N = 200 configuration
//! (parse + polish), and the fallback search at N = 500.

// `criterion_group!` generates an undocumented `pub fn`.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stringnet_math::thomson::{ThomsonMethod, best_known, configuration, solve};

/// Best-known E(20) (published table).
const E20: f64 = 150.881568334;

fn bench_thomson(c: &mut Criterion) {
    // The first seed whose single L-BFGS run reaches the best-known E(20).
    let seed = (0..100)
        .find(|&s| {
            solve(20, s, &ThomsonMethod::LocalLbfgs).is_ok_and(|r| (r.energy - E20).abs() <= 1e-9 * E20)
        })
        .unwrap_or(0);
    println!("N = 20: LocalLbfgs seed {seed} reaches the best-known energy");
    c.bench_function("solve_n20_local_lbfgs", |b| {
        b.iter(|| solve(black_box(20), black_box(seed), &ThomsonMethod::LocalLbfgs))
    });
    let hops = ThomsonMethod::BasinHopping { hops: 3 };
    let bh = solve(20, 0, &hops).map(|s| s.energy).unwrap_or(f64::NAN);
    println!("N = 20: BasinHopping{{hops: 3}} seed 0 gives E = {bh:.9} (best known {E20})");
    c.bench_function("solve_n20_basin_hopping_3", |b| b.iter(|| solve(black_box(20), black_box(0), &hops)));
    c.bench_function("best_known_200", |b| b.iter(|| best_known(black_box(200))));
    c.bench_function("configuration_500", |b| b.iter(|| configuration(black_box(500))));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench_thomson
}
criterion_main!(benches);
