//! Allocating defenders to attacker clusters as teams (bottleneck over the gathering time).
//!
//! Cluster `k` needs a team of `n_k` defenders (Algorithm 1 for the cluster's radius,
//! [`team_size`]) that gathers at `g_k`. Defender `i` needs `T(|r_i − g_k|)` to get there (the
//! time-optimal rest-to-rest time, paper eq. 12, or any non-decreasing time function). An
//! allocation gives every cluster exactly `n_k` distinct defenders; spare defenders are reserves.
//! It minimises the latest gathering time `max_k max_{i ∈ team k} T_ik` (bottleneck), ties by the
//! sum of the gathering times — the multi-team form of the paper's `T_d` (§IV-1).
//!
//! **Exact algorithm:** expand cluster `k` into `n_k` identical slots and solve the bottleneck
//! assignment slots × defenders with [`crate::assignment`] (threshold search with Hopcroft–Karp,
//! then the min-sum assignment below the threshold), `O(S² N)` for `S` slots and `N` defenders.
//!
//! **Too few defenders:** clusters are served in order of urgency — the smallest
//! `time_to_protected_s` first (ties by cluster id) — each with its whole team if the defenders
//! left suffice, otherwise it is skipped and reported in [`Allocation::unserved`] (a partial team
//! cannot meet Condition 1). Later, smaller teams may still be served.
//!
//! **Re-allocation** ([`reallocate_teams`]): after a split, a merge or the loss of a defender, the
//! bottleneck is solved again; among the allocations reaching that bottleneck, the one that moves
//! the fewest defenders away from their previous cluster is kept (ties by the sum). Previous
//! cluster ids are first mapped through the tracking events ([`carry_over`]): the defenders of a
//! merged cluster follow it into the cluster that absorbed it.
//!
//! `docs/paper_map.md`, "Adversarial attackers, clusters, allocation (issue 10)".
//!
//! # References
//! - V. S. Chipade, D. Panagou, *Herding an adversarial attacking swarm with multiple defender
//!   StringNets*, IEEE CDC 2020 (team allocation to clusters).
//! - R. Burkard, M. Dell'Amico, S. Martello, *Assignment Problems*, SIAM 2009, §6.2.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::Vec3;
use crate::assignment::{AssignmentError, AssignmentWorkspace, CostMatrix};
use crate::clusters::{ClusterEvent, ClusterId};
use crate::min_defenders::{
    MinDefendersError, RadiusRule, StartRule, TABLE_MAX_N, min_defenders, sphere_radius_m,
};

/// Clusters smaller than this radius [m] (e.g. one attacker, radius 0) are sized as this radius.
pub const MIN_CLUSTER_RADIUS_M: f64 = 1.0;

/// The least closing tolerance [m] a team is sized for: its sphere's longest edge `L_max` stays
/// `2 ×` this below R̄_sb, so that `b_close = min(b_d, (R̄_sb − L_max)/2)` (`docs/paper_map.md`,
/// "Enclosing") is at least this. A team sized right at Condition 1's boundary (`L_max` within
/// millimetres of R̄_sb) could never pass its close test, and its stalled enclosing's morph would
/// hold its strings at R̄_sb, where tracking errors of millimetres break Condition 1.
pub const MIN_CLOSING_TOLERANCE_M: f64 = 1.0;

/// What one cluster needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TeamDemand {
    /// The cluster.
    pub cluster: ClusterId,
    /// Where its team gathers [m; world].
    pub gathering_point_m: Vec3,
    /// Team size `n_k` (≥ 1).
    pub team_size: usize,
    /// Time [s] the cluster needs to reach `P` (its urgency when defenders are too few).
    pub time_to_protected_s: f64,
}

/// One defender available for allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AvailableDefender {
    /// Defender id (its index in the scenario).
    pub id: usize,
    /// Position [m; world].
    pub position_m: Vec3,
}

/// An allocation of defenders to clusters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Allocation {
    /// `(defender id, cluster)` for every allocated defender, by defender id.
    pub teams: Vec<(usize, ClusterId)>,
    /// Unallocated defenders (reserves), ascending ids.
    pub reserves: Vec<usize>,
    /// Clusters left without a team for lack of defenders, in priority order.
    pub unserved: Vec<ClusterId>,
    /// The latest gathering time over every team [s] (0 when no team).
    pub latest_gathering_s: f64,
    /// The sum of the allocated defenders' gathering times [s].
    pub total_gathering_s: f64,
}

impl Allocation {
    /// The cluster of defender `id`, `None` for a reserve.
    pub fn cluster_of(&self, id: usize) -> Option<ClusterId> {
        self.teams.iter().find(|(d, _)| *d == id).map(|(_, c)| *c)
    }
}

/// Why an allocation could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AllocationError {
    /// A time or position was not finite (or a team size was 0).
    #[error("{field} = {value}: must be {allowed}")]
    Invalid {
        /// The input field.
        field: String,
        /// The rejected value, as text.
        value: String,
        /// What is allowed.
        allowed: &'static str,
    },
    /// The assignment solver rejected the cost matrix.
    #[error(transparent)]
    Assignment(#[from] AssignmentError),
    /// Algorithm 1 failed for a cluster radius.
    #[error(transparent)]
    MinDefenders(#[from] MinDefendersError),
}

/// Team size for a cluster of radius `cluster_radius_m` (floored at [`MIN_CLUSTER_RADIUS_M`]):
/// the sphere radius ρ_sn by `rule` with tracking error `tracking_error_m` and edge limit
/// `max_edge_m`, then Algorithm 1 (table search) for the edge limit `max_edge_m` less
/// `2 ×` [`MIN_CLOSING_TOLERANCE_M`] (the smallest team whose sphere leaves room to close).
///
/// ```
/// use stringnet_math::allocation::team_size;
/// use stringnet_math::min_defenders::RadiusRule;
/// // The default scenario's swarm (ρ_ac = 45 m, b_d = 10 m, R̄_sb = 84.6 m): the icosahedron.
/// assert_eq!(team_size(45.0, 10.0, 84.6, RadiusRule::Conservative).unwrap(), 12);
/// assert!(team_size(5.0, 10.0, 84.6, RadiusRule::Conservative).unwrap() <= 12);
/// ```
pub fn team_size(
    cluster_radius_m: f64,
    tracking_error_m: f64,
    max_edge_m: f64,
    rule: RadiusRule,
) -> Result<usize, AllocationError> {
    let radius = if cluster_radius_m.is_finite() {
        cluster_radius_m.max(MIN_CLUSTER_RADIUS_M)
    } else {
        cluster_radius_m
    };
    let rho_sn =
        sphere_radius_m(rule, radius, tracking_error_m, max_edge_m).map_err(MinDefendersError::from)?;
    let closable_edge_m = max_edge_m - 2.0 * MIN_CLOSING_TOLERANCE_M;
    Ok(min_defenders(closable_edge_m, rho_sn, StartRule::Table, TABLE_MAX_N)?.n_defenders)
}

/// Map a previous allocation's clusters through tracking `events`: a defender of a cluster that
/// merged into another now belongs to the absorbing cluster; splits keep the id that the tracker
/// kept, so nothing changes for them.
pub fn carry_over(previous: &[(usize, ClusterId)], events: &[ClusterEvent]) -> Vec<(usize, ClusterId)> {
    previous
        .iter()
        .map(|&(d, c)| {
            let merged = events.iter().find_map(|e| match e {
                ClusterEvent::Merged { from, into } if from.contains(&c) => Some(*into),
                _ => None,
            });
            (d, merged.unwrap_or(c))
        })
        .collect()
}

/// The exact bottleneck allocation (ties by the sum). See the module docs for the rule when the
/// defenders are too few.
///
/// # Errors
/// A non-finite position, time or gathering time, or a team size of 0.
///
/// ```
/// use stringnet_math::{Vec3, clusters::ClusterId, allocation::*};
/// let defenders: Vec<AvailableDefender> = (0..4)
///     .map(|i| AvailableDefender { id: i, position_m: Vec3::new(10.0 * i as f64, 0.0, 0.0) })
///     .collect();
/// let demand = |k, x: f64| TeamDemand { cluster: ClusterId(k), gathering_point_m: Vec3::new(x, 0.0, 0.0), team_size: 2, time_to_protected_s: 60.0 };
/// let a = allocate_teams(&defenders, &[demand(0, -5.0), demand(1, 35.0)], |d| d).unwrap();
/// assert_eq!(a.teams, vec![(0, ClusterId(0)), (1, ClusterId(0)), (2, ClusterId(1)), (3, ClusterId(1))]);
/// assert_eq!(a.latest_gathering_s, 15.0);
/// ```
pub fn allocate_teams(
    defenders: &[AvailableDefender],
    demands: &[TeamDemand],
    time_s: impl Fn(f64) -> f64,
) -> Result<Allocation, AllocationError> {
    reallocate_teams(defenders, demands, time_s, &[])
}

/// The exact bottleneck allocation that, among those reaching the bottleneck, keeps the most
/// defenders in their `previous` cluster (`(defender id, cluster)`, already mapped through
/// [`carry_over`]), ties by the sum. Lost defenders are simply absent from `defenders`.
///
/// # Errors
/// As [`allocate_teams`].
pub fn reallocate_teams(
    defenders: &[AvailableDefender],
    demands: &[TeamDemand],
    time_s: impl Fn(f64) -> f64,
    previous: &[(usize, ClusterId)],
) -> Result<Allocation, AllocationError> {
    check_inputs(defenders, demands)?;
    let served = served_demands(defenders.len(), demands);
    let slots: Vec<&TeamDemand> = served.iter().flat_map(|d| std::iter::repeat_n(*d, d.team_size)).collect();
    let (rows, cols) = (slots.len(), defenders.len());
    // One time per (cluster, defender), copied to the cluster's identical slot rows.
    let mut cost = Vec::with_capacity(rows * cols);
    for demand in &served {
        let start = cost.len();
        for d in defenders {
            let t = time_s(d.position_m.distance(demand.gathering_point_m));
            if !t.is_finite() {
                return Err(AllocationError::Invalid {
                    field: format!("time_s(defender {})", d.id),
                    value: t.to_string(),
                    allowed: "finite",
                });
            }
            cost.push(t);
        }
        for _ in 1..demand.team_size {
            cost.extend_from_within(start..start + cols);
        }
    }
    let matrix = CostMatrix::new(rows, cols, cost)?;
    let mut ws = AssignmentWorkspace::new();
    // Every entry is finite and rows ≤ cols, so an assignment always exists.
    let Some(mut best) = ws.bottleneck(&matrix) else {
        return Err(AllocationError::Invalid {
            field: "cost".into(),
            value: "no assignment".into(),
            allowed: "finite",
        });
    };
    if !previous.is_empty() && rows > 0 {
        // Lexicographic: fewest moves first, then the sum, below the bottleneck.
        let threshold = best.max_cost;
        let max_finite = (0..rows).flat_map(|r| matrix.row(r).iter().copied()).fold(0.0_f64, f64::max);
        let penalty = (rows as f64) * max_finite + 1.0;
        let mut masked = Vec::with_capacity(rows * cols);
        for (r, slot) in slots.iter().enumerate() {
            for (c, d) in defenders.iter().enumerate() {
                let t = matrix.get(r, c);
                let kept = previous.iter().any(|&(id, k)| id == d.id && k == slot.cluster);
                masked.push(if t > threshold {
                    f64::INFINITY
                } else if kept {
                    t
                } else {
                    t + penalty
                });
            }
        }
        if let Some(stable) = ws.min_sum(&CostMatrix::new(rows, cols, masked)?) {
            let (max_cost, total_cost) = matrix.evaluate(&stable.slot_of);
            best = crate::assignment::Assignment { slot_of: stable.slot_of, max_cost, total_cost };
        }
    }
    let mut teams: Vec<(usize, ClusterId)> =
        best.slot_of.iter().enumerate().map(|(r, &c)| (defenders[c].id, slots[r].cluster)).collect();
    teams.sort_unstable_by_key(|t| t.0);
    let mut reserves: Vec<usize> = defenders
        .iter()
        .map(|d| d.id)
        .filter(|id| teams.binary_search_by_key(id, |t| t.0).is_err())
        .collect();
    reserves.sort_unstable();
    let unserved = priority_order(demands)
        .into_iter()
        .filter(|d| !served.iter().any(|s| s.cluster == d.cluster))
        .map(|d| d.cluster)
        .collect();
    Ok(Allocation {
        teams,
        reserves,
        unserved,
        latest_gathering_s: if rows == 0 { 0.0 } else { best.max_cost },
        total_gathering_s: best.total_cost,
    })
}

/// Reject non-finite positions and times and empty teams.
fn check_inputs(defenders: &[AvailableDefender], demands: &[TeamDemand]) -> Result<(), AllocationError> {
    let invalid =
        |field: String, value: String, allowed| Err(AllocationError::Invalid { field, value, allowed });
    for d in defenders {
        if !d.position_m.is_finite() {
            return invalid(format!("defender {}.position_m", d.id), format!("{:?}", d.position_m), "finite");
        }
    }
    for d in demands {
        if !d.gathering_point_m.is_finite() {
            return invalid(
                format!("cluster {}.gathering_point_m", d.cluster.0),
                format!("{:?}", d.gathering_point_m),
                "finite",
            );
        }
        if !d.time_to_protected_s.is_finite() {
            return invalid(
                format!("cluster {}.time_to_protected_s", d.cluster.0),
                d.time_to_protected_s.to_string(),
                "finite",
            );
        }
        if d.team_size == 0 {
            return invalid(format!("cluster {}.team_size", d.cluster.0), "0".into(), ">= 1");
        }
    }
    Ok(())
}

/// Demands by urgency: smallest time to `P` first, ties by cluster id.
fn priority_order(demands: &[TeamDemand]) -> Vec<&TeamDemand> {
    let mut order: Vec<&TeamDemand> = demands.iter().collect();
    order.sort_by(|a, b| {
        a.time_to_protected_s.total_cmp(&b.time_to_protected_s).then(a.cluster.cmp(&b.cluster))
    });
    order
}

/// The demands served with `n_defenders`: by priority, each whole team that still fits.
fn served_demands(n_defenders: usize, demands: &[TeamDemand]) -> Vec<&TeamDemand> {
    let mut left = n_defenders;
    let mut served = Vec::new();
    for d in priority_order(demands) {
        if d.team_size <= left {
            left -= d.team_size;
            served.push(d);
        }
    }
    served
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::time_optimal::rest_to_rest_time_s;
    use proptest::prelude::*;

    fn t_opt(d: f64) -> f64 {
        rest_to_rest_time_s(d, 16.8, 0.2)
    }

    /// Brute force over every map defender → cluster or reserve with exact team sizes:
    /// the lexicographic minimum of (latest, sum).
    fn brute_force(defenders: &[AvailableDefender], demands: &[TeamDemand]) -> (f64, f64) {
        let k = demands.len();
        let n = defenders.len();
        let mut best = (f64::INFINITY, f64::INFINITY);
        let total = (k + 1).pow(n as u32);
        for code in 0..total {
            let mut c = code;
            let mut counts = vec![0usize; k];
            let (mut max, mut sum) = (0.0_f64, 0.0);
            for d in defenders {
                let choice = c % (k + 1);
                c /= k + 1;
                if choice < k {
                    counts[choice] += 1;
                    let t = t_opt(d.position_m.distance(demands[choice].gathering_point_m));
                    max = max.max(t);
                    sum += t;
                }
            }
            if counts.iter().zip(demands).all(|(c, d)| *c == d.team_size)
                && (max < best.0 || (max == best.0 && sum < best.1))
            {
                best = (max, sum);
            }
        }
        best
    }

    fn p() -> impl Strategy<Value = Vec3> {
        (-200.0..200.0_f64, -200.0..200.0_f64, 0.0..100.0_f64).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn exact_allocation_matches_brute_force_on_small_cases(
            positions in prop::collection::vec(p(), 1..=8),
            goals in prop::collection::vec((p(), 1usize..4), 1..=3),
        ) {
            let defenders: Vec<AvailableDefender> =
                positions.iter().enumerate().map(|(id, &position_m)| AvailableDefender { id, position_m }).collect();
            let demands: Vec<TeamDemand> = goals.iter().enumerate().map(|(k, &(g, n))| TeamDemand {
                cluster: ClusterId(k as u32), gathering_point_m: g, team_size: n, time_to_protected_s: k as f64,
            }).collect();
            let a = allocate_teams(&defenders, &demands, t_opt).unwrap();
            // Oracle on the served clusters only (the priority rule decides which are served).
            let served: Vec<TeamDemand> =
                demands.iter().filter(|d| !a.unserved.contains(&d.cluster)).copied().collect();
            let (max, sum) = brute_force(&defenders, &served);
            if served.is_empty() {
                prop_assert!(a.teams.is_empty());
            } else {
                prop_assert!((a.latest_gathering_s - max).abs() <= 1e-9, "{} vs {}", a.latest_gathering_s, max);
                prop_assert!((a.total_gathering_s - sum).abs() <= 1e-6 * sum.max(1.0), "{} vs {}", a.total_gathering_s, sum);
            }
            for d in &served {
                prop_assert_eq!(a.teams.iter().filter(|t| t.1 == d.cluster).count(), d.team_size);
            }
            prop_assert_eq!(a.teams.len() + a.reserves.len(), defenders.len());
            // Unserved clusters are exactly those that did not fit, in priority order.
            let needed: usize = served.iter().map(|d| d.team_size).sum();
            prop_assert!(needed <= defenders.len());
            for u in &a.unserved {
                let d = demands.iter().find(|d| d.cluster == *u).unwrap();
                let before: usize = served.iter().filter(|s| s.time_to_protected_s < d.time_to_protected_s).map(|s| s.team_size).sum();
                prop_assert!(before + d.team_size > defenders.len());
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn reallocation_reaches_the_same_bottleneck_and_keeps_an_optimal_allocation_unchanged(
            positions in prop::collection::vec(p(), 1..=12),
            goals in prop::collection::vec((p(), 1usize..4), 1..=3),
            lost in 0usize..12,
        ) {
            let defenders: Vec<AvailableDefender> =
                positions.iter().enumerate().map(|(id, &position_m)| AvailableDefender { id, position_m }).collect();
            let demands: Vec<TeamDemand> = goals.iter().enumerate().map(|(k, &(g, n))| TeamDemand {
                cluster: ClusterId(k as u32), gathering_point_m: g, team_size: n, time_to_protected_s: k as f64,
            }).collect();
            let fresh = allocate_teams(&defenders, &demands, t_opt).unwrap();
            let same = reallocate_teams(&defenders, &demands, t_opt, &fresh.teams).unwrap();
            prop_assert_eq!(&same.teams, &fresh.teams);
            // After losing one defender: the fresh optimum's bottleneck, and no more moves than needed
            // (every kept defender that could stay within the bottleneck does, checked by count).
            let left: Vec<AvailableDefender> = defenders.iter().copied().filter(|d| d.id != lost).collect();
            let again = reallocate_teams(&left, &demands, t_opt, &fresh.teams).unwrap();
            let optimum = allocate_teams(&left, &demands, t_opt).unwrap();
            prop_assert!((again.latest_gathering_s - optimum.latest_gathering_s).abs() <= 1e-12);
            let kept = |a: &Allocation| a.teams.iter().filter(|t| fresh.cluster_of(t.0) == Some(t.1)).count();
            prop_assert!(kept(&again) >= kept(&optimum));
        }
    }

    #[test]
    fn too_few_defenders_serve_the_most_urgent_cluster_first() {
        let defenders: Vec<AvailableDefender> =
            (0..5).map(|i| AvailableDefender { id: i, position_m: Vec3::new(i as f64, 0.0, 0.0) }).collect();
        let d = |k, size, urgency| TeamDemand {
            cluster: ClusterId(k),
            gathering_point_m: Vec3::new(100.0 * k as f64, 0.0, 0.0),
            team_size: size,
            time_to_protected_s: urgency,
        };
        let a = allocate_teams(&defenders, &[d(0, 4, 90.0), d(1, 4, 30.0), d(2, 1, 60.0)], t_opt).unwrap();
        assert_eq!(a.unserved, vec![ClusterId(0)]);
        assert_eq!(a.teams.iter().filter(|t| t.1 == ClusterId(1)).count(), 4);
        assert_eq!(a.teams.iter().filter(|t| t.1 == ClusterId(2)).count(), 1);
        assert!(a.reserves.is_empty());
        let bad = allocate_teams(&defenders, &[d(0, 0, 1.0)], t_opt).unwrap_err();
        assert!(bad.to_string().starts_with("cluster 0.team_size"), "{bad}");
    }

    #[test]
    fn reallocation_keeps_teams_where_the_bottleneck_allows_and_follows_merges() {
        // Two clusters at x = ±100; defenders symmetric, so several optimal allocations exist.
        let defenders: Vec<AvailableDefender> = [-90.0, -80.0, 80.0, 90.0, 0.0, 1.0]
            .iter()
            .enumerate()
            .map(|(id, &x)| AvailableDefender { id, position_m: Vec3::new(x, 0.0, 0.0) })
            .collect();
        let demand = |k: u32, x: f64, n| TeamDemand {
            cluster: ClusterId(k),
            gathering_point_m: Vec3::new(x, 0.0, 0.0),
            team_size: n,
            time_to_protected_s: 50.0,
        };
        let demands = [demand(0, -100.0, 2), demand(1, 100.0, 2)];
        let fresh = allocate_teams(&defenders, &demands, t_opt).unwrap();
        assert_eq!(fresh.reserves, vec![4, 5]);
        // Defender 1 is lost: a reserve replaces it; 0, 2, 3 keep their clusters.
        let left: Vec<AvailableDefender> = defenders.iter().copied().filter(|d| d.id != 1).collect();
        let again = reallocate_teams(&left, &demands, t_opt, &fresh.teams).unwrap();
        for id in [0, 2, 3] {
            assert_eq!(again.cluster_of(id), fresh.cluster_of(id), "defender {id}");
        }
        assert_eq!(again.teams.len(), 4);
        // A merge of 1 into 0: defenders of 1 now count as 0's.
        let merged = carry_over(
            &fresh.teams,
            &[ClusterEvent::Merged { from: vec![ClusterId(0), ClusterId(1)], into: ClusterId(0) }],
        );
        assert!(merged.iter().all(|t| t.1 == ClusterId(0)));
        // The bottleneck is never worse than the fresh one for the same inputs.
        let fresh_left = allocate_teams(&left, &demands, t_opt).unwrap();
        assert!((again.latest_gathering_s - fresh_left.latest_gathering_s).abs() < 1e-12);
        assert!(team_size(f64::NAN, 10.0, 84.6, RadiusRule::Conservative).is_err());
    }

    #[test]
    fn every_team_sized_leaves_its_sphere_room_to_close() {
        use crate::min_defenders::stored_r_rel_table;
        let (b_d, r_bar) = (10.0, 84.6);
        // A radius whose tetrahedron's longest edge is 2 mm below R̄_sb (the design a battery
        // episode hit): Algorithm 1 alone gives 4, which could never close; the sizing gives more.
        let tetrahedron_r_rel = stored_r_rel_table().iter().find(|r| r.n == 4).unwrap().r_max_rel;
        let rho_sn_at_boundary = (r_bar - 0.002) / tetrahedron_r_rel;
        let radius = (rho_sn_at_boundary.powi(2) - r_bar * r_bar / 3.0).sqrt() - b_d;
        assert_eq!(
            min_defenders(r_bar, rho_sn_at_boundary, StartRule::Table, TABLE_MAX_N).unwrap().n_defenders,
            4
        );
        assert!(team_size(radius, b_d, r_bar, RadiusRule::Conservative).unwrap() > 4);
        for k in 0..=440 {
            let radius = 0.1 * k as f64;
            let n = team_size(radius, b_d, r_bar, RadiusRule::Conservative).unwrap();
            let rho_sn =
                sphere_radius_m(RadiusRule::Conservative, radius.max(MIN_CLUSTER_RADIUS_M), b_d, r_bar)
                    .unwrap();
            let l_max = stored_r_rel_table().iter().find(|r| r.n == n).unwrap().r_max_rel * rho_sn;
            assert!(
                l_max <= r_bar - 2.0 * MIN_CLOSING_TOLERANCE_M,
                "radius {radius}: N = {n}, L_max = {l_max}"
            );
        }
    }
}
