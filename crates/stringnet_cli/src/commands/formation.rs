//! `stringnet formation`: a sphere, hemisphere or plane formation of N defenders with its
//! StringNet (paper §III; design "Formations and the StringNet").
//!
//! Positions are in the formation's body frame (body `+z` points at the attackers). The
//! configuration is the stored best-known Thomson minimum (`thomson::configuration`) unless
//! `--seed` asks for a seeded search (`thomson::solve`).

use crate::InputError;
use crate::output::print_stdout;
use anyhow::{Result, anyhow};
use serde::Serialize;
use stringnet_math::Vec3;
use stringnet_math::formation::Formations;
use stringnet_math::mesh::{NetTopology, max_edge_length, mean_edge_length};
use stringnet_math::param::positive;
use stringnet_math::thomson::{self, ThomsonMethod};

/// Fewer points have no closed net (a tetrahedron is the smallest).
pub const MIN_DEFENDERS: usize = 4;
/// The largest N accepted: the Thomson search is O(N²) per step.
pub const MAX_DEFENDERS: usize = 1000;

/// Which formation to build.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    /// The Thomson sphere with its closed net (convex hull).
    Sphere,
    /// The sphere opened along φ = ±π, azimuth halved (open net).
    Hemisphere,
    /// The hemisphere projected onto the body xy plane, radii scaled by k_pl (open net).
    Plane,
}

/// Arguments of `stringnet formation`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Formation: sphere (closed net), hemisphere or plane (open nets).
    #[arg(long, value_enum)]
    pub shape: Shape,
    /// Number of defenders N (4 ≤ N ≤ 1000).
    #[arg(long, allow_negative_numbers = true)]
    pub defenders: usize,
    /// Sphere radius ρ_sn [m]. Default 1: the unit formation, whose edge lengths are R/ρ_sn.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub radius: f64,
    /// Edge-length limit R̄_sb [m]. Sets the plane's k_pl to the Lemma 1 bound R̄_sb / R_hs^max
    /// and reports whether Condition 1 (every edge < R̄_sb) holds. Without it the plane uses
    /// k_pl = 1.
    #[arg(long, allow_negative_numbers = true)]
    pub max_edge: Option<f64>,
    /// Use a seeded Thomson search instead of the stored best-known configuration: one L-BFGS
    /// minimisation from a random start drawn with this seed (or basin hopping with --hops).
    #[arg(long, allow_negative_numbers = true)]
    pub seed: Option<u64>,
    /// With --seed: basin-hopping steps after the local minimisation (0 = local minimum only).
    #[arg(long, default_value_t = 0, requires = "seed", allow_negative_numbers = true)]
    pub hops: usize,
    /// Print the full result as JSON (positions, edges, faces) instead of a short summary.
    #[arg(long)]
    pub json: bool,
}

/// What `formation` reports (the JSON document).
#[derive(Debug, Serialize)]
pub struct Report {
    /// The formation.
    pub shape: Shape,
    /// Number of defenders.
    pub n: usize,
    /// Sphere radius ρ_sn [m].
    pub radius_m: f64,
    /// Plane scale factor (plane only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k_pl: Option<f64>,
    /// Lemma 1 bound R̄_sb / R_hs^max on k_pl (with --max-edge only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k_pl_bound: Option<f64>,
    /// Thomson energy Σ_{i<j} 1/|x_i − x_j| on the unit sphere (sphere only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy: Option<f64>,
    /// `best_known` (stored configuration) or `seeded_search`.
    pub configuration: &'static str,
    /// The search seed (with --seed only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Slot positions in the body frame [m], indexed by slot l.
    pub positions: Vec<[f64; 3]>,
    /// String edges `[j, k]`, j < k.
    pub edges: Vec<[usize; 2]>,
    /// Net faces `[j, k, l]`.
    pub faces: Vec<[usize; 3]>,
    /// Longest edge [m].
    pub max_edge_m: f64,
    /// Mean edge length [m].
    pub mean_edge_m: f64,
    /// The edge-length limit R̄_sb [m] (with --max-edge only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_edge_limit_m: Option<f64>,
    /// Whether every edge is shorter than R̄_sb (with --max-edge only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub condition1_holds: Option<bool>,
}

/// Validates the arguments (each error names the argument).
fn validate(args: &Args) -> Result<(), InputError> {
    if !(MIN_DEFENDERS..=MAX_DEFENDERS).contains(&args.defenders) {
        return Err(InputError(format!(
            "--defenders = {}: must be in {MIN_DEFENDERS}..={MAX_DEFENDERS} (a closed net needs at least 4 points)",
            args.defenders
        )));
    }
    positive("--radius", args.radius)?;
    if let Some(r) = args.max_edge {
        positive("--max-edge", r)?;
    }
    Ok(())
}

/// The unit-sphere configuration the formation uses.
fn unit_configuration(args: &Args) -> Result<thomson::ThomsonSolution, InputError> {
    let solution = match args.seed {
        None => thomson::configuration(args.defenders)?,
        Some(seed) => {
            let method = if args.hops == 0 {
                ThomsonMethod::LocalLbfgs
            } else {
                ThomsonMethod::BasinHopping { hops: args.hops }
            };
            thomson::solve(args.defenders, seed, &method)?
        }
    };
    Ok(solution)
}

/// Builds the formation `args` asks for.
pub fn build(args: &Args) -> Result<Report> {
    validate(args)?;
    let unit = unit_configuration(args)?;
    let f = Formations::from_unit_sphere(&unit.points, args.radius, 1.0)
        .map_err(|e| anyhow!("formation of {} defenders: {e}", args.defenders))?;
    let k_pl_bound = match args.max_edge {
        Some(r) => Some(f.k_pl_bound(r)?),
        None => None,
    };
    let k_pl = k_pl_bound.unwrap_or(1.0);
    let f = f.with_k_pl(k_pl)?;
    let (points, net): (&[Vec3], &NetTopology) = match args.shape {
        Shape::Sphere => (&f.sphere_in_body, &f.closed_net),
        Shape::Hemisphere => (&f.hemisphere_in_body, &f.open_net),
        Shape::Plane => (&f.plane_in_body, &f.open_net),
    };
    let no_edges = || anyhow!("the {:?} net of {} defenders has no edges", args.shape, args.defenders);
    let max_edge_m = max_edge_length(points, &net.edges).ok_or_else(no_edges)?;
    let mean_edge_m = mean_edge_length(points, &net.edges).ok_or_else(no_edges)?;
    Ok(Report {
        shape: args.shape,
        n: args.defenders,
        radius_m: args.radius,
        k_pl: (args.shape == Shape::Plane).then_some(k_pl),
        k_pl_bound,
        energy: (args.shape == Shape::Sphere).then_some(f.energy_unit),
        configuration: if args.seed.is_some() { "seeded_search" } else { "best_known" },
        seed: args.seed,
        positions: points.iter().map(|p| p.to_array()).collect(),
        edges: net.edges.clone(),
        faces: net.faces.clone(),
        max_edge_m,
        mean_edge_m,
        max_edge_limit_m: args.max_edge,
        condition1_holds: args.max_edge.map(|r| max_edge_m < r),
    })
}

/// The short human-readable summary.
fn summary(r: &Report) -> String {
    let shape = match r.shape {
        Shape::Sphere => "sphere (closed net)",
        Shape::Hemisphere => "hemisphere (open net)",
        Shape::Plane => "plane (open net)",
    };
    let mut s = format!("{shape}: {} defenders, radius {} m", r.n, r.radius_m);
    match r.seed {
        Some(seed) => s += &format!(", seeded Thomson search (seed {seed})\n"),
        None => s += ", best-known Thomson configuration\n",
    }
    s += &format!(
        "  {} edges, {} faces; longest edge {:.4} m, mean edge {:.4} m\n",
        r.edges.len(),
        r.faces.len(),
        r.max_edge_m,
        r.mean_edge_m
    );
    if let Some(e) = r.energy {
        s += &format!("  Thomson energy (unit radius) {e:.9}\n");
    }
    if let Some(k) = r.k_pl {
        match r.k_pl_bound {
            Some(_) => s += &format!("  k_pl = {k:.4} (Lemma 1 bound R̄_sb / R_hs^max)\n"),
            None => s += "  k_pl = 1 (no --max-edge given, so no Lemma 1 bound to scale to)\n",
        }
    } else if let Some(b) = r.k_pl_bound {
        s += &format!("  Lemma 1 bound on the plane's k_pl: {b:.4}\n");
    }
    if let (Some(limit), Some(ok)) = (r.max_edge_limit_m, r.condition1_holds) {
        let verdict = if ok { "holds" } else { "FAILS" };
        s += &format!("  Condition 1 (every edge < {limit} m) {verdict}\n");
    }
    s += "  (--json prints positions, edges and faces)";
    s
}

/// Runs `stringnet formation`.
pub fn run(args: &Args) -> Result<()> {
    let report = build(args)?;
    if args.json {
        print_stdout(&serde_json::to_string_pretty(&report)?)?;
    } else {
        print_stdout(&summary(&report))?;
    }
    Ok(())
}
