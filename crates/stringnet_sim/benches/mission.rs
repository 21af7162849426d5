//! The default scenario end to end with recording off (`docs/performance.md`: ≥ 3000× real time
//! on one core), side by side with the bare loop (the same 26 agents and 18 065 steps of the
//! damped double integrator under a PD law, `stringnet_sim::agent::bare_pd_loop`); the first 30 s
//! of `large-200v100` (300 agents); and one step of each phase to show where the time goes.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::{Duration, Instant};
use stringnet_math::Vec3;
use stringnet_math::dynamics::TimeStep;
use stringnet_sim::agent::{AgentState, bare_pd_loop};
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
    // Issue 10: a splitting swarm on the default geometry against the closed-loop defence (target
    // ≥ 500× real time without recording; it is herded at about 293 s).
    let split =
        load_scenario(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/adversarial/split-2.toml"))
            .expect("adversarial scenario");
    g.bench_function("split-2_run_no_recording", |b| {
        b.iter(|| {
            let mut m = Mission::new(split.clone()).expect("mission");
            black_box(m.run(|_, _| {}))
        })
    });
    // The anchor: as many agents and steps as the default run (20 defenders + 6 attackers,
    // 18 065 steps to herded).
    let default = load_scenario("default").expect("bundled scenario");
    let agents = default.n_defenders() + default.n_attackers();
    let limits = default.defender_limits;
    let dt = TimeStep::new(default.config.time.dt_s).expect("valid step");
    g.bench_function("bare_loop", |b| {
        b.iter(|| {
            let mut states: Vec<AgentState> =
                (0..agents).map(|k| AgentState::at_rest(Vec3::new(400.0, 10.0 * k as f64, 0.0))).collect();
            bare_pd_loop(&mut states, &vec![Vec3::ZERO; agents], &limits, dt, 18_065);
            black_box(states)
        })
    });
    g.bench_function("setup_and_gathering_plan", |b| {
        b.iter(|| black_box(Mission::new(default_scenario()).expect("mission")))
    });
    g.finish();
}

/// The first 30 s simulated of `large-200v100` (200 defenders, 100 attackers: gathering and the
/// start of seeking), with setup, recording off.
fn large_run(c: &mut Criterion) {
    let mut g = c.benchmark_group("mission_large");
    g.sample_size(10);
    let scenario = load_scenario("large-200v100").expect("bundled scenario");
    g.bench_function("large-200v100_first_30s_no_recording", |b| {
        b.iter(|| {
            let mut m = Mission::new(scenario.clone()).expect("mission");
            while m.world.t_s < 30.0 && m.step().finished.is_none() {}
            black_box(m.world.steps)
        })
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

criterion_group!(benches, whole_run, large_run, steps_per_phase);
criterion_main!(benches);
