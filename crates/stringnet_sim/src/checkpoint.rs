//! A run's checkpoint: the resolved scenario, the whole [`World`], and the two pieces of memory
//! that live with their algorithms (the attacker policy's and each contact resolver's history).
//! Resuming rebuilds everything derived from the scenario and continues bit for bit: the same
//! steps give the same bytes as an uninterrupted run (`docs/paper_map.md`, "Checkpoints").

use crate::derived::Derived;
use crate::mission::{Mission, MissionError};
use crate::scenario::ScenarioConfig;
use crate::world::World;
use serde::{Deserialize, Serialize};

/// Everything a mission needs to continue exactly where it was.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Checkpoint {
    /// The fully resolved scenario, with the TOML's own key names.
    pub scenario: ScenarioConfig,
    /// All evolving state.
    pub world: World,
    /// The attacker policy's memory ([`crate::attackers::AttackerPolicy::memory`]).
    pub attacker_memory: serde_json::Value,
    /// Each team's contact resolver history (steps since each attacker's last contact).
    pub contact_history: Vec<Vec<u32>>,
}

impl Mission {
    /// The mission's checkpoint now.
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            scenario: self.scenario.config.clone(),
            world: self.world.clone(),
            attacker_memory: self.policy_memory(),
            contact_history: self.contact_histories(),
        }
    }

    /// The mission that continues `checkpoint`: the scenario is validated again and everything
    /// derived from it is rebuilt; the world and the memories are taken as they are.
    pub fn resume(checkpoint: Checkpoint) -> Result<Mission, MissionError> {
        let scenario = checkpoint.scenario.validate()?;
        let derived = Derived::from_scenario(&scenario)?;
        let mut mission = Mission::with_world(scenario, derived, checkpoint.world)?;
        mission.restore_memories(&checkpoint.attacker_memory, checkpoint.contact_history)?;
        Ok(mission)
    }
}
