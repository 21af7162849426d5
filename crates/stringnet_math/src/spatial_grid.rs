//! A uniform hash grid for neighbour queries within a radius (`docs/performance.md`, "Spatial
//! grid"): every pairwise term with a cut-off (defender–defender avoidance) costs
//! O(N · neighbours) instead of O(N²) at large team sizes; the closest-pair metric is a sweep
//! along `x` ([`closest_pair_sq`]).
//!
//! Points are binned by their cell `⌊x / cell_m⌋` (per axis); cells are hashed into a table of a
//! power-of-two size ≥ 2 N, so the grid needs no bounding box and stays small however far apart
//! the points are. Two cells may share a bucket: a query visiting a cell takes from its bucket
//! only the points of that cell (so none twice), then filters on the exact squared distance. Rebuilt per step; after the first rebuilds at a given
//! point count it allocates nothing.
//!
//! Exactness: [`SpatialGrid::neighbours_within`] returns exactly the ids `j` with
//! `|p_j − c|² < r²` (computed as `(p_j − c)·(p_j − c)`, the same expression as a brute-force
//! loop), sorted ascending, so a sum over them in that order equals the brute-force sum to the
//! last bit (terms beyond the cut-off being exactly zero). Cell ranges are taken over the ball
//! grown by a relative 1e-9, so round-off in the squared distance cannot hide a neighbour in an
//! unvisited cell. Non-finite points are never reported.

use crate::Vec3;

/// Queries touching more cells than this scan every point instead.
const MAX_QUERY_CELLS: i64 = 64;

/// A uniform hash grid over a point set (see the module docs).
///
/// ```
/// use stringnet_math::{Vec3, spatial_grid::SpatialGrid};
/// let points = [Vec3::ZERO, Vec3::new(100.0, 0.0, 0.0), Vec3::new(3.0, 0.0, 0.0)];
/// let mut grid = SpatialGrid::default();
/// grid.rebuild(&points, 5.0);
/// let mut near = Vec::new();
/// grid.neighbours_within(Vec3::new(1.0, 0.0, 0.0), 2.5, &mut near);
/// assert_eq!(near, vec![0, 2]);
/// ```
#[derive(Debug, Clone, Default)]
pub struct SpatialGrid {
    cell_m: f64,
    mask: usize,
    points: Vec<Vec3>,
    /// `starts[b]..starts[b + 1]` indexes `items` for bucket `b`.
    starts: Vec<u32>,
    /// Point ids ordered by bucket (ascending id within a bucket).
    items: Vec<u32>,
    bucket_of: Vec<u32>,
    /// The cell of each point (valid where `bucket_of` is not `u32::MAX`).
    cell_of_point: Vec<[i64; 3]>,
}

impl SpatialGrid {
    /// Rebuild over `points_m` with cells of `cell_m` (a non-finite or non-positive cell size is
    /// replaced by 1 m; any size is correct, one near the query radius is fastest).
    pub fn rebuild(&mut self, points_m: &[Vec3], cell_m: f64) {
        self.cell_m = if cell_m.is_finite() && cell_m > 0.0 { cell_m } else { 1.0 };
        let buckets = (2 * points_m.len()).next_power_of_two().max(2);
        self.mask = buckets - 1;
        self.points.clear();
        self.points.extend_from_slice(points_m);
        self.starts.clear();
        self.starts.resize(buckets + 1, 0);
        self.bucket_of.clear();
        self.cell_of_point.clear();
        for p in points_m {
            let cell = self.cell_of(*p);
            let b = if p.is_finite() { self.bucket(cell) } else { u32::MAX };
            self.cell_of_point.push(cell);
            self.bucket_of.push(b);
            if b != u32::MAX {
                self.starts[b as usize + 1] += 1;
            }
        }
        for k in 0..buckets {
            self.starts[k + 1] += self.starts[k];
        }
        self.items.clear();
        self.items.resize(self.starts[buckets] as usize, 0);
        // Fill each bucket from its end backwards (ids descending), with `starts[b + 1]` as the
        // cursor: afterwards it holds the bucket's first item, so the ids end up ascending.
        for (i, b) in self.bucket_of.iter().enumerate().rev() {
            if *b != u32::MAX {
                let slot = &mut self.starts[*b as usize + 1];
                *slot -= 1;
                self.items[*slot as usize] = i as u32;
            }
        }
        // Shift back: bucket b now spans starts[b + 1]..starts[b + 2]; move it to starts[b]..
        self.starts.rotate_left(1);
        self.starts[buckets] = self.items.len() as u32;
    }

    /// Number of points the grid was built over.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the grid holds no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    fn cell_of(&self, p: Vec3) -> [i64; 3] {
        let c = (p / self.cell_m).floor();
        // `as` saturates: far-away cells only collide in the table (correct, slower).
        [c.x as i64, c.y as i64, c.z as i64]
    }

    fn bucket(&self, [x, y, z]: [i64; 3]) -> u32 {
        let h = (x.wrapping_mul(73_856_093) ^ y.wrapping_mul(19_349_663) ^ z.wrapping_mul(83_492_791)) as u64;
        (h as usize & self.mask) as u32
    }

    /// Calls `visit(id, squared_distance)` for every point with `|p − centre|² < radius_m²`,
    /// in no particular order, each once.
    pub fn for_each_within(&self, centre_m: Vec3, radius_m: f64, mut visit: impl FnMut(usize, f64)) {
        if !centre_m.is_finite() || radius_m.is_nan() || radius_m <= 0.0 {
            return;
        }
        let r2 = radius_m * radius_m;
        let mut check = |i: usize| {
            let d2 = self.points[i].distance_squared(centre_m);
            if d2 < r2 {
                visit(i, d2);
            }
        };
        let grown = radius_m * (1.0 + 1e-9) + 1e-300;
        let (lo, hi) =
            (self.cell_of(centre_m - Vec3::splat(grown)), self.cell_of(centre_m + Vec3::splat(grown)));
        let span = |k: usize| hi[k].saturating_sub(lo[k]).saturating_add(1);
        let cells = span(0).saturating_mul(span(1)).saturating_mul(span(2));
        if cells > MAX_QUERY_CELLS || cells > self.points.len() as i64 {
            (0..self.points.len()).filter(|&i| self.bucket_of[i] != u32::MAX).for_each(&mut check);
            return;
        }
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    let b = self.bucket([x, y, z]) as usize;
                    let (s, e) = (self.starts[b] as usize, self.starts[b + 1] as usize);
                    for &i in &self.items[s..e] {
                        if self.cell_of_point[i as usize] == [x, y, z] {
                            check(i as usize);
                        }
                    }
                }
            }
        }
    }

    /// The ids of the points with `|p − centre|² < radius_m²`, sorted ascending, into `out`
    /// (cleared first).
    pub fn neighbours_within(&self, centre_m: Vec3, radius_m: f64, out: &mut Vec<usize>) {
        out.clear();
        self.for_each_within(centre_m, radius_m, |i, _| out.push(i));
        out.sort_unstable();
    }
}

/// Sorts `order` (the ids of `points_m`) by `x` (`f64::total_cmp`, so NaN at either end), by
/// insertion from its previous order: O(N) for points that moved little since the last call
/// (reset to `0..N` when the count changes).
pub fn sort_by_x_kept(points_m: &[Vec3], order: &mut Vec<usize>) {
    if order.len() != points_m.len() {
        order.clear();
        order.extend(0..points_m.len());
    }
    for k in 1..order.len() {
        let id = order[k];
        let x = points_m[id].x;
        let mut slot = k;
        while slot > 0 && points_m[order[slot - 1]].x.total_cmp(&x).is_gt() {
            order[slot] = order[slot - 1];
            slot -= 1;
        }
        order[slot] = id;
    }
}

/// The smallest squared distance between two of `points_m` that is below `bound_sq` (`bound_sq`
/// itself when no pair is closer): the closest-pair metric, by a sweep along `x`. `order` holds
/// the point ids sorted by `x` (`f64::total_cmp`) and is kept between calls: sorted by insertion
/// from the previous call's order, it costs O(N) for points that moved little (reset when the
/// count changes). For each point the sweep stops at the first later point whose `dx²` is at
/// least the current minimum: every later pair's squared distance is at least its `dx²` (a
/// rounded sum of non-negative squares is at least each one, and `|dx|` grows along the sorted
/// `x`), so it cannot lower the minimum. The result equals the brute-force double loop's
/// `min` over every pair to the last bit (a minimum does not depend on the order; NaN distances
/// are skipped by `f64::min` in both).
///
/// ```
/// use stringnet_math::{Vec3, spatial_grid::closest_pair_sq};
/// let p = [Vec3::ZERO, Vec3::new(10.0, 0.0, 0.0), Vec3::new(0.0, 3.0, 0.0)];
/// let mut order = Vec::new();
/// assert_eq!(closest_pair_sq(&p, f64::INFINITY, &mut order), 9.0);
/// assert_eq!(closest_pair_sq(&p, 4.0, &mut order), 4.0);
/// ```
pub fn closest_pair_sq(points_m: &[Vec3], bound_sq: f64, order: &mut Vec<usize>) -> f64 {
    sweep_pairs_along_x(points_m, order, bound_sq, |_, _, d2, closest_sq| closest_sq.min(d2))
}

/// The sweep along `x` shared by the pairwise terms: `order` is sorted by `x`
/// ([`sort_by_x_kept`]), then for each point in that order every later point `j` is visited,
/// `visit(i, j, |r_i − r_j|², bound_sq)` returning the bound for the pairs after it, until the
/// first `j` whose `dx²` is at least the bound (no later pair can be within it: a rounded sum of
/// non-negative squares is at least each one, and `|dx|` grows along the sorted `x`). Returns
/// the last bound.
pub fn sweep_pairs_along_x(
    points_m: &[Vec3],
    order: &mut Vec<usize>,
    mut bound_sq: f64,
    mut visit: impl FnMut(usize, usize, f64, f64) -> f64,
) -> f64 {
    sort_by_x_kept(points_m, order);
    for (k, &i) in order.iter().enumerate() {
        let a = points_m[i];
        for &j in &order[k + 1..] {
            let b = points_m[j];
            let dx = b.x - a.x;
            if dx * dx >= bound_sq {
                break;
            }
            bound_sq = visit(i, j, a.distance_squared(b), bound_sq);
        }
    }
    bound_sq
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn point(extent: f64) -> impl Strategy<Value = Vec3> {
        (-extent..extent, -extent..extent, -extent..extent).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    proptest! {
        /// Claim: the grid's neighbour sets equal brute force's exactly (same ids, sorted), for
        /// any cell size, clustered and spread points, duplicates included.
        #[test]
        fn neighbour_sets_equal_brute_force(
            mut points in prop::collection::vec(point(200.0), 0..120),
            clustered in prop::collection::vec(point(3.0), 0..40),
            queries in prop::collection::vec((point(220.0), 0.0..90.0f64), 1..12),
            cell in 0.5..150.0f64,
        ) {
            points.extend(clustered);
            if let Some(&p) = points.first() {
                points.push(p);
            }
            let mut grid = SpatialGrid::default();
            grid.rebuild(&points, cell);
            let mut near = Vec::new();
            for (c, r) in queries.iter().copied().chain(points.iter().map(|p| (*p, cell))) {
                grid.neighbours_within(c, r, &mut near);
                let brute: Vec<usize> =
                    (0..points.len()).filter(|&j| points[j].distance_squared(c) < r * r).collect();
                prop_assert_eq!(&near, &brute);
            }
        }

        /// Claim: the closest-pair sweep equals the brute-force double loop to the last bit, for
        /// any bound, clustered points, duplicates and non-finite points, and with the order kept
        /// from a call on other points.
        #[test]
        fn closest_pair_equals_brute_force(
            mut points in prop::collection::vec(point(100.0), 2..150),
            clustered in prop::collection::vec(point(2.0), 0..20),
            bound in 0.1..50.0f64,
            special in 0..4usize,
        ) {
            points.extend(clustered);
            let first = points[0];
            points.push(first);
            match special {
                1 => points.push(Vec3::new(f64::NAN, 1.0, 2.0)),
                2 => points.push(Vec3::new(1.0, f64::INFINITY, 0.0)),
                3 => points.push(Vec3::new(-f64::NAN, 0.0, 0.0)),
                _ => {}
            }
            let mut order = Vec::new();
            for bound_sq in [bound * bound, f64::INFINITY, f64::NAN, 0.0] {
                let mut brute = bound_sq;
                for (j, a) in points.iter().enumerate() {
                    for b in &points[j + 1..] {
                        brute = brute.min(a.distance_squared(*b));
                    }
                }
                let fast = closest_pair_sq(&points, bound_sq, &mut order);
                prop_assert_eq!(fast.to_bits(), brute.to_bits());
                // The order kept from a call on moved points still gives the same value.
                let moved: Vec<Vec3> = points.iter().rev().map(|p| *p + Vec3::new(0.3, 0.0, 0.0)).collect();
                closest_pair_sq(&moved, bound_sq, &mut order);
                prop_assert_eq!(closest_pair_sq(&points, bound_sq, &mut order).to_bits(), brute.to_bits());
            }
        }
    }

    #[test]
    fn non_finite_points_and_queries_are_never_reported() {
        let points = [Vec3::ZERO, Vec3::splat(f64::NAN), Vec3::new(f64::INFINITY, 0.0, 0.0), Vec3::X];
        let mut grid = SpatialGrid::default();
        grid.rebuild(&points, 2.0);
        let mut near = Vec::new();
        grid.neighbours_within(Vec3::ZERO, 5.0, &mut near);
        assert_eq!(near, vec![0, 3]);
        grid.neighbours_within(Vec3::ZERO, 1e9, &mut near);
        assert_eq!(near, vec![0, 3]);
        grid.neighbours_within(Vec3::splat(f64::NAN), 5.0, &mut near);
        assert!(near.is_empty());
        grid.rebuild(&[], f64::NAN);
        grid.neighbours_within(Vec3::ZERO, 5.0, &mut near);
        assert!(near.is_empty() && grid.is_empty());
    }

    #[test]
    fn far_apart_points_share_a_small_table() {
        // Points 1e12 m apart in 1 m cells: the table has 2N buckets, not a box's worth of cells.
        let points: Vec<Vec3> = (0..50).map(|k| Vec3::new(1e12 * f64::from(k), -3e11, 7.0)).collect();
        let mut grid = SpatialGrid::default();
        grid.rebuild(&points, 1.0);
        assert_eq!(grid.len(), 50);
        assert!(grid.starts.len() <= 129);
        let mut near = Vec::new();
        grid.neighbours_within(points[17] + Vec3::new(0.5, 0.0, 0.0), 1.0, &mut near);
        assert_eq!(near, vec![17]);
    }
}
