//! One control + integration step for 20 defenders (throughput in agent-steps):
//! - `bare`: finite-time tracker + RK4 per defender, each tracking a moving reference;
//! - `avoidance`: the same plus defender–defender avoidance against all 19 others, with the
//!   defenders on a 5 × 4 grid at 5 m spacing so that most pairs are inside the 15 m blending
//!   range (a worst case: in formation no pair is in range);
//! - `pd`: the enclosing PD + RK4.

// `criterion_group!` generates an undocumented `pub fn`.
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use stringnet_math::Vec3;
use stringnet_math::avoidance::{AvoidanceParams, avoidance_accel_against_all};
use stringnet_math::dynamics::{AgentLimits, TimeStep};
use stringnet_sim::agent::AgentState;
use stringnet_sim::tracking::{EnclosingPd, FiniteTimeTracker, Reference};

const N: usize = 20;

fn grid(spacing_m: f64) -> Vec<AgentState> {
    (0..N)
        .map(|k| {
            let (i, j) = ((k % 5) as f64, (k / 5) as f64);
            AgentState::at_rest(Vec3::new(spacing_m * i, spacing_m * j, 20.0))
        })
        .collect()
}

fn reference(start: Vec3, t: f64) -> Reference {
    let v = Vec3::new(6.0, 2.0, -1.0);
    Reference {
        position_m: start + Vec3::new(1.0, -0.5, 0.3) + t * v,
        velocity_mps: v,
        accel_mps2: Vec3::ZERO,
    }
}

fn bench(c: &mut Criterion) {
    let limits = AgentLimits::new(21.0, 0.2).expect("limits");
    let dt = TimeStep::new(0.01).expect("dt");
    let tracker = FiniteTimeTracker::spec_default(&limits).expect("tracker");
    let pd = EnclosingPd::spec_default(&limits).expect("pd");
    let avoid = AvoidanceParams::defender_default();
    let mut group = c.benchmark_group("controller_step_20_defenders");
    group.throughput(Throughput::Elements(N as u64));

    let starts: Vec<Vec3> = grid(5.0).iter().map(|a| a.position_m).collect();

    group.bench_function("bare", |b| {
        let mut agents = grid(5.0);
        let mut t = 0.0;
        b.iter(|| {
            for (a, s) in agents.iter_mut().zip(&starts) {
                let u = tracker.command(a.position_m, a.velocity_mps, &reference(*s, t), Vec3::ZERO);
                a.step(u, &limits, dt);
            }
            t += dt.dt_s();
            black_box(&agents);
        });
    });

    group.bench_function("avoidance", |b| {
        let mut agents = grid(5.0);
        let mut pos = vec![Vec3::ZERO; N];
        let mut vel = vec![Vec3::ZERO; N];
        let mut t = 0.0;
        b.iter(|| {
            for (k, a) in agents.iter().enumerate() {
                pos[k] = a.position_m;
                vel[k] = a.velocity_mps;
            }
            for (k, (a, s)) in agents.iter_mut().zip(&starts).enumerate() {
                let col = avoidance_accel_against_all(k, &pos, &vel, &avoid);
                let u = tracker.command(pos[k], vel[k], &reference(*s, t), col);
                a.step(u, &limits, dt);
            }
            t += dt.dt_s();
            black_box(&agents);
        });
    });

    group.bench_function("pd", |b| {
        let mut agents = grid(5.0);
        let mut t = 0.0;
        b.iter(|| {
            for (a, s) in agents.iter_mut().zip(&starts) {
                let u = pd.command(a.position_m, a.velocity_mps, &reference(*s, t), Vec3::ZERO);
                a.step(u, &limits, dt);
            }
            t += dt.dt_s();
            black_box(&agents);
        });
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
