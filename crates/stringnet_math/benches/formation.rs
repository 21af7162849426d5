//! Formation and minimum-defenders timings: the three formations of the default scenario
//! (N = 20, including the Thomson configuration, hull, cut placement and both nets), the same at
//! N = 200, one hull, Algorithm 1 for the default scenario, and the R_rel table up to N = 200
//! (the full N = 4..=500 table is timed by `time stringnet table --out FILE`).

// `criterion_group!` generates an undocumented `pub fn`.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stringnet_math::formation::formations;
use stringnet_math::mesh::closed_net_from_hull;
use stringnet_math::min_defenders::{StartRule, min_defenders, r_rel_table};
use stringnet_math::thomson::configuration;

fn bench_formation(c: &mut Criterion) {
    c.bench_function("formations_n20", |b| b.iter(|| formations(black_box(20), 73.56, 1.2)));
    c.bench_function("formations_n200", |b| b.iter(|| formations(black_box(200), 73.56, 1.2)));
    if let Ok(s) = configuration(200) {
        c.bench_function("closed_net_from_hull_n200", |b| {
            b.iter(|| closed_net_from_hull(black_box(&s.points)))
        });
    }
    c.bench_function("min_defenders_default_scenario_fit_start", |b| {
        b.iter(|| min_defenders(black_box(84.6), 73.56, StartRule::MeanEdgeFit, 500))
    });
    let mut slow = c.benchmark_group("table");
    slow.sample_size(10);
    slow.bench_function("r_rel_table_200", |b| b.iter(|| r_rel_table(black_box(200))));
    slow.finish();
}

criterion_group!(benches, bench_formation);
criterion_main!(benches);
