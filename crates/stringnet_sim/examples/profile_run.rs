//! A run without recording, for profilers (`docs/performance.md`): callgrind counts the
//! instructions of exactly this, repeatably on a shared machine.
//!
//! `profile_run <scenario> [t_max_s]`: the bundled scenario (or TOML path) stepped until it
//! finishes or its clock reaches `t_max_s`; `profile_run --bare <agents> <steps>`: the bare loop
//! (`stringnet_sim::agent::bare_pd_loop`). Prints `agent_steps=<n>` (agents × steps) on stdout.

use std::process::ExitCode;
use stringnet_math::Vec3;
use stringnet_math::dynamics::{AgentLimits, TimeStep};
use stringnet_sim::agent::{AgentState, bare_pd_loop};
use stringnet_sim::mission::Mission;
use stringnet_sim::scenario::load_scenario;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("profile_run: {e}");
            ExitCode::from(2)
        }
    }
}

fn number<T: std::str::FromStr>(args: &[String], k: usize, what: &str) -> Result<Option<T>, String> {
    args.get(k).map(|s| s.parse::<T>().map_err(|_| format!("{what}: not a number: {s}"))).transpose()
}

fn run(args: &[String]) -> Result<String, String> {
    if args.first().map(String::as_str) == Some("--bare") {
        let n: usize = number(args, 1, "agents")?.unwrap_or(26);
        let steps: usize = number(args, 2, "steps")?.unwrap_or(18_065);
        let limits = AgentLimits::new(21.0, 0.2).map_err(|e| e.to_string())?;
        let dt = TimeStep::new(0.01).map_err(|e| e.to_string())?;
        let mut agents: Vec<AgentState> =
            (0..n).map(|k| AgentState::at_rest(Vec3::new(400.0, 10.0 * k as f64, 0.0))).collect();
        let goals = vec![Vec3::ZERO; n];
        bare_pd_loop(&mut agents, &goals, &limits, dt, steps);
        let spread = agents.iter().map(|a| a.position_m.length()).fold(0.0, f64::max);
        return Ok(format!(
            "bare agents={n} steps={steps} agent_steps={} farthest_m={spread:.3e}",
            n * steps
        ));
    }
    let name = args.first().map_or("default", String::as_str);
    let t_max_s: f64 = number(args, 1, "t_max_s")?.unwrap_or(f64::INFINITY);
    let scenario = load_scenario(name).map_err(|e| e.to_string())?;
    let agents = scenario.n_defenders() + scenario.n_attackers();
    let mut mission = Mission::new(scenario).map_err(|e| e.to_string())?;
    let mut outcome = None;
    while outcome.is_none() && mission.world.t_s < t_max_s {
        outcome = mission.step().finished;
    }
    let steps = mission.world.steps;
    Ok(format!(
        "{name} agents={agents} steps={steps} agent_steps={} t_s={} outcome={outcome:?}",
        agents as u64 * steps,
        mission.world.t_s
    ))
}
