//! The sphere's radius and the minimum number of defenders (paper §III-A, eq. 4, Algorithm 1).
//!
//! - **Radius:** the closed net must contain the swarm's ball `ρ_ac` even when every face is an
//!   equilateral triangle of side `R̄_sb` (a face's circumradius is `R̄_sb/√3`). The conservative
//!   rule (design, design §B13.8) puts the tracking error inside the geometric condition,
//!   `ρ_sn = sqrt((ρ_ac + b_d)² + R̄_sb²/3)`; the paper takes
//!   `ρ_sn = max(sqrt(ρ_ac² + R̄_sb²/3), ρ_ac + b_d)`.
//! - **Mean-edge fit** (eq. 4): `f_N(N) = sqrt(2(1 − 2 cos a)/(1 − cos a))`, `a = πN/(3N − 6)`, the
//!   chord of an equilateral spherical triangle whose angle is the mean face angle. It is a lower
//!   bound of `R_rel(N) = R_sb^max / ρ_sn` (equal for the tetrahedron, octahedron and icosahedron),
//!   so `N_d0 = ⌈f_N⁻¹(R̄_sb/ρ_sn)⌉` is a safe start for Algorithm 1.
//! - **Algorithm 1:** from `N_d0`, increase `N` until Condition 1 holds strictly,
//!   `R_rel(N) ρ_sn < R̄_sb`. `R_rel` is not monotone in `N`: the first `N` that passes is returned.
//! - **Table:** `R_rel(N)` precomputed for `N = 4..=500` (`data/r_rel_table.tsv`), searched
//!   linearly, as the paper proposes.
//!
//! # References
//! - Zhang, Chipade, Panagou, *Herding an adversarial swarm in three-dimensional spaces*, ACC 2021,
//!   §III-A (radius rule, eq. 4, Algorithm 1, Figs. 3–4).
//! - Background design §B9.2, §B12 and §B13 items 5 and 8.

use std::f64::consts::PI;
use std::sync::OnceLock;

use rayon::prelude::*;

use crate::formation::{FormationError, formations};
use crate::mesh::mean_edge_length;
use crate::param::{ParamError, non_negative, positive};

/// The largest `N` in the stored table.
pub const TABLE_MAX_N: usize = 500;

/// The stored table, produced by [`r_rel_table`]`(TABLE_MAX_N)` and [`r_rel_table_tsv`].
const TABLE_TSV: &str = include_str!("../data/r_rel_table.tsv");

/// How the sphere's radius `ρ_sn` is chosen from the swarm radius, the tracking error and the
/// edge limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RadiusRule {
    /// `sqrt((ρ_ac + b_d)² + R̄_sb²/3)` (design default; design §B13.8).
    #[default]
    Conservative,
    /// The paper's `max(sqrt(ρ_ac² + R̄_sb²/3), ρ_ac + b_d)`.
    Paper,
}

/// The sphere's radius `ρ_sn` [m] for swarm radius `swarm_radius_m` (ρ_ac), tracking error
/// `tracking_error_m` (b_d) and edge limit `max_edge_m` (R̄_sb), by `rule`.
///
/// # Errors
/// `swarm_radius_m` or `max_edge_m` not finite and `> 0`, `tracking_error_m` not finite and `≥ 0`.
///
/// ```
/// use stringnet_math::min_defenders::{sphere_radius_m, RadiusRule};
/// let rho = sphere_radius_m(RadiusRule::Conservative, 45.0, 10.0, 84.6).unwrap();
/// assert!((rho - 73.557).abs() < 1e-3);
/// let paper = sphere_radius_m(RadiusRule::Paper, 45.0, 10.0, 84.6).unwrap();
/// assert!((paper - 66.413).abs() < 1e-3);
/// ```
pub fn sphere_radius_m(
    rule: RadiusRule,
    swarm_radius_m: f64,
    tracking_error_m: f64,
    max_edge_m: f64,
) -> Result<f64, ParamError> {
    let rho_ac = positive("swarm_radius_m", swarm_radius_m)?;
    let b_d = non_negative("tracking_error_m", tracking_error_m)?;
    let r = positive("max_edge_m", max_edge_m)?;
    Ok(match rule {
        RadiusRule::Conservative => ((rho_ac + b_d).powi(2) + r * r / 3.0).sqrt(),
        RadiusRule::Paper => (rho_ac * rho_ac + r * r / 3.0).sqrt().max(rho_ac + b_d),
    })
}

/// Paper eq. 4, the fit of the mean relative edge: `f_N(N) = sqrt(2(1 − 2 cos a)/(1 − cos a))`,
/// `a = πN/(3N − 6)`; strictly decreasing in `N`.
///
/// # Errors
/// `n < 4` (error naming `n_defenders`).
///
/// ```
/// use stringnet_math::min_defenders::mean_edge_fit;
/// assert!((mean_edge_fit(4).unwrap() - 1.633).abs() < 1e-3);   // tetrahedron
/// assert!((mean_edge_fit(6).unwrap() - 1.414).abs() < 1e-3);   // octahedron
/// assert!((mean_edge_fit(12).unwrap() - 1.0515).abs() < 1e-4); // icosahedron
/// ```
pub fn mean_edge_fit(n: usize) -> Result<f64, ParamError> {
    if n < 4 {
        return Err(ParamError::new("n_defenders", n, ">= 4"));
    }
    let nf = n as f64;
    let c = (PI * nf / (3.0 * nf - 6.0)).cos();
    Ok((2.0 * (1.0 - 2.0 * c) / (1.0 - c)).sqrt())
}

/// The largest `N` [`mean_edge_fit_inverse`] returns (`f_N(N) ≈ 2.7/√N`, so `ratio ≳ 3e-6`).
const MAX_FIT_N: f64 = 1e12;

/// `⌈f_N⁻¹(ratio)⌉`: the smallest `N ≥ 4` with `f_N(N) ≤ ratio` (Algorithm 1's start `N_d0`).
///
/// # Errors
/// `ratio` not finite and `> 0`, or so small that `N` would exceed `1e12`.
///
/// ```
/// use stringnet_math::min_defenders::mean_edge_fit_inverse;
/// assert_eq!(mean_edge_fit_inverse(0.8).unwrap(), 22);
/// assert_eq!(mean_edge_fit_inverse(0.3).unwrap(), 161);
/// assert_eq!(mean_edge_fit_inverse(2.0).unwrap(), 4);
/// ```
pub fn mean_edge_fit_inverse(ratio: f64) -> Result<usize, ParamError> {
    let ratio = positive("ratio", ratio)?;
    // f² (1 − c) = 2 − 4c  ⇒  c = (2 − f²)/(4 − f²), then a(3N − 6) = πN ⇒ N = 6a/(3a − π).
    let f2 = ratio * ratio;
    let mut n = if f2 >= 8.0 / 3.0 {
        4
    } else {
        let a = ((2.0 - f2) / (4.0 - f2)).clamp(-1.0, 1.0).acos();
        let estimate = 6.0 * a / (3.0 * a - PI);
        if !(estimate.is_finite() && estimate < MAX_FIT_N) {
            return Err(ParamError::new(
                "ratio",
                ratio,
                format!("large enough that f_N^-1(ratio) < {MAX_FIT_N:e}"),
            ));
        }
        (estimate.ceil() as usize).max(4)
    };
    // Rounding guard: settle on the exact smallest N by evaluating f_N itself.
    while n > 4 && mean_edge_fit(n - 1).is_ok_and(|f| f <= ratio) {
        n -= 1;
    }
    while mean_edge_fit(n).is_ok_and(|f| f > ratio) {
        n += 1;
    }
    Ok(n)
}

/// Relative edge lengths of the `N`-point formation (edges divided by `ρ_sn`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RRelRow {
    /// Number of defenders `N`.
    pub n: usize,
    /// `R_rel(N) = R_sb^max / ρ_sn`, the longest closed-net (hull) edge on the unit sphere.
    pub r_max_rel: f64,
    /// `R_sb^av / ρ_sn`, the mean closed-net edge on the unit sphere.
    pub r_mean_rel: f64,
    /// `R_hs^max / ρ_sn`, the longest open-net edge on the unit hemisphere.
    pub r_hs_max_rel: f64,
}

/// The relative edges of `formations(n, 1, 1)` (the configuration `thomson::configuration(n)`).
///
/// # Errors
/// `n < 4`, or nets that do not validate.
///
/// ```
/// use stringnet_math::min_defenders::relative_edges;
/// let row = relative_edges(12).unwrap();
/// assert!((row.r_max_rel - 1.0515).abs() < 1e-4); // the icosahedron
/// ```
pub fn relative_edges(n: usize) -> Result<RRelRow, FormationError> {
    let f = formations(n, 1.0, 1.0)?;
    Ok(RRelRow {
        n,
        r_max_rel: f.sphere_max_edge_m(),
        r_mean_rel: mean_edge_length(&f.sphere_in_body, &f.closed_net.edges).unwrap_or(0.0),
        r_hs_max_rel: f.hemisphere_max_edge_m(),
    })
}

/// The table of [`relative_edges`] for `N = 4..=max_n` (in parallel over `N`; each row depends only
/// on its `N`, so the result does not depend on the number of threads).
///
/// # Errors
/// The first `N` whose formation fails.
pub fn r_rel_table(max_n: usize) -> Result<Vec<RRelRow>, FormationError> {
    (4..=max_n).into_par_iter().map(relative_edges).collect()
}

/// The table as tab-separated text with a header line `n r_max_rel r_mean_rel r_hs_max_rel`, 12
/// decimals (the format of `data/r_rel_table.tsv`).
pub fn r_rel_table_tsv(rows: &[RRelRow]) -> String {
    let mut s = String::from("n\tr_max_rel\tr_mean_rel\tr_hs_max_rel\n");
    for r in rows {
        s.push_str(&format!("{}\t{:.12}\t{:.12}\t{:.12}\n", r.n, r.r_max_rel, r.r_mean_rel, r.r_hs_max_rel));
    }
    s
}

/// Parses [`r_rel_table_tsv`]'s format; `None` on any malformed line.
pub fn parse_r_rel_table(tsv: &str) -> Option<Vec<RRelRow>> {
    tsv.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|line| {
            let mut c = line.split('\t');
            let n = c.next()?.trim().parse().ok()?;
            let mut next = || c.next()?.trim().parse::<f64>().ok();
            Some(RRelRow { n, r_max_rel: next()?, r_mean_rel: next()?, r_hs_max_rel: next()? })
        })
        .collect()
}

/// The stored table `data/r_rel_table.tsv` (`N = 4..=500`), parsed once; empty if it is malformed
/// (a test guards against that).
pub fn stored_r_rel_table() -> &'static [RRelRow] {
    static TABLE: OnceLock<Vec<RRelRow>> = OnceLock::new();
    TABLE.get_or_init(|| parse_r_rel_table(TABLE_TSV).unwrap_or_default())
}

/// Where Algorithm 1 starts, or the table search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartRule {
    /// Algorithm 1 from `N_d0 = 4`.
    Four,
    /// Algorithm 1 from `N_d0 = ⌈f_N⁻¹(R̄_sb/ρ_sn)⌉` (the paper's proposal).
    #[default]
    MeanEdgeFit,
    /// Linear search over the stored `R_rel` table from `N = 4`.
    Table,
}

/// The result of the minimum-defenders search.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MinDefenders {
    /// The smallest `N` found whose closed net satisfies Condition 1 (first passing `N`).
    pub n_defenders: usize,
    /// The sphere radius `ρ_sn` [m] it was checked at.
    pub rho_sn_m: f64,
    /// `R_rel(N_d) = R_sb^max / ρ_sn` of the returned formation.
    pub max_edge_ratio: f64,
    /// The limit `R̄_sb / ρ_sn` that `max_edge_ratio` is below.
    pub limit_ratio: f64,
    /// How many `N` were tried (formations built, or table rows read), first and last included.
    pub formations_evaluated: usize,
    /// The first `N` tried.
    pub start: usize,
}

/// Why no minimum number of defenders was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MinDefendersError {
    /// A parameter is out of range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A formation could not be built.
    #[error(transparent)]
    Formation(#[from] FormationError),
    /// No `N ≤ max_n` satisfies Condition 1.
    #[error("no N <= {max_n} satisfies Condition 1 (R_rel(N) * rho_sn < max edge)")]
    NotFound {
        /// The largest `N` tried.
        max_n: usize,
    },
}

/// Algorithm 1 (or the table search): the first `N` from the start with `R_rel(N) ρ_sn < R̄_sb`
/// (Condition 1, strict), trying `N ≤ max_n` (the table search stops at [`TABLE_MAX_N`]).
/// Algorithm 1 builds each formation with [`relative_edges`].
///
/// # Errors
/// `max_edge_m` or `rho_sn_m` not finite and `> 0`, a formation that fails, or no `N` found.
///
/// ```
/// use stringnet_math::min_defenders::{min_defenders, StartRule};
/// // Default scenario: R̄ = 84.6 m, ρ_sn = 73.56 m → the icosahedron (R_rel 1.0515 < 1.150).
/// let m = min_defenders(84.6, 73.56, StartRule::MeanEdgeFit, 500).unwrap();
/// assert_eq!(m.n_defenders, 12);
/// ```
pub fn min_defenders(
    max_edge_m: f64,
    rho_sn_m: f64,
    start_rule: StartRule,
    max_n: usize,
) -> Result<MinDefenders, MinDefendersError> {
    let max_edge_m = positive("max_edge_m", max_edge_m)?;
    let rho_sn_m = positive("rho_sn_m", rho_sn_m)?;
    let limit_ratio = max_edge_m / rho_sn_m;
    let start = match start_rule {
        StartRule::Four | StartRule::Table => 4,
        StartRule::MeanEdgeFit => mean_edge_fit_inverse(limit_ratio)?,
    };
    let found = match start_rule {
        StartRule::Table => {
            let rows = stored_r_rel_table().iter().filter(|r| r.n >= start && r.n <= max_n);
            first_passing(rows.map(|r| Ok((r.n, r.r_max_rel))), rho_sn_m, max_edge_m)?
        }
        _ => {
            let evaluated = (start..=max_n).map(|n| relative_edges(n).map(|r| (n, r.r_max_rel)));
            first_passing(evaluated, rho_sn_m, max_edge_m)?
        }
    };
    let (n_defenders, max_edge_ratio, formations_evaluated) =
        found.ok_or(MinDefendersError::NotFound { max_n: max_n.min(max_n_for(start_rule)) })?;
    Ok(MinDefenders { n_defenders, rho_sn_m, max_edge_ratio, limit_ratio, formations_evaluated, start })
}

fn max_n_for(start_rule: StartRule) -> usize {
    match start_rule {
        StartRule::Table => TABLE_MAX_N,
        _ => usize::MAX,
    }
}

/// The largest team `M ≤ n_defenders` whose own closed net meets Condition 1 at `rho_sn_m`,
/// `R_rel(M) ρ_sn < R̄_sb` (strict, `R_rel` from the stored table, or [`relative_edges`] beyond it),
/// among the sizes at or above Algorithm 1's minimum (the table search up to [`TABLE_MAX_N`]),
/// the scenario validator's criterion. `R_rel` is not monotone in `N` (at the default ratio 13 and
/// 17 fail while 12 and 16 pass), so a team whose own size fails forms its net from the `M`
/// returned here and keeps the other `N − M` defenders as reserves (`docs/paper_map.md`,
/// "Geometry rules (issue 9)").
///
/// `None` when no size works: `n_defenders` below Algorithm 1's minimum, no minimum at all, or
/// lengths that are not finite and `> 0`.
///
/// ```
/// use stringnet_math::min_defenders::largest_admissible_team;
/// assert_eq!(largest_admissible_team(13, 73.557, 84.6), Some(12));
/// assert_eq!(largest_admissible_team(20, 73.557, 84.6), Some(20));
/// assert_eq!(largest_admissible_team(11, 73.557, 84.6), None);
/// ```
pub fn largest_admissible_team(n_defenders: usize, rho_sn_m: f64, max_edge_m: f64) -> Option<usize> {
    let minimum = min_defenders(max_edge_m, rho_sn_m, StartRule::Table, TABLE_MAX_N).ok()?.n_defenders;
    let table = stored_r_rel_table();
    (minimum..=n_defenders).rev().find(|&m| {
        let r_rel = match table.iter().find(|r| r.n == m) {
            Some(row) => Some(row.r_max_rel),
            None => relative_edges(m).ok().map(|r| r.r_max_rel),
        };
        r_rel.is_some_and(|r| satisfies_condition1(r, rho_sn_m, max_edge_m))
    })
}

/// The largest team `M ≤ n_defenders` that is admissible ([`largest_admissible_team`]'s
/// criterion) and whose slots are all more than
/// [`DEFENDER_MIN_SEPARATION_M`](crate::avoidance::DEFENDER_MIN_SEPARATION_M) apart, with the plane
/// at `k_pl = (R̄_sb − plane_edge_margin_m)/R_hs^max`, so that the avoidance can be fitted to the
/// slots (`AvoidanceParams::fitted_to_slots`; `docs/paper_map.md`, "Geometry rules (issue 9)").
/// At the default ratio this is `largest_admissible_team` except for 16 sizes in 346..=500 whose
/// planar slots come closer than 2 m. Builds one formation per size tried. `None` when no size
/// works.
pub fn largest_gatherable_team(
    n_defenders: usize,
    rho_sn_m: f64,
    max_edge_m: f64,
    plane_edge_margin_m: f64,
) -> Option<usize> {
    let mut m = largest_admissible_team(n_defenders, rho_sn_m, max_edge_m)?;
    loop {
        let spread = formations(m, rho_sn_m, 1.0).ok().and_then(|f| {
            let k_pl = (max_edge_m - plane_edge_margin_m) / f.hemisphere_max_edge_m();
            f.with_k_pl(k_pl).ok().map(|f| f.min_slot_separation_m())
        });
        if spread.is_some_and(|d| d > crate::avoidance::DEFENDER_MIN_SEPARATION_M) {
            return Some(m);
        }
        m = largest_admissible_team(m.checked_sub(1)?, rho_sn_m, max_edge_m)?;
    }
}

/// Condition 1 for a closed net on the sphere of radius `rho_sn_m`: `R_rel ρ_sn < R̄_sb` (strict).
fn satisfies_condition1(r_rel: f64, rho_sn_m: f64, max_edge_m: f64) -> bool {
    r_rel * rho_sn_m < max_edge_m
}

/// The first `(N, R_rel)` in order that satisfies Condition 1, with the number of `N` tried.
fn first_passing(
    candidates: impl Iterator<Item = Result<(usize, f64), FormationError>>,
    rho_sn_m: f64,
    max_edge_m: f64,
) -> Result<Option<(usize, f64, usize)>, FormationError> {
    for (tried, candidate) in candidates.enumerate() {
        let (n, r_rel) = candidate?;
        if satisfies_condition1(r_rel, rho_sn_m, max_edge_m) {
            return Ok(Some((n, r_rel, tried + 1)));
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Claim: a size whose planar slots come closer than the physical minimum (346 at the
    /// default ratio, 1.79 m) falls back to the next size that is admissible and spread enough
    /// (345); sizes below keep their admissible team.
    #[test]
    fn largest_gatherable_team_skips_sizes_with_slots_too_close() {
        let (rho, r_bar, margin) = (73.557, 84.6, 4.0);
        assert_eq!(largest_gatherable_team(346, rho, r_bar, margin), Some(345));
        assert_eq!(largest_gatherable_team(17, rho, r_bar, margin), Some(16));
        assert_eq!(largest_gatherable_team(90, rho, r_bar, margin), Some(90));
        assert_eq!(largest_gatherable_team(11, rho, r_bar, margin), None);
    }

    /// Claim: 13 and 17 defenders at the default ratio break Condition 1 on their own (the
    /// validator's criterion), and the largest admissible subset is 12 and 16; sizes that pass
    /// keep the whole team; below Algorithm 1's minimum there is none.
    #[test]
    fn largest_admissible_team_at_13_and_17_is_12_and_16() {
        let (rho, r_bar) = (73.557, 84.6);
        let own = |n: usize| stored_r_rel_table().iter().find(|r| r.n == n).unwrap().r_max_rel * rho;
        assert!(own(13) >= r_bar && own(17) >= r_bar && own(12) < r_bar && own(16) < r_bar);
        assert_eq!(largest_admissible_team(13, rho, r_bar), Some(12));
        assert_eq!(largest_admissible_team(17, rho, r_bar), Some(16));
        for n in [12, 14, 16, 18, 100, 500] {
            assert_eq!(largest_admissible_team(n, rho, r_bar), Some(n), "N = {n}");
        }
        assert_eq!(largest_admissible_team(4, rho, r_bar), None);
        assert_eq!(largest_admissible_team(20, f64::NAN, r_bar), None);
        // Every M returned passes, and every size between M and N fails.
        for n in 12..=60 {
            let m = largest_admissible_team(n, rho, r_bar).unwrap();
            assert!(own(m) < r_bar);
            assert!((m + 1..=n).all(|k| own(k) >= r_bar), "N = {n}, M = {m}");
        }
    }
    use crate::thomson;

    /// Rows regenerated against the stored table: stored Thomson configurations (N ≤ 200) and one
    /// row of the spiral-start local search beyond them (N = 250).
    const SAMPLE: [usize; 9] = [4, 5, 12, 20, 32, 100, 150, 200, 250];

    #[test]
    fn mean_edge_fit_inverse_matches_the_digest_table() {
        for (ratio, n) in [
            (0.3, 161),
            (0.4, 90),
            (0.5, 57),
            (0.6, 40),
            (0.7, 29),
            (0.8, 22),
            (0.9, 17),
            (1.0, 14),
            (1.2, 9),
            (1.5, 6),
        ] {
            assert_eq!(mean_edge_fit_inverse(ratio).unwrap(), n, "ratio {ratio}");
        }
        for n in 4..400 {
            // The inverse of each value is that N itself (f_N strictly decreasing).
            assert_eq!(mean_edge_fit_inverse(mean_edge_fit(n).unwrap()).unwrap(), n);
            assert!(mean_edge_fit(n + 1).unwrap() < mean_edge_fit(n).unwrap());
        }
        assert!(mean_edge_fit_inverse(0.0).is_err());
        assert!(mean_edge_fit_inverse(1e-300).is_err());
        assert!(mean_edge_fit_inverse(1e-4).unwrap() > 100_000_000);
        assert!(mean_edge_fit(3).is_err());
    }

    #[test]
    fn radius_rules_match_their_formulas() {
        let c = sphere_radius_m(RadiusRule::Conservative, 45.0, 10.0, 84.6).unwrap();
        assert!((c - (55f64.powi(2) + 84.6f64.powi(2) / 3.0).sqrt()).abs() < 1e-12);
        // The paper's rule takes ρ_ac + b_d when that is larger.
        assert_eq!(sphere_radius_m(RadiusRule::Paper, 45.0, 100.0, 10.0).unwrap(), 145.0);
        // The conservative radius is never smaller than the paper's.
        for b in [0.0, 5.0, 10.0, 50.0] {
            let (c, p) = (
                sphere_radius_m(RadiusRule::Conservative, 45.0, b, 84.6).unwrap(),
                sphere_radius_m(RadiusRule::Paper, 45.0, b, 84.6).unwrap(),
            );
            assert!(c >= p);
        }
        assert!(sphere_radius_m(RadiusRule::Conservative, 45.0, -1.0, 84.6).is_err());
    }

    #[test]
    fn stored_table_covers_4_to_500() {
        let t = stored_r_rel_table();
        assert_eq!(t.len(), TABLE_MAX_N - 3);
        assert!(t.iter().enumerate().all(|(i, r)| r.n == i + 4));
        assert!(t.iter().all(|r| r.r_hs_max_rel <= r.r_max_rel + 1e-12 && r.r_mean_rel <= r.r_max_rel));
    }

    #[test]
    fn stored_table_matches_a_regenerated_sample() {
        let t = stored_r_rel_table();
        for n in SAMPLE {
            let fresh = relative_edges(n).unwrap();
            let stored = t[n - 4];
            assert_eq!(stored.n, n);
            for (a, b) in [
                (fresh.r_max_rel, stored.r_max_rel),
                (fresh.r_mean_rel, stored.r_mean_rel),
                (fresh.r_hs_max_rel, stored.r_hs_max_rel),
            ] {
                assert!((a - b).abs() < 1e-9, "N = {n}: regenerated {a}, stored {b}");
            }
        }
    }

    #[test]
    fn table_does_not_depend_on_the_thread_count() {
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| r_rel_table(40).unwrap())
        };
        assert_eq!(run(1), run(3));
    }

    #[test]
    fn table_text_round_trips() {
        let rows = vec![RRelRow { n: 4, r_max_rel: 1.5, r_mean_rel: 1.25, r_hs_max_rel: 1.125 }];
        assert_eq!(parse_r_rel_table(&r_rel_table_tsv(&rows)), Some(rows));
        assert_eq!(parse_r_rel_table("n\tr\n4\tx\t1\t1\n"), None);
    }

    #[test]
    fn mean_edge_fit_is_below_r_rel_except_regular_polyhedra() {
        // The stored table rows come from thomson::configuration(n), i.e. the stored best-known
        // minima for N ≤ 200; the sample test above checks they are what configuration gives.
        let t = stored_r_rel_table();
        for n in 4..=204 {
            let (fit, r_rel) = (mean_edge_fit(n).unwrap(), t[n - 4].r_max_rel);
            if matches!(n, 4 | 6 | 12) {
                assert!((fit - r_rel).abs() < 1e-9, "N = {n}: f_N {fit} should equal R_rel {r_rel}");
            } else {
                assert!(fit < r_rel, "N = {n}: f_N {fit} >= R_rel {r_rel}");
            }
        }
    }

    #[test]
    fn reference_values_from_the_digest() {
        let t = stored_r_rel_table();
        assert!((t[20 - 4].r_max_rel - 1.084).abs() < 1e-3, "R_rel(20) = {}", t[16].r_max_rel);
        assert!((t[12 - 4].r_max_rel - 1.0515).abs() < 1e-4);
        // R̄/ρ = 0.8: the fit starts at 22 (paper Fig. 3). The paper's figure reads the minimum as 32
        // (R_rel(32) ≈ 0.72); with the true minimum of N = 31 (E = 385.530838063, C3v) the longest
        // hull edge is 0.7725 < 0.8, so the first passing N is 31, and R_rel(32) = 0.7136.
        let m = min_defenders(0.8, 1.0, StartRule::Table, TABLE_MAX_N).unwrap();
        assert_eq!(m.n_defenders, 31);
        assert!((t[31 - 4].r_max_rel - 0.7725).abs() < 1e-4);
        assert!((t[32 - 4].r_max_rel - 0.7136).abs() < 1e-4);
        assert_eq!(mean_edge_fit_inverse(0.8).unwrap(), 22);
        let fit = min_defenders(0.8, 1.0, StartRule::MeanEdgeFit, TABLE_MAX_N).unwrap();
        assert_eq!((fit.start, fit.n_defenders, fit.formations_evaluated), (22, 31, 10));
    }

    #[test]
    fn algorithm1_start_rules_agree_and_count_evaluations() {
        // Default scenario: R̄ = 84.6 m, ρ_sn = 73.56 m.
        let from_fit = min_defenders(84.6, 73.56, StartRule::MeanEdgeFit, 200).unwrap();
        let from_four = min_defenders(84.6, 73.56, StartRule::Four, 200).unwrap();
        let table = min_defenders(84.6, 73.56, StartRule::Table, 200).unwrap();
        assert_eq!(from_fit.n_defenders, 12);
        assert_eq!(from_four.n_defenders, 12);
        assert_eq!(table.n_defenders, 12);
        assert_eq!(from_four.formations_evaluated, 12 - 4 + 1);
        assert_eq!(from_fit.formations_evaluated, 12 - from_fit.start + 1);
        assert!(from_fit.start > 4 && from_fit.start <= 12);
        assert!(from_fit.max_edge_ratio * 73.56 < 84.6);
    }

    #[test]
    fn condition1_is_strict_and_the_first_passing_n_is_returned() {
        let t = stored_r_rel_table();
        // A limit exactly equal to R_rel(12): 12 fails (strict), the next passing N is returned.
        let r12 = t[12 - 4].r_max_rel;
        let m = min_defenders(r12, 1.0, StartRule::Table, TABLE_MAX_N).unwrap();
        assert!(m.n_defenders > 12);
        let first = t.iter().find(|r| r.r_max_rel < r12).unwrap();
        assert_eq!(m.n_defenders, first.n);
        // Non-monotone R_rel: find some N whose successor is longer, and check the search stops at
        // the first passing N, not a later one.
        let i = t.windows(2).position(|w| w[1].r_max_rel > w[0].r_max_rel).unwrap();
        let limit = t[i].r_max_rel * (1.0 + 1e-12);
        let m = min_defenders(limit, 1.0, StartRule::Table, TABLE_MAX_N).unwrap();
        assert!(m.n_defenders <= t[i].n);
        assert!(t[..m.n_defenders - 4].iter().all(|r| r.r_max_rel >= limit));
        assert!(matches!(
            min_defenders(0.01, 1.0, StartRule::Table, TABLE_MAX_N),
            Err(MinDefendersError::NotFound { max_n: 500 })
        ));
    }

    #[test]
    fn closed_and_open_nets_validate_for_every_stored_configuration() {
        for n in 4..=thomson::MAX_STORED_N {
            let f = formations(n, 1.0, 1.0).unwrap_or_else(|e| panic!("N = {n}: {e}"));
            assert_eq!(f.closed_net.edges.len(), 3 * n - 6);
            assert_eq!(f.closed_net.faces.len(), 2 * n - 4);
        }
    }
}
