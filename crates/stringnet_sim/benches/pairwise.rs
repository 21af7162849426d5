//! Where the spatial grid pays (`docs/performance.md`): the defender–defender avoidance of every
//! defender with its pair list rebuilt at every call by the sweep along x and through the grid
//! (skin 0), and with the list kept (the steady state between rebuilds), for teams on a sphere of
//! slots 10 m apart (the formations' spacing scale), each defender 3 m off its slot.
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stringnet_math::Vec3;
use stringnet_math::avoidance::{AvoidanceParams, avoidance_accels_over_pairs};
use stringnet_math::pair_list::PairList;

fn team(n: usize) -> (Vec<Vec3>, Vec<Vec3>) {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    // Sphere area per slot ≈ (10 m)²: radius = 10 sqrt(n / 4π).
    let radius = 10.0 * (n as f64 / (4.0 * std::f64::consts::PI)).sqrt();
    let positions = (0..n)
        .map(|j| {
            let z = 1.0 - 2.0 * (j as f64 + 0.5) / n as f64;
            let rho = (1.0 - z * z).sqrt();
            let t = golden * j as f64;
            radius * Vec3::new(rho * t.cos(), rho * t.sin(), z) + 3.0 * Vec3::new(t.sin(), t.cos(), 0.0)
        })
        .collect();
    let velocities = (0..n).map(|j| Vec3::new((j % 3) as f64, -1.0, 0.5)).collect();
    (positions, velocities)
}

fn avoidance(c: &mut Criterion) {
    let mut g = c.benchmark_group("pairwise_avoidance");
    g.sample_size(20);
    let params = AvoidanceParams::fitted_to_slots(10.0).expect("valid spacing");
    for n in [20, 32, 48, 64, 100, 200] {
        let (p, v) = team(n);
        for (label, grid_above, skin_m) in
            [("sweep", usize::MAX, 0.0), ("grid", 0, 0.0), ("kept", usize::MAX, 5.0)]
        {
            let (mut list, mut out) = (PairList::with_grid_above(grid_above), Vec::new());
            g.bench_with_input(BenchmarkId::new(label, n), &n, |b, _| {
                b.iter(|| {
                    let pairs = list.pairs(&p, params.blend_outer_m, skin_m);
                    avoidance_accels_over_pairs(&p, &v, &params, pairs, &mut out);
                    black_box(out[0])
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, avoidance);
criterion_main!(benches);
