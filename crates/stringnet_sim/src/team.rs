//! A team: the defenders that form one StringNet, run the four phases together on one cluster of
//! attackers and enclose it; each team has its own design, phase, net, attackers and the reserves
//! it keeps (`docs/paper_map.md`, "Teams", "Closed-loop defence").

use crate::agent::AgentState;
use crate::mission::Event;
use crate::perception::SwarmEstimate;
use crate::phases::stall::StallMonitor;
use crate::phases::{CentreState, Phase, PhaseName};
use crate::team_geometry::TeamDesign;
use crate::world::{AttachedNet, NetState};
use serde::{Deserialize, Serialize};
use stringnet_math::Vec3;
use stringnet_math::clusters::ClusterId;
use stringnet_math::formation::Formations;
use stringnet_math::gathering::GatheringPlan;
use stringnet_math::geometry::point_inside_closed_net;
use stringnet_math::mesh::NetTopology;

/// A team's id (its index in `World::teams`; a disbanded team keeps its place, empty and done).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct TeamId(pub usize);

/// Entry times [s] of each phase (`null` for a phase never entered).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PhaseTimes {
    /// Gathering (0).
    pub gathering: Option<f64>,
    /// Seeking.
    pub seeking: Option<f64>,
    /// Enclosing.
    pub enclosing: Option<f64>,
    /// The closed net attached.
    pub closed: Option<f64>,
    /// Herding.
    pub herding: Option<f64>,
    /// The run ended.
    pub done: Option<f64>,
}

impl PhaseTimes {
    /// Records the first entry into `phase` at `t_s` (a later entry keeps the first).
    pub fn enter(&mut self, phase: PhaseName, t_s: f64) {
        let slot = match phase {
            PhaseName::Gathering => &mut self.gathering,
            PhaseName::Seeking => &mut self.seeking,
            PhaseName::Enclosing => &mut self.enclosing,
            PhaseName::Herding => &mut self.herding,
            PhaseName::Done => &mut self.done,
        };
        slot.get_or_insert(t_s);
    }

    /// The earliest entry of each phase over `times` (what `summary.json` reports at the top).
    pub fn first_of<'a>(times: impl IntoIterator<Item = &'a PhaseTimes>) -> PhaseTimes {
        let min = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(x), Some(y)) => Some(x.min(y)),
            (x, None) => x,
            (None, y) => y,
        };
        times.into_iter().fold(PhaseTimes::default(), |acc, t| PhaseTimes {
            gathering: min(acc.gathering, t.gathering),
            seeking: min(acc.seeking, t.seeking),
            enclosing: min(acc.enclosing, t.enclosing),
            closed: min(acc.closed, t.closed),
            herding: min(acc.herding, t.herding),
            done: min(acc.done, t.done),
        })
    }
}

/// One team of defenders and its net.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Team {
    /// The team's id.
    pub id: TeamId,
    /// Defender ids of the net's members; member `k` holds slot `slot_of_member[k]`.
    pub members: Vec<usize>,
    /// Slot index of each member (the gathering assignment, kept through every phase).
    pub slot_of_member: Vec<usize>,
    /// Defender ids kept in reserve (not in the net; they hold their start).
    pub reserves: Vec<usize>,
    /// The gathering plan (by member); `None` while the swarm has not been sensed (the members
    /// hold their starts at rest).
    pub plan: Option<GatheringPlan>,
    /// Progress of the current phase (`docs/paper_map.md`, "Stalled phases").
    pub stall: StallMonitor,
    /// The phase and its state.
    pub phase: Phase,
    /// The attached net (by defender id).
    pub net: AttachedNet,
    /// When the team entered each phase.
    pub phase_times: PhaseTimes,
    /// The attackers (by id) inside the closed net when it closed (empty before): the ones it holds.
    pub enclosed: Vec<usize>,
    /// The cluster it takes (`None` before the swarm is sensed).
    pub cluster: Option<ClusterId>,
    /// What its net is designed for (the geometry is rebuilt from it).
    pub design: TeamDesign,
    /// The defenders' estimate of its cluster (of the attackers it holds, once closed).
    pub estimate: SwarmEstimate,
    /// After a defender was lost from the closed net: the net (with its hole) waits for the
    /// members to reach their new slots, then the whole closed net attaches again.
    pub remesh_pending: bool,
    /// Not before this time [s] is a failed gathering plan tried again.
    #[serde(default)]
    pub plan_retry_s: f64,
    /// Condition 1 per attached edge: whether the edge was at least R̄_sb long after the last step.
    pub edge_violating: Vec<bool>,
    /// The centre when the run ended (for the last `trajectory.csv` rows).
    pub last_centre: Option<CentreState>,
}

impl Team {
    /// The unit axis [world] along which the team's net opens (body z: from the plane or the
    /// hemisphere's apex toward its cluster), once it has a formation; `None` while it holds
    /// before its first plan, and in herding (callers choose their own fallback).
    pub fn opening_axis(&self) -> Option<Vec3> {
        match &self.phase {
            Phase::Gathering(_) => self.plan.as_ref().map(|p| p.world_from_body * Vec3::Z),
            Phase::Seeking(s) => Some(s.body.body_z()),
            Phase::Enclosing(e) => Some(e.world_from_body * Vec3::Z),
            Phase::Herding(_) | Phase::Done => None,
        }
    }

    /// Attaches the formation's open or closed net: the topology is by slot, the net joins the
    /// members that hold those slots.
    pub fn attach_net(
        &mut self,
        state: NetState,
        formations: &Formations,
        t_s: f64,
        events: &mut Vec<Event>,
    ) {
        let by_slot = if state == NetState::Closed { &formations.closed_net } else { &formations.open_net };
        let topology = self.topology_of(by_slot);
        events.push(Event::NetAttached {
            t_s,
            team: self.id,
            state,
            edges: topology.edges.len(),
            faces: topology.faces.len(),
        });
        self.net = AttachedNet { state, topology };
    }

    /// Whether the team is still in play (a disbanded team is done and has no members).
    pub fn is_active(&self) -> bool {
        !self.members.is_empty() && self.phase != Phase::Done
    }

    /// Whether it herds a closed net that holds no attacker (a net closed on a cluster that had left
    /// the sensing zone, its estimate coasting): its defenders are the defence's to re-allocate
    /// (`docs/paper_map.md`, "Empty closed nets").
    pub fn herds_nothing(&self) -> bool {
        matches!(self.phase, Phase::Herding(_)) && self.enclosed.is_empty()
    }

    /// Its defenders: the members, then the reserves.
    pub fn defenders(&self) -> impl Iterator<Item = usize> + '_ {
        self.members.iter().chain(&self.reserves).copied()
    }

    /// Whether defender `j` is one of its members or reserves.
    pub fn has_defender(&self, j: usize) -> bool {
        self.members.contains(&j) || self.reserves.contains(&j)
    }

    /// The net `by_slot` (edges and faces by slot) joining the members that hold those slots.
    pub fn topology_of(&self, by_slot: &NetTopology) -> NetTopology {
        let mut defender_of_slot =
            vec![0; by_slot.edges.iter().flatten().max().map_or(0, |m| m + 1).max(self.slot_of_member.len())];
        for (&j, &l) in self.members.iter().zip(&self.slot_of_member) {
            if let Some(d) = defender_of_slot.get_mut(l) {
                *d = j;
            }
        }
        NetTopology {
            edges: by_slot
                .edges
                .iter()
                .map(|e| sorted2(defender_of_slot[e[0]], defender_of_slot[e[1]]))
                .collect(),
            faces: by_slot.faces.iter().map(|t| t.map(|l| defender_of_slot[l])).collect(),
        }
    }

    /// Detaches the net (the team is disbanded or re-plans its gathering).
    pub fn detach_net(&mut self, t_s: f64, events: &mut Vec<Event>) {
        if self.net.state == NetState::None {
            return;
        }
        events.push(Event::NetAttached { t_s, team: self.id, state: NetState::None, edges: 0, faces: 0 });
        self.net = AttachedNet { state: NetState::None, topology: NetTopology::default() };
        self.edge_violating.clear();
    }

    /// Removes the lost defender `j` from the attached net: the edges and faces at it go (a hole
    /// until the team re-meshes), and it leaves the members and reserves.
    pub fn lose_defender(&mut self, j: usize) {
        let topology = &mut self.net.topology;
        let kept: Vec<bool> = topology.edges.iter().map(|e| !e.contains(&j)).collect();
        let mut k = 0;
        topology.edges.retain(|_| {
            k += 1;
            kept[k - 1]
        });
        let mut k = 0;
        self.edge_violating.retain(|_| {
            k += 1;
            kept.get(k - 1).copied().unwrap_or(true)
        });
        topology.faces.retain(|f| !f.contains(&j));
        if let Some(k) = self.members.iter().position(|&m| m == j) {
            self.members.remove(k);
            self.slot_of_member.remove(k);
        }
        self.reserves.retain(|&r| r != j);
    }

    /// Which attackers the closed net holds at closure: every attacker inside it not `held` by
    /// another net or no longer free; each of
    /// `expected` (its cluster's members) left outside is an event.
    pub fn record_enclosure(
        &mut self,
        defenders: &[AgentState],
        attackers: &[AgentState],
        held: &[bool],
        expected: &[usize],
        t_s: f64,
        events: &mut Vec<Event>,
    ) {
        let corners: Vec<Vec3> = defenders.iter().map(|d| d.position_m).collect();
        let faces = &self.net.topology.faces;
        self.enclosed.clear();
        for (i, a) in attackers.iter().enumerate() {
            if !held[i] && point_inside_closed_net(a.position_m, &corners, faces) {
                self.enclosed.push(i);
            } else if expected.contains(&i) {
                events.push(Event::NotEnclosedAtClosure { t_s, team: self.id, attacker: i });
            }
        }
    }
}

impl Team {
    /// The attackers its closed net holds that are no longer inside its faces (winding number, as
    /// at closure) leave `enclosed`; returns them, ascending. Only a net with a hole can lose one
    /// (a defender lost and no reserve in its slot yet): contacts keep every held attacker inside
    /// a whole net (`docs/paper_map.md`, "Faults").
    /// `corners_m` are the defenders' positions, by defender id.
    pub fn release_escaped(&mut self, corners_m: &[Vec3], attackers: &[AgentState]) -> Vec<usize> {
        let faces = &self.net.topology.faces;
        let mut escaped = Vec::new();
        self.enclosed.retain(|&i| {
            let inside = point_inside_closed_net(attackers[i].position_m, corners_m, faces);
            if !inside {
                escaped.push(i);
            }
            inside
        });
        escaped
    }
}

fn sorted2(a: usize, b: usize) -> [usize; 2] {
    if a < b { [a, b] } else { [b, a] }
}
