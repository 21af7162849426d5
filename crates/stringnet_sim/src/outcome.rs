//! How a run ends, computed in one place from the snapshot after a step (`docs/paper_map.md`,
//! "Outcomes and fates").

use crate::agent::AgentState;
use crate::derived::Derived;
use crate::phases::Phase;
use crate::scenario::Scenario;
use crate::world::World;

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Every attacker was enclosed at closure and every one is inside `S`.
    Herded,
    /// The enclosed attackers are inside `S`, but some attacker was outside the net at closure.
    NotAllEnclosed,
    /// An attacker entered `P`.
    Breached,
    /// `t_max` was reached.
    Timeout,
    /// Some state stopped being finite.
    NonFinite,
}

impl Outcome {
    /// The outcome as written in `summary.json`.
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Herded => "herded",
            Outcome::NotAllEnclosed => "not_all_enclosed",
            Outcome::Breached => "breached",
            Outcome::Timeout => "timeout",
            Outcome::NonFinite => "non_finite",
        }
    }
}

/// The termination reason, if the run ends after this step.
pub fn termination(world: &World, scenario: &Scenario, derived: &Derived) -> Option<Outcome> {
    let w = world;
    if !w.defenders.iter().chain(&w.attackers).all(AgentState::is_finite) {
        return Some(Outcome::NonFinite);
    }
    let cfg = &scenario.config;
    let rho_p = cfg.protected_area.radius_m;
    if w.attackers.iter().any(|a| a.position_m.distance(derived.protected_centre_m) <= rho_p) {
        return Some(Outcome::Breached);
    }
    for team in &w.teams {
        if let Phase::Herding(_) = team.phase {
            let (s, rho_s) = (derived.safe_centre_m, cfg.safe_area.radius_m);
            let enclosed = w.attackers.iter().zip(&team.enclosed_at_closure).filter(|(_, inside)| **inside);
            let mut any = false;
            let all_in_s = enclosed.inspect(|_| any = true).all(|(a, _)| a.position_m.distance(s) < rho_s);
            if any && all_in_s {
                let all_enclosed = team.enclosed_at_closure.iter().all(|e| *e);
                return Some(if all_enclosed { Outcome::Herded } else { Outcome::NotAllEnclosed });
            }
            if !any {
                return Some(Outcome::NotAllEnclosed);
            }
        }
    }
    (w.t_s >= cfg.time.t_max_s - 0.5 * cfg.time.dt_s).then_some(Outcome::Timeout)
}
