//! `stringnet min-defenders`: the minimum number of defenders whose closed net satisfies
//! Condition 1 for a swarm radius and an edge limit (paper §III-A, Algorithm 1).
//!
//! `ρ_sn` comes from the radius rule (conservative by default, design); Algorithm 1 starts at 4, at
//! `⌈f_N⁻¹(R̄_sb/ρ_sn)⌉` (default), or is replaced by the linear search over the stored table.

use crate::InputError;
use crate::commands::formation::MAX_DEFENDERS;
use crate::output::print_stdout;
use anyhow::Result;
use serde::Serialize;
use stringnet_math::min_defenders::{
    MinDefendersError, RadiusRule, StartRule, TABLE_MAX_N, min_defenders, sphere_radius_m,
};
use stringnet_math::param::{non_negative, positive};

/// Where the search starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Start {
    /// Algorithm 1 from N = 4.
    Four,
    /// Algorithm 1 from N = ⌈f_N⁻¹(R̄_sb/ρ_sn)⌉, the paper's start.
    Fit,
    /// Linear search over the stored R_rel table (N = 4..=500), no formation built.
    Table,
}

/// The sphere-radius rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Rule {
    /// ρ_sn = sqrt((ρ_ac + b_d)² + R̄_sb²/3) (design).
    Conservative,
    /// The paper's ρ_sn = max(sqrt(ρ_ac² + R̄_sb²/3), ρ_ac + b_d).
    Paper,
}

/// Arguments of `stringnet min-defenders`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Radius of the attackers' formation ρ_ac [m], > 0.
    #[arg(long, allow_negative_numbers = true)]
    pub rho_ac: f64,
    /// Edge-length limit R̄_sb [m], > 0.
    #[arg(long, allow_negative_numbers = true)]
    pub max_edge: f64,
    /// Tracking-error bound b_d [m], ≥ 0. Default 10: the default scenario's b_d.
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub tracking_error: f64,
    /// Where the search starts: four, fit (the paper's f_N⁻¹ start) or table (stored R_rel).
    #[arg(long, value_enum, default_value_t = Start::Fit)]
    pub start: Start,
    /// Rule for the sphere's radius ρ_sn.
    #[arg(long, value_enum, default_value_t = Rule::Conservative)]
    pub radius_rule: Rule,
    /// Print the result as JSON instead of a short summary.
    #[arg(long)]
    pub json: bool,
}

/// What `min-defenders` reports (the JSON document).
#[derive(Debug, Serialize)]
pub struct Report {
    /// The minimum number of defenders (the first N from the start that passes Condition 1).
    pub n_defenders: usize,
    /// The sphere radius ρ_sn [m].
    pub rho_sn_m: f64,
    /// R_max/ρ_sn of the returned formation.
    pub max_edge_ratio: f64,
    /// R̄_sb/ρ_sn, the limit `max_edge_ratio` is below.
    pub limit_ratio: f64,
    /// How many N were tried, the first and the last included.
    pub formations_evaluated: usize,
    /// The first N tried.
    pub start: usize,
    /// The start rule.
    pub start_rule: Start,
    /// The radius rule.
    pub radius_rule: Rule,
    /// ρ_ac [m].
    pub rho_ac_m: f64,
    /// R̄_sb [m].
    pub max_edge_m: f64,
    /// b_d [m].
    pub tracking_error_m: f64,
}

/// Runs the search `args` asks for.
pub fn compute(args: &Args) -> Result<Report> {
    let rho_ac = positive("--rho-ac", args.rho_ac).map_err(InputError::from)?;
    let max_edge = positive("--max-edge", args.max_edge).map_err(InputError::from)?;
    let b_d = non_negative("--tracking-error", args.tracking_error).map_err(InputError::from)?;
    let rule = match args.radius_rule {
        Rule::Conservative => RadiusRule::Conservative,
        Rule::Paper => RadiusRule::Paper,
    };
    let rho_sn = sphere_radius_m(rule, rho_ac, b_d, max_edge).map_err(InputError::from)?;
    let (start_rule, max_n) = match args.start {
        Start::Four => (StartRule::Four, MAX_DEFENDERS),
        Start::Fit => (StartRule::MeanEdgeFit, MAX_DEFENDERS),
        Start::Table => (StartRule::Table, TABLE_MAX_N),
    };
    let m = min_defenders(max_edge, rho_sn, start_rule, max_n).map_err(|e| match e {
        MinDefendersError::NotFound { max_n } => anyhow::Error::new(InputError(format!(
            "--max-edge = {max_edge}: R̄_sb/ρ_sn = {:.4} needs more than {max_n} defenders",
            max_edge / rho_sn
        ))),
        other => anyhow::Error::new(other),
    })?;
    Ok(Report {
        n_defenders: m.n_defenders,
        rho_sn_m: m.rho_sn_m,
        max_edge_ratio: m.max_edge_ratio,
        limit_ratio: m.limit_ratio,
        formations_evaluated: m.formations_evaluated,
        start: m.start,
        start_rule: args.start,
        radius_rule: args.radius_rule,
        rho_ac_m: rho_ac,
        max_edge_m: max_edge,
        tracking_error_m: b_d,
    })
}

/// The short human-readable summary.
fn summary(r: &Report) -> String {
    let how = match r.start_rule {
        Start::Four => format!("Algorithm 1 from N = {}", r.start),
        Start::Fit => format!("Algorithm 1 from N = {} = ceil(f_N^-1({:.4}))", r.start, r.limit_ratio),
        Start::Table => "linear search over the stored R_rel table".to_owned(),
    };
    let rule = match r.radius_rule {
        Rule::Conservative => "conservative",
        Rule::Paper => "paper's",
    };
    format!(
        "minimum number of defenders: {}\n  rho_sn = {:.3} m ({rule} radius rule), R̄_sb/rho_sn = {:.4}, \
         R_max/rho_sn at N = {}: {:.4}\n  {how}: {} formations evaluated",
        r.n_defenders, r.rho_sn_m, r.limit_ratio, r.n_defenders, r.max_edge_ratio, r.formations_evaluated
    )
}

/// Runs `stringnet min-defenders`.
pub fn run(args: &Args) -> Result<()> {
    let report = compute(args)?;
    if args.json {
        print_stdout(&serde_json::to_string_pretty(&report)?)?;
    } else {
        print_stdout(&summary(&report))?;
    }
    Ok(())
}
