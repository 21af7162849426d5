//! The one world that holds every piece of mutable simulation state (rapier's `PhysicsWorld`
//! habit): agents and their inputs, the teams (each with its phase, net and Condition 1 flags),
//! the clock, the sensor's random stream, the last swarm estimate and the run's metrics. Scratch
//! buffers live in the mission's pipeline, not here; serialising a `World` is a snapshot.

use crate::agent::AgentState;
use crate::defence::DefenceState;
use crate::outcome::{AttackerFate, Fate};
use crate::perception::{Perception, SwarmEstimate};
use crate::team::Team;
use serde::{Deserialize, Serialize};
use stringnet_math::Vec3;
use stringnet_math::mesh::NetTopology;

/// Which net, if any, the defenders have attached.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NetState {
    /// No net yet (gathering).
    None,
    /// The open net of the plane / hemisphere (seeking, enclosing).
    Open,
    /// The closed spherical net (herding).
    Closed,
}

/// The attached net: its state and topology by defender id.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AttachedNet {
    /// none, open or closed.
    pub state: NetState,
    /// Edges and faces by defender id (empty for `NetState::None`).
    pub topology: NetTopology,
}

/// Running extremes and counters of a run (what `summary.json` reports).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Smallest distance [m] of any attacker from the centre of `P`, minus ρ_p (distance to `P`'s surface).
    pub min_attacker_gap_to_p_m: f64,
    /// Longest attached edge [m] seen.
    pub max_attached_edge_m: f64,
    /// Smallest distance [m] between two defenders' centres seen.
    pub min_defender_separation_m: f64,
    /// Contact episodes (onsets) between an attacker and an attached net.
    pub net_contacts: u64,
    /// Attacker–net contacts resolved, counted per step.
    pub net_contact_steps: u64,
    /// Warning events raised.
    pub warnings: u64,
    /// Largest defender input norm [m/s²] commanded.
    pub max_defender_input_mps2: f64,
    /// Largest attacker input norm [m/s²] commanded.
    pub max_attacker_input_mps2: f64,
    /// Largest defender speed [m/s].
    pub max_defender_speed_mps: f64,
    /// Largest attacker speed [m/s].
    pub max_attacker_speed_mps: f64,
    /// Condition 1 violations started (an edge longer than R̄_sb while attached).
    pub edge_violations: u64,
}

impl Default for Metrics {
    fn default() -> Self {
        Self {
            min_attacker_gap_to_p_m: f64::INFINITY,
            max_attached_edge_m: 0.0,
            min_defender_separation_m: f64::INFINITY,
            net_contacts: 0,
            net_contact_steps: 0,
            warnings: 0,
            max_defender_input_mps2: 0.0,
            max_attacker_input_mps2: 0.0,
            max_defender_speed_mps: 0.0,
            max_attacker_speed_mps: 0.0,
            edge_violations: 0,
        }
    }
}

/// All mutable state of a run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct World {
    /// Simulated time [s].
    pub t_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// Defenders' states [world], indexed by defender id.
    pub defenders: Vec<AgentState>,
    /// Attackers' states [world], indexed by attacker id (0 is the leader).
    pub attackers: Vec<AgentState>,
    /// Last commanded defender inputs [m/s²; world].
    pub defender_inputs_mps2: Vec<Vec3>,
    /// Last commanded attacker inputs [m/s²; world].
    pub attacker_inputs_mps2: Vec<Vec3>,
    /// The teams, each with its cluster, phase, net and attackers (a disbanded team keeps its
    /// place, empty and done, so that a team's id is its index).
    pub teams: Vec<Team>,
    /// The closed loop's memory: clusters, lost defenders, the last allocation.
    pub defence: DefenceState,
    /// The defenders' sensor (zone, noise and its random stream).
    pub perception: Perception,
    /// Whether the defenders have sensed the swarm yet (they hold at rest until they do).
    pub swarm_sensed: bool,
    /// The defenders' last estimate of the swarm (`P`'s centre, at rest, before it is sensed).
    pub estimate: SwarmEstimate,
    /// Whether no gathering centre gave the lead ΔT_g.
    pub gathering_infeasible: bool,
    /// Every attacker's fate so far, by attacker id.
    pub fates: Vec<AttackerFate>,
    /// Running metrics.
    pub metrics: Metrics,
    /// How the run ended, once it has.
    #[serde(default)]
    pub outcome: Option<crate::outcome::Outcome>,
}

impl World {
    /// The free attackers (ids, ascending) now outside the defenders' sensing zone: held off out of
    /// sight, where no team can see them to close a net on them (the paper's zone `Z_d`, §II). An
    /// attacker whose position is not finite is in none.
    pub fn free_out_of_sight(&self) -> Vec<usize> {
        let zone = self.perception.zone();
        self.attackers
            .iter()
            .zip(&self.fates)
            .enumerate()
            .filter(|(_, (a, f))| {
                f.fate == Fate::Free && a.position_m.is_finite() && !zone.contains(a.position_m)
            })
            .map(|(i, _)| i)
            .collect()
    }

    /// The free attackers (ids, ascending) that a herding team's closed net holds: caught and on
    /// their way to `S` (or held by a net guarding `P`), not yet herded. The other free ones are
    /// outside every closed net.
    pub fn free_in_closed_net(&self) -> Vec<usize> {
        let mut held: Vec<usize> = self
            .teams
            .iter()
            .filter(|t| !t.members.is_empty() && t.net.state == NetState::Closed)
            .flat_map(|t| t.enclosed.iter().copied())
            .filter(|&i| self.fates[i].fate == Fate::Free)
            .collect();
        held.sort_unstable();
        held
    }

    /// The free attackers (ids, ascending) in sight and in no closed net whose cluster no team
    /// takes: no team was formed for it, most often because the defenders left over were too few
    /// for Algorithm 1's minimum, else because it appeared after the last re-allocation
    /// (`docs/paper_map.md`, "Outputs"). A team still on its way to its cluster takes it.
    pub fn free_untaken(&self) -> Vec<usize> {
        let in_closed_net = self.free_in_closed_net();
        let out_of_sight = self.free_out_of_sight();
        let mut untaken: Vec<usize> = self
            .defence
            .clusters
            .iter()
            .filter(|c| !self.teams.iter().any(|t| !t.members.is_empty() && t.cluster == Some(c.id)))
            .flat_map(|c| c.members.iter().copied())
            .filter(|&i| {
                self.fates.get(i).is_some_and(|f| f.fate == Fate::Free)
                    && in_closed_net.binary_search(&i).is_err()
                    && out_of_sight.binary_search(&i).is_err()
            })
            .collect();
        // Clusters are disjoint: sorting is all the list needs.
        untaken.sort_unstable();
        untaken
    }
}
