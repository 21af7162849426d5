//! `stringnet dominance [SCENARIO] [--paper] [--directions K] [--delta D] [--json] [--out DIR]`:
//! the defenders' dominance regions around `P` (paper §V, Fig. 6; docs/paper_map.md "Dominance
//! regions" and "Errors, validation and dominance").
//!
//! By default the regions are those of the gathering planner that `run` uses: its centres keep
//! out of `ρ_p + k_pl ρ_sn + gathering.keep_out_extra_m`, so every start inside the reported
//! `Dom_est` gives a feasible gathering plan. `--paper` gives the paper's definition, centres
//! anywhere beyond `ρ_p`. Both regions of a mode use the same range of centres (Theorem 3).
//!
//! For K near-uniform directions (a Fibonacci sphere) it reports the estimated boundary
//! `∂Dom_est` (eq. 16, the smooth-max bound) and the exact one `∂Dom` (best bottleneck assignment
//! to the planar formation, certified to `--tolerance`), as distances from `P` of the attackers'
//! start. Attackers starting farther out than the boundary are in the region (the defenders can
//! gather in their path `ΔT_g` early). Everything comes from the scenario: the defenders' start
//! positions (shifted so that `P` is the origin), ΔT_g (`gathering.lead_s`), ρ̄_ac
//! (`stringnet.swarm_radius_m`), v̄_a, the planning bound `planning_margin · ū_d`, C_D, ρ_p, and
//! the planar formation of the simulation (`k_pl = (R̄_sb − plane_edge_margin_m)/R_hs^max`).
//!
//! `--out DIR` writes `dominance.json`, `dominance.csv` and `dominance.png` (two 3D panels of the
//! boundary surfaces like the paper's Fig. 6, and the x–y and x–z cross-sections through `P`);
//! without it a table (or `--json`) goes to stdout.

use crate::InputError;
use crate::commands::run::scenario_from_args;
use crate::figures::net3d::{Camera, FaceStyle, Framing, Scene3d, draw_scene};
use crate::figures::{FONT, draw_error, render_png};
use crate::output::Staged;
use anyhow::{Context, Result, anyhow};
use plotters::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use stringnet_math::Vec3;
use stringnet_math::dominance::{
    DominanceParams, EstimatedBoundary, TrueBoundary, direction_angles_rad, estimated_boundaries,
    fibonacci_directions, true_boundaries,
};
use stringnet_math::mesh::closed_net_from_hull;
use stringnet_sim::derived::Derived;
use stringnet_sim::scenario::Scenario;

/// The most directions accepted (the exact search costs ~50 µs per direction).
pub const MAX_DIRECTIONS: usize = 200_000;
/// Directions per cross-section of the figure.
const SECTION_DIRECTIONS: usize = 360;

/// Arguments of `stringnet dominance`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario: a bundled name (default, straight-to-goal, …) or a TOML file path.
    #[arg(default_value = "default")]
    pub scenario: String,
    /// Number K of directions (a Fibonacci sphere), 1 ≤ K ≤ 200000.
    #[arg(long, default_value_t = 400)]
    pub directions: usize,
    /// Exponent δ ≥ 2 of the smooth max in the estimate (larger is tighter).
    #[arg(long, default_value_t = 8.0, allow_negative_numbers = true)]
    pub delta: f64,
    /// Tolerance \[m\] of the exact boundary's certified search, > 0.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub tolerance: f64,
    /// The paper's regions (gathering centres anywhere beyond ρ_p) instead of those of the
    /// planner that `run` uses (centres beyond its keep-out).
    #[arg(long)]
    pub paper: bool,
    /// Print the full result as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Write dominance.json, dominance.csv and dominance.png into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Whose gathering centres the regions are for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// The planner that `run` uses: centres at least its keep-out `ρ_p + k_pl ρ_sn + clearance`
    /// from `P` (the default).
    Planner,
    /// The paper's definition: centres anywhere farther than `ρ_p` from `P` (`--paper`).
    Paper,
}

impl Mode {
    /// `planner` or `paper`, as in the JSON and CSV.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Planner => "planner",
            Self::Paper => "paper",
        }
    }
}

/// The parameters as resolved from the scenario and the arguments.
#[derive(Debug, Clone, Serialize)]
pub struct Parameters {
    /// Whose gathering centres: `planner` (default) or `paper`.
    pub mode: Mode,
    /// δ.
    pub delta: f64,
    /// ΔT_g \[s\].
    pub gathering_lead_s: f64,
    /// ρ̄_ac \[m\].
    pub swarm_radius_m: f64,
    /// v̄_a \[m/s\].
    pub attacker_max_speed_mps: f64,
    /// ū_d \[m/s²\].
    pub defender_max_accel_mps2: f64,
    /// The planner's margin on ū_d.
    pub planning_margin: f64,
    /// C_D \[1/m\].
    pub drag_coeff: f64,
    /// Centre of `P` \[m; world\]; the analysis puts it at the origin.
    pub protected_centre_m: [f64; 3],
    /// ρ_p \[m\].
    pub protected_radius_m: f64,
    /// The planner's clearance beyond `ρ_p + k_pl ρ_sn` \[m\] (`gathering.keep_out_extra_m`).
    pub keep_out_extra_m: f64,
    /// `R_0`, the least distance of a gathering centre from `P` \[m\]: the keep-out
    /// `ρ_p + k_pl ρ_sn + keep_out_extra_m` in `planner` mode, `ρ_p` in `paper` mode.
    pub min_centre_distance_m: f64,
    /// ρ_sn \[m\].
    pub rho_sn_m: f64,
    /// k_pl of the planar formation.
    pub k_pl: f64,
    /// ρ_sn,p = k_pl ρ_sn \[m\].
    pub plane_radius_m: f64,
    /// Tolerance of the exact search \[m\].
    pub tolerance_m: f64,
}

/// One direction.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Row {
    /// Polar angle from +z \[rad\].
    pub theta_rad: f64,
    /// Azimuth atan2(y, x) \[rad\].
    pub phi_rad: f64,
    /// `∂Dom_est`: the estimated boundary's distance from `P` \[m\] (eq. 16).
    pub r_est_m: f64,
    /// `∂Dom`: the exact boundary's distance from `P` \[m\] (attained by a witness centre).
    pub r_true_m: f64,
    /// Certified lower bound on the exact boundary \[m\].
    pub r_true_lower_m: f64,
    /// Centre distance from `P` minimising the estimate's f(R) \[m\].
    pub centre_est_m: f64,
    /// Witness centre distance from `P` of the exact boundary \[m\].
    pub centre_true_m: f64,
    /// Whether the exact search reached its tolerance.
    pub certified: bool,
}

/// One direction of a cross-section through `P`.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SectionRow {
    /// Angle in the section's plane from +x (toward +y or +z) \[rad\].
    pub angle_rad: f64,
    /// `∂Dom_est` \[m\].
    pub r_est_m: f64,
    /// `∂Dom` \[m\].
    pub r_true_m: f64,
}

/// Extremes over the directions, and the check of Theorem 3.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Smallest and largest `∂Dom_est` \[m\].
    pub r_est_range_m: [f64; 2],
    /// Smallest and largest `∂Dom` \[m\].
    pub r_true_range_m: [f64; 2],
    /// Mean of `r_est − r_true` \[m\] (how conservative the estimate is).
    pub mean_gap_m: f64,
    /// Directions where `r_true > r_est + tolerance` (Theorem 3 broken); should be 0.
    pub theorem3_violations: usize,
    /// Directions whose exact search stopped before reaching its tolerance.
    pub uncertified: usize,
    /// Directions whose exact witness centre is at the inner end `R_0` of the centres' range.
    pub true_centre_at_inner_end: usize,
    /// Bottleneck assignments solved by the exact search, in total.
    pub bottleneck_assignments: usize,
}

/// The scenario's own attackers: where their centre starts, and whether that is in the regions.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct AttackersStart {
    /// The attackers' centre of mass relative to `P` \[m\].
    pub centre_m: [f64; 3],
    /// Distance of the attackers' centre of mass from `P` \[m\].
    pub distance_m: f64,
    /// Polar angle of its direction from +z \[rad\].
    pub theta_rad: f64,
    /// Azimuth of its direction \[rad\].
    pub phi_rad: f64,
    /// `∂Dom_est` in that direction \[m\].
    pub r_est_m: f64,
    /// `∂Dom` in that direction \[m\].
    pub r_true_m: f64,
    /// Whether the start is in `Dom_est` (gathering in time guaranteed by Theorem 3).
    pub in_dom_est: bool,
    /// Whether the start is in `Dom` (some centre on the ray gives the lead ΔT_g).
    pub in_dom: bool,
}

/// What `dominance` reports (the JSON document).
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Scenario name.
    pub scenario: String,
    /// Number of defenders.
    pub n_defenders: usize,
    /// Resolved parameters.
    pub parameters: Parameters,
    /// Number of directions K.
    pub directions: usize,
    /// Extremes and checks.
    pub summary: Summary,
    /// Per direction (Fibonacci sphere order).
    pub rows: Vec<Row>,
    /// Cross-section through `P` in the x–y plane (direction `(cos a, sin a, 0)`).
    pub section_xy: Vec<SectionRow>,
    /// Cross-section through `P` in the x–z plane (direction `(cos a, 0, sin a)`).
    pub section_xz: Vec<SectionRow>,
    /// Defenders' start positions relative to `P` \[m\].
    pub defenders_m: Vec<[f64; 3]>,
    /// The scenario's attackers' start, checked against both regions (absent when their centre
    /// is at `P`).
    pub attackers: Option<AttackersStart>,
}

/// What both regions of one mode are computed from.
#[derive(Debug, Clone)]
pub struct RegionInputs {
    /// The defenders' start positions relative to `P` \[m\].
    pub defenders_m: Vec<Vec3>,
    /// The planar formation's slots that the simulation uses \[m; body\].
    pub plane_slots_in_body: Vec<Vec3>,
    /// k_pl of that formation.
    pub k_pl: f64,
    /// ρ_sn,p = k_pl ρ_sn \[m\].
    pub plane_radius_m: f64,
    /// The checked parameters (same for the estimate and the exact region).
    pub params: DominanceParams,
}

/// The inputs of `mode`'s regions for `scenario`, with smooth-max exponent `delta` and exact-search
/// tolerance `tolerance_m`. The plane, `k_pl`, the keep-out and the planning bound are derived as
/// the simulation derives them for its gathering plan.
pub fn region_inputs(scenario: &Scenario, mode: Mode, delta: f64, tolerance_m: f64) -> Result<RegionInputs> {
    let c = &scenario.config;
    if c.defenders.positions_m.is_empty() {
        return Err(InputError(format!(
            "{}: defenders.positions_m = []: the dominance region needs at least 1 defender",
            c.name
        ))
        .into());
    }
    // What the mission derives, in the one place it is derived.
    let derived = Derived::from_scenario(scenario).map_err(|e| anyhow!("{}: {e}", c.name))?;
    let config = derived.dominance_config(scenario, mode == Mode::Paper, delta, tolerance_m);
    let params = DominanceParams::new(&config).map_err(InputError::from)?;
    let f = &derived.geometry.formations;
    Ok(RegionInputs {
        defenders_m: derived.dominance_defenders_m(scenario),
        plane_slots_in_body: f.plane_in_body.clone(),
        k_pl: f.k_pl,
        plane_radius_m: f.k_pl * scenario.rho_sn_m,
        params,
    })
}

fn check_args(args: &Args) -> Result<(), InputError> {
    if !(args.delta.is_finite() && args.delta >= 2.0) {
        return Err(InputError(format!("--delta = {}: must be finite and >= 2", args.delta)));
    }
    if !(1..=MAX_DIRECTIONS).contains(&args.directions) {
        return Err(InputError(format!(
            "--directions = {}: must be in 1..={MAX_DIRECTIONS}",
            args.directions
        )));
    }
    if !(args.tolerance.is_finite() && args.tolerance > 0.0) {
        return Err(InputError(format!("--tolerance = {}: must be finite and > 0", args.tolerance)));
    }
    Ok(())
}

/// Computes the report (no output).
pub fn compute(args: &Args) -> Result<Report> {
    check_args(args)?;
    let scenario = scenario_from_args(&args.scenario, None)?;
    let c = &scenario.config;
    let p_centre = Vec3::from_array(c.protected_area.centre_m);
    let mode = if args.paper { Mode::Paper } else { Mode::Planner };
    let RegionInputs { defenders_m: defenders, plane_slots_in_body: slots, k_pl, plane_radius_m, params } =
        region_inputs(&scenario, mode, args.delta, args.tolerance)?;
    let config = *params.config();

    let dirs = fibonacci_directions(args.directions).map_err(InputError::from)?;
    let est = estimated_boundaries(&dirs, &defenders, &params)?;
    let tru = true_boundaries(&dirs, &defenders, &slots, &params)?;
    let rows: Vec<Row> = dirs
        .iter()
        .zip(est.iter().zip(&tru))
        .map(|(u, (e, t))| {
            let (theta_rad, phi_rad) = direction_angles_rad(*u);
            Row {
                theta_rad,
                phi_rad,
                r_est_m: e.boundary_m,
                r_true_m: t.boundary_m,
                r_true_lower_m: t.lower_bound_m,
                centre_est_m: e.centre_m,
                centre_true_m: t.centre_m,
                certified: t.certified,
            }
        })
        .collect();
    let section = |plane: fn(f64) -> Vec3| -> Result<Vec<SectionRow>> {
        let angles: Vec<f64> = (0..SECTION_DIRECTIONS)
            .map(|i| std::f64::consts::TAU * i as f64 / SECTION_DIRECTIONS as f64)
            .collect();
        let d: Vec<Vec3> = angles.iter().map(|&a| plane(a)).collect();
        let e: Vec<EstimatedBoundary> = estimated_boundaries(&d, &defenders, &params)?;
        let t: Vec<TrueBoundary> = true_boundaries(&d, &defenders, &slots, &params)?;
        Ok(angles
            .iter()
            .zip(e.iter().zip(&t))
            .map(|(&angle_rad, (e, t))| SectionRow {
                angle_rad,
                r_est_m: e.boundary_m,
                r_true_m: t.boundary_m,
            })
            .collect())
    };
    let attackers_centre = c.attackers.positions_m.iter().map(|p| Vec3::from_array(*p)).sum::<Vec3>()
        / c.attackers.positions_m.len().max(1) as f64
        - p_centre;
    let attackers = match attackers_centre.try_normalize() {
        Some(u) => {
            let e = estimated_boundaries(&[u], &defenders, &params)?[0];
            let t = true_boundaries(&[u], &defenders, &slots, &params)?[0];
            let (theta_rad, phi_rad) = direction_angles_rad(u);
            let distance_m = attackers_centre.length();
            Some(AttackersStart {
                centre_m: attackers_centre.to_array(),
                distance_m,
                theta_rad,
                phi_rad,
                r_est_m: e.boundary_m,
                r_true_m: t.boundary_m,
                in_dom_est: distance_m >= e.boundary_m,
                in_dom: distance_m >= t.boundary_m,
            })
        }
        None => None,
    };
    let section_xy = section(|a| Vec3::new(a.cos(), a.sin(), 0.0))?;
    let section_xz = section(|a| Vec3::new(a.cos(), 0.0, a.sin()))?;

    let range = |f: fn(&Row) -> f64| {
        rows.iter().map(f).fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], v| [lo.min(v), hi.max(v)])
    };
    let summary = Summary {
        r_est_range_m: range(|r| r.r_est_m),
        r_true_range_m: range(|r| r.r_true_m),
        mean_gap_m: rows.iter().map(|r| r.r_est_m - r.r_true_m).sum::<f64>() / rows.len() as f64,
        theorem3_violations: rows.iter().filter(|r| r.r_true_m > r.r_est_m + args.tolerance).count(),
        uncertified: rows.iter().filter(|r| !r.certified).count(),
        true_centre_at_inner_end: rows
            .iter()
            .filter(|r| r.centre_true_m == config.min_centre_distance_m)
            .count(),
        bottleneck_assignments: tru.iter().map(|t| t.evaluations).sum(),
    };
    Ok(Report {
        scenario: c.name.clone(),
        n_defenders: defenders.len(),
        parameters: Parameters {
            mode,
            delta: args.delta,
            gathering_lead_s: config.gathering_lead_s,
            swarm_radius_m: config.swarm_radius_m,
            attacker_max_speed_mps: config.attacker_max_speed_mps,
            defender_max_accel_mps2: c.defenders.max_accel_mps2,
            planning_margin: c.gathering.planning_margin,
            drag_coeff: c.drag_coeff,
            protected_centre_m: c.protected_area.centre_m,
            protected_radius_m: c.protected_area.radius_m,
            keep_out_extra_m: c.gathering.keep_out_extra_m,
            min_centre_distance_m: config.min_centre_distance_m,
            rho_sn_m: scenario.rho_sn_m,
            k_pl,
            plane_radius_m,
            tolerance_m: args.tolerance,
        },
        directions: args.directions,
        summary,
        rows,
        section_xy,
        section_xz,
        defenders_m: defenders.iter().map(|d| d.to_array()).collect(),
        attackers,
    })
}

/// The report's header lines.
fn summary_text(r: &Report) -> String {
    let p = &r.parameters;
    let s = &r.summary;
    let header = format!(
        "dominance regions ({}) of scenario '{}': {} defenders, {} directions\n  \
         delta = {}, ΔT_g = {} s, ρ̄_ac = {} m, v̄_a = {:.3} m/s, planning ū = {:.3} m/s² ({} × ū_d), \
         ρ_p = {} m, plane radius = {:.2} m, gathering centres beyond R_0 = {:.2} m\n  \
         ∂Dom_est: {:.1} … {:.1} m from P;  ∂Dom (exact, ±{} m): {:.1} … {:.1} m;  mean gap {:.1} m\n  \
         Theorem 3 (Dom_est ⊆ Dom) violations: {};  uncertified: {};  exact witness at R = R_0 in {} of {} directions",
        mode_text(p.mode),
        r.scenario,
        r.n_defenders,
        r.directions,
        p.delta,
        p.gathering_lead_s,
        p.swarm_radius_m,
        p.attacker_max_speed_mps,
        p.planning_margin * p.defender_max_accel_mps2,
        p.planning_margin,
        p.protected_radius_m,
        p.plane_radius_m,
        p.min_centre_distance_m,
        s.r_est_range_m[0],
        s.r_est_range_m[1],
        p.tolerance_m,
        s.r_true_range_m[0],
        s.r_true_range_m[1],
        s.mean_gap_m,
        s.theorem3_violations,
        s.uncertified,
        s.true_centre_at_inner_end,
        r.directions,
    );
    format!("{header}\n{}", attackers_text(r))
}

/// The mode as the header names it.
fn mode_text(mode: Mode) -> &'static str {
    match mode {
        Mode::Planner => "planner: the gathering planner of `run`, with its keep-out",
        Mode::Paper => "paper: the paper's definition, no keep-out",
    }
}

/// The line on the scenario's own attackers.
fn attackers_text(r: &Report) -> String {
    match &r.attackers {
        Some(a) => {
            let yes = |b: bool| if b { "inside" } else { "outside" };
            format!(
                "  the scenario's attackers start {:.1} m from P (theta {:.1}°, phi {:.1}°): {} Dom_est (boundary {:.1} m), {} Dom (boundary {:.1} m)",
                a.distance_m,
                a.theta_rad.to_degrees(),
                a.phi_rad.to_degrees(),
                yes(a.in_dom_est),
                a.r_est_m,
                yes(a.in_dom),
                a.r_true_m
            )
        }
        None => "  the scenario's attackers start at P".to_owned(),
    }
}

/// The per-direction table for stdout.
fn table(r: &Report) -> String {
    let mut t = String::from("theta_deg  phi_deg   r_est_m  r_true_m\n");
    for row in &r.rows {
        // Writing to a String cannot fail.
        let _ = writeln!(
            t,
            "{:9.2} {:8.2} {:9.2} {:9.2}",
            row.theta_rad.to_degrees(),
            row.phi_rad.to_degrees(),
            row.r_est_m,
            row.r_true_m
        );
    }
    t
}

/// `dominance.csv`: one row per direction, the mode in the first column.
pub fn csv(r: &Report) -> String {
    let mut s = String::from(
        "mode,theta_rad,phi_rad,r_est_m,r_true_m,r_true_lower_m,centre_est_m,centre_true_m,certified\n",
    );
    for row in &r.rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{}",
            r.parameters.mode.as_str(),
            row.theta_rad,
            row.phi_rad,
            row.r_est_m,
            row.r_true_m,
            row.r_true_lower_m,
            row.centre_est_m,
            row.centre_true_m,
            row.certified
        );
    }
    s
}

/// Which boundary distance of a row a surface shows.
type RowRadius = fn(&Row) -> f64;

const EST_COLOR: RGBColor = RGBColor(215, 60, 40);
const TRUE_COLOR: RGBColor = RGBColor(40, 90, 200);
const DEFENDER_COLOR: RGBColor = RGBColor(10, 20, 120);
const P_COLOR: RGBColor = RGBColor(0, 140, 60);

/// `dominance.png`: top, the two boundary surfaces (estimate, exact) in 3D around `P` with the
/// defenders; bottom, the x–y and x–z cross-sections with both boundaries.
pub fn draw_figure(path: &Path, r: &Report) -> Result<()> {
    let dirs: Vec<Vec3> = r
        .rows
        .iter()
        .map(|row| {
            let (st, ct) = row.theta_rad.sin_cos();
            Vec3::new(st * row.phi_rad.cos(), st * row.phi_rad.sin(), ct)
        })
        .collect();
    // The directions' convex hull triangulates the unit sphere; scaling each vertex by its
    // boundary distance gives the (star-shaped) boundary surface.
    let faces = closed_net_from_hull(&dirs).map(|n| n.faces).unwrap_or_default();
    let defenders: Vec<Vec3> = r.defenders_m.iter().map(|d| Vec3::from_array(*d)).collect();
    let reach = r
        .rows
        .iter()
        .map(|row| row.r_est_m.max(row.r_true_m))
        .chain(defenders.iter().map(|d| d.length()))
        .chain(r.attackers.map(|a| a.distance_m))
        .fold(r.parameters.protected_radius_m, f64::max);
    let camera = Camera::from_degrees(-60.0, 25.0);
    let framing = Framing::Fixed { centre: Vec3::ZERO, half_extent: 1.05 * reach };
    render_png(path, (1600, 1480), |root| {
        let (title, body) = root.split_vertically(50);
        title
            .margin(10, 0, 0, 0)
            .titled(
                &format!(
                    "Dominance regions ({} mode), scenario '{}' (cf. paper Fig. 6): Dom_est and Dom lie outside their boundaries",
                    r.parameters.mode.as_str(),
                    r.scenario
                ),
                (FONT, 24),
            )
            .map_err(draw_error)?;
        let (top, bottom) = body.split_vertically(760);
        let panels = top.split_evenly((1, 2));
        let surfaces: [(&str, RGBColor, RowRadius); 2] = [
            ("estimate ∂Dom_est (eq. 16)", EST_COLOR, |row| row.r_est_m),
            ("exact ∂Dom (best assignment)", TRUE_COLOR, |row| row.r_true_m),
        ];
        for (panel, (name, color, radius)) in panels.iter().zip(surfaces) {
            let points: Vec<Vec3> = dirs.iter().zip(&r.rows).map(|(u, row)| *u * radius(row)).collect();
            let mut scene = Scene3d::new();
            scene
                .faces(&points, &faces, FaceStyle { color, alpha: 0.28, shade: true })
                .wire_sphere(Vec3::ZERO, r.parameters.protected_radius_m, (6, 3), P_COLOR)
                .points(&defenders, DEFENDER_COLOR, 3)
                .label(Vec3::ZERO, "P", P_COLOR);
            if let Some(a) = &r.attackers {
                let at = Vec3::from_array(a.centre_m);
                scene.points(&[at], BLACK, 5).label(at, "attackers' start", BLACK);
            }
            if faces.is_empty() {
                scene.points(&points, color, 3);
            }
            let title = format!("{name}, {} directions; blue dots: defenders", r.directions);
            draw_scene(panel, &scene, &camera, framing, Some(&title), true)?;
        }
        let sections = bottom.split_evenly((1, 2));
        draw_section(&sections[0], r, &r.section_xy, "x–y plane through P", "y − y_P [m]", |d| d[1], reach)?;
        draw_section(&sections[1], r, &r.section_xz, "x–z plane through P", "z − z_P [m]", |d| d[2], reach)?;
        Ok(())
    })
}

/// One cross-section: both boundaries as closed curves, `P`'s circle and the defenders projected.
fn draw_section<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    r: &Report,
    rows: &[SectionRow],
    title: &str,
    y_label: &str,
    second: fn(&[f64; 3]) -> f64,
    reach: f64,
) -> Result<()> {
    let (w, h) = area.dim_in_pixel();
    // Equal scales on both axes: the plot area is (w − 75) × (h − 95) pixels.
    let (pw, ph) = (f64::from(w.saturating_sub(75)).max(1.0), f64::from(h.saturating_sub(95)).max(1.0));
    let half_y = 1.08 * reach;
    let half_x = half_y * pw / ph;
    let mut ctx = ChartBuilder::on(area)
        .caption(title, (FONT, 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(-half_x..half_x, -half_y..half_y)
        .map_err(draw_error)?;
    ctx.configure_mesh()
        .x_desc("x − x_P [m]")
        .y_desc(y_label)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(draw_error)?;
    let curve = |radius: fn(&SectionRow) -> f64| -> Vec<(f64, f64)> {
        rows.iter()
            .chain(rows.first())
            .map(|s| (radius(s) * s.angle_rad.cos(), radius(s) * s.angle_rad.sin()))
            .collect()
    };
    let rho_p = r.parameters.protected_radius_m;
    let circle: Vec<(f64, f64)> = (0..=96)
        .map(|i| {
            let a = std::f64::consts::TAU * f64::from(i) / 96.0;
            (rho_p * a.cos(), rho_p * a.sin())
        })
        .collect();
    let legend_line = |c: RGBColor| {
        move |(x, y): (i32, i32)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
    };
    ctx.draw_series(LineSeries::new(curve(|s| s.r_est_m), EST_COLOR.stroke_width(2)))
        .map_err(draw_error)?
        .label("∂Dom_est (estimate)")
        .legend(legend_line(EST_COLOR));
    ctx.draw_series(LineSeries::new(curve(|s| s.r_true_m), TRUE_COLOR.stroke_width(2)))
        .map_err(draw_error)?
        .label("∂Dom (exact)")
        .legend(legend_line(TRUE_COLOR));
    ctx.draw_series(LineSeries::new(circle, P_COLOR.stroke_width(2)))
        .map_err(draw_error)?
        .label("P (radius ρ_p)")
        .legend(legend_line(P_COLOR));
    ctx.draw_series(r.defenders_m.iter().map(|d| Circle::new((d[0], second(d)), 3, DEFENDER_COLOR.filled())))
        .map_err(draw_error)?
        .label("defenders (projected)")
        .legend(|(x, y)| Circle::new((x + 10, y), 3, DEFENDER_COLOR.filled()));
    if let Some(a) = &r.attackers {
        let at = (a.centre_m[0], second(&a.centre_m));
        ctx.draw_series(std::iter::once(Cross::new(at, 6, BLACK.stroke_width(2))))
            .map_err(draw_error)?
            .label("attackers' start (projected)")
            .legend(|(x, y)| Cross::new((x + 10, y), 5, BLACK.stroke_width(2)));
    }
    ctx.configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 14))
        .draw()
        .map_err(draw_error)?;
    Ok(())
}

/// Writes `text` to stdout; a closed pipe (`… | head`) is not an error.
fn emit(text: &str) -> Result<()> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

/// Runs `stringnet dominance`.
pub fn run(args: &Args) -> Result<()> {
    let report = compute(args)?;
    let json = || -> Result<String> { Ok(serde_json::to_string_pretty(&report)? + "\n") };
    match &args.out {
        Some(dir) => {
            let mut staged = Staged::new(dir)?;
            staged.write("dominance.json", json()?.as_bytes())?;
            staged.write("dominance.csv", csv(&report).as_bytes())?;
            let png = staged.path("dominance.png");
            draw_figure(&png, &report).context("drawing dominance.png")?;
            let dir = staged.commit()?;
            if args.json {
                emit(&json()?)
            } else {
                emit(&format!(
                    "{}\nwrote {}/dominance.{{json,csv,png}}\n",
                    summary_text(&report),
                    dir.display()
                ))
            }
        }
        None if args.json => emit(&json()?),
        None => emit(&format!("{}\n{}", summary_text(&report), table(&report))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use stringnet_math::dominance::estimated_boundary;
    use stringnet_math::formation::formations;
    use stringnet_math::gathering::{GatheringPlan, GatheringProblem, GatheringSettings, plan_gathering};
    use stringnet_sim::scenario::BUNDLED;

    fn args(directions: usize, delta: f64) -> Args {
        Args {
            scenario: "default".into(),
            directions,
            delta,
            tolerance: 0.1,
            paper: false,
            json: false,
            out: None,
        }
    }

    #[test]
    fn default_scenario_satisfies_theorem3_in_both_modes() {
        for paper in [false, true] {
            let r = compute(&Args { paper, ..args(60, 8.0) }).unwrap();
            assert_eq!(r.rows.len(), 60);
            assert_eq!(r.n_defenders, 20);
            assert_eq!(r.summary.theorem3_violations, 0, "paper {paper}");
            assert_eq!(r.summary.uncertified, 0);
            for (row, s) in r
                .rows
                .iter()
                .map(|w| (w.r_true_m, w.r_est_m))
                .chain(r.section_xy.iter().chain(&r.section_xz).map(|s| (s.r_true_m, s.r_est_m)))
            {
                assert!(row <= s + 0.1, "paper {paper}: {row} > {s}");
            }
            // The defenders sit on the +x side: both boundaries are nearer P there.
            let at = |a: f64| r.section_xy.iter().find(|s| (s.angle_rad - a).abs() < 1e-9).unwrap();
            assert!(at(0.0).r_true_m < at(std::f64::consts::PI).r_true_m);
            assert!(at(0.0).r_est_m < at(std::f64::consts::PI).r_est_m);
            // The default attackers start about 481 m out: inside Dom in both modes; inside the
            // paper's Dom_est, outside the planner's (536 m there: the estimate is sufficient,
            // not necessary; the run's plan is feasible, with the lead that Dom shows).
            let a = r.attackers.unwrap();
            assert!((a.distance_m - 480.9).abs() < 0.1 && a.in_dom && a.in_dom_est == paper, "{a:?}");
            let lines = csv(&r);
            assert_eq!(lines.lines().count(), 61);
            assert!(lines.starts_with("mode,theta_rad,phi_rad,r_est_m,r_true_m,"));
            let mode = if paper { "paper" } else { "planner" };
            assert!(lines.lines().skip(1).all(|l| l.starts_with(&format!("{mode},"))));
            assert_eq!(r.parameters.mode.as_str(), mode);
        }
    }

    /// The planner's keep-out: R_0 = ρ_p + k_pl ρ_sn + 10 m ≈ 135 m for the default scenario,
    /// where the paper takes ρ_p = 40 m; the planner's region is never larger than the paper's.
    #[test]
    fn planner_mode_keeps_gathering_centres_out_of_the_keep_out() {
        let planner = compute(&args(40, 8.0)).unwrap();
        let paper = compute(&Args { paper: true, ..args(40, 8.0) }).unwrap();
        let p = &planner.parameters;
        assert!((p.min_centre_distance_m - (40.0 + p.plane_radius_m + 10.0)).abs() < 1e-9, "{p:?}");
        assert!(p.min_centre_distance_m > 130.0);
        assert_eq!(paper.parameters.min_centre_distance_m, 40.0);
        for (a, b) in planner.rows.iter().zip(&paper.rows) {
            assert!(a.centre_est_m >= p.min_centre_distance_m && a.centre_true_m >= p.min_centre_distance_m);
            assert!(a.r_est_m >= b.r_est_m - 1e-9 && a.r_true_m >= b.r_true_m - 0.1);
        }
        assert!(planner.rows.iter().zip(&paper.rows).any(|(a, b)| a.r_est_m > b.r_est_m + 50.0));
    }

    /// The gathering plan `run` makes at t = 0 for attackers whose centre starts at
    /// `attackers_centre_m`, built as `Mission::new` builds it (formations at ρ_sn, the simulation's
    /// `k_pl`, `GatheringProblem` and `GatheringSettings` from the scenario).
    fn run_gathering_plan(scenario: &Scenario, attackers_centre_m: Vec3) -> GatheringPlan {
        let cfg = &scenario.config;
        let n_d = scenario.n_defenders();
        let rho_sn = scenario.rho_sn_m;
        let unit = formations(n_d, rho_sn, 1.0).unwrap();
        let k_pl =
            (cfg.stringnet.max_edge_m - cfg.stringnet.plane_edge_margin_m) / unit.hemisphere_max_edge_m();
        let formations = unit.with_k_pl(k_pl).unwrap();
        let defenders: Vec<Vec3> = cfg.defenders.positions_m.iter().map(|p| Vec3::from_array(*p)).collect();
        plan_gathering(
            &GatheringProblem {
                defenders_m: &defenders,
                plane_slots_in_body: &formations.plane_in_body,
                attackers_centre_m,
                protected_centre_m: Vec3::from_array(cfg.protected_area.centre_m),
                protected_radius_m: cfg.protected_area.radius_m,
                attackers_radius_m: cfg.stringnet.swarm_radius_m,
                attackers_max_speed_mps: scenario.attacker_limits.max_speed_mps(),
                defenders_max_accel_mps2: cfg.defenders.max_accel_mps2,
                drag_coeff: cfg.drag_coeff,
                plane_radius_m: formations.k_pl * rho_sn,
            },
            &GatheringSettings {
                planning_margin: cfg.gathering.planning_margin,
                lead_time_s: cfg.gathering.lead_s,
                keep_out_clearance_m: cfg.gathering.keep_out_extra_m,
                ..GatheringSettings::default()
            },
        )
        .unwrap()
    }

    fn bundled(k: usize) -> Scenario {
        let (name, text) = BUNDLED[k % BUNDLED.len()];
        Scenario::from_toml(name, text).unwrap()
    }

    /// Regression: the paper's `Dom_est` (centres from ρ_p) contains starts for which `run`'s
    /// planner (centres beyond its keep-out) flags `gathering_infeasible`; that is why the
    /// default mode is the planner's.
    #[test]
    fn paper_dom_est_contains_starts_the_planner_cannot_gather_for() {
        let scenario = bundled(0);
        let inputs = region_inputs(&scenario, Mode::Paper, 8.0, 0.1).unwrap();
        let p_centre = Vec3::from_array(scenario.config.protected_area.centre_m);
        let infeasible = fibonacci_directions(40)
            .unwrap()
            .into_iter()
            .filter(|u| {
                let e = estimated_boundary(*u, &inputs.defenders_m, &inputs.params).unwrap();
                !run_gathering_plan(&scenario, p_centre + *u * (e.boundary_m + 1.0)).feasible
            })
            .count();
        // All 40 today (the keep-out is 135 m against ρ_p = 40 m).
        assert!(infeasible >= 30, "only {infeasible} of 40 directions");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(160))]

        /// Every start inside the reported `Dom_est` (planner mode), along any direction and at
        /// any distance beyond its boundary, gives a gathering plan of `run` that is feasible.
        #[test]
        fn every_start_inside_the_planner_dom_est_gathers_in_time(
            k in 0..BUNDLED.len(), z in -1.0..1.0f64, phi in 0.0..std::f64::consts::TAU,
            beyond_m in prop_oneof![0.001..1.0f64, 1.0..800.0f64],
        ) {
            let scenario = bundled(k);
            let inputs = region_inputs(&scenario, Mode::Planner, 8.0, 0.1).unwrap();
            let r = (1.0 - z * z).sqrt();
            let u = Vec3::new(r * phi.cos(), r * phi.sin(), z);
            let e = estimated_boundary(u, &inputs.defenders_m, &inputs.params).unwrap();
            let p_centre = Vec3::from_array(scenario.config.protected_area.centre_m);
            let plan = run_gathering_plan(&scenario, p_centre + u * (e.boundary_m + beyond_m));
            prop_assert!(plan.feasible, "{}: u {u:?}, {} m beyond {e:?}: lead {} s", scenario.config.name, beyond_m, plan.lead_s);
        }
    }

    #[test]
    fn bad_input_names_the_argument() {
        let e = compute(&args(10, 1.5)).unwrap_err();
        assert!(e.downcast_ref::<InputError>().is_some());
        assert!(e.to_string().starts_with("--delta = 1.5"), "{e}");
        let e = compute(&args(0, 8.0)).unwrap_err();
        assert!(e.to_string().starts_with("--directions = 0"), "{e}");
        let mut a = args(10, 8.0);
        a.tolerance = 0.0;
        assert!(compute(&a).unwrap_err().to_string().starts_with("--tolerance"));
        a = args(10, 8.0);
        a.scenario = "/nonexistent/scenario.toml".into();
        assert!(compute(&a).unwrap_err().downcast_ref::<InputError>().is_some());
    }

    #[test]
    fn scenario_without_defenders_is_an_input_error() {
        let text = stringnet_sim::scenario::BUNDLED[0].1;
        let start = text.find("positions_m = [\n  [45.0").unwrap();
        let end = start + text[start..].find("]\n\n").unwrap() + 2;
        let edited = format!("{}positions_m = []\n{}", &text[..start], &text[end..]);
        let dir = std::env::temp_dir().join(format!("stringnet-dominance-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("no-defenders.toml");
        std::fs::write(&path, edited).unwrap();
        let mut a = args(10, 8.0);
        a.scenario = path.to_string_lossy().into_owned();
        let e = compute(&a).unwrap_err();
        assert!(e.downcast_ref::<InputError>().is_some());
        assert!(e.to_string().contains("defenders"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn out_writes_three_files() {
        let dir = std::env::temp_dir().join(format!("stringnet-dominance-out-{}", std::process::id()));
        let mut a = args(40, 8.0);
        a.out = Some(dir.clone());
        run(&a).unwrap();
        for f in ["dominance.json", "dominance.csv", "dominance.png"] {
            assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 100, "{f}");
        }
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("dominance.json")).unwrap()).unwrap();
        assert_eq!(json["rows"].as_array().unwrap().len(), 40);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
