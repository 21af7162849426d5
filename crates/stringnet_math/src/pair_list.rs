//! A Verlet pair list (the neighbour list of molecular dynamics, with a skin: Verlet, *Phys. Rev.*
//! 159, 1967): every pair of points within `cutoff + skin` of each other when the list was built,
//! kept while no point has moved more than half the skin since (`docs/performance.md`, "Pair
//! list"). A pair farther than `cutoff + skin` at the build is then still farther than `cutoff`,
//! so the list holds every pair within `cutoff` now: a sum over the list's pairs, culled at
//! `cutoff`, takes exactly the terms of a sum over every pair, in the list's order (ascending
//! `(i, j)`, `i < j`, the order of a double loop).
//!
//! Defenders move at most `v̄_d dt` (0.1 m at the default step) per step, so with a skin of a few
//! metres the list is rebuilt every few tens of steps, and a step checks `N` displacements and
//! the few listed pairs instead of sorting and sweeping.
//!
//! Round-off: the displacement allowed is half the skin less a relative 1e-9 and an absolute
//! 1e-12 of the largest coordinate at the build (round-off in a coordinate difference is below
//! 1e-15 of that), so a rounding cannot hide a pair; a list that cannot keep that margin (a skin
//! of 0) is rebuilt at every call. A non-finite point fails the displacement test and rebuilds
//! the list at every call; its pairs are never listed (their distances are NaN or infinite).

use crate::Vec3;
use crate::spatial_grid::{SpatialGrid, sweep_pairs_along_x};

/// Above this many points a rebuild finds the pairs through the hash grid, at or below it by the
/// sweep along `x` (callgrind over the first seconds of the large scenarios: the grid costs more
/// at 100 points, less at 200; `docs/performance.md`).
pub const GRID_ABOVE_POINTS: usize = 150;

/// The list and its build (see the module docs); rebuildable at any time, so not state: any
/// contents give the same pairs within the cut-off.
///
/// ```
/// use stringnet_math::{Vec3, pair_list::PairList};
/// let mut points = vec![Vec3::ZERO, Vec3::new(3.0, 0.0, 0.0), Vec3::new(9.0, 0.0, 0.0)];
/// let mut list = PairList::default();
/// // Cut-off 4 m, skin 4 m: pairs within 8 m are listed.
/// assert_eq!(list.pairs(&points, 4.0, 4.0), &[(0, 1), (1, 2)]);
/// points[2].x = 8.0; // moved 1 m < 2 m: the list is kept
/// assert_eq!(list.pairs(&points, 4.0, 4.0), &[(0, 1), (1, 2)]);
/// assert_eq!(list.rebuilds(), 1);
/// ```
#[derive(Debug, Clone)]
pub struct PairList {
    grid_above: usize,
    /// The points at the last build [m].
    built_at_m: Vec<Vec3>,
    /// `cutoff + skin` at the last build [m].
    radius_m: f64,
    /// The absolute round-off slack of the last build [m].
    slack_m: f64,
    /// Pairs `(i, j)`, `i < j`, ascending, within `radius_m` at the last build.
    pairs: Vec<(usize, usize)>,
    order_by_x: Vec<usize>,
    grid: SpatialGrid,
    neighbours: Vec<usize>,
    rebuilds: u64,
}

impl Default for PairList {
    fn default() -> Self {
        Self::with_grid_above(GRID_ABOVE_POINTS)
    }
}

impl PairList {
    /// An empty list whose rebuilds use the hash grid above `grid_above` points (the sweep along
    /// `x` at or below it); [`GRID_ABOVE_POINTS`] by default.
    pub fn with_grid_above(grid_above: usize) -> Self {
        Self {
            grid_above,
            built_at_m: Vec::new(),
            radius_m: f64::NAN,
            slack_m: 0.0,
            pairs: Vec::new(),
            order_by_x: Vec::new(),
            grid: SpatialGrid::default(),
            neighbours: Vec::new(),
            rebuilds: 0,
        }
    }

    /// A superset of the pairs `(i, j)`, `i < j`, of `points_m` whose squared distance is below
    /// `cutoff_m²`, ascending: the kept list if it still covers `points_m` at `|cutoff_m|`, else
    /// the list rebuilt for `|cutoff_m| + skin_m` (a negative or NaN skin counts as 0; a NaN
    /// cut-off lists no pair, as no squared distance is below NaN).
    pub fn pairs(&mut self, points_m: &[Vec3], cutoff_m: f64, skin_m: f64) -> &[(usize, usize)] {
        let cutoff_m = cutoff_m.abs();
        if !self.covers(points_m, cutoff_m) {
            self.rebuild(points_m, cutoff_m + skin_m.max(0.0));
        }
        &self.pairs
    }

    /// How many times the list was built.
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    /// Whether every pair within `cutoff_m` of `points_m` is listed: the same points, and none
    /// moved more than half of `radius_m − cutoff_m` (less the slack) since the build.
    fn covers(&self, points_m: &[Vec3], cutoff_m: f64) -> bool {
        if points_m.len() != self.built_at_m.len() {
            return false;
        }
        let half_skin = 0.5 * (self.radius_m - cutoff_m) * (1.0 - 1e-9) - self.slack_m;
        // Also rejects NaN (no build yet, or a non-finite cut-off).
        if half_skin.is_nan() || half_skin <= 0.0 {
            return false;
        }
        let allowed_sq = half_skin * half_skin;
        points_m.iter().zip(&self.built_at_m).all(|(p, b)| p.distance_squared(*b) <= allowed_sq)
    }

    fn rebuild(&mut self, points_m: &[Vec3], radius_m: f64) {
        self.rebuilds += 1;
        self.built_at_m.clear();
        self.built_at_m.extend_from_slice(points_m);
        self.radius_m = radius_m;
        let scale =
            points_m.iter().filter(|p| p.is_finite()).map(|p| p.abs().max_element()).fold(0.0, f64::max);
        self.slack_m = 1e-12 * (1.0 + scale + radius_m.abs());
        self.pairs.clear();
        let radius_sq = radius_m * radius_m;
        if points_m.len() > self.grid_above {
            self.grid.rebuild(points_m, radius_m);
            for (i, p) in points_m.iter().enumerate() {
                self.grid.neighbours_within(*p, radius_m, &mut self.neighbours);
                self.pairs.extend(self.neighbours.iter().filter(|&&j| j > i).map(|&j| (i, j)));
            }
            return;
        }
        let pairs = &mut self.pairs;
        sweep_pairs_along_x(points_m, &mut self.order_by_x, radius_sq, |i, j, d2, bound_sq| {
            if d2 < radius_sq {
                pairs.push((i.min(j), i.max(j)));
            }
            bound_sq
        });
        pairs.sort_unstable();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn point(extent: f64) -> impl Strategy<Value = Vec3> {
        (-extent..extent, -extent..extent, -extent..extent).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    /// Every pair within `cutoff_m` by the double loop, ascending.
    fn brute_force(points: &[Vec3], cutoff_m: f64) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for i in 0..points.len() {
            for j in i + 1..points.len() {
                if points[i].distance_squared(points[j]) < cutoff_m * cutoff_m {
                    out.push((i, j));
                }
            }
        }
        out
    }

    proptest! {
        /// Claim: along any motion, the list's pairs culled at the cut-off are the double loop's
        /// pairs exactly (same pairs, same order), through the sweep and through the grid, for
        /// any skin (0, negative and NaN included: rebuilt every call) and cut-offs that change
        /// (negative ones too: the double loop compares with their square).
        #[test]
        fn culled_pairs_equal_brute_force_along_a_motion(
            start in prop::collection::vec(point(60.0), 0..50),
            clustered in prop::collection::vec(point(3.0), 0..10),
            steps in prop::collection::vec((prop::collection::vec(point(1.5), 61), -12.0..12.0f64), 1..25),
            skin in prop::sample::select(vec![f64::NAN, -1.0, 0.0, 0.5, 3.0, 10.0]),
            grid_above in prop::sample::select(vec![0usize, usize::MAX]),
        ) {
            let mut points: Vec<Vec3> = start.into_iter().chain(clustered).collect();
            if let Some(&p) = points.first() {
                points.push(p);
            }
            let mut list = PairList::with_grid_above(grid_above);
            for (moves, cutoff) in steps {
                for (p, d) in points.iter_mut().zip(&moves) {
                    *p += *d;
                }
                let culled: Vec<(usize, usize)> = list
                    .pairs(&points, cutoff, skin)
                    .iter()
                    .copied()
                    .filter(|&(i, j)| points[i].distance_squared(points[j]) < cutoff * cutoff)
                    .collect();
                prop_assert_eq!(culled, brute_force(&points, cutoff));
            }
        }
    }

    #[test]
    fn small_moves_keep_the_list_and_a_larger_move_or_cutoff_rebuilds_it() {
        let mut points = vec![Vec3::ZERO, Vec3::new(5.0, 0.0, 0.0), Vec3::new(0.0, 20.0, 0.0)];
        let mut list = PairList::default();
        assert_eq!(list.pairs(&points, 6.0, 4.0), &[(0, 1)]);
        for _ in 0..19 {
            points[2].y -= 0.1;
            list.pairs(&points, 6.0, 4.0);
        }
        assert_eq!(list.rebuilds(), 1, "1.9 m < half the skin: kept");
        points[2].y -= 0.2;
        assert_eq!(list.pairs(&points, 6.0, 4.0), &[(0, 1)]);
        assert_eq!(list.rebuilds(), 2, "2.1 m > half the skin: rebuilt");
        list.pairs(&points, 9.0, 4.0);
        assert_eq!(list.rebuilds(), 2, "unmoved, a larger cut-off within the listed 10 m: kept");
        list.pairs(&points, 12.0, 4.0);
        assert_eq!(list.rebuilds(), 3, "a cut-off the list cannot cover: rebuilt");
        points.push(Vec3::ZERO);
        list.pairs(&points, 12.0, 4.0);
        assert_eq!(list.rebuilds(), 4, "a new point: rebuilt");
        points[0] = Vec3::NAN;
        assert_eq!(list.pairs(&points, 12.0, 4.0), &[(1, 3)]);
        list.pairs(&points, 12.0, 4.0);
        assert_eq!(list.rebuilds(), 6, "a non-finite point: rebuilt at every call");
    }
}
