//! The default scenario end to end with recording off (issue: ≥ 1000× real time on one core),
//! and one step of each phase to show where the time goes.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::{Duration, Instant};
use stringnet_sim::mission::Mission;
use stringnet_sim::phases::PhaseName;
use stringnet_sim::scenario::{Scenario, load_scenario};

fn default_scenario() -> Scenario {
    Scenario::default_embedded().expect("the embedded default scenario is valid")
}

fn whole_run(c: &mut Criterion) {
    let mut g = c.benchmark_group("mission");
    g.sample_size(10);
    for name in ["default", "straight-to-goal"] {
        let scenario = load_scenario(name).expect("bundled scenario");
        g.bench_function(format!("{name}_run_no_recording"), |b| {
            b.iter(|| {
                let mut m = Mission::new(scenario.clone()).expect("mission");
                black_box(m.run(|_, _| {}))
            })
        });
    }
    g.bench_function("setup_and_gathering_plan", |b| {
        b.iter(|| black_box(Mission::new(default_scenario()).expect("mission")))
    });
    g.finish();
}

/// Benchmarks 100 steps from the start of each phase of the default scenario (the run up to the
/// phase is not timed).
fn steps_per_phase(c: &mut Criterion) {
    let mut g = c.benchmark_group("mission_100_steps");
    g.sample_size(10);
    for phase in [PhaseName::Gathering, PhaseName::Seeking, PhaseName::Enclosing, PhaseName::Herding] {
        g.bench_function(phase.as_str(), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let mut m = Mission::new(default_scenario()).expect("mission");
                    while m.phase_name() < phase {
                        m.step();
                    }
                    let start = Instant::now();
                    for _ in 0..100 {
                        black_box(m.step());
                    }
                    total += start.elapsed();
                }
                total
            })
        });
    }
    g.finish();
}

criterion_group!(benches, whole_run, steps_per_phase);
criterion_main!(benches);
