//! The closed loop of the defence (`docs/paper_map.md`, "Closed-loop defence"): what the
//! defenders sense is clustered at a fixed rate with stable ids, defenders are allocated to the
//! clusters as teams (bottleneck over the gathering time, each team at least Algorithm 1's minimum
//! for its cluster's radius), and the defenders left over hold a picket between the most urgent
//! unserved cluster and `P`. The pure algorithms are in `stringnet_math::{clusters, allocation}`;
//! this module keeps their state between re-plans and turns their answers into team orders.

use crate::outcome::{AttackerFate, Fate};
use crate::perception::SensedAttacker;
use crate::phases::Phase;
use crate::scenario::Scenario;
use crate::team::{Team, TeamId};
use crate::team_geometry::TeamDesign;
use crate::tracking::{APPROACH_GAIN_PER_S, Reference};
use serde::{Deserialize, Serialize};
use stringnet_math::Vec3;
use stringnet_math::allocation::{
    AllocationError, AvailableDefender, MIN_CLUSTER_RADIUS_M, TeamDemand, carry_over, reallocate_teams,
    team_size,
};
use stringnet_math::clusters::{
    Cluster, ClusterEvent, ClusterId, ClusterParams, RawCluster, cluster_attackers, track_clusters,
};
use stringnet_math::param::ParamError;
use stringnet_math::time_optimal::rest_to_rest_time_s;

/// How often [s] the defenders re-cluster what they sense and re-check their plans.
pub const REPLAN_PERIOD_S: f64 = 1.0;

/// How long [s] a change of the clusters may stay unsettled before the defence re-allocates
/// anyway (a change re-allocates once the next re-clustering confirms it).
pub const SETTLE_S: f64 = 6.0;

/// Re-clusterings in a row without a change that confirm a change of the clusters.
pub const QUIET_TICKS: u32 = 3;

/// Distance [m] from an unserved cluster, toward `P`, at which the picket holds (at most).
pub const PICKET_STANDOFF_M: f64 = 80.0;

/// Beaters each team keeps out of its net once the swarm has shown it evades (at most; never
/// below Algorithm 1's minimum for the team's cluster).
pub const BEATERS_PER_TEAM: usize = 4;

/// Margin [m] by which the beaters put the centre of the defenders' bounding ball behind the rim
/// of the cluster.
pub const BEATER_MARGIN_M: f64 = 30.0;

/// The beaters' speed cap, as a fraction of v̄_d (`docs/paper_map.md`, "Beaters"): the full speed,
/// not the transit's 0.9 (`tracking::TRANSIT_SPEED_FRACTION`), since a beater must get past a swarm
/// fleeing at v̄_a and gains only v̄_d − v̄_a on it at best.
pub const BEATER_SPEED_FRACTION: f64 = 1.0;

/// Radius [m] of the ring the beaters (and the picket) spread on across their axis.
pub const RING_RADIUS_M: f64 = 15.0;

/// One cluster as the defence remembers it between re-plans.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackedCluster {
    /// Its stable id.
    pub id: ClusterId,
    /// Attacker ids, ascending.
    pub members: Vec<usize>,
    /// Mean position [m; world] when clustered.
    pub centroid_m: Vec3,
    /// Centre [m; world] of its enclosing ball.
    pub ball_centre_m: Vec3,
    /// Radius [m] of its enclosing ball.
    pub radius_m: f64,
}

impl TrackedCluster {
    fn from_cluster(c: &Cluster) -> TrackedCluster {
        TrackedCluster {
            id: c.id,
            members: c.shape.members.clone(),
            centroid_m: c.shape.centroid_m,
            ball_centre_m: c.shape.ball_centre_m,
            radius_m: c.shape.radius_m,
        }
    }

    fn to_cluster(&self) -> Cluster {
        Cluster {
            id: self.id,
            shape: RawCluster {
                members: self.members.clone(),
                centroid_m: self.centroid_m,
                ball_centre_m: self.ball_centre_m,
                radius_m: self.radius_m,
            },
        }
    }
}

/// The defence's memory between re-plans (part of the world; serialised in checkpoints).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DefenceState {
    /// The free attackers' clusters at the last re-plan.
    pub clusters: Vec<TrackedCluster>,
    /// The next fresh cluster id.
    pub next_cluster_id: u32,
    /// When [s] the next re-plan is due.
    pub next_replan_s: f64,
    /// Whether each defender has been lost (`[[faults]]`), by defender id.
    pub lost: Vec<bool>,
    /// Whether each fault of the scenario has been applied, by fault index.
    pub faults_applied: Vec<bool>,
    /// `(defender id, cluster)` of the last allocation (to keep assignments stable).
    pub allocation: Vec<(usize, ClusterId)>,
    /// The cluster the reserves picket (an unserved cluster), if any.
    pub picket: Option<ClusterId>,
    /// Since when [s] the clusters have changed without a re-allocation (`None`: settled).
    pub unsettled_since_s: Option<f64>,
    /// The cluster changes seen since then (for keeping assignments through them).
    pub unsettled_events: Vec<ClusterEvent>,
    /// Re-clusterings in a row without a change since the last change.
    #[serde(default)]
    pub quiet_ticks: u32,
    /// Whether the swarm has shown it evades (its cluster receded out of a seeking net's reach, or
    /// stalled seeking while receding, or split while enclosed, or failed a close test): teams then
    /// keep beaters (`docs/paper_map.md`, "Beaters").
    #[serde(default)]
    pub evasive: bool,
    /// Whether the teams must be re-allocated with beaters (set when the swarm is first seen to
    /// evade, cleared by the re-allocation).
    #[serde(default)]
    pub beaters_due: bool,
    /// The herding team that guards `P` and the cluster it guards against, if one does
    /// (`docs/paper_map.md`, "Guarding").
    #[serde(default)]
    pub guarding: Option<(TeamId, ClusterId)>,
    /// Whether each attacker has ever been sensed, by attacker id (grown as ids are seen): the
    /// part of the swarm the defence knows of, also once it leaves the sensing zone.
    #[serde(default)]
    pub seen: Vec<bool>,
}

impl DefenceState {
    /// Nothing clustered, nothing lost.
    pub fn new(n_defenders: usize, n_faults: usize) -> DefenceState {
        DefenceState {
            lost: vec![false; n_defenders],
            faults_applied: vec![false; n_faults],
            ..DefenceState::default()
        }
    }

    /// Notes the changes of one re-clustering at `t_s`; returns the changes to re-allocate for
    /// once they are confirmed ([`QUIET_TICKS`] re-clusterings in a row see no new change, or
    /// [`SETTLE_S`] passed), else `None`.
    pub fn settle(&mut self, events: Vec<ClusterEvent>, t_s: f64) -> Option<Vec<ClusterEvent>> {
        if events.is_empty() {
            self.quiet_ticks = self.quiet_ticks.saturating_add(1);
        } else {
            self.quiet_ticks = 0;
            self.unsettled_events.extend(events);
            self.unsettled_since_s.get_or_insert(t_s);
        }
        let since = self.unsettled_since_s?;
        (self.quiet_ticks >= QUIET_TICKS || t_s - since >= SETTLE_S).then(|| {
            self.unsettled_since_s = None;
            std::mem::take(&mut self.unsettled_events)
        })
    }

    /// Notes that the swarm evades (the first time: the teams are re-allocated with beaters).
    pub fn note_evasion(&mut self) {
        if !self.evasive {
            self.evasive = true;
            self.beaters_due = true;
        }
    }

    /// The defenders lost so far (ids, ascending).
    pub fn lost_defenders(&self) -> Vec<usize> {
        (0..self.lost.len()).filter(|&j| self.lost[j]).collect()
    }

    /// Beaters per team the allocation keeps: [`BEATERS_PER_TEAM`] once the swarm evades, else 0.
    pub fn beaters_per_team(&self) -> usize {
        if self.evasive { BEATERS_PER_TEAM } else { 0 }
    }

    /// Whether some attacker the defence has sensed before is free (`excluded` false: held by no
    /// closed net, not breached) and in no cluster now: a part of the swarm out of sight.
    pub fn part_out_of_sight(&self, excluded: &[bool]) -> bool {
        self.seen.iter().enumerate().any(|(id, &seen)| {
            seen && not_excluded(excluded, id)
                && !self.clusters.iter().any(|c| c.members.binary_search(&id).is_ok())
        })
    }

    /// The cluster with id `id`, if it still exists.
    pub fn cluster(&self, id: ClusterId) -> Option<&TrackedCluster> {
        self.clusters.iter().find(|c| c.id == id)
    }

    /// Re-clusters the sensed attackers that are not `excluded` (by attacker id: already held by
    /// a closed net or no longer free) and matches the clusters to the previous ones; returns what
    /// changed.
    pub fn recluster(
        &mut self,
        sensed: &[SensedAttacker],
        excluded: &[bool],
        params: ClusterParams,
    ) -> Vec<ClusterEvent> {
        for s in sensed {
            if self.seen.len() <= s.id {
                self.seen.resize(s.id + 1, false);
            }
            self.seen[s.id] = true;
        }
        let (ids, positions): (Vec<usize>, Vec<Vec3>) =
            sensed.iter().filter(|s| not_excluded(excluded, s.id)).map(|s| (s.id, s.position_m)).unzip();
        if ids.is_empty() {
            // No free attacker sensed (the swarm left the sensing zone): the clusters with a free
            // member stand as they were.
            self.clusters.retain(|c| c.members.iter().any(|&i| not_excluded(excluded, i)));
            return Vec::new();
        }
        let raw = cluster_attackers(&ids, &positions, params);
        let previous: Vec<Cluster> = self.clusters.iter().map(TrackedCluster::to_cluster).collect();
        let tracking = track_clusters(&previous, ClusterId(self.next_cluster_id), raw);
        self.clusters = tracking.clusters.iter().map(TrackedCluster::from_cluster).collect();
        self.next_cluster_id = tracking.next_id.0;
        tracking.events
    }
}

/// Whether attacker `id` is not marked in `excluded` (by attacker id, as [`held_attackers`] gives:
/// an id beyond it is not excluded).
fn not_excluded(excluded: &[bool], id: usize) -> bool {
    !excluded.get(id).copied().unwrap_or(false)
}

/// By attacker id: whether it is no longer the defence's to cluster or to close a net on (held by
/// a herding team's closed net, or no longer free).
pub fn held_attackers(teams: &[Team], fates: &[AttackerFate]) -> Vec<bool> {
    let mut held: Vec<bool> = fates.iter().map(|f| f.fate != Fate::Free).collect();
    for t in teams.iter().filter(|t| t.is_active() && matches!(t.phase, Phase::Herding(_))) {
        for &i in &t.enclosed {
            held[i] = true;
        }
    }
    held
}

/// Whether one of `events` splits a cluster that an active team is enclosing: attackers escape
/// the net that was closing on them, evidence that the swarm evades (`docs/paper_map.md`,
/// "Beaters").
pub fn escaped_while_enclosed(events: &[ClusterEvent], teams: &[Team]) -> bool {
    events.iter().any(|e| match e {
        ClusterEvent::Split { from, .. } => teams
            .iter()
            .any(|t| t.is_active() && t.cluster == Some(*from) && matches!(t.phase, Phase::Enclosing(_))),
        _ => false,
    })
}

/// The clustering the defence uses: single linkage at ρ_ac, balls at most ρ_ac.
pub fn cluster_params(scenario: &Scenario) -> Result<ClusterParams, ParamError> {
    let rho_ac = scenario.config.stringnet.swarm_radius_m;
    ClusterParams::new(rho_ac, rho_ac)
}

/// Whether `team` goes on through a re-allocation as it is (`docs/paper_map.md`, "Incumbent
/// teams"): it is active, its net has not closed, and its cluster is still tracked. A cluster that
/// grew wider than the radius the team's net is designed for (every cluster is within ρ_ac) keeps
/// its team: whether the cluster still fits the net is the close test's to say
/// ([`crate::phases::enclosing::holds_cluster`]). Re-forming such a team would only throw away its
/// gathering or seeking.
pub fn incumbent(team: &Team, defence: &DefenceState) -> bool {
    team.is_active()
        && !matches!(team.phase, Phase::Herding(_))
        && team.cluster.and_then(|c| defence.cluster(c)).is_some()
}

/// Why a re-allocation disbanded a team (`team_disbanded`'s `reason`; `docs/paper_map.md`,
/// "Incumbent teams").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DisbandReason {
    /// Its closed net holds no attacker (`Team::herds_nothing`).
    EmptyNet,
    /// Every team that had not committed was re-formed: the swarm was first seen to evade (the
    /// teams take beaters).
    Evasion,
    /// Every team that had not committed was re-formed: a defender was lost before its net closed.
    DefenderLost,
    /// Its cluster is gone: merged into another one, or no longer tracked.
    ClusterGone,
    /// Its cluster outgrew the radius its net is designed for. No longer given since a team goes on
    /// while its cluster is tracked ([`incumbent`], 2026-12-25); kept so that the events and
    /// checkpoints written before still load.
    ClusterOutgrown,
    /// It would have gone on, but keeping it (even with its reserves given up) left a cluster
    /// without a team, so the teams were re-formed.
    ClusterUnserved,
}

/// Why `team`, not kept by a re-allocation, is disbanded: `reform_all` when every team that had
/// not committed is re-formed. A team that has not committed whose cluster is still tracked is an
/// incumbent ([`incumbent`]); it is disbanded only when keeping the incumbents left a cluster
/// without a team.
pub fn disband_reason(
    team: &Team,
    defence: &DefenceState,
    reform_all: Option<DisbandReason>,
) -> DisbandReason {
    if team.herds_nothing() {
        return DisbandReason::EmptyNet;
    }
    if let Some(reason) = reform_all {
        return reason;
    }
    match team.cluster.and_then(|c| defence.cluster(c)) {
        None => DisbandReason::ClusterGone,
        Some(_) => DisbandReason::ClusterUnserved,
    }
}

/// The attackers a team is after, as two ascending id lists: the ones its closed net holds once it
/// herds, else its cluster's members; and, while it encloses, the ones it committed to when
/// enclosing began (`docs/paper_map.md`, "A split inside the net").
pub fn team_targets<'a>(team: &'a Team, defence: &'a DefenceState) -> (&'a [usize], &'a [usize]) {
    let members: &[usize] = match &team.phase {
        Phase::Herding(_) => &team.enclosed,
        _ => team.cluster.and_then(|c| defence.cluster(c)).map_or(&[], |c| &c.members),
    };
    let committed: &[usize] = match &team.phase {
        Phase::Enclosing(e) => &e.committed,
        _ => &[],
    };
    (members, committed)
}

/// What was sensed of a team's targets ([`team_targets`]) into `out` (cleared first), in the sensed
/// order: every member, and every committed attacker still free (as the close test reads them).
/// Its [`crate::perception::swarm_estimate`] is the team's estimate; for the whole swarm it is the swarm's to the bit.
pub fn team_sensed(
    sensed: &[SensedAttacker],
    (members, committed): (&[usize], &[usize]),
    fates: &[AttackerFate],
    out: &mut Vec<SensedAttacker>,
) {
    out.clear();
    out.extend(
        sensed
            .iter()
            .filter(|s| {
                members.binary_search(&s.id).is_ok()
                    || (committed.binary_search(&s.id).is_ok() && fates[s.id].fate == Fate::Free)
            })
            .copied(),
    );
}

/// One team the allocation asks for.
#[derive(Debug, Clone, PartialEq)]
pub struct TeamOrder {
    /// The cluster it takes.
    pub cluster: ClusterId,
    /// Its design (the radius its net holds, how many defenders it gets).
    pub design: TeamDesign,
    /// Its defenders, ascending ids (its net takes the first of them that its geometry admits).
    pub defenders: Vec<usize>,
}

/// What an allocation decided.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Orders {
    /// The teams, in the order of the clusters' urgency.
    pub teams: Vec<TeamOrder>,
    /// Defenders given to no team (they picket).
    pub reserves: Vec<usize>,
    /// Clusters left without a team, most urgent first.
    pub unserved: Vec<ClusterId>,
}

/// What the allocation is told besides the clusters and the defenders.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AllocationRules {
    /// Whether the clusters are the whole free swarm (no committed team holds attackers): a lone
    /// cluster is then the paper's swarm, its net designed for ρ_ac. A lone cluster beside
    /// committed teams is a part of the swarm, designed for its own radius.
    pub whole_swarm: bool,
    /// Beaters each team keeps (`DefenceState::beaters_per_team`).
    pub beaters_per_team: usize,
    /// Whether spare defenders stay out of the teams (reserves, in no team: they hold their
    /// starts, or picket) because a part of the swarm is out of sight
    /// ([`DefenceState::part_out_of_sight`]) and will need a team when it comes back.
    pub keep_spares: bool,
}

/// The radius [m] a team's net is designed for, for a cluster of measured radius `radius_m`:
/// ρ_ac when the cluster is the only one (the paper's team), else the cluster's radius (at least
/// `MIN_CLUSTER_RADIUS_M`: a lone attacker has radius 0) plus `margin_m`, at most ρ_ac.
fn design_radius_m(scenario: &Scenario, only_cluster: bool, radius_m: f64, margin_m: f64) -> f64 {
    let rho_ac = scenario.config.stringnet.swarm_radius_m;
    if only_cluster { rho_ac } else { (radius_m.max(MIN_CLUSTER_RADIUS_M) + margin_m).min(rho_ac) }
}

/// Allocates `available` defenders to `clusters` (`docs/paper_map.md`, "Closed-loop defence"):
/// each cluster's team is sized by Algorithm 1 for its design radius (the cluster's radius plus
/// b_d, or b_d/2, or nothing: the largest margin with which every cluster can be served), the
/// defenders go by the exact bottleneck allocation over the rest-to-rest time to the cluster,
/// kept where the bottleneck allows from `previous` (mapped through `events`), and spare
/// defenders join the teams (fewest first, the nearest spare) — with one cluster, all of them.
/// Each team keeps up to `rules.beaters_per_team` of its defenders out of its net as beaters,
/// never going below Algorithm 1's minimum.
#[allow(clippy::too_many_arguments)]
pub fn allocate(
    scenario: &Scenario,
    clusters: &[TrackedCluster],
    available: &[AvailableDefender],
    previous: &[(usize, ClusterId)],
    events: &[ClusterEvent],
    protected_centre_m: Vec3,
    planning_accel_mps2: f64,
    rules: AllocationRules,
) -> Result<Orders, AllocationError> {
    let s = &scenario.config.stringnet;
    let only = clusters.len() == 1 && rules.whole_swarm;
    let v_a = scenario.attacker_limits.max_speed_mps();
    let rho_p = scenario.config.protected_area.radius_m;
    let demands_with = |margin_m: f64| -> Result<Vec<(TeamDemand, f64)>, AllocationError> {
        clusters
            .iter()
            .map(|c| {
                let design_m = design_radius_m(scenario, only, c.radius_m, margin_m);
                let n = team_size(design_m, s.tracking_error_m, s.max_edge_m, s.radius_rule)?;
                let time_to_protected_s = (c.centroid_m.distance(protected_centre_m) - rho_p).max(0.0) / v_a;
                let demand = TeamDemand {
                    cluster: c.id,
                    gathering_point_m: c.centroid_m,
                    team_size: n,
                    time_to_protected_s,
                };
                Ok((demand, design_m))
            })
            .collect()
    };
    let margins = [s.tracking_error_m, 0.5 * s.tracking_error_m, 0.0];
    let mut chosen = demands_with(margins[0])?;
    for &m in &margins {
        chosen = demands_with(m)?;
        if chosen.iter().map(|(d, _)| d.team_size).sum::<usize>() <= available.len() {
            break;
        }
    }
    let demands: Vec<TeamDemand> = chosen.iter().map(|(d, _)| *d).collect();
    let drag = scenario.config.drag_coeff;
    let time_s = |d: f64| rest_to_rest_time_s(d, planning_accel_mps2, drag);
    let allocation = reallocate_teams(available, &demands, time_s, &carry_over(previous, events))?;
    let mut teams: Vec<TeamOrder> = Vec::new();
    let mut minimum: Vec<usize> = Vec::new();
    let mut by_urgency: Vec<&(TeamDemand, f64)> =
        chosen.iter().filter(|(d, _)| !allocation.unserved.contains(&d.cluster)).collect();
    by_urgency.sort_by(|a, b| {
        a.0.time_to_protected_s.total_cmp(&b.0.time_to_protected_s).then(a.0.cluster.cmp(&b.0.cluster))
    });
    for (demand, design_m) in by_urgency {
        let defenders: Vec<usize> =
            allocation.teams.iter().filter(|(_, c)| *c == demand.cluster).map(|(d, _)| *d).collect();
        minimum.push(demand.team_size);
        teams.push(TeamOrder {
            cluster: demand.cluster,
            design: TeamDesign { swarm_radius_m: *design_m, defenders: defenders.len(), beaters: 0 },
            defenders,
        });
    }
    let mut spare = allocation.reserves.clone();
    let position_of = |id: usize| available.iter().find(|d| d.id == id).map_or(Vec3::ZERO, |d| d.position_m);
    while !rules.keep_spares && !spare.is_empty() && !teams.is_empty() {
        let k = (0..teams.len()).min_by_key(|&k| teams[k].defenders.len()).unwrap_or(0);
        let goal = clusters.iter().find(|c| c.id == teams[k].cluster).map_or(Vec3::ZERO, |c| c.centroid_m);
        let nearest = (0..spare.len())
            .min_by(|&a, &b| {
                position_of(spare[a]).distance(goal).total_cmp(&position_of(spare[b]).distance(goal))
            })
            .unwrap_or(0);
        let id = spare.remove(nearest);
        teams[k].defenders.push(id);
    }
    for (t, min) in teams.iter_mut().zip(minimum) {
        t.defenders.sort_unstable();
        t.design.defenders = t.defenders.len();
        t.design.beaters = rules.beaters_per_team.min(t.defenders.len().saturating_sub(min));
    }
    Ok(Orders { teams, reserves: spare, unserved: allocation.unserved })
}

/// Where reserve `k` of `n` holds the picket against a cluster at `cluster_centre_m`: on its line
/// to `P`, [`PICKET_STANDOFF_M`] from it (less when `P` is nearer), spread on a ring of
/// [`RING_RADIUS_M`] around that point across the line.
pub fn picket_point_m(
    cluster_centre_m: Vec3,
    protected_centre_m: Vec3,
    protected_radius_m: f64,
    k: usize,
    n: usize,
) -> Vec3 {
    let to_p = protected_centre_m - cluster_centre_m;
    let distance = to_p.length();
    let axis = if distance > 1e-9 { to_p / distance } else { Vec3::X };
    let standoff = PICKET_STANDOFF_M.min((distance - protected_radius_m - 20.0).max(0.0));
    ring_point_m(cluster_centre_m + standoff * axis, axis, k, n)
}

/// Where beater `k` of `n` holds behind a cluster at `cluster_centre_m` whose team's net is
/// designed for radius `design_radius_m` (ρ) and opens along the unit `opening_axis` (from the
/// net toward the cluster) with sphere radius `rho_sn_m` (`docs/paper_map.md`, "Beaters"): at
/// `d = ρ_sn + 2 (ρ + m)` beyond the cluster's centre on the axis, so that the smallest ball
/// around the hemisphere (its apex `ρ_sn` before the centre) and the beaters has its centre
/// `ρ + m` behind the cluster (the wider plane at the end of seeking still puts it past the
/// cluster's rim) — an attacker inside that ball that flees its centre flies into the net —
/// spread on a ring of [`RING_RADIUS_M`] across the axis.
pub fn beater_point_m(
    cluster_centre_m: Vec3,
    opening_axis: Vec3,
    rho_sn_m: f64,
    design_radius_m: f64,
    k: usize,
    n: usize,
) -> Vec3 {
    let d = rho_sn_m + 2.0 * (design_radius_m + BEATER_MARGIN_M);
    ring_point_m(cluster_centre_m + d * opening_axis, opening_axis, k, n)
}

/// A beater's reference: its station, moving with the cluster at `cluster_velocity_mps` plus an
/// approach [`APPROACH_GAIN_PER_S`] × (station − r), the sum capped at [`BEATER_SPEED_FRACTION`]
/// of `max_speed_mps`.
pub fn beater_reference(
    station_m: Vec3,
    position_m: Vec3,
    cluster_velocity_mps: Vec3,
    max_speed_mps: f64,
) -> Reference {
    let v = cluster_velocity_mps + APPROACH_GAIN_PER_S * (station_m - position_m);
    let cap = BEATER_SPEED_FRACTION * max_speed_mps;
    let velocity_mps = if v.length() > cap { v.normalize() * cap } else { v };
    Reference { position_m: station_m, velocity_mps, accel_mps2: Vec3::ZERO }
}

/// Point `k` of `n` on the ring of [`RING_RADIUS_M`] around `centre_m` across the unit `axis`
/// (the centre itself when `n ≤ 1`).
fn ring_point_m(centre_m: Vec3, axis: Vec3, k: usize, n: usize) -> Vec3 {
    if n <= 1 {
        return centre_m;
    }
    let e1 = crate::attackers::steer::perpendicular(axis);
    let e2 = axis.cross(e1);
    let theta = std::f64::consts::TAU * k as f64 / n as f64;
    centre_m + RING_RADIUS_M * (e1 * theta.cos() + e2 * theta.sin())
}

/// Margin [m] beyond its herding keep-out from `P` at which a guarding net holds
/// (`docs/paper_map.md`, "Guarding").
pub const GUARD_MARGIN_M: f64 = 20.0;

/// Where a herding net guards `P` against a cluster at `threat_m` that no team or reserve can take
/// (`docs/paper_map.md`, "Guarding"): on the cluster's line to `P`, `keep_out_m` +
/// [`GUARD_MARGIN_M`] from `P`'s centre (`keep_out_m` the team's herding keep-out, so its whole net
/// stays outside `P`).
pub fn guard_point_m(threat_m: Vec3, protected_centre_m: Vec3, keep_out_m: f64) -> Vec3 {
    let axis = (threat_m - protected_centre_m).normalize_or(Vec3::X);
    protected_centre_m + (keep_out_m + GUARD_MARGIN_M) * axis
}

/// Where in `S` a team herds when several teams herd (`docs/paper_map.md`, "Closed-loop
/// defence"): of 32 directions spread over the sphere (Fibonacci lattice), the point at
/// `offset_m` from `S`'s centre farthest from the other herding teams' goals, so that their nets
/// meet as little as they can while the whole net (and every attacker in it) ends inside `S`.
pub fn herding_goal_apart_m(safe_centre_m: Vec3, offset_m: f64, others_m: &[Vec3]) -> Vec3 {
    const N: usize = 32;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let candidate = |k: usize| {
        let z = 1.0 - 2.0 * (k as f64 + 0.5) / N as f64;
        let r = (1.0 - z * z).sqrt();
        let phi = golden * k as f64;
        safe_centre_m + offset_m.max(0.0) * Vec3::new(r * phi.cos(), r * phi.sin(), z)
    };
    let clearance = |p: Vec3| others_m.iter().map(|o| o.distance(p)).fold(f64::INFINITY, f64::min);
    (0..N).map(candidate).max_by(|a, b| clearance(*a).total_cmp(&clearance(*b))).unwrap_or(safe_centre_m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::team_geometry::TeamGeometry;

    fn cluster(id: u32, members: Vec<usize>, centre_m: Vec3, radius_m: f64) -> TrackedCluster {
        TrackedCluster { id: ClusterId(id), members, centroid_m: centre_m, ball_centre_m: centre_m, radius_m }
    }

    fn rules(beaters_per_team: usize) -> AllocationRules {
        AllocationRules { whole_swarm: true, beaters_per_team, keep_spares: false }
    }

    fn defenders(n: usize) -> Vec<AvailableDefender> {
        (0..n)
            .map(|j| AvailableDefender {
                id: j,
                position_m: Vec3::new(45.0 + 15.0 * (j / 4) as f64, -22.5 + 15.0 * (j % 4) as f64, 20.0),
            })
            .collect()
    }

    #[test]
    fn a_change_is_confirmed_by_three_quiet_reclusterings_or_after_settle_s() {
        let mut d = DefenceState::new(4, 0);
        let split = ClusterEvent::Split { from: ClusterId(0), into: vec![ClusterId(0), ClusterId(1)] };
        assert_eq!(d.settle(vec![split.clone()], 10.0), None);
        assert_eq!(d.settle(Vec::new(), 11.0), None);
        assert_eq!(d.settle(Vec::new(), 12.0), None);
        assert_eq!(d.settle(Vec::new(), 13.0), Some(vec![split.clone()]));
        // Nothing pending: quiet re-clusterings confirm nothing.
        assert_eq!(d.settle(Vec::new(), 14.0), None);
        // A flicker keeps resetting the quiet count; SETTLE_S confirms it anyway.
        let merged = ClusterEvent::Merged { from: vec![ClusterId(0), ClusterId(1)], into: ClusterId(0) };
        assert_eq!(d.settle(vec![split.clone()], 20.0), None);
        assert_eq!(d.settle(vec![merged.clone()], 21.0), None);
        assert_eq!(d.settle(vec![split.clone()], 22.0), None);
        assert_eq!(d.settle(Vec::new(), 26.0), Some(vec![split.clone(), merged, split]));
    }

    #[test]
    fn one_cluster_gets_every_defender_as_the_papers_team() {
        let s = Scenario::default_embedded().expect("default");
        let c = [cluster(0, (0..6).collect(), Vec3::new(-450.0, 100.0, 150.0), 25.0)];
        let o = allocate(&s, &c, &defenders(20), &[], &[], Vec3::ZERO, 16.8, rules(0)).expect("allocation");
        assert_eq!(o.teams.len(), 1);
        assert_eq!(o.teams[0].defenders, (0..20).collect::<Vec<_>>());
        assert_eq!(o.teams[0].design, TeamDesign { swarm_radius_m: 45.0, defenders: 20, beaters: 0 });
        assert!(o.reserves.is_empty() && o.unserved.is_empty());
    }

    #[test]
    fn a_part_of_the_swarm_out_of_sight_keeps_the_spare_defenders_out_of_the_teams() {
        let s = Scenario::default_embedded().expect("default");
        let mut d = DefenceState::new(20, 0);
        let sensed = |ids: &[usize]| -> Vec<SensedAttacker> {
            ids.iter()
                .map(|&id| SensedAttacker {
                    id,
                    position_m: Vec3::new(-450.0, 100.0 + 5.0 * id as f64, 150.0),
                    velocity_mps: Vec3::ZERO,
                })
                .collect()
        };
        let params = cluster_params(&s).expect("params");
        let none_held = vec![false; 6];
        d.recluster(&sensed(&[0, 1, 2, 3, 4, 5]), &none_held, params);
        assert!(!d.part_out_of_sight(&none_held));
        // Five of the six leave the sensing zone: they are still the defence's to take.
        d.recluster(&sensed(&[2]), &none_held, params);
        assert!(d.part_out_of_sight(&none_held));
        // Held by a closed net (or breached), they are not.
        let held = vec![true, true, false, true, true, true];
        assert!(!d.part_out_of_sight(&held));
        // The cluster in sight gets Algorithm 1's team for its own radius; the rest stay spare.
        let c = [cluster(0, vec![2], Vec3::new(-450.0, 110.0, 150.0), 0.0)];
        let rules = AllocationRules { whole_swarm: false, beaters_per_team: 0, keep_spares: true };
        let o = allocate(&s, &c, &defenders(20), &[], &[], Vec3::ZERO, 16.8, rules).expect("allocation");
        let minimum = team_size(
            MIN_CLUSTER_RADIUS_M + s.config.stringnet.tracking_error_m,
            s.config.stringnet.tracking_error_m,
            s.config.stringnet.max_edge_m,
            s.config.stringnet.radius_rule,
        )
        .expect("team size");
        assert_eq!(o.teams[0].defenders.len(), minimum);
        assert_eq!(o.reserves.len(), 20 - minimum);
    }

    #[test]
    fn clusters_out_of_sight_stand_while_only_held_attackers_are_sensed() {
        let s = Scenario::default_embedded().expect("default");
        let params = cluster_params(&s).expect("params");
        let mut d = DefenceState::new(20, 0);
        let at = |id: usize, x_m: f64| SensedAttacker {
            id,
            position_m: Vec3::new(x_m, 5.0 * id as f64, 150.0),
            velocity_mps: Vec3::ZERO,
        };
        let none_held = vec![false; 3];
        d.recluster(&[at(0, -450.0), at(1, -450.0), at(2, 300.0)], &none_held, params);
        assert_eq!(d.clusters.len(), 2);
        let free_id = d.clusters.iter().find(|c| c.members == [0, 1]).expect("free cluster").id;
        // Attacker 2 is taken by a closed net; attackers 0 and 1 leave the sensing zone. Only the
        // held attacker is sensed: the free cluster stands (its team goes on), the held one goes.
        let held = vec![false, false, true];
        let events = d.recluster(&[at(2, 300.0)], &held, params);
        assert!(events.is_empty());
        assert_eq!(d.clusters.len(), 1);
        assert_eq!(d.clusters[0].id, free_id);
        assert_eq!(d.clusters[0].members, [0, 1]);
        // With nothing sensed at all, the clusters stand too.
        assert!(d.recluster(&[], &held, params).is_empty());
        assert_eq!(d.cluster(free_id).map(|c| c.members.clone()), Some(vec![0, 1]));
        // Back in sight, they are clustered and matched to the same id.
        d.recluster(&[at(0, -440.0), at(1, -440.0), at(2, 300.0)], &held, params);
        assert_eq!(d.clusters.len(), 1);
        assert_eq!(d.clusters[0].id, free_id);
    }

    #[test]
    fn a_lone_cluster_beside_committed_teams_is_designed_for_its_own_radius() {
        let s = Scenario::default_embedded().expect("default");
        // Two attackers left after the other teams closed their nets: 7 defenders are enough for
        // their own radius, not for the paper's ρ_ac (12).
        let c = [cluster(2, vec![2, 5], Vec3::new(-300.0, 50.0, 150.0), 1.5)];
        let part = AllocationRules { whole_swarm: false, beaters_per_team: 0, keep_spares: false };
        let o = allocate(&s, &c, &defenders(7), &[], &[], Vec3::ZERO, 16.8, part).expect("allocation");
        assert!(o.unserved.is_empty(), "{o:?}");
        assert_eq!(o.teams[0].defenders.len(), 7);
        assert!(o.teams[0].design.swarm_radius_m < 45.0);
        let o = allocate(&s, &c, &defenders(7), &[], &[], Vec3::ZERO, 16.8, rules(0)).expect("allocation");
        assert_eq!(o.unserved, vec![ClusterId(2)], "as the whole swarm it needs 12");
    }

    #[test]
    fn separate_clusters_get_disjoint_teams_that_each_meet_condition_1() {
        let s = Scenario::default_embedded().expect("default");
        let c = [
            cluster(0, vec![0, 2, 4], Vec3::new(-300.0, 200.0, 150.0), 18.0),
            cluster(1, vec![1, 3], Vec3::new(-300.0, -200.0, 150.0), 12.0),
            // A lone attacker: radius 0.
            cluster(2, vec![5], Vec3::new(-350.0, 0.0, 300.0), 0.0),
        ];
        let o = allocate(&s, &c, &defenders(20), &[], &[], Vec3::ZERO, 16.8, rules(0)).expect("allocation");
        assert_eq!(o.teams.len(), 3, "{o:?}");
        let mut all: Vec<usize> = o.teams.iter().flat_map(|t| t.defenders.iter().copied()).collect();
        all.extend(&o.reserves);
        all.sort_unstable();
        assert_eq!(all, (0..20).collect::<Vec<_>>(), "every defender once");
        for t in &o.teams {
            assert!(t.design.swarm_radius_m >= MIN_CLUSTER_RADIUS_M && t.design.swarm_radius_m <= 45.0);
            let g = TeamGeometry::new(&s, t.design).expect("geometry").expect("an admissible net");
            assert!(g.formations.sphere_max_edge_m() < s.config.stringnet.max_edge_m, "{t:?}");
        }
    }

    #[test]
    fn an_evasive_swarm_leaves_beaters_out_of_the_net_but_never_below_the_minimum() {
        let s = Scenario::default_embedded().expect("default");
        let c = [cluster(0, (0..6).collect(), Vec3::new(-450.0, 100.0, 150.0), 25.0)];
        let o = allocate(&s, &c, &defenders(20), &[], &[], Vec3::ZERO, 16.8, rules(BEATERS_PER_TEAM))
            .expect("allocation");
        assert_eq!(o.teams[0].design, TeamDesign { swarm_radius_m: 45.0, defenders: 20, beaters: 4 });
        let g = TeamGeometry::new(&s, o.teams[0].design).expect("geometry").expect("a net");
        assert_eq!(g.net_size, 16, "the net takes all but the beaters");
        // Algorithm 1 needs 12 at ρ_ac = 45 m: with 13 defenders only one is left to beat.
        let o = allocate(&s, &c, &defenders(13), &[], &[], Vec3::ZERO, 16.8, rules(BEATERS_PER_TEAM))
            .expect("allocation");
        assert_eq!(o.teams[0].design.beaters, 1);
        let mut state = DefenceState::new(20, 0);
        assert_eq!(state.beaters_per_team(), 0);
        state.note_evasion();
        assert!(state.evasive && state.beaters_due);
        assert_eq!(state.beaters_per_team(), BEATERS_PER_TEAM);
        state.beaters_due = false;
        state.note_evasion();
        assert!(!state.beaters_due, "re-allocated once, on the first evidence");
    }

    #[test]
    fn beaters_put_the_bounding_balls_centre_behind_the_cluster_so_fleeing_leads_into_the_net() {
        use stringnet_math::Quat;
        use stringnet_math::enclosing_ball::min_enclosing_ball;
        let s = Scenario::default_embedded().expect("default");
        let design = TeamDesign { swarm_radius_m: 45.0, defenders: 20, beaters: BEATERS_PER_TEAM };
        let g = TeamGeometry::new(&s, design).expect("geometry").expect("a net");
        let (rho, rho_sn) = (design.swarm_radius_m, g.rho_sn_m);
        for (axis, centre) in [
            (Vec3::new(-1.0, 0.0, 0.0), Vec3::new(-300.0, 50.0, 120.0)),
            (Vec3::new(0.3, -0.5, 0.8).normalize(), Vec3::new(10.0, -20.0, 400.0)),
        ] {
            let world_from_body = Quat::from_rotation_arc(Vec3::Z, axis);
            let beaters: Vec<Vec3> = (0..BEATERS_PER_TEAM)
                .map(|k| beater_point_m(centre, axis, rho_sn, rho, k, BEATERS_PER_TEAM))
                .collect();
            // The hemisphere around the cluster (enclosing) and the plane ρ_sn before it (the end
            // of seeking), each with the beaters.
            let hemisphere = g.formations.hemisphere_in_body.iter().map(|x| centre + world_from_body * *x);
            let plane =
                g.formations.plane_in_body.iter().map(|x| centre - rho_sn * axis + world_from_body * *x);
            for (net, is_hemisphere) in [(hemisphere.collect::<Vec<_>>(), true), (plane.collect(), false)] {
                let mut points = net.clone();
                points.extend(&beaters);
                let ball = min_enclosing_ball(&points).expect("a ball");
                let behind_m = (ball.centre_m - centre).dot(axis);
                // ρ + m behind for the hemisphere; the plane is wider (k_pl ρ_sn), still past the rim.
                let wanted_m = if is_hemisphere { rho + BEATER_MARGIN_M - 1.0 } else { rho };
                assert!(behind_m >= wanted_m, "centre only {behind_m:.1} m behind");
                // Every point of the cluster's ball is inside the defenders' ball and flees from
                // its centre toward the net's side (−axis).
                for k in 0..64 {
                    let u = Vec3::new((k as f64 * 0.7).cos(), (k as f64 * 1.3).sin(), (k as f64 * 0.4).cos());
                    let p = centre + rho * u.normalize_or(Vec3::X) * ((k % 4) as f64 / 3.0);
                    assert!(p.distance(ball.centre_m) < ball.radius_m, "{p} outside the ball");
                    assert!((p - ball.centre_m).dot(axis) < 0.0, "{p} would flee away from the net");
                }
            }
        }
    }

    #[test]
    fn a_beaters_reference_closes_its_gap_at_a_capped_speed() {
        let (v_max, cluster_v) = (10.25, Vec3::new(-6.0, 0.0, 0.0));
        let far = beater_reference(Vec3::new(-500.0, 0.0, 0.0), Vec3::ZERO, cluster_v, v_max);
        assert!((far.velocity_mps.length() - BEATER_SPEED_FRACTION * v_max).abs() < 1e-9);
        assert!(far.velocity_mps.x < 0.0 && far.position_m == Vec3::new(-500.0, 0.0, 0.0));
        // On station it moves with the cluster.
        let on = beater_reference(Vec3::new(-5.0, 0.0, 0.0), Vec3::new(-5.0, 0.0, 0.0), cluster_v, v_max);
        assert_eq!(on.velocity_mps, cluster_v);
    }

    #[test]
    fn herding_goals_keep_apart_inside_s() {
        let s = Vec3::new(150.0, 250.0, 150.0);
        let first = herding_goal_apart_m(s, 33.0, &[]);
        let second = herding_goal_apart_m(s, 33.0, &[first]);
        let third = herding_goal_apart_m(s, 33.0, &[first, second]);
        for g in [first, second, third] {
            assert!((g.distance(s) - 33.0).abs() < 1e-9);
        }
        assert!(second.distance(first) > 60.0, "nearly opposite: {}", second.distance(first));
        assert!(third.distance(first) > 40.0 && third.distance(second) > 40.0);
    }

    #[test]
    fn the_picket_stands_between_the_cluster_and_p() {
        let c = Vec3::new(-400.0, 0.0, 0.0);
        let p = picket_point_m(c, Vec3::ZERO, 40.0, 0, 1);
        assert!((p - Vec3::new(-320.0, 0.0, 0.0)).length() < 1e-9);
        // Near P the standoff shrinks: never past 20 m outside P.
        let near = picket_point_m(Vec3::new(-70.0, 0.0, 0.0), Vec3::ZERO, 40.0, 0, 1);
        assert!((near - Vec3::new(-60.0, 0.0, 0.0)).length() < 1e-9);
        let ring = picket_point_m(c, Vec3::ZERO, 40.0, 1, 4);
        assert!((ring.distance(p) - 15.0).abs() < 1e-9);
    }
}
