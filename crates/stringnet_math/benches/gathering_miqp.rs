//! The paper's MIQP (feature `miqp`) on the default scenario's gathering instance at the
//! planner's centre: building the interference weights, and the exact branch and bound.

// `criterion_group!` generates an undocumented `pub fn`.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stringnet_math::assignment::CostMatrix;
use stringnet_math::gathering::{GatheringPlanner, GatheringSettings};
use stringnet_math::miqp::{MiqpInstance, solve_branch_and_bound};
use stringnet_math::time_optimal::rest_to_rest_time_s;

#[path = "support/default_gathering.rs"]
mod default_gathering;

/// Tube radius of the interference lengths: 2 × agent radius 0.5 m + 1 m safety.
const TUBE_RADIUS_M: f64 = 2.0;

fn bench(c: &mut Criterion) {
    let inst = default_gathering::DefaultGathering::new();
    let problem = inst.problem();
    let settings = GatheringSettings::default();
    let plan = GatheringPlanner::new().plan(&problem, &settings).expect("default instance");
    let goals: Vec<_> = inst.slots.iter().map(|&s| plan.centre_m + plan.world_from_body * s).collect();
    let u = settings.planning_margin * problem.defenders_max_accel_mps2;
    let times = CostMatrix::from_fn(20, 20, |j, l| {
        rest_to_rest_time_s(inst.defenders[j].distance(goals[l]), u, problem.drag_coeff)
    })
    .expect("default instance");
    c.bench_function("miqp_build_default_20", |b| {
        b.iter(|| {
            MiqpInstance::from_paths(&inst.defenders, &goals, times.clone(), TUBE_RADIUS_M)
                .expect("default instance")
        })
    });
    let miqp =
        MiqpInstance::from_paths(&inst.defenders, &goals, times, TUBE_RADIUS_M).expect("default instance");
    c.bench_function("miqp_branch_and_bound_default_20", |b| {
        b.iter(|| solve_branch_and_bound(black_box(&miqp), usize::MAX).expect("default instance"))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
