//! How a run ends, and what became of every attacker, computed in one place from the snapshot
//! after a step (`docs/paper_map.md`, "Outcomes and fates").
//!
//! An attacker's fate is `herded` once it is inside `S` while a team that enclosed it at closure
//! herds it, `breached` once it enters `P`, and `free` otherwise. The outcome is about every
//! attacker: `herded` when all are herded, `breached` at once when one enters `P`, `timeout` at
//! `t_max`, `non_finite` when any state stops being finite. A free attacker does not end the run.

use crate::agent::AgentState;
use crate::derived::Derived;
use crate::phases::Phase;
use crate::scenario::Scenario;
use crate::team::TeamId;
use crate::world::World;
use serde::{Deserialize, Serialize};

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Every attacker's fate is `herded`.
    Herded,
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
            Outcome::Breached => "breached",
            Outcome::Timeout => "timeout",
            Outcome::NonFinite => "non_finite",
        }
    }
}

/// What became of one attacker.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Fate {
    /// Inside `S` inside a closed net.
    Herded,
    /// Entered `P`.
    Breached,
    /// Neither (yet).
    Free,
}

impl Fate {
    /// The fate as written in `summary.json`.
    pub fn as_str(self) -> &'static str {
        match self {
            Fate::Herded => "herded",
            Fate::Breached => "breached",
            Fate::Free => "free",
        }
    }
}

/// One attacker's fate, when it was decided and by which team (`summary.json` `attackers`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AttackerFate {
    /// Attacker id.
    pub id: usize,
    /// Its fate.
    pub fate: Fate,
    /// When the fate was decided [s] (`null` while free).
    pub t_s: Option<f64>,
    /// The team whose net holds it (`null` when no net does).
    pub team: Option<TeamId>,
}

impl AttackerFate {
    /// A free attacker.
    pub fn free(id: usize) -> AttackerFate {
        AttackerFate { id, fate: Fate::Free, t_s: None, team: None }
    }
}

/// Decides the fates of the free attackers from the snapshot at the end of a step: `breached`
/// inside `P`; `herded` inside `S` while a herding team holds it.
pub fn update_fates(world: &mut World, scenario: &Scenario, derived: &Derived) {
    let cfg = &scenario.config;
    let (rho_p, rho_s) = (cfg.protected_area.radius_m, cfg.safe_area.radius_m);
    let t_s = world.t_s;
    for (i, (a, f)) in world.attackers.iter().zip(&mut world.fates).enumerate() {
        if f.fate != Fate::Free {
            continue;
        }
        let holder = world
            .teams
            .iter()
            .find(|t| t.enclosed.contains(&i) && matches!(t.phase, Phase::Herding(_)))
            .map(|t| t.id);
        if a.position_m.distance(derived.protected_centre_m) <= rho_p {
            *f = AttackerFate { id: i, fate: Fate::Breached, t_s: Some(t_s), team: holder };
        } else if let Some(team) = holder
            && a.position_m.distance(derived.safe_centre_m) < rho_s
        {
            *f = AttackerFate { id: i, fate: Fate::Herded, t_s: Some(t_s), team: Some(team) };
        }
    }
}

/// The termination reason, if the run ends after this step (fates already updated).
pub fn termination(world: &World, scenario: &Scenario) -> Option<Outcome> {
    let w = world;
    if !w.defenders.iter().chain(&w.attackers).all(AgentState::is_finite) {
        return Some(Outcome::NonFinite);
    }
    if w.fates.iter().any(|f| f.fate == Fate::Breached) {
        return Some(Outcome::Breached);
    }
    if w.fates.iter().all(|f| f.fate == Fate::Herded) {
        return Some(Outcome::Herded);
    }
    let time = &scenario.config.time;
    (w.t_s >= time.t_max_s - 0.5 * time.dt_s).then_some(Outcome::Timeout)
}
