//! Defender-to-slot assignment: min-sum (linear assignment) and bottleneck (min-max) assignment
//! on an `f64` cost matrix.
//!
//! For a cost matrix `C ∈ (ℝ ∪ {+∞})^{n×m}`, `n ≤ m` (rows = defenders, columns = slots), an
//! assignment is an injective map `a: rows → columns`. This module solves
//!
//! - **min-sum**: `min_a Σ_j C[j, a(j)]` — the paper's MIQP objective (eqs. 9–10 of the 2D
//!   StringNet paper, design §B7.2) when every path-interference length is 0;
//! - **bottleneck, ties by sum**: `min_a max_j C[j, a(j)]`, and among the minimisers the one with
//!   the least `Σ_j C[j, a(j)]` — the gathering time `T_d` of the 3D paper §IV-1 / §V is the max
//!   over defenders of their travel time under the best assignment (design, "The four phases" 1).
//!
//! `+∞` marks a forbidden pair. NaN and `−∞` are rejected when the matrix is built.
//!
//! Algorithms: min-sum is the shortest-augmenting-path Hungarian method with row/column
//! potentials (Jonker–Volgenant style, `O(n² m)`). Bottleneck: binary search over the sorted
//! distinct finite costs (starting at the lower bound `max_j min_l C[j,l]`), feasibility of a
//! threshold `t` = a matching saturating all rows in the bipartite graph `{C ≤ t}` (Hopcroft–Karp);
//! then the min-sum assignment restricted to `{C ≤ t*}` breaks ties by the total.
//!
//! # References
//! - R. Jonker, A. Volgenant, *A shortest augmenting path algorithm for dense and sparse linear
//!   assignment problems*, Computing 38 (1987).
//! - J. E. Hopcroft, R. M. Karp, *An n^{5/2} algorithm for maximum matchings in bipartite graphs*,
//!   SIAM J. Comput. 2 (1973).
//! - R. Burkard, M. Dell'Amico, S. Martello, *Assignment Problems*, SIAM 2009, §6.2 (bottleneck).
//! - V. S. Chipade, D. Panagou, *Multiagent planning and control for swarm herding in 2-D obstacle
//!   environments under bounded inputs*, IEEE T-RO 2021, eqs. 9–10 (the MIQP).

use thiserror::Error;

/// Why a cost matrix was rejected.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AssignmentError {
    /// `data.len() != rows * cols`.
    #[error("cost matrix of {rows}×{cols} needs {} entries, got {len}", rows * cols)]
    Shape {
        /// Number of rows.
        rows: usize,
        /// Number of columns.
        cols: usize,
        /// Number of entries given.
        len: usize,
    },
    /// More rows than columns: not every row can get its own column.
    #[error("cost matrix has {rows} rows but only {cols} columns: need rows <= cols")]
    MoreRowsThanCols {
        /// Number of rows.
        rows: usize,
        /// Number of columns.
        cols: usize,
    },
    /// An entry is NaN or `−∞`.
    #[error("cost[{row}][{col}] = {value}: must be finite or +inf")]
    InvalidEntry {
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        col: usize,
        /// The rejected value.
        value: f64,
    },
}

/// A dense row-major cost matrix with `rows ≤ cols`; entries are finite or `+∞` (forbidden).
/// `Default` is the empty 0 × 0 matrix.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CostMatrix {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

/// Checks one entry.
fn check_entry(row: usize, col: usize, value: f64) -> Result<(), AssignmentError> {
    if value.is_nan() || value == f64::NEG_INFINITY {
        Err(AssignmentError::InvalidEntry { row, col, value })
    } else {
        Ok(())
    }
}

impl CostMatrix {
    /// A `rows × cols` matrix from row-major `data`.
    ///
    /// ```
    /// use stringnet_math::assignment::CostMatrix;
    /// let c = CostMatrix::new(2, 2, vec![1.0, 2.0, 3.0, f64::INFINITY]).unwrap();
    /// assert_eq!(c.get(1, 0), 3.0);
    /// assert!(CostMatrix::new(1, 1, vec![f64::NAN]).is_err());
    /// ```
    pub fn new(rows: usize, cols: usize, data: Vec<f64>) -> Result<Self, AssignmentError> {
        if data.len() != rows * cols {
            return Err(AssignmentError::Shape { rows, cols, len: data.len() });
        }
        if rows > cols {
            return Err(AssignmentError::MoreRowsThanCols { rows, cols });
        }
        for (k, &v) in data.iter().enumerate() {
            check_entry(k / cols.max(1), k % cols.max(1), v)?;
        }
        Ok(Self { rows, cols, data })
    }

    /// A `rows × cols` matrix with entry `(r, c) = f(r, c)`.
    ///
    /// ```
    /// use stringnet_math::assignment::CostMatrix;
    /// let c = CostMatrix::from_fn(2, 3, |r, c| (r * 3 + c) as f64).unwrap();
    /// assert_eq!(c.get(1, 2), 5.0);
    /// ```
    pub fn from_fn(
        rows: usize,
        cols: usize,
        f: impl FnMut(usize, usize) -> f64,
    ) -> Result<Self, AssignmentError> {
        let mut m = Self { rows: 0, cols: 0, data: Vec::with_capacity(rows * cols) };
        m.refill(rows, cols, f)?;
        Ok(m)
    }

    /// Overwrites this matrix with a `rows × cols` matrix `f(r, c)`, reusing its storage (for hot
    /// loops). On error the matrix is left empty (0 × 0).
    pub fn refill(
        &mut self,
        rows: usize,
        cols: usize,
        mut f: impl FnMut(usize, usize) -> f64,
    ) -> Result<(), AssignmentError> {
        self.data.clear();
        self.rows = 0;
        self.cols = 0;
        if rows > cols {
            return Err(AssignmentError::MoreRowsThanCols { rows, cols });
        }
        for r in 0..rows {
            for c in 0..cols {
                let v = f(r, c);
                if let Err(e) = check_entry(r, c, v) {
                    self.data.clear();
                    return Err(e);
                }
                self.data.push(v);
            }
        }
        self.rows = rows;
        self.cols = cols;
        Ok(())
    }

    /// Number of rows (defenders).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns (slots).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Entry `(row, col)`. Panics when out of range, like slice indexing.
    pub fn get(&self, row: usize, col: usize) -> f64 {
        self.data[row * self.cols + col]
    }

    /// Row `row` as a slice.
    pub fn row(&self, row: usize) -> &[f64] {
        &self.data[row * self.cols..(row + 1) * self.cols]
    }

    /// The cost of `slot_of` (row `j` → column `slot_of[j]`): `(max, total)`; `(0, 0)` when empty.
    pub fn evaluate(&self, slot_of: &[usize]) -> (f64, f64) {
        let mut max = if slot_of.is_empty() { 0.0 } else { f64::NEG_INFINITY };
        let mut total = 0.0;
        for (r, &c) in slot_of.iter().enumerate() {
            let v = self.get(r, c);
            max = max.max(v);
            total += v;
        }
        (max, total)
    }
}

/// An assignment of every row to its own column.
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    /// `slot_of[j]` = the column (slot) of row (defender) `j`; all distinct.
    pub slot_of: Vec<usize>,
    /// `max_j C[j, slot_of[j]]` (0 for an empty matrix).
    pub max_cost: f64,
    /// `Σ_j C[j, slot_of[j]]`.
    pub total_cost: f64,
}

/// Reusable scratch memory for the solvers: no allocation per solve once warmed up.
#[derive(Debug, Clone, Default)]
pub struct AssignmentWorkspace {
    // Hungarian (1-based, index 0 is the virtual column / row).
    u: Vec<f64>,
    v: Vec<f64>,
    minv: Vec<f64>,
    col_row: Vec<usize>,
    way: Vec<usize>,
    used: Vec<bool>,
    // Bottleneck.
    sorted: Vec<f64>,
    masked: Vec<f64>,
    // Hopcroft–Karp.
    row_match: Vec<usize>,
    col_match: Vec<usize>,
    dist: Vec<usize>,
    queue: Vec<usize>,
    stack: Vec<(usize, usize)>,
}

const NONE: usize = usize::MAX;

impl AssignmentWorkspace {
    /// An empty workspace; it grows to the largest matrix it has solved.
    pub fn new() -> Self {
        Self::default()
    }

    /// Min-sum assignment of `cost`; `None` when no assignment of finite total cost exists.
    /// Same result as [`min_sum_assignment`], without allocating once warmed up (except the
    /// returned `slot_of`).
    pub fn min_sum(&mut self, cost: &CostMatrix) -> Option<Assignment> {
        let slot_of = self.hungarian(cost.rows, cost.cols, &cost.data)?;
        let (max_cost, total_cost) = cost.evaluate(&slot_of);
        Some(Assignment { slot_of, max_cost, total_cost })
    }

    /// Bottleneck assignment of `cost` with ties broken by the total; `None` when no assignment
    /// of finite cost exists. Same result as [`bottleneck_assignment`].
    pub fn bottleneck(&mut self, cost: &CostMatrix) -> Option<Assignment> {
        let threshold = self.bottleneck_value(cost)?;
        let mut masked = std::mem::take(&mut self.masked);
        masked.clear();
        masked.extend(cost.data.iter().map(|&c| if c <= threshold { c } else { f64::INFINITY }));
        let slot_of = self.hungarian(cost.rows, cost.cols, &masked);
        self.masked = masked;
        let slot_of = slot_of?;
        let (max_cost, total_cost) = cost.evaluate(&slot_of);
        Some(Assignment { slot_of, max_cost, total_cost })
    }

    /// The bottleneck value `min_a max_j C[j, a(j)]` alone (no tie-break, no assignment);
    /// `None` when no assignment of finite cost exists; `Some(0)` for an empty matrix.
    pub fn bottleneck_value(&mut self, cost: &CostMatrix) -> Option<f64> {
        let (n, m) = (cost.rows, cost.cols);
        if n == 0 {
            return Some(0.0);
        }
        // Lower bound: every row needs some column.
        let mut lower = f64::NEG_INFINITY;
        for r in 0..n {
            let row_min = cost.row(r).iter().copied().fold(f64::INFINITY, f64::min);
            lower = lower.max(row_min);
        }
        if n == m {
            for c in 0..m {
                let col_min = (0..n).map(|r| cost.get(r, c)).fold(f64::INFINITY, f64::min);
                lower = lower.max(col_min);
            }
        }
        if !lower.is_finite() {
            return None;
        }
        let mut sorted = std::mem::take(&mut self.sorted);
        sorted.clear();
        sorted.extend(cost.data.iter().copied().filter(|&c| c >= lower && c.is_finite()));
        sorted.sort_unstable_by(f64::total_cmp);
        sorted.dedup();
        let result = self.search_threshold(cost, &sorted);
        self.sorted = sorted;
        result
    }

    /// Smallest value of `sorted` (ascending, distinct) at which rows can all be matched.
    fn search_threshold(&mut self, cost: &CostMatrix, sorted: &[f64]) -> Option<f64> {
        let last = *sorted.last()?;
        if !self.saturating_matching_exists(cost, last) {
            return None;
        }
        // Invariant: sorted[hi] feasible; everything below lo infeasible.
        let (mut lo, mut hi) = (0usize, sorted.len() - 1);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if self.saturating_matching_exists(cost, sorted[mid]) {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        Some(sorted[hi])
    }

    /// Hopcroft–Karp on the graph `{(r, c): C[r, c] ≤ threshold}`: does a matching saturate every row?
    fn saturating_matching_exists(&mut self, cost: &CostMatrix, threshold: f64) -> bool {
        let (n, m) = (cost.rows, cost.cols);
        self.row_match.clear();
        self.row_match.resize(n, NONE);
        self.col_match.clear();
        self.col_match.resize(m, NONE);
        self.dist.clear();
        self.dist.resize(n, usize::MAX);
        let edge = |r: usize, c: usize| cost.data[r * m + c] <= threshold;
        // Greedy start.
        let mut matched = 0;
        for r in 0..n {
            for c in 0..m {
                if self.col_match[c] == NONE && edge(r, c) {
                    self.row_match[r] = c;
                    self.col_match[c] = r;
                    matched += 1;
                    break;
                }
            }
        }
        loop {
            if matched == n {
                return true;
            }
            // BFS layers from the free rows.
            self.queue.clear();
            for r in 0..n {
                if self.row_match[r] == NONE {
                    self.dist[r] = 0;
                    self.queue.push(r);
                } else {
                    self.dist[r] = usize::MAX;
                }
            }
            let mut found = false;
            let mut head = 0;
            while head < self.queue.len() {
                let r = self.queue[head];
                head += 1;
                for c in 0..m {
                    if !edge(r, c) {
                        continue;
                    }
                    let r2 = self.col_match[c];
                    if r2 == NONE {
                        found = true;
                    } else if self.dist[r2] == usize::MAX {
                        self.dist[r2] = self.dist[r] + 1;
                        self.queue.push(r2);
                    }
                }
            }
            if !found {
                return false;
            }
            // DFS along the layers from every free row (iterative).
            for start in 0..n {
                if self.row_match[start] != NONE {
                    continue;
                }
                if self.augment_from(cost, threshold, start) {
                    matched += 1;
                }
            }
        }
    }

    /// One layered DFS from free row `start`; flips the path when it reaches a free column.
    fn augment_from(&mut self, cost: &CostMatrix, threshold: f64, start: usize) -> bool {
        let m = cost.cols;
        self.stack.clear();
        self.stack.push((start, 0));
        while let Some(&(r, first_c)) = self.stack.last() {
            let mut next_c = first_c;
            let mut descend = None;
            while next_c < m {
                let c = next_c;
                next_c += 1;
                if cost.data[r * m + c] > threshold {
                    continue;
                }
                let r2 = self.col_match[c];
                if r2 == NONE {
                    // Augment along the stack: each row on it takes the column it came through.
                    let mut col = c;
                    while let Some((row, _)) = self.stack.pop() {
                        let prev = self.row_match[row];
                        self.row_match[row] = col;
                        self.col_match[col] = row;
                        col = prev;
                    }
                    return true;
                }
                if self.dist[r2] == self.dist[r].saturating_add(1) {
                    descend = Some(r2);
                    break;
                }
            }
            let top = self.stack.len() - 1;
            self.stack[top].1 = next_c;
            match descend {
                Some(r2) => self.stack.push((r2, 0)),
                None => {
                    // Dead end: remove the row from this phase's layers.
                    self.dist[r] = usize::MAX;
                    self.stack.pop();
                }
            }
        }
        false
    }

    /// Shortest-augmenting-path Hungarian method on a row-major `n × m` matrix (`n ≤ m`).
    /// Returns `slot_of`, or `None` when no finite-cost assignment exists.
    fn hungarian(&mut self, n: usize, m: usize, a: &[f64]) -> Option<Vec<usize>> {
        let inf = f64::INFINITY;
        self.u.clear();
        self.u.resize(n + 1, 0.0);
        self.v.clear();
        self.v.resize(m + 1, 0.0);
        self.col_row.clear();
        self.col_row.resize(m + 1, 0);
        self.way.clear();
        self.way.resize(m + 1, 0);
        for i in 1..=n {
            self.col_row[0] = i;
            let mut j0 = 0usize;
            self.minv.clear();
            self.minv.resize(m + 1, inf);
            self.used.clear();
            self.used.resize(m + 1, false);
            loop {
                self.used[j0] = true;
                let i0 = self.col_row[j0];
                let mut delta = inf;
                let mut j1 = 0usize;
                let row = &a[(i0 - 1) * m..i0 * m];
                let ui0 = self.u[i0];
                for j in 1..=m {
                    if self.used[j] {
                        continue;
                    }
                    let cur = row[j - 1] - ui0 - self.v[j];
                    if cur < self.minv[j] {
                        self.minv[j] = cur;
                        self.way[j] = j0;
                    }
                    if self.minv[j] < delta {
                        delta = self.minv[j];
                        j1 = j;
                    }
                }
                if j1 == 0 || !delta.is_finite() {
                    return None;
                }
                for j in 0..=m {
                    if self.used[j] {
                        self.u[self.col_row[j]] += delta;
                        self.v[j] -= delta;
                    } else {
                        self.minv[j] -= delta;
                    }
                }
                j0 = j1;
                if self.col_row[j0] == 0 {
                    break;
                }
            }
            loop {
                let j1 = self.way[j0];
                self.col_row[j0] = self.col_row[j1];
                j0 = j1;
                if j0 == 0 {
                    break;
                }
            }
        }
        let mut slot_of = vec![0usize; n];
        for j in 1..=m {
            let r = self.col_row[j];
            if r != 0 {
                slot_of[r - 1] = j - 1;
            }
        }
        Some(slot_of)
    }
}

/// Min-sum assignment: `argmin_a Σ_j C[j, a(j)]`; `None` when no finite-cost assignment exists.
///
/// ```
/// use stringnet_math::assignment::{min_sum_assignment, CostMatrix};
/// let c = CostMatrix::new(3, 3, vec![4.0, 1.0, 3.0, 2.0, 0.0, 5.0, 3.0, 2.0, 2.0]).unwrap();
/// let a = min_sum_assignment(&c).unwrap();
/// assert_eq!(a.slot_of, vec![1, 0, 2]);
/// assert_eq!(a.total_cost, 5.0);
/// ```
pub fn min_sum_assignment(cost: &CostMatrix) -> Option<Assignment> {
    AssignmentWorkspace::new().min_sum(cost)
}

/// Bottleneck assignment: minimises `max_j C[j, a(j)]`, ties broken by the least total;
/// `None` when no finite-cost assignment exists.
///
/// ```
/// use stringnet_math::assignment::{bottleneck_assignment, CostMatrix};
/// // Min-sum picks the diagonal (total 11, max 10); the bottleneck takes the anti-diagonal.
/// let c = CostMatrix::new(2, 2, vec![1.0, 6.0, 6.0, 10.0]).unwrap();
/// let a = bottleneck_assignment(&c).unwrap();
/// assert_eq!(a.slot_of, vec![1, 0]);
/// assert_eq!((a.max_cost, a.total_cost), (6.0, 12.0));
/// ```
pub fn bottleneck_assignment(cost: &CostMatrix) -> Option<Assignment> {
    AssignmentWorkspace::new().bottleneck(cost)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Every permutation (injective map rows → cols) by recursion; calls `f` on each.
    fn for_each_injection(n: usize, m: usize, f: &mut impl FnMut(&[usize])) {
        fn rec(
            k: usize,
            n: usize,
            m: usize,
            cur: &mut Vec<usize>,
            used: &mut [bool],
            f: &mut impl FnMut(&[usize]),
        ) {
            if k == n {
                f(cur);
                return;
            }
            for c in 0..m {
                if !used[c] {
                    used[c] = true;
                    cur.push(c);
                    rec(k + 1, n, m, cur, used, f);
                    cur.pop();
                    used[c] = false;
                }
            }
        }
        rec(0, n, m, &mut Vec::new(), &mut vec![false; m], f);
    }

    /// Brute force: (best total, (best max, best total among best max)); infinities when none.
    fn brute(c: &CostMatrix) -> (f64, (f64, f64)) {
        let mut best_sum = f64::INFINITY;
        let mut best_bn = (f64::INFINITY, f64::INFINITY);
        for_each_injection(c.rows(), c.cols(), &mut |p| {
            let (mx, tot) = c.evaluate(p);
            if !tot.is_finite() {
                return;
            }
            best_sum = best_sum.min(tot);
            if mx < best_bn.0 || (mx == best_bn.0 && tot < best_bn.1) {
                best_bn = (mx, tot);
            }
        });
        (best_sum, best_bn)
    }

    fn assert_valid(a: &Assignment, c: &CostMatrix) {
        assert_eq!(a.slot_of.len(), c.rows());
        let mut seen = vec![false; c.cols()];
        for &s in &a.slot_of {
            assert!(!seen[s], "slot {s} used twice");
            seen[s] = true;
        }
        let (mx, tot) = c.evaluate(&a.slot_of);
        assert_eq!((mx, tot), (a.max_cost, a.total_cost));
    }

    /// Matrices up to 7×7 with entries from a small set (many ties), some forbidden.
    fn tie_heavy_matrix() -> impl Strategy<Value = CostMatrix> {
        (1usize..=7, 0usize..=2).prop_flat_map(|(n, extra)| {
            let m = n + extra.min(7 - n);
            prop::collection::vec(
                prop_oneof![8 => (0u8..5).prop_map(f64::from), 1 => Just(f64::INFINITY)],
                n * m,
            )
            .prop_map(move |d| CostMatrix::new(n, m, d).unwrap())
        })
    }

    /// Square matrices up to 7×7 with continuous entries.
    fn continuous_matrix() -> impl Strategy<Value = CostMatrix> {
        (1usize..=7).prop_flat_map(|n| {
            prop::collection::vec(-50.0f64..300.0, n * n).prop_map(move |d| CostMatrix::new(n, n, d).unwrap())
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        #[test]
        fn min_sum_matches_brute_force(c in prop_oneof![tie_heavy_matrix(), continuous_matrix()]) {
            let (best, _) = brute(&c);
            match min_sum_assignment(&c) {
                None => prop_assert!(best.is_infinite()),
                Some(a) => {
                    assert_valid(&a, &c);
                    prop_assert!((a.total_cost - best).abs() <= 1e-9 * best.abs().max(1.0));
                }
            }
        }

        #[test]
        fn bottleneck_matches_brute_force_with_ties_by_total(
            c in prop_oneof![tie_heavy_matrix(), continuous_matrix()]
        ) {
            let (_, (mx, tot)) = brute(&c);
            match bottleneck_assignment(&c) {
                None => prop_assert!(mx.is_infinite()),
                Some(a) => {
                    assert_valid(&a, &c);
                    prop_assert_eq!(a.max_cost, mx);
                    prop_assert!((a.total_cost - tot).abs() <= 1e-9 * tot.abs().max(1.0));
                    let mut ws = AssignmentWorkspace::new();
                    prop_assert_eq!(ws.bottleneck_value(&c), Some(mx));
                }
            }
        }

        #[test]
        fn min_sum_matches_kuhn_munkres(n in 1usize..=25, seed in any::<u64>()) {
            use rand::{Rng, SeedableRng};
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let ints: Vec<i64> = (0..n * n).map(|_| rng.random_range(0..1000)).collect();
            let c = CostMatrix::new(n, n, ints.iter().map(|&x| x as f64).collect()).unwrap();
            let w = pathfinding::matrix::Matrix::from_vec(n, n, ints.iter().map(|&x| -x).collect()).unwrap();
            let (neg_total, _) = pathfinding::kuhn_munkres::kuhn_munkres(&w);
            let a = min_sum_assignment(&c).unwrap();
            assert_valid(&a, &c);
            prop_assert_eq!(a.total_cost, -neg_total as f64);
        }
    }

    #[test]
    fn forbidden_everywhere_but_one_permutation() {
        let inf = f64::INFINITY;
        let c = CostMatrix::new(3, 3, vec![inf, 5.0, inf, inf, inf, 1.0, 2.0, inf, inf]).unwrap();
        for a in [min_sum_assignment(&c).unwrap(), bottleneck_assignment(&c).unwrap()] {
            assert_eq!(a.slot_of, vec![1, 2, 0]);
            assert_eq!((a.max_cost, a.total_cost), (5.0, 8.0));
        }
    }

    #[test]
    fn infeasible_and_empty_matrices() {
        let inf = f64::INFINITY;
        let c = CostMatrix::new(2, 2, vec![1.0, inf, 2.0, inf]).unwrap();
        assert!(min_sum_assignment(&c).is_none());
        assert!(bottleneck_assignment(&c).is_none());
        let e = CostMatrix::new(0, 0, vec![]).unwrap();
        let a = bottleneck_assignment(&e).unwrap();
        assert!(a.slot_of.is_empty());
        assert_eq!((a.max_cost, a.total_cost), (0.0, 0.0));
    }

    #[test]
    fn rejects_bad_matrices() {
        assert!(matches!(CostMatrix::new(2, 2, vec![1.0; 3]), Err(AssignmentError::Shape { .. })));
        assert!(matches!(CostMatrix::new(3, 2, vec![1.0; 6]), Err(AssignmentError::MoreRowsThanCols { .. })));
        let e = CostMatrix::new(1, 2, vec![0.0, f64::NEG_INFINITY]).unwrap_err();
        assert_eq!(e.to_string(), "cost[0][1] = -inf: must be finite or +inf");
    }

    #[test]
    fn workspace_reuse_gives_identical_results() {
        let mut ws = AssignmentWorkspace::new();
        for n in [7usize, 3, 20, 1, 12] {
            let c =
                CostMatrix::from_fn(n, n, |r, k| ((r * 7 + k * 13) % 11) as f64 + 0.1 * r as f64).unwrap();
            assert_eq!(ws.bottleneck(&c), bottleneck_assignment(&c));
            assert_eq!(ws.min_sum(&c), min_sum_assignment(&c));
        }
    }
}
