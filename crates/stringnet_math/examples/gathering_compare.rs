//! Bottleneck assignment (the planner's) vs the paper's MIQP (sum of times + pairwise
//! path-interference lengths, solved exactly) on the default scenario's gathering instance, at
//! the centre the planner chooses. Prints latest arrival, total time, interference and runtime.
//!
//! `cargo run --release -p stringnet_math --features miqp --example gathering_compare [-- --milp]`
//! (`--milp` also solves the MILP linearisation with good_lp + microlp; on this instance both exact
//! solvers take about a second, the MILP somewhat less than the branch and bound).

use std::time::Instant;
use stringnet_math::assignment::{CostMatrix, bottleneck_assignment, min_sum_assignment};
use stringnet_math::gathering::{GatheringPlanner, GatheringSettings};
use stringnet_math::miqp::{MiqpInstance, solve_branch_and_bound, solve_milp};
use stringnet_math::time_optimal::rest_to_rest_time_s;

#[path = "../benches/support/default_gathering.rs"]
mod default_gathering;

/// Tube radius of the interference lengths: 2 × agent radius 0.5 m + 1 m safety.
const TUBE_RADIUS_M: f64 = 2.0;

/// Median wall time in ms of `runs` calls of `f`.
fn median_ms(runs: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..runs)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[runs / 2]
}

fn main() {
    let with_milp = std::env::args().any(|a| a == "--milp");
    let inst = default_gathering::DefaultGathering::new();
    let problem = inst.problem();
    let settings = GatheringSettings::default();
    let mut planner = GatheringPlanner::new();
    let plan = planner.plan(&problem, &settings).expect("default plan");
    let plan_ms = median_ms(101, || {
        planner.plan(&problem, &settings).expect("default plan");
    });
    println!(
        "default scenario: rho_sn = {:.2} m, k_pl = {:.4}, plane radius = {:.2} m, r_ac = {:?}",
        inst.rho_sn_m, inst.k_pl, inst.plane_radius_m, inst.attackers_centre
    );
    println!(
        "plan: gamma = {:.2} m in [{:.1}, {:.1}], centre = ({:.2}, {:.2}, {:.2}), |centre| = {:.1} m, T_a = {:.2} s, lead = {:.3} s, feasible = {}, {} candidates, {:.3} ms (median of 101)",
        plan.gamma_m,
        plan.gamma_range_m.0,
        plan.gamma_range_m.1,
        plan.centre_m.x,
        plan.centre_m.y,
        plan.centre_m.z,
        plan.centre_m.length(),
        plan.attackers_arrival_s,
        plan.lead_s,
        plan.feasible,
        plan.candidates_evaluated,
        plan_ms
    );
    let goals: Vec<_> = inst.slots.iter().map(|&s| plan.centre_m + plan.world_from_body * s).collect();
    let u = settings.planning_margin * problem.defenders_max_accel_mps2;
    let times = CostMatrix::from_fn(20, 20, |j, l| {
        rest_to_rest_time_s(inst.defenders[j].distance(goals[l]), u, problem.drag_coeff)
    })
    .expect("times");
    let build_start = Instant::now();
    let miqp = MiqpInstance::from_paths(&inst.defenders, &goals, times.clone(), TUBE_RADIUS_M).expect("miqp");
    let build_ms = build_start.elapsed().as_secs_f64() * 1e3;
    println!(
        "MIQP instance: tube radius {TUBE_RADIUS_M} m, {} interfering pairs of choices, built in {build_ms:.2} ms",
        miqp.interfering_pairs()
    );
    let row = |name: &str, slot_of: &[usize], ms: f64, extra: &str| {
        let (total, latest, inter) = miqp.evaluate(slot_of);
        println!(
            "{name:<28} latest {latest:8.3} s  total {total:9.3} s  interference {inter:8.3} m  MIQP objective {:9.3}  {ms:9.3} ms  {extra}",
            total + inter
        );
    };
    let bn = bottleneck_assignment(&times).expect("bottleneck");
    let bn_ms = median_ms(101, || {
        bottleneck_assignment(&times).expect("bottleneck");
    });
    row("bottleneck (planner)", &bn.slot_of, bn_ms, "");
    let ms = min_sum_assignment(&times).expect("min-sum");
    let ms_ms = median_ms(101, || {
        min_sum_assignment(&times).expect("min-sum");
    });
    row("min-sum (MIQP with L = 0)", &ms.slot_of, ms_ms, "");
    let bb = solve_branch_and_bound(&miqp, usize::MAX).expect("branch and bound");
    let bb_ms = median_ms(11, || {
        solve_branch_and_bound(&miqp, usize::MAX).expect("branch and bound");
    });
    row(
        "MIQP exact (branch & bound)",
        &bb.slot_of,
        bb_ms,
        &format!("{} nodes, proven optimal = {}", bb.nodes, bb.proven_optimal),
    );
    if with_milp {
        let s = Instant::now();
        match solve_milp(&miqp) {
            Ok(sol) => row(
                "MIQP exact (MILP, microlp)",
                &sol.slot_of,
                s.elapsed().as_secs_f64() * 1e3,
                &format!("objective gap to B&B {:.2e}", sol.objective - bb.objective),
            ),
            Err(e) => println!("MILP failed: {e}"),
        }
    }
}
