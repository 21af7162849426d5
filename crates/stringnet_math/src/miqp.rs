//! The 2D StringNet paper's defender–goal assignment MIQP (T-RO eqs. 9–10; design §B7.2), solved
//! exactly, as a reference for the planner's bottleneck assignment (design "The four phases" 1).
//!
//! With binaries `Ξ_jl` (defender `j` takes goal `l`),
//!
//! `min Σ_{j,l} T_jl Ξ_jl + Σ_{(j,l) ≠ (j',l')} L^{j'l'}_{jl} Ξ_jl Ξ_j'l'`
//! `s.t. Σ_l Ξ_jl = 1 ∀j,  Σ_j Ξ_jl ≤ 1 ∀l` (`= 1` when square),
//!
//! where `T_jl` is the travel time and `L^{j'l'}_{jl}` the length of the straight path `j → l`
//! that lies within the tube of radius `r_tube` (e.g. `2 ρ_d` + a safety margin) around the path
//! `j' → l'`, i.e. where the two agents could collide ([`tube_overlap_length_m`], exact). Both
//! orders of a pair appear in the sum, so an unordered pair of choices costs
//! `w = L^{j'l'}_{jl} + L^{jl}_{j'l'}`.
//!
//! Two exact solvers:
//! - [`solve_branch_and_bound`] (own code): depth-first branch and bound over defenders. At a node
//!   with some defenders fixed, the adjusted cost of a free pair is `T_jl + Σ_fixed w`, and the
//!   min-sum assignment of the free defenders on those costs is a lower bound (the interference
//!   among free defenders, ≥ 0, is dropped — a Gilmore–Lawler-type bound). That assignment is
//!   also a feasible completion, which updates the incumbent; when it has no interference among
//!   the free defenders the node is solved. Branching is on the free defender whose completion
//!   slot interferes most.
//! - [`solve_milp`] (feature `miqp`, `good_lp` + `microlp`): the standard linearisation,
//!   `y_ab ≥ Ξ_a + Ξ_b − 1`, `y_ab ≥ 0` for every pair with `w_ab > 0` (sufficient because
//!   `w ≥ 0` and the objective is minimised), objective `Σ T Ξ + Σ w y`.
//!
//! # References
//! - V. S. Chipade, D. Panagou, *Multiagent planning and control for swarm herding in 2-D obstacle
//!   environments under bounded inputs*, IEEE T-RO 2021, eqs. 9–10.
//! - P. C. Gilmore, *Optimal and suboptimal algorithms for the quadratic assignment problem*,
//!   J. SIAM 10 (1962) (the lower bound).
//! - Zhang, Chipade, Panagou, *Herding an adversarial swarm in three-dimensional spaces*, ACC 2021,
//!   §IV-1 (the gathering assignment).

use crate::assignment::{AssignmentWorkspace, CostMatrix};
use crate::{Vec3, param::non_negative};
use thiserror::Error;

/// Why an MIQP instance could not be built or solved.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MiqpError {
    /// A parameter outside its range.
    #[error(transparent)]
    Param(#[from] crate::ParamError),
    /// Sizes do not fit together.
    #[error("{0}")]
    Shape(String),
    /// A time or interference length is negative, NaN or infinite.
    #[error("{what} = {value}: must be finite and >= 0")]
    BadValue {
        /// Which entry.
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// The MILP solver failed.
    #[error("MILP solver: {0}")]
    Solver(String),
}

/// Length [m] of the part of the segment `path_start → path_end` that lies within `radius_m` of
/// the segment `other_start → other_end` (the paper's `L^{j'l'}_{jl}` for straight paths).
///
/// Exact: the distance from a point moving along the first segment to the second segment is
/// convex in the path parameter `t`, and its square is a quadratic in `t` on each of at most three
/// pieces (the projection onto the other segment clamped at its start, inside, clamped at its
/// end); the sublevel set `{dist² ≤ r²}` is solved piece by piece in closed form.
///
/// ```
/// use stringnet_math::{Vec3, miqp::tube_overlap_length_m};
/// // Two segments crossing at right angles: 2 m of the first lie within 1 m of the second.
/// let l = tube_overlap_length_m(Vec3::new(-10.0, 0.0, 0.0), Vec3::new(10.0, 0.0, 0.0),
///                                 Vec3::new(0.0, -10.0, 0.0), Vec3::new(0.0, 10.0, 0.0), 1.0);
/// assert!((l - 2.0).abs() < 1e-12);
/// ```
pub fn tube_overlap_length_m(
    path_start: Vec3,
    path_end: Vec3,
    other_start: Vec3,
    other_end: Vec3,
    radius_m: f64,
) -> f64 {
    let u = path_end - path_start;
    let len = u.length();
    let r2 = radius_m * radius_m;
    if len.is_nan() || len <= 0.0 || radius_m.is_nan() || radius_m < 0.0 {
        return 0.0;
    }
    let v = other_end - other_start;
    let vv = v.length_squared();
    let w0 = path_start - other_start;
    // Quadratic q(t) = a t² + b t + c for dist² on a piece where the nearest point is fixed
    // (endpoint `p`) or the interior (perpendicular part).
    let endpoint_quadratic = |p: Vec3| {
        let w = path_start - p;
        (u.length_squared(), 2.0 * w.dot(u), w.length_squared())
    };
    let mut breaks = [0.0, 1.0, 1.0, 1.0];
    let mut nb = 1;
    let (s0, s1) = if vv > 0.0 { (w0.dot(v) / vv, u.dot(v) / vv) } else { (0.0, 0.0) };
    if vv > 0.0 && s1 != 0.0 {
        for s in [0.0, 1.0] {
            let t = (s - s0) / s1;
            if t > 0.0 && t < 1.0 {
                breaks[nb] = t;
                nb += 1;
            }
        }
        breaks[1..nb].sort_by(f64::total_cmp);
    }
    breaks[nb] = 1.0;
    let mut total = 0.0;
    for k in 0..nb {
        let (ta, tb) = (breaks[k], breaks[k + 1]);
        if tb <= ta {
            continue;
        }
        let tm = 0.5 * (ta + tb);
        let s = s0 + s1 * tm;
        let (a, b, c) = if vv == 0.0 || s <= 0.0 {
            endpoint_quadratic(other_start)
        } else if s >= 1.0 {
            endpoint_quadratic(other_end)
        } else {
            let vh = v / vv.sqrt();
            let wp = w0 - w0.dot(vh) * vh;
            let up = u - u.dot(vh) * vh;
            (up.length_squared(), 2.0 * wp.dot(up), wp.length_squared())
        };
        total += sublevel_length(a, b, c - r2, ta, tb);
    }
    total * len
}

/// Length of `{t ∈ [ta, tb] : a t² + b t + c ≤ 0}` for `a ≥ 0` (a convex quadratic).
fn sublevel_length(a: f64, b: f64, c: f64, ta: f64, tb: f64) -> f64 {
    let scale = a.abs().max(b.abs()).max(c.abs()).max(f64::MIN_POSITIVE);
    let (lo, hi) = if a <= 1e-14 * scale {
        // Linear (or constant): b t + c ≤ 0.
        if b.abs() <= 1e-14 * scale {
            if c <= 0.0 { (ta, tb) } else { return 0.0 }
        } else if b > 0.0 {
            (f64::NEG_INFINITY, -c / b)
        } else {
            (-c / b, f64::INFINITY)
        }
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            return 0.0;
        }
        // Stable roots.
        let sq = disc.sqrt();
        let qq = -0.5 * (b + b.signum() * sq);
        let (r1, r2) = if qq == 0.0 { (0.0, 0.0) } else { (qq / a, c / qq) };
        (r1.min(r2), r1.max(r2))
    };
    (hi.min(tb) - lo.max(ta)).max(0.0)
}

/// An instance of the MIQP: times `T` (rows = defenders, columns = goals) and the symmetric pair
/// weights `w[(j,l),(j',l')] = L^{j'l'}_{jl} + L^{jl}_{j'l'}` (0 whenever `j = j'` or `l = l'`).
#[derive(Debug, Clone, PartialEq)]
pub struct MiqpInstance {
    times: CostMatrix,
    /// Dense `(n m) × (n m)` symmetric matrix, index `j m + l`.
    pair_weight: Vec<f64>,
}

/// An exact solution of the MIQP.
#[derive(Debug, Clone, PartialEq)]
pub struct MiqpSolution {
    /// Goal of each defender.
    pub slot_of: Vec<usize>,
    /// The objective `Σ T + Σ w` of `slot_of`.
    pub objective: f64,
    /// `Σ_j T_{j, slot_of[j]}` [s].
    pub total_time_s: f64,
    /// `max_j T_{j, slot_of[j]}` [s].
    pub latest_time_s: f64,
    /// The interference part `Σ_{pairs} w` [m].
    pub interference_m: f64,
    /// Branch-and-bound nodes visited (0 for the MILP).
    pub nodes: usize,
    /// True when optimality was proven (false only when a node limit stopped the search).
    pub proven_optimal: bool,
}

impl MiqpInstance {
    /// An instance from a time matrix and a dense symmetric pair-weight matrix of size
    /// `(n m)²` (index `j m + l`); entries with `j = j'` or `l = l'` are ignored (set to 0).
    pub fn new(times: CostMatrix, mut pair_weight: Vec<f64>) -> Result<Self, MiqpError> {
        let (n, m) = (times.rows(), times.cols());
        let k = n * m;
        if pair_weight.len() != k * k {
            return Err(MiqpError::Shape(format!(
                "pair weights of a {n}×{m} instance need {} entries, got {}",
                k * k,
                pair_weight.len()
            )));
        }
        for j in 0..n {
            for l in 0..m {
                let t = times.get(j, l);
                if !(t.is_finite() && t >= 0.0) {
                    return Err(MiqpError::BadValue { what: "time", value: t });
                }
            }
        }
        for a in 0..k {
            for b in 0..k {
                let (ja, la, jb, lb) = (a / m, a % m, b / m, b % m);
                let idx = a * k + b;
                if ja == jb || la == lb {
                    pair_weight[idx] = 0.0;
                    continue;
                }
                let w = pair_weight[idx];
                if !(w.is_finite() && w >= 0.0) {
                    return Err(MiqpError::BadValue { what: "pair weight", value: w });
                }
                if w != pair_weight[b * k + a] {
                    return Err(MiqpError::Shape(format!("pair weights not symmetric at ({a}, {b})")));
                }
            }
        }
        Ok(Self { times, pair_weight })
    }

    /// The instance of straight paths from `starts_m[j]` to `goals_m[l]`, with times `times`
    /// and interference tube radius `tube_radius_m` (the pair weights from
    /// [`tube_overlap_length_m`]).
    pub fn from_paths(
        starts_m: &[Vec3],
        goals_m: &[Vec3],
        times: CostMatrix,
        tube_radius_m: f64,
    ) -> Result<Self, MiqpError> {
        let r = non_negative("tube_radius_m", tube_radius_m)?;
        let (n, m) = (starts_m.len(), goals_m.len());
        if times.rows() != n || times.cols() != m {
            return Err(MiqpError::Shape(format!(
                "{n} starts and {m} goals but a {}×{} time matrix",
                times.rows(),
                times.cols()
            )));
        }
        let k = n * m;
        let mut w = vec![0.0; k * k];
        for a in 0..k {
            let (ja, la) = (a / m, a % m);
            for b in (a + 1)..k {
                let (jb, lb) = (b / m, b % m);
                if ja == jb || la == lb {
                    continue;
                }
                let (s1, e1, s2, e2) = (starts_m[ja], goals_m[la], starts_m[jb], goals_m[lb]);
                let v = tube_overlap_length_m(s1, e1, s2, e2, r) + tube_overlap_length_m(s2, e2, s1, e1, r);
                w[a * k + b] = v;
                w[b * k + a] = v;
            }
        }
        Self::new(times, w)
    }

    /// Number of defenders.
    pub fn rows(&self) -> usize {
        self.times.rows()
    }

    /// Number of goals.
    pub fn cols(&self) -> usize {
        self.times.cols()
    }

    /// The time matrix.
    pub fn times(&self) -> &CostMatrix {
        &self.times
    }

    /// Weight of the pair of choices `(j, l)` and `(j2, l2)`.
    pub fn pair_weight(&self, j: usize, l: usize, j2: usize, l2: usize) -> f64 {
        let (m, k) = (self.cols(), self.rows() * self.cols());
        self.pair_weight[(j * m + l) * k + j2 * m + l2]
    }

    /// Number of unordered pairs with a positive weight (the MILP's auxiliary variables).
    pub fn interfering_pairs(&self) -> usize {
        let k = self.rows() * self.cols();
        (0..k).map(|a| ((a + 1)..k).filter(|&b| self.pair_weight[a * k + b] > 0.0).count()).sum()
    }

    /// Objective parts of an assignment: `(Σ T, max T, Σ_{j<j'} w)`.
    pub fn evaluate(&self, slot_of: &[usize]) -> (f64, f64, f64) {
        let (total, latest) = {
            let (mx, tot) = self.times.evaluate(slot_of);
            (tot, mx)
        };
        let mut inter = 0.0;
        for (j, &l) in slot_of.iter().enumerate() {
            for (j2, &l2) in slot_of.iter().enumerate().skip(j + 1) {
                inter += self.pair_weight(j, l, j2, l2);
            }
        }
        (total, latest, inter)
    }

    /// The full solution record of an assignment.
    fn solution(&self, slot_of: Vec<usize>, nodes: usize, proven_optimal: bool) -> MiqpSolution {
        let (total_time_s, latest_time_s, interference_m) = self.evaluate(&slot_of);
        MiqpSolution {
            slot_of,
            objective: total_time_s + interference_m,
            total_time_s,
            latest_time_s,
            interference_m,
            nodes,
            proven_optimal,
        }
    }
}

/// Search state of the branch and bound.
struct BranchAndBound<'a> {
    inst: &'a MiqpInstance,
    ws: AssignmentWorkspace,
    sub: CostMatrix,
    best: f64,
    best_slot_of: Vec<usize>,
    nodes: usize,
    max_nodes: usize,
    hit_limit: bool,
}

impl BranchAndBound<'_> {
    /// `adj`: adjusted costs (n × m) valid for free rows; `slot_of[j]` is `usize::MAX` for free rows.
    fn node(&mut self, acc: f64, adj: &[f64], slot_of: &mut Vec<usize>, col_used: &mut Vec<bool>) {
        let (n, m) = (self.inst.rows(), self.inst.cols());
        self.nodes += 1;
        if self.nodes > self.max_nodes {
            self.hit_limit = true;
            return;
        }
        let free_rows: Vec<usize> = (0..n).filter(|&j| slot_of[j] == usize::MAX).collect();
        if free_rows.is_empty() {
            if acc < self.best {
                self.best = acc;
                self.best_slot_of.clone_from(slot_of);
            }
            return;
        }
        let free_cols: Vec<usize> = (0..m).filter(|&l| !col_used[l]).collect();
        if self
            .sub
            .refill(free_rows.len(), free_cols.len(), |r, c| adj[free_rows[r] * m + free_cols[c]])
            .is_err()
        {
            return;
        }
        let Some(a) = self.ws.min_sum(&self.sub) else { return };
        let bound = acc + a.total_cost;
        if self.best.is_finite() && bound >= self.best - 1e-9 * self.best.abs().max(1.0) {
            return;
        }
        // The completion is feasible: its true objective adds the interference among free rows.
        let completion: Vec<(usize, usize)> =
            free_rows.iter().zip(&a.slot_of).map(|(&j, &c)| (j, free_cols[c])).collect();
        let mut conflict = vec![0.0; completion.len()];
        let mut inter = 0.0;
        for (p, &(j, l)) in completion.iter().enumerate() {
            for (q, &(j2, l2)) in completion.iter().enumerate().skip(p + 1) {
                let w = self.inst.pair_weight(j, l, j2, l2);
                inter += w;
                conflict[p] += w;
                conflict[q] += w;
            }
        }
        if bound + inter < self.best {
            self.best = bound + inter;
            self.best_slot_of.clone_from(slot_of);
            for &(j, l) in &completion {
                self.best_slot_of[j] = l;
            }
        }
        if inter == 0.0 {
            return; // The bound is attained: this subtree is solved.
        }
        // Branch on the free row whose completion slot interferes most.
        let mut p_star = 0;
        for p in 1..completion.len() {
            if conflict[p] > conflict[p_star] {
                p_star = p;
            }
        }
        let (j, l_first) = completion[p_star];
        let mut order: Vec<usize> = free_cols.clone();
        order.sort_by(|&x, &y| {
            let kx = (x != l_first, adj[j * m + x]);
            let ky = (y != l_first, adj[j * m + y]);
            kx.0.cmp(&ky.0).then(kx.1.total_cmp(&ky.1))
        });
        let mut child = adj.to_vec();
        for l in order {
            // Child: fix (j, l); free pairs pay their interference with it.
            for &j2 in &free_rows {
                if j2 == j {
                    continue;
                }
                for &l2 in &free_cols {
                    child[j2 * m + l2] = adj[j2 * m + l2] + self.inst.pair_weight(j, l, j2, l2);
                }
            }
            slot_of[j] = l;
            col_used[l] = true;
            self.node(acc + adj[j * m + l], &child, slot_of, col_used);
            slot_of[j] = usize::MAX;
            col_used[l] = false;
            if self.hit_limit {
                return;
            }
        }
    }
}

/// Solves the MIQP exactly by branch and bound (see the module docs); `max_nodes` bounds the
/// search (`proven_optimal = false` when it stops there, with the best assignment found).
/// `None` when there are no defenders.
///
/// ```
/// use stringnet_math::assignment::CostMatrix;
/// use stringnet_math::miqp::{MiqpInstance, solve_branch_and_bound};
/// // Diagonal is cheapest in time (2) but its two paths interfere (w = 5); the swap costs 4.
/// let times = CostMatrix::new(2, 2, vec![1.0, 2.0, 2.0, 1.0]).unwrap();
/// let mut w = vec![0.0; 16];
/// w[0 * 4 + 3] = 5.0; // (0,0) with (1,1)
/// w[3 * 4 + 0] = 5.0;
/// let s = solve_branch_and_bound(&MiqpInstance::new(times, w).unwrap(), usize::MAX).unwrap();
/// assert_eq!(s.slot_of, vec![1, 0]);
/// assert_eq!(s.objective, 4.0);
/// ```
pub fn solve_branch_and_bound(inst: &MiqpInstance, max_nodes: usize) -> Option<MiqpSolution> {
    let (n, m) = (inst.rows(), inst.cols());
    if n == 0 {
        return None;
    }
    let adj: Vec<f64> = (0..n * m).map(|k| inst.times.get(k / m, k % m)).collect();
    let mut bb = BranchAndBound {
        inst,
        ws: AssignmentWorkspace::new(),
        sub: CostMatrix::default(),
        best: f64::INFINITY,
        best_slot_of: Vec::new(),
        nodes: 0,
        max_nodes,
        hit_limit: false,
    };
    bb.node(0.0, &adj, &mut vec![usize::MAX; n], &mut vec![false; m]);
    if bb.best_slot_of.is_empty() {
        return None;
    }
    let nodes = bb.nodes;
    let proven = !bb.hit_limit;
    Some(inst.solution(bb.best_slot_of, nodes, proven))
}

/// Solves the MIQP exactly as a MILP (linearised pair products) with `good_lp` + `microlp`.
///
/// # Errors
/// The solver's failure, e.g. an infeasible instance.
pub fn solve_milp(inst: &MiqpInstance) -> Result<MiqpSolution, MiqpError> {
    use good_lp::{Expression, Solution, SolverModel, microlp, variable, variables};
    let (n, m) = (inst.rows(), inst.cols());
    let k = n * m;
    let mut vars = variables!();
    let x: Vec<_> = (0..k).map(|_| vars.add(variable().binary())).collect();
    let mut objective = Expression::from(0.0);
    for (a, &xa) in x.iter().enumerate() {
        objective += inst.times.get(a / m, a % m) * xa;
    }
    let mut links = Vec::new();
    for a in 0..k {
        for b in (a + 1)..k {
            let w = inst.pair_weight[a * k + b];
            if w > 0.0 {
                let y = vars.add(variable().min(0.0));
                objective += w * y;
                links.push((a, b, y));
            }
        }
    }
    let mut model = vars.minimise(objective).using(microlp);
    for j in 0..n {
        let row: Expression = (0..m).map(|l| x[j * m + l]).sum();
        model.add_constraint(row.eq(1.0));
    }
    for l in 0..m {
        let col: Expression = (0..n).map(|j| x[j * m + l]).sum();
        if n == m {
            model.add_constraint(col.eq(1.0));
        } else {
            model.add_constraint(col.leq(1.0));
        }
    }
    for &(a, b, y) in &links {
        model.add_constraint((x[a] + x[b] - y).leq(1.0));
    }
    let sol = model.solve().map_err(|e| MiqpError::Solver(e.to_string()))?;
    let mut slot_of = vec![usize::MAX; n];
    for j in 0..n {
        for l in 0..m {
            if sol.value(x[j * m + l]) > 0.5 {
                slot_of[j] = l;
            }
        }
    }
    if slot_of.contains(&usize::MAX) {
        return Err(MiqpError::Solver("solution leaves a defender unassigned".into()));
    }
    Ok(inst.solution(slot_of, 0, true))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assignment::min_sum_assignment;
    use crate::time_optimal::rest_to_rest_time_s;
    use proptest::prelude::*;
    use rand::{Rng, SeedableRng};

    /// The best objective over all assignments (brute force).
    fn brute(inst: &MiqpInstance) -> f64 {
        fn rec(inst: &MiqpInstance, k: usize, cur: &mut Vec<usize>, used: &mut [bool], best: &mut f64) {
            if k == inst.rows() {
                let (t, _, w) = inst.evaluate(cur);
                *best = best.min(t + w);
                return;
            }
            for l in 0..inst.cols() {
                if !used[l] {
                    used[l] = true;
                    cur.push(l);
                    rec(inst, k + 1, cur, used, best);
                    cur.pop();
                    used[l] = false;
                }
            }
        }
        let mut best = f64::INFINITY;
        rec(inst, 0, &mut Vec::new(), &mut vec![false; inst.cols()], &mut best);
        best
    }

    /// Random geometric instance: `n` starts and goals in a small box so paths interfere.
    fn geometric(n: usize, seed: u64, tube: f64) -> MiqpInstance {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut p =
            |s: f64| Vec3::new(rng.random_range(-s..s), rng.random_range(-s..s), rng.random_range(-2.0..2.0));
        let starts: Vec<Vec3> = (0..n).map(|_| p(10.0)).collect();
        let goals: Vec<Vec3> = (0..n).map(|_| p(10.0) + Vec3::new(30.0, 0.0, 0.0)).collect();
        let times =
            CostMatrix::from_fn(n, n, |j, l| rest_to_rest_time_s(starts[j].distance(goals[l]), 16.8, 0.2))
                .unwrap();
        MiqpInstance::from_paths(&starts, &goals, times, tube).unwrap()
    }

    fn sampled_overlap(a0: Vec3, a1: Vec3, b0: Vec3, b1: Vec3, r: f64, samples: usize) -> f64 {
        let closest = |p: Vec3| {
            let v = b1 - b0;
            let s = if v.length_squared() > 0.0 {
                ((p - b0).dot(v) / v.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            p.distance(b0 + s * v)
        };
        let inside = (0..samples)
            .filter(|&i| closest(a0 + (i as f64 + 0.5) / samples as f64 * (a1 - a0)) <= r)
            .count();
        inside as f64 / samples as f64 * a0.distance(a1)
    }

    fn point() -> impl Strategy<Value = Vec3> {
        (-5.0f64..5.0, -5.0f64..5.0, -5.0f64..5.0).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        #[test]
        fn tube_overlap_matches_fine_sampling(a0 in point(), a1 in point(), b0 in point(), b1 in point(), r in 0.1f64..4.0) {
            let exact = tube_overlap_length_m(a0, a1, b0, b1, r);
            let sampled = sampled_overlap(a0, a1, b0, b1, r, 20_000);
            // The sampled set is an interval: its error is at most two sample spacings.
            prop_assert!((exact - sampled).abs() <= 2.0 * a0.distance(a1) / 20_000.0 + 1e-9, "{exact} vs {sampled}");
        }

        #[test]
        fn branch_and_bound_is_exact_against_brute_force(n in 2usize..=6, seed in any::<u64>()) {
            let inst = geometric(n, seed, 1.5);
            let s = solve_branch_and_bound(&inst, usize::MAX).unwrap();
            prop_assert!(s.proven_optimal);
            let best = brute(&inst);
            prop_assert!((s.objective - best).abs() <= 1e-9 * best.max(1.0), "{} vs {best}", s.objective);
            let (t, mx, w) = inst.evaluate(&s.slot_of);
            prop_assert_eq!((t, mx, w), (s.total_time_s, s.latest_time_s, s.interference_m));
        }
    }

    #[test]
    fn random_instances_really_interfere() {
        let with = (0..20u64).filter(|&seed| geometric(5, seed, 1.5).interfering_pairs() > 0).count();
        assert!(with >= 18, "only {with} of 20 instances have interference");
        // And on some of them the interference changes the optimum (the min-sum is not optimal).
        let changed = (0..20u64)
            .filter(|&seed| {
                let inst = geometric(5, seed, 1.5);
                let ms = min_sum_assignment(inst.times()).unwrap();
                let (t, _, w) = inst.evaluate(&ms.slot_of);
                brute(&inst) < t + w - 1e-9
            })
            .count();
        assert!(changed >= 3, "only {changed} of 20 instances have an optimum other than the min-sum");
    }

    #[test]
    fn milp_is_exact_against_brute_force() {
        for (n, seed) in [(3, 1u64), (4, 2), (5, 3), (6, 4), (6, 5)] {
            let inst = geometric(n, seed, 1.5);
            assert!(inst.interfering_pairs() > 0);
            let s = solve_milp(&inst).unwrap();
            let best = brute(&inst);
            assert!((s.objective - best).abs() <= 1e-6 * best.max(1.0), "n = {n}: {} vs {best}", s.objective);
        }
    }

    #[test]
    fn without_interference_the_miqp_is_the_min_sum_assignment() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for n in [1usize, 4, 9, 15] {
            let times = CostMatrix::from_fn(n, n, |_, _| rng.random_range(0.0..50.0)).unwrap();
            let inst = MiqpInstance::new(times.clone(), vec![0.0; n * n * n * n]).unwrap();
            let ms = min_sum_assignment(&times).unwrap().total_cost;
            let bb = solve_branch_and_bound(&inst, usize::MAX).unwrap();
            assert!((bb.objective - ms).abs() < 1e-9 * ms.max(1.0));
            assert_eq!(bb.nodes, 1, "the root's completion is optimal");
            if n <= 9 {
                let milp = solve_milp(&inst).unwrap();
                assert!((milp.objective - ms).abs() < 1e-6 * ms.max(1.0));
            }
        }
    }

    #[test]
    fn overlap_of_parallel_and_degenerate_segments() {
        let (o, x) = (Vec3::ZERO, Vec3::new(10.0, 0.0, 0.0));
        // Parallel at distance 1, overlapping on x ∈ [5, 10], within r = 2: caps add √3 on the left.
        let l = tube_overlap_length_m(o, x, Vec3::new(5.0, 1.0, 0.0), Vec3::new(15.0, 1.0, 0.0), 2.0);
        assert!((l - (5.0 + 3f64.sqrt())).abs() < 1e-12, "{l}");
        // Against a point (degenerate segment) at distance 1: chord 2·√3.
        let p = Vec3::new(4.0, 1.0, 0.0);
        assert!((tube_overlap_length_m(o, x, p, p, 2.0) - 2.0 * 3f64.sqrt()).abs() < 1e-12);
        assert_eq!(tube_overlap_length_m(o, o, p, x, 2.0), 0.0);
        assert_eq!(
            tube_overlap_length_m(o, x, Vec3::new(0.0, 5.0, 0.0), Vec3::new(10.0, 5.0, 0.0), 2.0),
            0.0
        );
    }

    #[test]
    fn bad_instances_are_rejected() {
        let t = CostMatrix::new(2, 2, vec![1.0; 4]).unwrap();
        assert!(matches!(MiqpInstance::new(t.clone(), vec![0.0; 15]), Err(MiqpError::Shape(_))));
        let mut w = vec![0.0; 16];
        w[3] = -1.0;
        w[12] = -1.0;
        assert!(matches!(MiqpInstance::new(t.clone(), w), Err(MiqpError::BadValue { .. })));
        let mut w = vec![0.0; 16];
        w[3] = 1.0;
        assert!(matches!(MiqpInstance::new(t.clone(), w), Err(MiqpError::Shape(_))));
        let e = MiqpInstance::from_paths(&[Vec3::ZERO; 2], &[Vec3::X; 2], t, -1.0).unwrap_err();
        assert!(e.to_string().starts_with("tube_radius_m = -1"), "{e}");
    }
}
