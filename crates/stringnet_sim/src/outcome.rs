//! How a run ends, and what became of every attacker, computed in one place from the snapshot
//! after a step (`docs/paper_map.md`, "Outcomes and fates").
//!
//! An attacker's fate is `herded` while it is inside `S` and a team that enclosed it at closure
//! herds it (it is `free` again, with a `released` event, if it leaves `S` or its net: a fate says
//! where the attacker is when the run ends), `breached` once it enters `P`, and `free` otherwise.
//! The outcome is about every attacker: `herded` when all are herded, `breached` at once when one enters `P`, `timeout` at
//! `t_max`, `non_finite` when any state stops being finite. A free attacker does not end the run.

use crate::agent::AgentState;
use crate::derived::Derived;
use crate::mission::Event;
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

/// Why an attacker's net no longer holds it (`released` events).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReleaseReason {
    /// It got out of its closed net through the hole a lost defender left.
    EscapedNet,
    /// Herded, then out of `S` (its net still holds it: a net larger than `S`).
    LeftSafeArea,
}

/// Decides the fates from the snapshot at the end of a step: `breached` inside `P` (final);
/// `herded` inside `S` while a herding team holds it; a herded attacker no longer inside `S` or
/// held goes back to `free`, with a `released` event (`left_safe_area`; an escape from its net is
/// released where the net is checked, `Mission::release_escaped`).
pub fn update_fates(world: &mut World, scenario: &Scenario, derived: &Derived, events: &mut Vec<Event>) {
    let cfg = &scenario.config;
    let (rho_p, rho_s) = (cfg.protected_area.radius_m, cfg.safe_area.radius_m);
    let t_s = world.t_s;
    for (i, (a, f)) in world.attackers.iter().zip(&mut world.fates).enumerate() {
        if f.fate == Fate::Breached {
            continue;
        }
        let holder = world
            .teams
            .iter()
            .find(|t| t.enclosed.contains(&i) && matches!(t.phase, Phase::Herding(_)))
            .map(|t| t.id);
        let in_s = a.position_m.distance(derived.safe_centre_m) < rho_s;
        if a.position_m.distance(derived.protected_centre_m) <= rho_p {
            *f = AttackerFate { id: i, fate: Fate::Breached, t_s: Some(t_s), team: holder };
        } else if let Some(team) = holder
            && in_s
        {
            if f.fate != Fate::Herded {
                *f = AttackerFate { id: i, fate: Fate::Herded, t_s: Some(t_s), team: Some(team) };
            }
        } else if f.fate == Fate::Herded {
            // Still held, so out of `S`; an escape from the net was released where it was checked.
            if let Some(team) = holder {
                events.push(Event::Released { t_s, team, attacker: i, reason: ReleaseReason::LeftSafeArea });
            }
            *f = AttackerFate::free(i);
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
