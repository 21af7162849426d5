//! What one team's net is made of, derived from the swarm radius it is designed for and the
//! defenders it has: ρ_sn by the radius rule, the net's size (the largest admissible and
//! gatherable subset), the three formations, the closing tolerance, the morph's duration and
//! the herding keep-out. The whole-swarm team of the paper is [`crate::derived::Derived::geometry`];
//! the closed-loop defence builds one per cluster (`docs/paper_map.md`, "Closed-loop defence").

use crate::mission::MissionError;
use crate::phases::closing_tolerance_m;
use crate::scenario::Scenario;
use stringnet_math::avoidance::DEFENDER_MIN_SEPARATION_M;
use stringnet_math::formation::{Formations, formations};
use stringnet_math::min_defenders::{largest_admissible_team, largest_gatherable_team, sphere_radius_m};

/// The fastest a morphing slot may move, as a fraction of the defenders' terminal speed
/// (`docs/paper_map.md`, "Condition 1 through the morph").
pub const MORPH_SPEED_FRACTION: f64 = 0.5;

/// Clearance [m] between the closed net and `P` on the herding path.
pub const HERDING_CLEARANCE_M: f64 = 10.0;

/// What a team is designed for: the swarm radius its net must hold and how many defenders it
/// was given (serialisable; the geometry is rebuilt from it).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TeamDesign {
    /// The radius [m] the team assumes its attackers stay within (ρ_ac for the whole swarm).
    pub swarm_radius_m: f64,
    /// Defenders given to the team (its net takes the largest admissible subset of all but the
    /// beaters).
    pub defenders: usize,
    /// Defenders the team keeps out of its net as beaters behind its cluster (an evasive swarm,
    /// `docs/paper_map.md`, "Beaters"); 0 for the paper's team.
    #[serde(default)]
    pub beaters: usize,
}

/// One team's net geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct TeamGeometry {
    /// What it was built for.
    pub design: TeamDesign,
    /// ρ_sn [m] by the scenario's radius rule for the design's swarm radius.
    pub rho_sn_m: f64,
    /// How many defenders form the net (the rest of the design's are reserves).
    pub net_size: usize,
    /// The three formations and their nets at ρ_sn (plane at the simulation `k_pl`).
    pub formations: Formations,
    /// The closing tolerance b_close [m] (paper §IV-3, `docs/paper_map.md`).
    pub closing_tolerance_m: f64,
    /// Longest sphere edge L_max [m].
    pub longest_sphere_edge_m: f64,
    /// The morph's duration [s]: `enclosing.morph_s`, lengthened so that no slot moves faster than
    /// [`MORPH_SPEED_FRACTION`] of the defenders' terminal speed (Condition 1 through the morph).
    pub morph_duration_s: f64,
    /// Radius [m] of the ball around `P` that the herding agent's path stays outside:
    /// `ρ_p + ρ_sn + b_d + 10 m` (the whole closed net 10 m outside `P`).
    pub herding_keep_out_m: f64,
}

impl TeamGeometry {
    /// The geometry of a team designed as `design` in `scenario`; `None` when no subset of its
    /// defenders meets Condition 1 at that radius.
    pub fn new(scenario: &Scenario, design: TeamDesign) -> Result<Option<TeamGeometry>, MissionError> {
        let cfg = &scenario.config;
        let s = &cfg.stringnet;
        let rho_sn_m =
            sphere_radius_m(s.radius_rule, design.swarm_radius_m, s.tracking_error_m, s.max_edge_m)?;
        // A team whose own sphere breaks Condition 1 forms its net from the largest admissible
        // subset; the other defenders are reserves (docs/paper_map.md, "Admissible subset").
        let Some(mut net_size) =
            largest_admissible_team(design.defenders.saturating_sub(design.beaters), rho_sn_m, s.max_edge_m)
        else {
            return Ok(None);
        };
        let simulation_formations = |n: usize| -> Result<Formations, MissionError> {
            let unit = formations(n, rho_sn_m, 1.0)?;
            let k_pl = (s.max_edge_m - s.plane_edge_margin_m) / unit.hemisphere_max_edge_m();
            Ok(unit.with_k_pl(k_pl)?)
        };
        let mut formations = simulation_formations(net_size)?;
        // Slots closer than two defenders may sit (16 sizes in 346..=500 at the default ratio):
        // the net is formed by the largest team whose slots are spread enough, the rest are
        // reserves (docs/paper_map.md, "Gathering cannot deadlock").
        if formations.min_slot_separation_m() <= DEFENDER_MIN_SEPARATION_M
            && let Some(m) = largest_gatherable_team(net_size, rho_sn_m, s.max_edge_m, s.plane_edge_margin_m)
        {
            net_size = m;
            formations = simulation_formations(m)?;
        }
        let longest_sphere_edge_m = formations.sphere_max_edge_m();
        let morph_speed_mps = MORPH_SPEED_FRACTION * scenario.defender_limits.max_speed_mps();
        let morph_duration_s =
            cfg.enclosing.morph_s.max(formations.morph_duration_for_slot_speed_s(morph_speed_mps));
        Ok(Some(TeamGeometry {
            design,
            rho_sn_m,
            net_size,
            closing_tolerance_m: closing_tolerance_m(s.tracking_error_m, s.max_edge_m, longest_sphere_edge_m),
            longest_sphere_edge_m,
            formations,
            morph_duration_s,
            herding_keep_out_m: cfg.protected_area.radius_m
                + rho_sn_m
                + s.tracking_error_m
                + HERDING_CLEARANCE_M,
        }))
    }
}
