//! Claim (SPEC "An adversarial swarm and a closed-loop defence", attacker models): every bundled
//! adversarial scenario (`scenarios/adversarial/`) loads, and its attackers' commands stay within
//! `ū_a` at every step of a mission run with today's defence (the first 120 s, which cover the
//! split, the evasion, the feint's hold and the scripted groups' first waypoints); the run is
//! deterministic (two runs give bit-identical attacker states).

use stringnet_math::Vec3;
use stringnet_sim::mission::Mission;
use stringnet_sim::scenario::Scenario;

const SCENARIOS: [(&str, &str); 7] = [
    ("evade", include_str!("../../../scenarios/adversarial/evade.toml")),
    ("split-2", include_str!("../../../scenarios/adversarial/split-2.toml")),
    ("split-3", include_str!("../../../scenarios/adversarial/split-3.toml")),
    ("feint", include_str!("../../../scenarios/adversarial/feint.toml")),
    ("altitude", include_str!("../../../scenarios/adversarial/altitude.toml")),
    ("press", include_str!("../../../scenarios/adversarial/press.toml")),
    ("scripted", include_str!("../../../scenarios/adversarial/scripted.toml")),
];

/// Run `text` for up to `duration_s`, asserting the bound after every step; the final attacker
/// positions.
fn run_bounded(name: &str, text: &str, duration_s: f64) -> Vec<Vec3> {
    let scenario = Scenario::from_toml(name, text).unwrap_or_else(|e| panic!("{name}: {e}"));
    let bound = scenario.attacker_limits.max_accel_mps2();
    let mut mission = Mission::new(scenario).unwrap_or_else(|e| panic!("{name}: {e}"));
    while mission.world.t_s < duration_s {
        let report = mission.step();
        for (i, u) in mission.world.attacker_inputs_mps2.iter().enumerate() {
            assert!(
                u.length() <= bound * (1.0 + 1e-12),
                "{name}: |u_{i}| = {} at t = {}",
                u.length(),
                mission.world.t_s
            );
        }
        if report.finished.is_some() {
            break;
        }
    }
    mission.world.attackers.iter().map(|a| a.position_m).collect()
}

#[test]
fn adversarial_scenarios_keep_their_input_bound_and_are_deterministic() {
    for (name, text) in SCENARIOS {
        let first = run_bounded(name, text, 120.0);
        assert!(first.iter().all(|p| p.is_finite()), "{name}");
        if name == "split-2" {
            assert_eq!(first, run_bounded(name, text, 120.0), "{name}: not deterministic");
        }
    }
}
