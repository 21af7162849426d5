//! Gathering planner benchmarks: the whole plan for the default scenario's 20 defenders (centre
//! search with assignments) and one 20 × 20 bottleneck assignment.

// `criterion_group!` generates an undocumented `pub fn`.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stringnet_math::assignment::{AssignmentWorkspace, CostMatrix};
use stringnet_math::gathering::{GatheringPlanner, GatheringProblem, GatheringSettings};

#[path = "support/default_gathering.rs"]
mod default_gathering;

fn bench(c: &mut Criterion) {
    let inst = default_gathering::DefaultGathering::new();
    let problem: GatheringProblem<'_> = inst.problem();
    let settings = GatheringSettings::default();
    let mut planner = GatheringPlanner::new();
    c.bench_function("gathering_plan_default_20", |b| {
        b.iter(|| planner.plan(black_box(&problem), &settings).expect("default instance"))
    });
    let plan = planner.plan(&problem, &settings).expect("default instance");
    let cost = CostMatrix::from_fn(20, 20, |j, l| {
        inst.defenders[j].distance(plan.centre_m + plan.world_from_body * inst.slots[l])
    })
    .expect("default instance");
    let mut ws = AssignmentWorkspace::new();
    c.bench_function("bottleneck_assignment_20x20", |b| {
        b.iter(|| ws.bottleneck(black_box(&cost)).expect("default instance"))
    });
    c.bench_function("min_sum_assignment_20x20", |b| {
        b.iter(|| ws.min_sum(black_box(&cost)).expect("default instance"))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
