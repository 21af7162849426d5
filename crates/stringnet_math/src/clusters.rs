//! Clustering the sensed attackers, with cluster ids kept stable over time.
//!
//! 1. **Single linkage** at the connectivity distance `d_c`: attackers `i`, `j` are linked when
//!    `|r_i − r_j| ≤ d_c`; the clusters are the connected components of that graph.
//! 2. **Radius bound**: every cluster's smallest enclosing ball must have radius `≤ ρ_ac` (paper §II:
//!    a herded swarm fits in a ball of radius `ρ_ac`, the ball the net is sized for). A larger
//!    component is split by recursive 2-means seeded along its widest direction (the point farthest
//!    from the ball's centre and the point farthest from that one), until every part fits.
//! 3. **Stable ids** ([`track_clusters`]): new clusters are matched one-to-one to the previous ones
//!    by member overlap (largest first), ties by centroid distance (nearest first), then by the
//!    order of the lists; an unmatched cluster gets a fresh id (`next_id`, counting up). Splits
//!    (a previous cluster's members now in several clusters) and merges (a cluster drawing members
//!    from several previous ones) are reported as [`ClusterEvent`]s.
//!
//! Everything is deterministic: clusters are listed by their smallest member id.
//! `docs/paper_map.md`, "Adversarial attackers, clusters, allocation (issue 10)".
//!
//! # References
//! - V. S. Chipade, D. Panagou, *Herding an adversarial attacking swarm with multiple defender
//!   StringNets* (multi-swarm herding, attackers clustered by connectivity), IEEE CDC 2020.
//! - J. C. Gower, G. J. S. Ross, *Minimum spanning trees and single linkage cluster analysis*,
//!   Applied Statistics 18 (1969).

use serde::{Deserialize, Serialize};

use crate::Vec3;
use crate::enclosing_ball::{Ball, min_enclosing_ball};
use crate::param::{ParamError, positive};

/// A cluster's identity, stable over re-clusterings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct ClusterId(pub u32);

/// Clustering parameters, validated by [`ClusterParams::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClusterParams {
    connectivity_m: f64,
    max_radius_m: f64,
}

impl ClusterParams {
    /// `connectivity_m` (single-linkage distance `d_c`) and `max_radius_m` (`ρ_ac`), both finite
    /// and `> 0`; the error names the field.
    pub fn new(connectivity_m: f64, max_radius_m: f64) -> Result<Self, ParamError> {
        Ok(Self {
            connectivity_m: positive("connectivity_m", connectivity_m)?,
            max_radius_m: positive("max_radius_m", max_radius_m)?,
        })
    }

    /// The connectivity distance `d_c` [m].
    pub fn connectivity_m(&self) -> f64 {
        self.connectivity_m
    }

    /// The largest enclosing radius `ρ_ac` of one cluster [m].
    pub fn max_radius_m(&self) -> f64 {
        self.max_radius_m
    }
}

/// One cluster of attackers, before ids are assigned.
#[derive(Debug, Clone, PartialEq)]
pub struct RawCluster {
    /// Attacker ids of the members, ascending.
    pub members: Vec<usize>,
    /// Mean of the members' positions [m; world].
    pub centroid_m: Vec3,
    /// Centre of the members' smallest enclosing ball [m; world].
    pub ball_centre_m: Vec3,
    /// Radius of that ball [m], `≤ ρ_ac`.
    pub radius_m: f64,
}

/// A cluster with its stable id.
#[derive(Debug, Clone, PartialEq)]
pub struct Cluster {
    /// Stable id.
    pub id: ClusterId,
    /// Members, centroid and enclosing ball.
    pub shape: RawCluster,
}

/// What changed between two clusterings.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum ClusterEvent {
    /// Members of cluster `from` are now in several clusters, `into` (ascending ids; `from` itself
    /// among them when it kept its id).
    Split {
        /// The previous cluster.
        from: ClusterId,
        /// The clusters now holding its members.
        into: Vec<ClusterId>,
    },
    /// Cluster `into` holds members of several previous clusters, `from` (ascending).
    Merged {
        /// The previous clusters.
        from: Vec<ClusterId>,
        /// The cluster now holding them.
        into: ClusterId,
    },
    /// A cluster with a fresh id.
    Appeared(ClusterId),
    /// A previous cluster matched by no new cluster.
    Vanished(ClusterId),
}

/// The result of [`track_clusters`].
#[derive(Debug, Clone, PartialEq)]
pub struct Tracking {
    /// The clusters with their ids, by smallest member id.
    pub clusters: Vec<Cluster>,
    /// The next fresh id to hand out.
    pub next_id: ClusterId,
    /// Splits, merges, appearances and disappearances, in that order.
    pub events: Vec<ClusterEvent>,
}

/// Cluster attackers `ids[k]` at `positions_m[k]` (same length; non-finite positions are left out):
/// single linkage at `d_c`, then larger components split until every ball is `≤ ρ_ac`.
///
/// ```
/// use stringnet_math::{Vec3, clusters::{ClusterParams, cluster_attackers}};
/// let p = [Vec3::ZERO, Vec3::new(10.0, 0.0, 0.0), Vec3::new(500.0, 0.0, 0.0)];
/// let c = cluster_attackers(&[0, 1, 2], &p, ClusterParams::new(30.0, 45.0).unwrap());
/// assert_eq!(c.len(), 2);
/// assert_eq!(c[0].members, vec![0, 1]);
/// assert!((c[0].radius_m - 5.0).abs() < 1e-12);
/// ```
pub fn cluster_attackers(ids: &[usize], positions_m: &[Vec3], params: ClusterParams) -> Vec<RawCluster> {
    let points: Vec<(usize, Vec3)> =
        ids.iter().copied().zip(positions_m.iter().copied()).filter(|(_, p)| p.is_finite()).collect();
    let n = points.len();
    // Union–find over the linkage graph.
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let d2 = params.connectivity_m * params.connectivity_m;
    for i in 0..n {
        for j in i + 1..n {
            if points[i].1.distance_squared(points[j].1) <= d2 {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                if a != b {
                    parent[a.max(b)] = a.min(b);
                }
            }
        }
    }
    let mut components: Vec<Vec<(usize, Vec3)>> = Vec::new();
    let mut component_of_root = vec![usize::MAX; n];
    for (i, point) in points.iter().enumerate() {
        let r = root(&mut parent, i);
        if component_of_root[r] == usize::MAX {
            component_of_root[r] = components.len();
            components.push(Vec::new());
        }
        components[component_of_root[r]].push(*point);
    }
    let mut out = Vec::with_capacity(components.len());
    for c in components {
        split_to_radius(c, params.max_radius_m, &mut out);
    }
    out.sort_by_key(|c| c.members.first().copied().unwrap_or(usize::MAX));
    out
}

/// Push `points` as one cluster if its ball fits in `max_radius_m`, else split in two by 2-means
/// and recurse.
fn split_to_radius(points: Vec<(usize, Vec3)>, max_radius_m: f64, out: &mut Vec<RawCluster>) {
    let positions: Vec<Vec3> = points.iter().map(|p| p.1).collect();
    let Some(ball) = min_enclosing_ball(&positions) else { return };
    if ball.radius_m <= max_radius_m || points.len() < 2 {
        out.push(raw_cluster(&points, ball));
        return;
    }
    let (a, b) = two_means(&points, ball.centre_m);
    split_to_radius(a, max_radius_m, out);
    split_to_radius(b, max_radius_m, out);
}

/// The cluster record of `points` with its enclosing `ball`.
fn raw_cluster(points: &[(usize, Vec3)], ball: Ball) -> RawCluster {
    let mut members: Vec<usize> = points.iter().map(|p| p.0).collect();
    members.sort_unstable();
    let centroid_m = points.iter().map(|p| p.1).sum::<Vec3>() / points.len() as f64;
    RawCluster { members, centroid_m, ball_centre_m: ball.centre_m, radius_m: ball.radius_m }
}

/// Lloyd's 2-means, seeded with the point farthest from `centre_m` and the point farthest from
/// that one (the widest direction); both parts non-empty for ≥ 2 distinct points.
type Part = Vec<(usize, Vec3)>;
fn two_means(points: &[(usize, Vec3)], centre_m: Vec3) -> (Part, Part) {
    let farthest_from = |q: Vec3| {
        let mut best = 0;
        for (k, p) in points.iter().enumerate() {
            if p.1.distance_squared(q) > points[best].1.distance_squared(q) {
                best = k;
            }
        }
        points[best].1
    };
    let mut seed_a = farthest_from(centre_m);
    let mut seed_b = farthest_from(seed_a);
    let mut side = vec![false; points.len()];
    for _ in 0..64 {
        let mut changed = false;
        for (s, p) in side.iter_mut().zip(points) {
            let to_b = p.1.distance_squared(seed_b) < p.1.distance_squared(seed_a);
            changed |= *s != to_b;
            *s = to_b;
        }
        let mean = |want: bool| {
            let (sum, n) = side
                .iter()
                .zip(points)
                .filter(|(s, _)| **s == want)
                .fold((Vec3::ZERO, 0usize), |(s, n), (_, p)| (s + p.1, n + 1));
            (n > 0).then(|| sum / n as f64)
        };
        match (mean(false), mean(true)) {
            (Some(a), Some(b)) => (seed_a, seed_b) = (a, b),
            _ => break,
        }
        if !changed {
            break;
        }
    }
    let (mut a, mut b): (Part, Part) = (Vec::new(), Vec::new());
    for (s, p) in side.iter().zip(points) {
        if *s { b.push(*p) } else { a.push(*p) }
    }
    if a.is_empty() || b.is_empty() {
        // Cannot happen for distinct points (the seeds differ); split by order to make progress.
        let mut all = a;
        all.append(&mut b);
        let rest = all.split_off(all.len() / 2);
        return (all, rest);
    }
    (a, b)
}

/// Give `clusters` ids, matching them to `previous` by member overlap (ties by centroid distance,
/// then list order); unmatched clusters get fresh ids from `next_id`. See the module docs.
///
/// ```
/// use stringnet_math::{Vec3, clusters::*};
/// let params = ClusterParams::new(30.0, 45.0).unwrap();
/// let p = [Vec3::ZERO, Vec3::new(10.0, 0.0, 0.0)];
/// let first = track_clusters(&[], ClusterId(0), cluster_attackers(&[0, 1], &p, params));
/// let q = [Vec3::ZERO, Vec3::new(100.0, 0.0, 0.0)];
/// let next = track_clusters(&first.clusters, first.next_id, cluster_attackers(&[0, 1], &q, params));
/// assert_eq!(next.clusters[0].id, ClusterId(0));
/// assert_eq!(next.events[0], ClusterEvent::Split { from: ClusterId(0), into: vec![ClusterId(0), ClusterId(1)] });
/// ```
pub fn track_clusters(previous: &[Cluster], next_id: ClusterId, clusters: Vec<RawCluster>) -> Tracking {
    let (np, nn) = (previous.len(), clusters.len());
    // Overlap counts by merging the sorted member lists.
    let overlap = |a: &[usize], b: &[usize]| {
        let (mut i, mut j, mut n) = (0, 0, 0usize);
        while i < a.len() && j < b.len() {
            match a[i].cmp(&b[j]) {
                std::cmp::Ordering::Less => i += 1,
                std::cmp::Ordering::Greater => j += 1,
                std::cmp::Ordering::Equal => {
                    n += 1;
                    i += 1;
                    j += 1;
                }
            }
        }
        n
    };
    let mut pairs = Vec::new();
    let mut overlaps = vec![0usize; np * nn];
    for (p, old) in previous.iter().enumerate() {
        for (k, new) in clusters.iter().enumerate() {
            let o = overlap(&old.shape.members, &new.members);
            overlaps[p * nn + k] = o;
            if o > 0 {
                pairs.push((o, old.shape.centroid_m.distance(new.centroid_m), p, k));
            }
        }
    }
    pairs.sort_by(|x, y| y.0.cmp(&x.0).then(x.1.total_cmp(&y.1)).then(x.2.cmp(&y.2)).then(x.3.cmp(&y.3)));
    let mut id_of_new: Vec<Option<ClusterId>> = vec![None; nn];
    let mut old_used = vec![false; np];
    for &(_, _, p, k) in &pairs {
        if !old_used[p] && id_of_new[k].is_none() {
            old_used[p] = true;
            id_of_new[k] = Some(previous[p].id);
        }
    }
    let mut next = next_id;
    let mut appeared = Vec::new();
    let out: Vec<Cluster> = clusters
        .into_iter()
        .zip(&id_of_new)
        .map(|(shape, id)| {
            let id = id.unwrap_or_else(|| {
                let fresh = next;
                next = ClusterId(next.0.saturating_add(1));
                appeared.push(fresh);
                fresh
            });
            Cluster { id, shape }
        })
        .collect();
    let mut events = Vec::new();
    for (p, old) in previous.iter().enumerate() {
        let mut into: Vec<ClusterId> =
            (0..nn).filter(|&k| overlaps[p * nn + k] > 0).map(|k| out[k].id).collect();
        if into.len() > 1 {
            into.sort_unstable();
            events.push(ClusterEvent::Split { from: old.id, into });
        }
    }
    for (k, new) in out.iter().enumerate() {
        let mut from: Vec<ClusterId> =
            (0..np).filter(|&p| overlaps[p * nn + k] > 0).map(|p| previous[p].id).collect();
        if from.len() > 1 {
            from.sort_unstable();
            events.push(ClusterEvent::Merged { from, into: new.id });
        }
    }
    events.extend(appeared.into_iter().map(ClusterEvent::Appeared));
    events.extend(
        previous.iter().zip(&old_used).filter(|(_, u)| !**u).map(|(c, _)| ClusterEvent::Vanished(c.id)),
    );
    Tracking { clusters: out, next_id: next, events }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn point() -> impl Strategy<Value = Vec3> {
        (-300.0..300.0_f64, -300.0..300.0_f64, -100.0..100.0_f64).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    fn ids(n: usize) -> Vec<usize> {
        (0..n).collect()
    }

    proptest! {
        #[test]
        fn clusters_partition_the_attackers_within_the_radius(points in prop::collection::vec(point(), 0..70)) {
            let params = ClusterParams::new(40.0, 45.0).unwrap();
            let c = cluster_attackers(&ids(points.len()), &points, params);
            let mut seen: Vec<usize> = c.iter().flat_map(|c| c.members.clone()).collect();
            seen.sort_unstable();
            prop_assert_eq!(seen, ids(points.len()));
            for cl in &c {
                prop_assert!(cl.radius_m <= 45.0);
                let pts: Vec<Vec3> = cl.members.iter().map(|&i| points[i]).collect();
                prop_assert!(pts.iter().all(|p| p.distance(cl.ball_centre_m) <= cl.radius_m + 1e-9));
            }
        }

        #[test]
        fn single_linkage_gives_the_connected_components_when_no_split_is_needed(points in prop::collection::vec(point(), 0..50)) {
            let params = ClusterParams::new(40.0, 1e6).unwrap();
            let c = cluster_attackers(&ids(points.len()), &points, params);
            let label = |i: usize| c.iter().position(|cl| cl.members.contains(&i));
            for i in 0..points.len() {
                for j in i + 1..points.len() {
                    if points[i].distance(points[j]) <= 40.0 {
                        prop_assert_eq!(label(i), label(j));
                    }
                }
            }
            // Every cluster is connected: each member links to another member (unless alone).
            for cl in &c {
                if cl.members.len() > 1 {
                    for &i in &cl.members {
                        prop_assert!(cl.members.iter().any(|&j| j != i && points[i].distance(points[j]) <= 40.0));
                    }
                }
            }
        }

        #[test]
        fn tracking_the_same_clusters_keeps_every_id(points in prop::collection::vec(point(), 1..40)) {
            let params = ClusterParams::new(40.0, 45.0).unwrap();
            let first = track_clusters(&[], ClusterId(7), cluster_attackers(&ids(points.len()), &points, params));
            prop_assert_eq!(first.next_id.0 as usize, 7 + first.clusters.len());
            let again = track_clusters(&first.clusters, first.next_id, cluster_attackers(&ids(points.len()), &points, params));
            prop_assert_eq!(&again.clusters, &first.clusters);
            prop_assert!(again.events.is_empty());
            // Input order does not matter.
            let rev_ids: Vec<usize> = ids(points.len()).into_iter().rev().collect();
            let rev_pts: Vec<Vec3> = points.iter().rev().copied().collect();
            let rev = cluster_attackers(&rev_ids, &rev_pts, params);
            let fwd = cluster_attackers(&ids(points.len()), &points, params);
            prop_assert_eq!(rev.iter().map(|c| &c.members).collect::<Vec<_>>(), fwd.iter().map(|c| &c.members).collect::<Vec<_>>());
        }
    }

    #[test]
    fn a_cluster_wider_than_rho_ac_is_split_and_ids_follow_splits_and_merges() {
        // One chain of 9 points 20 m apart: linked, but 160 m long, so it must be split.
        let chain: Vec<Vec3> = (0..9).map(|i| Vec3::new(20.0 * i as f64, 0.0, 0.0)).collect();
        let params = ClusterParams::new(25.0, 45.0).unwrap();
        let c = cluster_attackers(&ids(9), &chain, params);
        assert!(c.len() >= 2 && c.iter().all(|c| c.radius_m <= 45.0), "{c:?}");

        let together = [Vec3::ZERO, Vec3::X * 10.0, Vec3::X * 20.0, Vec3::Y * 10.0];
        let t0 = track_clusters(&[], ClusterId(0), cluster_attackers(&ids(4), &together, params));
        assert_eq!(t0.events, vec![ClusterEvent::Appeared(ClusterId(0))]);
        // Attacker 2 leaves: the three that stay keep id 0, the one that left is new.
        let apart = [Vec3::ZERO, Vec3::X * 10.0, Vec3::X * 300.0, Vec3::Y * 10.0];
        let t1 = track_clusters(&t0.clusters, t0.next_id, cluster_attackers(&ids(4), &apart, params));
        assert_eq!(t1.clusters[0].id, ClusterId(0));
        assert_eq!(t1.clusters[0].shape.members, vec![0, 1, 3]);
        assert_eq!(t1.clusters[1].id, ClusterId(1));
        assert_eq!(
            t1.events,
            vec![
                ClusterEvent::Split { from: ClusterId(0), into: vec![ClusterId(0), ClusterId(1)] },
                ClusterEvent::Appeared(ClusterId(1))
            ]
        );
        // Back together: a merge into id 0; id 1 vanishes.
        let t2 = track_clusters(&t1.clusters, t1.next_id, cluster_attackers(&ids(4), &together, params));
        assert_eq!(t2.clusters.len(), 1);
        assert_eq!(t2.clusters[0].id, ClusterId(0));
        assert_eq!(
            t2.events,
            vec![
                ClusterEvent::Merged { from: vec![ClusterId(0), ClusterId(1)], into: ClusterId(0) },
                ClusterEvent::Vanished(ClusterId(1))
            ]
        );
        assert_eq!(t2.next_id, ClusterId(2));
        assert!(ClusterParams::new(0.0, 1.0).unwrap_err().field == "connectivity_m");
        assert!(ClusterParams::new(1.0, f64::NAN).unwrap_err().field == "max_radius_m");
    }
}
