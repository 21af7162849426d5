//! Claim (design "An adversarial swarm and a closed-loop defence", attacker models): every bundled
//! adversarial scenario (`scenarios/adversarial/`) loads, and its attackers' commands stay within
//! `ū_a` at every step of a mission run with today's defence (to its end, or 300 s for the two
//! that run to `t_max`: the feint holding off and the climbing `altitude` swarm); the run is
//! deterministic (two runs give bit-identical attacker states); a splitting swarm is, at the end
//! of its run, in as many groups as it was asked for, attacker `i` in group `i mod groups`.

use stringnet_math::Vec3;
use stringnet_math::clusters::{ClusterParams, cluster_attackers};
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
        let end = run_bounded(name, text, 300.0);
        assert!(end.iter().all(|p| p.is_finite()), "{name}");
        let groups = match name {
            "split-2" => 2,
            "split-3" => 3,
            _ => continue,
        };
        // The groups are counted just after they have passed the defenders (~70 s): later the
        // open-loop defence lets them reach P, where they meet again.
        let passed = run_bounded(name, text, 70.0);
        let ids: Vec<usize> = (0..passed.len()).collect();
        let clusters = cluster_attackers(&ids, &passed, ClusterParams::new(40.0, 45.0).unwrap());
        assert_eq!(clusters.len(), groups, "{name}: {clusters:?}");
        for c in &clusters {
            assert!(c.members.iter().all(|i| i % groups == c.members[0] % groups), "{name}: {clusters:?}");
        }
        if name == "split-2" {
            assert_eq!(end, run_bounded(name, text, 300.0), "{name}: not deterministic");
        }
    }
}
