//! The Thomson problem: `N` unit charges on the unit sphere at minimum Coulomb energy.
//!
//! $$E(\mathbf x_1,\dots,\mathbf x_N) = \sum_{i<j} \frac{1}{\lVert \mathbf x_i - \mathbf x_j\rVert},
//! \qquad \lVert \mathbf x_i\rVert = 1 .$$
//!
//! This is the paper's eq. 2 (§III-A, "Optimal 3D formation") on the unit sphere, minimised as in
//! its eq. 3. **Convention:** the paper's double sum `Σ_i Σ_{j≠i}` counts every pair twice; we use
//! the `i < j` sum of the published tables (so `E(2) = 1/2`). Scaling to the formation radius
//! `ρ_sn` multiplies the energy by `1/ρ_sn` and does not change the minimiser.
//!
//! The paper minimises by gradient flow `ṗ = −∇Φ_C` in spherical coordinates `(θ, φ)`, whose
//! gradient is singular at the poles. Here every method works in Cartesian coordinates on the
//! sphere: the Euclidean gradient is projected onto each point's tangent plane and a step is
//! retracted onto the sphere by normalising.
//! - [`ThomsonMethod::GradientFlow`] — the paper's method (explicit Euler on the tangent flow).
//! - [`ThomsonMethod::LocalLbfgs`] — tangent-space L-BFGS with a backtracking (Armijo) line search.
//! - [`ThomsonMethod::BasinHopping`] — perturb the best minimum found, re-minimise with L-BFGS,
//!   keep it when lower (a global search; the problem has exponentially many local minima).
//!
//! The best configurations found by a long basin-hopping search (`examples/thomson_search.rs`) are
//! shipped as data (`data/thomson_best.txt`) for `2 ≤ N ≤ 200`, as the paper proposes
//! precomputing; [`best_known`] parses and polishes them, [`configuration`] is what formations use.
//!
//! # References
//! - J. J. Thomson, "On the structure of the atom", Phil. Mag. 7 (1904) 237–265.
//! - D. J. Wales, S. Ulker, "Structure and dynamics of spherical crystals characterized for the
//!   Thomson problem", Phys. Rev. B 74 (2006) 212101 (basin hopping, best-known minima).
//! - J. Nocedal, S. J. Wright, *Numerical Optimization*, 2nd ed., Springer 2006, Alg. 7.4 (L-BFGS).
//! - P.-A. Absil, R. Mahony, R. Sepulchre, *Optimization Algorithms on Matrix Manifolds*,
//!   Princeton 2008 (projection and retraction on the sphere).
//! - E. A. Rakhmanov, E. B. Saff, Y. M. Zhou, "Minimal discrete energy on the sphere",
//!   Math. Res. Lett. 1 (1994) 647–662 (the generalized spiral start).
//! - "Thomson problem", Wikipedia, table "Configurations of smallest known energy"
//!   (`data/thomson_published.tsv`).

use crate::Vec3;
use crate::param::{ParamError, positive};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The best configurations found by `examples/thomson_search.rs`: blocks of a header line `N E`
/// followed by `N` lines `x y z`.
const BEST_DATA: &str = include_str!("../data/thomson_best.txt");

/// The largest `N` stored in [`BEST_DATA`].
pub const MAX_STORED_N: usize = 200;

/// Coulomb energy `E = Σ_{i<j} 1/|x_i − x_j|` of points on the unit sphere (the `i < j`
/// convention of the published tables: half the paper's double sum of eq. 2).
///
/// ```
/// use stringnet_math::{Vec3, thomson::energy};
/// // Two antipodal charges: one pair at distance 2.
/// assert_eq!(energy(&[Vec3::Z, -Vec3::Z]), 0.5);
/// ```
pub fn energy(points_on_unit_sphere: &[Vec3]) -> f64 {
    let mut e = 0.0;
    for (i, a) in points_on_unit_sphere.iter().enumerate() {
        let mut ei = 0.0;
        for b in &points_on_unit_sphere[i + 1..] {
            ei += 1.0 / (*a - *b).length();
        }
        e += ei;
    }
    e
}

/// Energy and its Euclidean gradient `grad[i] = ∂E/∂x_i = −Σ_{j≠i} (x_i − x_j)/|x_i − x_j|³`;
/// returns the energy. `grad` must have the length of `points` (extra entries are untouched).
///
/// ```
/// use stringnet_math::{Vec3, thomson::energy_and_gradient};
/// let mut g = [Vec3::ZERO; 2];
/// let e = energy_and_gradient(&[Vec3::Z, -Vec3::Z], &mut g);
/// assert_eq!(e, 0.5);
/// assert_eq!(g[0], Vec3::new(0.0, 0.0, -0.25)); // pushed toward the other charge's far side
/// ```
pub fn energy_and_gradient(points: &[Vec3], grad: &mut [Vec3]) -> f64 {
    for g in grad.iter_mut().take(points.len()) {
        *g = Vec3::ZERO;
    }
    let mut e = 0.0;
    for i in 0..points.len().min(grad.len()) {
        let a = points[i];
        let mut gi = Vec3::ZERO;
        for j in i + 1..points.len() {
            let d = a - points[j];
            let inv = 1.0 / d.length();
            e += inv;
            let f = d * (inv * inv * inv);
            gi -= f;
            grad[j] += f;
        }
        grad[i] += gi;
    }
    e
}

/// How [`solve`] minimises the energy.
#[derive(Debug, Clone, PartialEq)]
pub enum ThomsonMethod {
    /// The paper's gradient flow `ẋ = −P_T ∇E` (explicit Euler with a fixed `step`, retracted onto
    /// the sphere), from a random start; stops after `max_iters` steps or when the largest tangent
    /// gradient falls below the local solver's tolerance.
    GradientFlow {
        /// Euler step (dimensionless time), `> 0`; stable for `step ≲ 1/N^{3/2}`.
        step: f64,
        /// Maximum number of Euler steps.
        max_iters: usize,
    },
    /// One tangent-space L-BFGS minimisation from a random start.
    LocalLbfgs,
    /// Basin hopping: `hops` perturbations of the best minimum found so far, each re-minimised by
    /// L-BFGS and kept when lower. The search starts from the generalized spiral and from a random
    /// start and keeps the lower.
    BasinHopping {
        /// Number of perturb-and-minimise steps after the start.
        hops: usize,
    },
}

/// A configuration on the unit sphere and its energy.
#[derive(Debug, Clone, PartialEq)]
pub struct ThomsonSolution {
    /// The points, each of unit length.
    pub points: Vec<Vec3>,
    /// `Σ_{i<j} 1/|x_i − x_j|` of `points`.
    pub energy: f64,
    /// How many local minimisations (or gradient-flow runs) produced it.
    pub local_minimisations: usize,
}

/// Minimise the Thomson energy of `n` points with `method`. Deterministic for `(n, seed, method)`
/// (a ChaCha8 stream seeded from `seed`).
///
/// # Errors
/// `n < 2` (error naming `n`), or a non-positive gradient-flow `step`.
///
/// ```
/// use stringnet_math::thomson::{solve, ThomsonMethod};
/// let s = solve(4, 1, &ThomsonMethod::LocalLbfgs).unwrap();
/// assert!((s.energy - 3.674234614).abs() < 1e-8); // the regular tetrahedron
/// ```
pub fn solve(n: usize, seed: u64, method: &ThomsonMethod) -> Result<ThomsonSolution, ParamError> {
    check_n(n)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut ws = Workspace::new(n);
    match *method {
        ThomsonMethod::GradientFlow { step, max_iters } => {
            let step = positive("step", step)?;
            let mut x = random_start(n, &mut rng);
            let energy = gradient_flow(&mut x, step, max_iters, &mut ws);
            Ok(solution_from_flat(&x, energy, 1))
        }
        ThomsonMethod::LocalLbfgs => {
            let mut x = random_start(n, &mut rng);
            let energy = lbfgs(&mut x, &mut ws, LBFGS_MAX_ITERS, gradient_tolerance(n));
            Ok(solution_from_flat(&x, energy, 1))
        }
        ThomsonMethod::BasinHopping { hops } => {
            let mut best = spiral_start(n);
            let mut best_e = lbfgs(&mut best, &mut ws, LBFGS_MAX_ITERS, gradient_tolerance(n));
            let mut x = random_start(n, &mut rng);
            let e = lbfgs(&mut x, &mut ws, LBFGS_MAX_ITERS, gradient_tolerance(n));
            if e < best_e {
                best_e = e;
                best = x;
            }
            let (best, best_e, used) = basin_hop(best, best_e, hops, f64::NEG_INFINITY, &mut rng, &mut ws);
            Ok(solution_from_flat(&best, best_e, used + 2))
        }
    }
}

/// The stored best-known configuration for `2 ≤ n ≤ 200`, parsed from the embedded data and
/// polished by the local solver to a tight tolerance; `None` when `n` is not stored.
///
/// ```
/// use stringnet_math::thomson::best_known;
/// let s = best_known(20).unwrap();
/// assert!((s.energy - 150.881568334).abs() < 1e-7);
/// assert!(best_known(1).is_none());
/// ```
pub fn best_known(n: usize) -> Option<ThomsonSolution> {
    let points = stored_points(n)?;
    let mut x = flat_from_points(&points);
    normalise_all(&mut x);
    let mut ws = Workspace::new(n);
    let energy = lbfgs(&mut x, &mut ws, LBFGS_MAX_ITERS, gradient_tolerance(n));
    Some(solution_from_flat(&x, energy, 1))
}

/// The configuration formations use: [`best_known`] when stored (`n ≤ 200`), else a deterministic
/// search: one L-BFGS minimisation from the generalized spiral (deterministic, no seed), stopped
/// at a tangent gradient of `1e-7 N` (~0.3 s at `N = 500`; random restarts would multiply that
/// and the spiral's minimum is already within ~1e-5 relative of the best known).
///
/// # Errors
/// `n < 2` (error naming `n`).
///
/// ```
/// use stringnet_math::thomson::configuration;
/// assert_eq!(configuration(12).unwrap().points.len(), 12);
/// assert!(configuration(1).is_err());
/// ```
pub fn configuration(n: usize) -> Result<ThomsonSolution, ParamError> {
    check_n(n)?;
    if let Some(s) = best_known(n) {
        return Ok(s);
    }
    let mut ws = Workspace::new(n);
    let mut best = spiral_start(n);
    let best_e = lbfgs(&mut best, &mut ws, LBFGS_MAX_ITERS, FALLBACK_GRADIENT_TOLERANCE * n as f64);
    Ok(solution_from_flat(&best, best_e, 1))
}

/// Basin hopping from `start` (first minimised locally): up to `hops` perturb-and-minimise steps,
/// each from the best so far, keeping the lower; stops early once the energy is `≤ stop_at`.
/// `local_minimisations` of the result counts the start plus the hops used. Deterministic for
/// `(start, hops, seed, stop_at)`. Used by the precompute example; [`solve`] with
/// [`ThomsonMethod::BasinHopping`] runs the same hops.
///
/// # Errors
/// Fewer than 2 points (error naming `n`).
pub fn basin_hop_points(
    start: &[Vec3],
    hops: usize,
    seed: u64,
    stop_at: f64,
) -> Result<ThomsonSolution, ParamError> {
    check_n(start.len())?;
    let n = start.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut ws = Workspace::new(n);
    let mut x = flat_from_points(start);
    normalise_all(&mut x);
    let e = lbfgs(&mut x, &mut ws, LBFGS_MAX_ITERS, gradient_tolerance(n));
    let (best, best_e, used) = basin_hop(x, e, hops, stop_at, &mut rng, &mut ws);
    Ok(solution_from_flat(&best, best_e, used + 1))
}

/// The stored best configuration for `n` as read from the data (unit length after
/// normalising, not polished); `None` when `n` is not stored.
pub fn stored_points(n: usize) -> Option<Vec<Vec3>> {
    let mut lines = BEST_DATA.lines();
    while let Some(header) = lines.next() {
        let mut it = header.split_whitespace();
        let block_n: usize = it.next()?.parse().ok()?;
        if block_n != n {
            if block_n > 0 {
                lines.nth(block_n - 1)?;
            }
            continue;
        }
        let mut points = Vec::with_capacity(n);
        for line in lines.by_ref().take(n) {
            let mut c = line.split_whitespace().map(str::parse::<f64>);
            let (Some(Ok(x)), Some(Ok(y)), Some(Ok(z))) = (c.next(), c.next(), c.next()) else {
                return None;
            };
            let p = Vec3::new(x, y, z).try_normalize()?;
            points.push(p);
        }
        return (points.len() == n).then_some(points);
    }
    None
}

fn check_n(n: usize) -> Result<(), ParamError> {
    if n < 2 { Err(ParamError::new("n", n, ">= 2")) } else { Ok(()) }
}

/// Maximum L-BFGS iterations of one local minimisation.
const LBFGS_MAX_ITERS: usize = 20_000;
/// L-BFGS memory.
const LBFGS_MEMORY: usize = 12;

/// Scratch buffers of one minimisation (flat structure-of-arrays layout `[x…, y…, z…]`).
struct Workspace {
    n: usize,
    grad: Vec<f64>,
    trial: Vec<f64>,
    trial_grad: Vec<f64>,
    dir: Vec<f64>,
    s: Vec<Vec<f64>>,
    y: Vec<Vec<f64>>,
    rho: Vec<f64>,
    alpha: Vec<f64>,
}

impl Workspace {
    fn new(n: usize) -> Self {
        let m = LBFGS_MEMORY;
        Self {
            n,
            grad: vec![0.0; 3 * n],
            trial: vec![0.0; 3 * n],
            trial_grad: vec![0.0; 3 * n],
            dir: vec![0.0; 3 * n],
            s: vec![vec![0.0; 3 * n]; m],
            y: vec![vec![0.0; 3 * n]; m],
            rho: vec![0.0; m],
            alpha: vec![0.0; m],
        }
    }
}

/// Lanes of the pair kernels: independent accumulators so the compiler can vectorise the
/// reductions (floating-point sums are not reassociated otherwise).
const LANES: usize = 4;

/// Energy and Euclidean gradient of the flat SoA configuration `x`; returns the energy.
fn energy_grad_flat(x: &[f64], grad: &mut [f64], n: usize) -> f64 {
    let (px, rest) = x.split_at(n);
    let (py, pz) = rest.split_at(n);
    let (gx, rest) = grad.split_at_mut(n);
    let (gy, gz) = rest.split_at_mut(n);
    gx.fill(0.0);
    gy.fill(0.0);
    gz.fill(0.0);
    let mut e = 0.0;
    for i in 0..n {
        let (xi, yi, zi) = (px[i], py[i], pz[i]);
        let mut acc = [[0.0f64; LANES]; 4]; // energy, gx, gy, gz of point i
        let (jx, jy, jz) = (&px[i + 1..], &py[i + 1..], &pz[i + 1..]);
        let (gjx, gjy, gjz) = (&mut gx[i + 1..], &mut gy[i + 1..], &mut gz[i + 1..]);
        let full = jx.len() / LANES * LANES;
        for c in (0..full).step_by(LANES) {
            let (cx, cy, cz) = (&jx[c..c + LANES], &jy[c..c + LANES], &jz[c..c + LANES]);
            let (hx, hy, hz) = (&mut gjx[c..c + LANES], &mut gjy[c..c + LANES], &mut gjz[c..c + LANES]);
            for l in 0..LANES {
                let dx = xi - cx[l];
                let dy = yi - cy[l];
                let dz = zi - cz[l];
                let inv = 1.0 / (dx * dx + dy * dy + dz * dz).sqrt();
                let inv3 = inv * inv * inv;
                acc[0][l] += inv;
                acc[1][l] -= dx * inv3;
                acc[2][l] -= dy * inv3;
                acc[3][l] -= dz * inv3;
                hx[l] += dx * inv3;
                hy[l] += dy * inv3;
                hz[l] += dz * inv3;
            }
        }
        for k in full..jx.len() {
            let dx = xi - jx[k];
            let dy = yi - jy[k];
            let dz = zi - jz[k];
            let inv = 1.0 / (dx * dx + dy * dy + dz * dz).sqrt();
            let inv3 = inv * inv * inv;
            acc[0][0] += inv;
            acc[1][0] -= dx * inv3;
            acc[2][0] -= dy * inv3;
            acc[3][0] -= dz * inv3;
            gjx[k] += dx * inv3;
            gjy[k] += dy * inv3;
            gjz[k] += dz * inv3;
        }
        let sum = |a: &[f64; LANES]| (a[0] + a[1]) + (a[2] + a[3]);
        e += sum(&acc[0]);
        gx[i] += sum(&acc[1]);
        gy[i] += sum(&acc[2]);
        gz[i] += sum(&acc[3]);
    }
    e
}

/// Energy only of the flat SoA configuration `x`.
fn energy_flat(x: &[f64], n: usize) -> f64 {
    let (px, rest) = x.split_at(n);
    let (py, pz) = rest.split_at(n);
    let mut e = 0.0;
    for i in 0..n {
        let (xi, yi, zi) = (px[i], py[i], pz[i]);
        let mut ei = 0.0;
        for k in i + 1..n {
            let dx = xi - px[k];
            let dy = yi - py[k];
            let dz = zi - pz[k];
            ei += 1.0 / (dx * dx + dy * dy + dz * dz).sqrt();
        }
        e += ei;
    }
    e
}

/// Remove from `v` its component along each point of `x` (projection onto the tangent planes).
fn project_tangent(x: &[f64], v: &mut [f64], n: usize) {
    for i in 0..n {
        let r = x[i] * v[i] + x[n + i] * v[n + i] + x[2 * n + i] * v[2 * n + i];
        v[i] -= r * x[i];
        v[n + i] -= r * x[n + i];
        v[2 * n + i] -= r * x[2 * n + i];
    }
}

/// Normalise every point of the flat configuration; a zero vector becomes `+z`.
fn normalise_all(x: &mut [f64]) {
    let n = x.len() / 3;
    for i in 0..n {
        let len = (x[i] * x[i] + x[n + i] * x[n + i] + x[2 * n + i] * x[2 * n + i]).sqrt();
        if len > 0.0 && len.is_finite() {
            x[i] /= len;
            x[n + i] /= len;
            x[2 * n + i] /= len;
        } else {
            x[i] = 0.0;
            x[n + i] = 0.0;
            x[2 * n + i] = 1.0;
        }
    }
}

/// Largest per-point length of a flat SoA vector.
fn max_point_norm(v: &[f64], n: usize) -> f64 {
    (0..n)
        .map(|i| (v[i] * v[i] + v[n + i] * v[n + i] + v[2 * n + i] * v[2 * n + i]).sqrt())
        .fold(0.0, f64::max)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

/// Largest tangent gradient per `N` at which [`configuration`] stops for `n` beyond the table: the
/// energy has converged to ~1e-14 relative there and the points to ~1e-8; the last digits of
/// the tight tolerance would cost another third of the time.
const FALLBACK_GRADIENT_TOLERANCE: f64 = 1e-7;

/// Tolerance on the largest tangent gradient of a point (force scales like `N`).
fn gradient_tolerance(n: usize) -> f64 {
    1e-11 * n as f64
}

/// Tangent-space L-BFGS from `x` (flat SoA, unit points), in place; returns the energy.
///
/// Direction: the two-loop recursion on tangent gradients, projected onto the tangent planes,
/// each point's step capped at a fraction of the mean spacing. Step: backtracking Armijo; near
/// the minimum, where energy differences drown in rounding, a step is also accepted when the
/// energy rises by no more than rounding and the tangent gradient shrinks. Stops when the largest
/// tangent gradient is below `tol` or no step is accepted.
fn lbfgs(x: &mut [f64], ws: &mut Workspace, max_iters: usize, tol: f64) -> f64 {
    let n = ws.n;
    let m = LBFGS_MEMORY;
    let max_step = 0.5 * (4.0 * std::f64::consts::PI / n as f64).sqrt();
    let mut f = energy_grad_flat(x, &mut ws.grad, n);
    project_tangent(x, &mut ws.grad, n);
    let mut stored = 0usize; // pairs in memory
    let mut head = 0usize; // next slot to write
    for _ in 0..max_iters {
        let gmax = max_point_norm(&ws.grad, n);
        if gmax < tol || !f.is_finite() {
            break;
        }
        let mut accepted = false;
        for attempt in 0..2 {
            if attempt == 1 {
                if stored == 0 {
                    break;
                }
                stored = 0;
            }
            // Two-loop recursion: dir = −H g.
            ws.dir.copy_from_slice(&ws.grad);
            for k in 0..stored {
                let idx = (head + m - 1 - k) % m;
                let a = ws.rho[idx] * dot(&ws.s[idx], &ws.dir);
                ws.alpha[idx] = a;
                for (d, yv) in ws.dir.iter_mut().zip(&ws.y[idx]) {
                    *d -= a * yv;
                }
            }
            if stored > 0 {
                let last = (head + m - 1) % m;
                let gamma = 1.0 / (ws.rho[last] * dot(&ws.y[last], &ws.y[last]));
                ws.dir.iter_mut().for_each(|d| *d *= gamma);
            } else {
                let scale = 0.1 * max_step / gmax;
                ws.dir.iter_mut().for_each(|d| *d *= scale);
            }
            for k in (0..stored).rev() {
                let idx = (head + m - 1 - k) % m;
                let b = ws.rho[idx] * dot(&ws.y[idx], &ws.dir);
                let c = ws.alpha[idx] - b;
                for (d, sv) in ws.dir.iter_mut().zip(&ws.s[idx]) {
                    *d += c * sv;
                }
            }
            ws.dir.iter_mut().for_each(|d| *d = -*d);
            project_tangent(x, &mut ws.dir, n);
            let dmax = max_point_norm(&ws.dir, n);
            if dmax > max_step {
                let c = max_step / dmax;
                ws.dir.iter_mut().for_each(|d| *d *= c);
            }
            let slope = dot(&ws.dir, &ws.grad);
            if slope >= 0.0 || !slope.is_finite() {
                continue;
            }
            let mut step = 1.0;
            let rounding = 64.0 * f64::EPSILON * f.abs();
            let gnorm2 = dot(&ws.grad, &ws.grad);
            for _ in 0..40 {
                for ((t, xv), d) in ws.trial.iter_mut().zip(x.iter()).zip(&ws.dir) {
                    *t = xv + step * d;
                }
                normalise_all(&mut ws.trial);
                let ft = energy_grad_flat(&ws.trial, &mut ws.trial_grad, n);
                let armijo = ft <= f + 1e-4 * step * slope;
                let mut ok = armijo;
                if !ok && ft.is_finite() && ft <= f + rounding {
                    project_tangent(&ws.trial, &mut ws.trial_grad, n);
                    ok = dot(&ws.trial_grad, &ws.trial_grad) < gnorm2;
                } else if ok {
                    project_tangent(&ws.trial, &mut ws.trial_grad, n);
                }
                if ok {
                    // Memory update with s = Δx, y = Δ(tangent gradient).
                    let (sv, yv) = (&mut ws.s[head], &mut ws.y[head]);
                    for i in 0..3 * n {
                        sv[i] = ws.trial[i] - x[i];
                        yv[i] = ws.trial_grad[i] - ws.grad[i];
                    }
                    let sy = dot(sv, yv);
                    if sy > 1e-300 && sy.is_finite() {
                        ws.rho[head] = 1.0 / sy;
                        head = (head + 1) % m;
                        stored = (stored + 1).min(m);
                    }
                    x.copy_from_slice(&ws.trial);
                    ws.grad.copy_from_slice(&ws.trial_grad);
                    f = ft;
                    accepted = true;
                    break;
                }
                step *= 0.5;
            }
            if accepted {
                break;
            }
        }
        if !accepted {
            break;
        }
    }
    energy_flat(x, n)
}

/// The paper's gradient flow: explicit Euler on `ẋ = −P_T ∇E`, retracted by normalising.
fn gradient_flow(x: &mut [f64], step: f64, max_iters: usize, ws: &mut Workspace) -> f64 {
    let n = ws.n;
    let tol = gradient_tolerance(n);
    for _ in 0..max_iters {
        energy_grad_flat(x, &mut ws.grad, n);
        project_tangent(x, &mut ws.grad, n);
        if max_point_norm(&ws.grad, n) < tol {
            break;
        }
        for (xv, g) in x.iter_mut().zip(&ws.grad) {
            *xv -= step * g;
        }
        normalise_all(x);
    }
    energy_flat(x, n)
}

/// Basin hopping from the local minimum `best` (energy `best_e`).
///
/// Each hop perturbs the best configuration by one of three moves, chosen at random: a Gaussian
/// kick of every point (σ = 0.35 × spacing per coordinate, then normalised); relocating one to
/// three random points to random positions; rotating a random spherical cap (angular radius
/// 0.6–1.4 rad) by a random angle. The perturbed configuration is minimised by L-BFGS and kept when lower.
fn basin_hop(
    mut best: Vec<f64>,
    mut best_e: f64,
    hops: usize,
    stop_at: f64,
    rng: &mut ChaCha8Rng,
    ws: &mut Workspace,
) -> (Vec<f64>, f64, usize) {
    let n = ws.n;
    let spacing = (4.0 * std::f64::consts::PI / n as f64).sqrt();
    let mut x = best.clone();
    let mut used = 0;
    for _ in 0..hops {
        if best_e <= stop_at {
            break;
        }
        used += 1;
        x.copy_from_slice(&best);
        match rng.random_range(0..3u32) {
            0 => {
                for i in 0..n {
                    for c in 0..3 {
                        x[c * n + i] += 0.35 * spacing * gaussian(rng);
                    }
                }
            }
            1 => {
                let moves = rng.random_range(1..=3usize);
                for _ in 0..moves {
                    let i = rng.random_range(0..n);
                    let p = random_unit(rng);
                    x[i] = p.x;
                    x[n + i] = p.y;
                    x[2 * n + i] = p.z;
                }
            }
            _ => {
                let axis = random_unit(rng);
                let radius = rng.random_range(0.6..1.4);
                let angle = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
                let rot = crate::Quat::from_axis_angle(axis, angle);
                let cos_r: f64 = f64::cos(radius);
                for i in 0..n {
                    let p = Vec3::new(x[i], x[n + i], x[2 * n + i]);
                    if p.dot(axis) > cos_r {
                        let q = rot * p;
                        x[i] = q.x;
                        x[n + i] = q.y;
                        x[2 * n + i] = q.z;
                    }
                }
            }
        }
        normalise_all(&mut x);
        let e = lbfgs(&mut x, ws, LBFGS_MAX_ITERS, gradient_tolerance(n));
        if e < best_e {
            best_e = e;
            best.copy_from_slice(&x);
        }
    }
    (best, best_e, used)
}

/// A standard normal sample (Box–Muller; no extra dependency).
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// A uniformly distributed unit vector (Archimedes: uniform z and azimuth).
fn random_unit(rng: &mut ChaCha8Rng) -> Vec3 {
    let z: f64 = rng.random_range(-1.0..1.0);
    let phi: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    let r = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// `n` independent uniform points (flat SoA).
fn random_start(n: usize, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let mut x = vec![0.0; 3 * n];
    for i in 0..n {
        let p = random_unit(rng);
        x[i] = p.x;
        x[n + i] = p.y;
        x[2 * n + i] = p.z;
    }
    x
}

/// The generalized spiral of Rakhmanov, Saff and Zhou (1994): a deterministic near-uniform start.
fn spiral_start(n: usize) -> Vec<f64> {
    let mut x = vec![0.0; 3 * n];
    let mut phi = 0.0f64;
    for k in 0..n {
        let h = -1.0 + 2.0 * k as f64 / (n - 1) as f64;
        let theta = h.clamp(-1.0, 1.0).acos();
        if k == 0 || k == n - 1 {
            phi = 0.0;
        } else {
            phi += 3.6 / (n as f64).sqrt() / (1.0 - h * h).sqrt();
        }
        x[k] = theta.sin() * phi.cos();
        x[n + k] = theta.sin() * phi.sin();
        x[2 * n + k] = theta.cos();
    }
    normalise_all(&mut x);
    x
}

fn flat_from_points(points: &[Vec3]) -> Vec<f64> {
    let n = points.len();
    let mut x = vec![0.0; 3 * n];
    for (i, p) in points.iter().enumerate() {
        x[i] = p.x;
        x[n + i] = p.y;
        x[2 * n + i] = p.z;
    }
    x
}

fn solution_from_flat(x: &[f64], energy_value: f64, local_minimisations: usize) -> ThomsonSolution {
    let n = x.len() / 3;
    let points: Vec<Vec3> =
        (0..n).map(|i| Vec3::new(x[i], x[n + i], x[2 * n + i]).try_normalize().unwrap_or(Vec3::Z)).collect();
    let e = if energy_value.is_finite() { energy(&points) } else { energy_value };
    ThomsonSolution { points, energy: e, local_minimisations }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const PUBLISHED: &str = include_str!("../data/thomson_published.tsv");

    fn published(n: usize) -> f64 {
        PUBLISHED
            .lines()
            .skip(1)
            .find_map(|l| {
                let mut c = l.split_whitespace();
                (c.next()?.parse::<usize>().ok()? == n).then(|| c.next()?.parse::<f64>().ok())?
            })
            .unwrap()
    }

    fn rel_gap(e: f64, n: usize) -> f64 {
        (e - published(n)) / published(n)
    }

    fn assert_unit(points: &[Vec3]) {
        for p in points {
            assert!((p.length() - 1.0).abs() < 1e-14, "|p| = {}", p.length());
        }
    }

    #[test]
    fn golden_best_known_reaches_published_energy_for_every_n_up_to_200() {
        for n in 2..=MAX_STORED_N {
            let s = best_known(n).unwrap_or_else(|| panic!("N = {n} not stored"));
            assert_eq!(s.points.len(), n);
            assert_unit(&s.points);
            let gap = rel_gap(s.energy, n);
            assert!(gap.abs() <= 1e-9, "N = {n}: E = {:.9}, gap {gap:e}", s.energy);
        }
        assert!(best_known(1).is_none());
        assert!(best_known(MAX_STORED_N + 1).is_none());
    }

    #[test]
    fn basin_hopping_from_random_starts_reaches_published_minimum_for_small_n() {
        for n in 2..=30 {
            let s = solve(n, 7, &ThomsonMethod::BasinHopping { hops: 20 }).unwrap();
            assert_unit(&s.points);
            let gap = rel_gap(s.energy, n);
            assert!(gap.abs() <= 1e-9, "N = {n}: E = {:.9}, gap {gap:e}", s.energy);
        }
    }

    #[test]
    fn local_lbfgs_reaches_published_minimum_for_n_up_to_15() {
        for n in 2..=15 {
            let s = solve(n, 1, &ThomsonMethod::LocalLbfgs).unwrap();
            let gap = rel_gap(s.energy, n);
            assert!(gap.abs() <= 1e-9, "N = {n}: E = {:.9}, gap {gap:e}", s.energy);
            assert_eq!(s.local_minimisations, 1);
        }
    }

    #[test]
    fn bitwise_determinism_for_a_seed() {
        for method in [
            ThomsonMethod::LocalLbfgs,
            ThomsonMethod::BasinHopping { hops: 5 },
            ThomsonMethod::GradientFlow { step: 1e-3, max_iters: 200 },
        ] {
            let a = solve(33, 42, &method).unwrap();
            let b = solve(33, 42, &method).unwrap();
            let bits = |s: &ThomsonSolution| -> Vec<u64> {
                s.points.iter().flat_map(|p| p.to_array().map(f64::to_bits)).collect()
            };
            assert_eq!(bits(&a), bits(&b), "{method:?}");
            assert_eq!(a.energy.to_bits(), b.energy.to_bits());
            let c = solve(33, 43, &method).unwrap();
            assert_ne!(bits(&a), bits(&c), "another seed gives another start");
        }
        let a = configuration(250).unwrap();
        let b = configuration(250).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn gradient_matches_central_finite_differences_in_the_tangent_plane() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let n = 9;
        let points: Vec<Vec3> = (0..n).map(|_| random_unit(&mut rng)).collect();
        let mut grad = vec![Vec3::ZERO; n];
        let e = energy_and_gradient(&points, &mut grad);
        assert!((e - energy(&points)).abs() <= 1e-12 * e);
        let h: f64 = 1e-6;
        for i in 0..n {
            let p = points[i];
            // An orthonormal tangent basis at p; move along great circles.
            let t1 = p.any_orthonormal_vector();
            let t2 = p.cross(t1);
            for t in [t1, t2] {
                let mut plus = points.clone();
                let mut minus = points.clone();
                plus[i] = (p * h.cos() + t * h.sin()).normalize();
                minus[i] = (p * h.cos() - t * h.sin()).normalize();
                let fd = (energy(&plus) - energy(&minus)) / (2.0 * h);
                let analytic = grad[i].dot(t);
                assert!(
                    (fd - analytic).abs() <= 1e-6 * (1.0 + analytic.abs()),
                    "point {i}: fd {fd} vs {analytic}"
                );
            }
        }
        // The flat SoA kernel agrees with the public one.
        let x = flat_from_points(&points);
        let mut g = vec![0.0; 3 * n];
        let e_flat = energy_grad_flat(&x, &mut g, n);
        assert!((e_flat - e).abs() <= 1e-13 * e);
        for i in 0..n {
            let gi = Vec3::new(g[i], g[n + i], g[2 * n + i]);
            assert!((gi - grad[i]).length() <= 1e-12 * (1.0 + grad[i].length()));
        }
    }

    #[test]
    fn gradient_flow_decreases_energy_monotonically_and_reaches_the_local_minimum() {
        let n = 12;
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut x = random_start(n, &mut rng);
        let mut ws = Workspace::new(n);
        let mut last = energy_flat(&x, n);
        for _ in 0..400 {
            let e = gradient_flow(&mut x, 1e-2, 10, &mut ws);
            assert!(e <= last + 1e-12 * last, "energy rose: {last} -> {e}");
            last = e;
        }
        // The icosahedron.
        assert!(rel_gap(last, n).abs() <= 1e-9, "E = {last}");
        let s = solve(n, 5, &ThomsonMethod::GradientFlow { step: 1e-2, max_iters: 4000 }).unwrap();
        assert_unit(&s.points);
        assert_eq!(s.energy.to_bits(), energy(&s.points).to_bits());
        assert!(rel_gap(s.energy, n).abs() <= 1e-9);
    }

    #[test]
    fn n_below_two_is_rejected_naming_n() {
        for method in [ThomsonMethod::LocalLbfgs, ThomsonMethod::BasinHopping { hops: 1 }] {
            for n in [0, 1] {
                let e = solve(n, 0, &method).unwrap_err();
                assert_eq!(e.field, "n");
                assert!(e.to_string().starts_with("n = "), "{e}");
            }
        }
        assert_eq!(configuration(1).unwrap_err().field, "n");
        assert_eq!(basin_hop_points(&[Vec3::Z], 1, 0, 0.0).unwrap_err().field, "n");
        let bad = ThomsonMethod::GradientFlow { step: 0.0, max_iters: 10 };
        assert_eq!(solve(5, 0, &bad).unwrap_err().field, "step");
    }

    #[test]
    fn configuration_beyond_the_table_is_a_converged_local_minimum() {
        let n = 232;
        let s = configuration(n).unwrap();
        assert_unit(&s.points);
        // Within a few 1e-5 of the best known (local minima of large N lie close together).
        assert!(rel_gap(s.energy, n) < 1e-4, "gap {}", rel_gap(s.energy, n));
        assert!(rel_gap(s.energy, n) > -1e-9);
        let mut g = vec![Vec3::ZERO; n];
        energy_and_gradient(&s.points, &mut g);
        let tangent_max =
            s.points.iter().zip(&g).map(|(p, gi)| (*gi - *p * gi.dot(*p)).length()).fold(0.0, f64::max);
        assert!(tangent_max < 1e-6 * n as f64, "tangent gradient {tangent_max}");
    }

    /// `n` random points on the unit sphere from a seed.
    fn points_on_sphere() -> impl Strategy<Value = Vec<Vec3>> {
        (2usize..40, any::<u64>()).prop_map(|(n, seed)| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            (0..n).map(|_| random_unit(&mut rng)).collect()
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// E depends only on the pair distances: a rotation changes it by rounding only, and
        /// the pair forces cancel (Σ_i ∂E/∂x_i = 0, Newton's third law).
        #[test]
        fn eq2_energy_rotation_invariant_and_forces_cancel(
            points in points_on_sphere(),
            axis in (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0),
            angle in -3.0f64..3.0,
        ) {
            let axis = Vec3::new(axis.0, axis.1, axis.2).try_normalize().unwrap_or(Vec3::Z);
            let rot = crate::Quat::from_axis_angle(axis, angle);
            let rotated: Vec<Vec3> = points.iter().map(|p| rot * *p).collect();
            let e = energy(&points);
            prop_assert!((energy(&rotated) - e).abs() <= 1e-12 * e);
            let mut g = vec![Vec3::ZERO; points.len()];
            prop_assert!((energy_and_gradient(&points, &mut g) - e).abs() <= 1e-12 * e);
            let scale: f64 = g.iter().map(|v| v.length()).sum();
            prop_assert!(g.iter().copied().sum::<Vec3>().length() <= 1e-12 * scale);
        }

        /// A local minimisation never raises the energy and returns unit points.
        #[test]
        fn lbfgs_never_raises_the_energy(points in points_on_sphere()) {
            let n = points.len();
            let mut x = flat_from_points(&points);
            let before = energy_flat(&x, n);
            let mut ws = Workspace::new(n);
            let after = lbfgs(&mut x, &mut ws, LBFGS_MAX_ITERS, gradient_tolerance(n));
            prop_assert!(after <= before * (1.0 + 1e-14));
            let s = solution_from_flat(&x, after, 1);
            for p in &s.points {
                prop_assert!((p.length() - 1.0).abs() < 1e-14);
            }
        }
    }
}
