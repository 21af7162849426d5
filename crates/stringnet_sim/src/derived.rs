//! What a mission derives once from its scenario: the simulation's `k_pl`, the three formations
//! and their nets, the closing tolerance, the planning limits, the controllers' gains and the
//! gathering problem. One place, used by `Mission::new`, the `dominance` command, the benchmarks
//! and the tests, so that every consumer plans with the same numbers (`docs/paper_map.md`,
//! "Derived quantities").

use crate::mission::MissionError;
use crate::phases::closing_tolerance_m;
use crate::scenario::Scenario;
use crate::tracking::{EnclosingPd, FiniteTimeTracker};
use crate::virtual_body::{AttitudeGains, SeekTranslationGains};
use stringnet_math::Vec3;
use stringnet_math::avoidance::{AvoidanceParams, DEFENDER_MIN_SEPARATION_M};
use stringnet_math::dominance::DominanceConfig;
use stringnet_math::dynamics::{AgentLimits, TimeStep};
use stringnet_math::formation::{Formations, formations};
use stringnet_math::gathering::{
    GatheringError, GatheringPlan, GatheringProblem, GatheringSettings, gathering_keep_out_m, plan_gathering,
};
use stringnet_math::min_defenders::{largest_admissible_team, largest_gatherable_team};

/// The fastest a morphing slot may move, as a fraction of the defenders' terminal speed
/// (`docs/paper_map.md`, "Condition 1 through the morph").
pub const MORPH_SPEED_FRACTION: f64 = 0.5;

/// Clearance [m] between the closed net and `P` on the herding path.
pub const HERDING_CLEARANCE_M: f64 = 10.0;

/// Quantities derived once from the scenario (nothing here changes during a run).
#[derive(Debug, Clone, PartialEq)]
pub struct Derived {
    /// How many defenders form the net (the rest are reserves; `docs/paper_map.md`, "Teams").
    pub team_size: usize,
    /// The three formations and their nets at ρ_sn (plane at the simulation `k_pl`) for the
    /// team's net size.
    pub formations: Formations,
    /// The closing tolerance b_close [m] (paper §IV-3, `docs/paper_map.md`).
    pub closing_tolerance_m: f64,
    /// Longest sphere edge L_max [m].
    pub longest_sphere_edge_m: f64,
    /// The defenders' limits with the planning margin applied to ū_d (gathering references).
    pub planning_limits: AgentLimits,
    /// The finite-time tracker (gathering, seeking, herding).
    pub tracker: FiniteTimeTracker,
    /// The enclosing PD.
    pub enclosing_pd: EnclosingPd,
    /// Defender–defender avoidance, fitted to the formations' slot spacing.
    pub avoidance: AvoidanceParams,
    /// The morph's duration [s]: `enclosing.morph_s`, lengthened so that no slot moves faster than
    /// [`MORPH_SPEED_FRACTION`] of the defenders' terminal speed (Condition 1 through the morph).
    pub morph_duration_s: f64,
    /// Radius [m] of the ball around `P` that the herding agent's path stays outside:
    /// `ρ_p + ρ_sn + b_d + 10 m` (the whole closed net 10 m outside `P`).
    pub herding_keep_out_m: f64,
    /// Seeking translation gains.
    pub seek_translation: SeekTranslationGains,
    /// Seeking attitude gains.
    pub seek_attitude: AttitudeGains,
    /// The integration step.
    pub dt: TimeStep,
    /// Centre of `P` [m; world].
    pub protected_centre_m: Vec3,
    /// Centre of `S` [m; world].
    pub safe_centre_m: Vec3,
}

impl Derived {
    /// Everything `Mission::new` derives from `scenario`.
    pub fn from_scenario(scenario: &Scenario) -> Result<Derived, MissionError> {
        let cfg = &scenario.config;
        // A team whose own sphere breaks Condition 1 forms its net from the largest admissible
        // subset; the other defenders are reserves (docs/paper_map.md, "Admissible subset").
        let max_edge_m = cfg.stringnet.max_edge_m;
        let team_size = largest_admissible_team(scenario.n_defenders(), scenario.rho_sn_m, max_edge_m)
            .unwrap_or(scenario.n_defenders());
        let margin_m = cfg.stringnet.plane_edge_margin_m;
        let simulation_formations = |n: usize| -> Result<Formations, MissionError> {
            let unit = formations(n, scenario.rho_sn_m, 1.0)?;
            let k_pl = (max_edge_m - margin_m) / unit.hemisphere_max_edge_m();
            Ok(unit.with_k_pl(k_pl)?)
        };
        let mut formations = simulation_formations(team_size)?;
        // Slots closer than two defenders may sit (16 sizes in 346..=500 at the default ratio):
        // the net is formed by the largest team whose slots are spread enough, the rest are
        // reserves (docs/paper_map.md, "Gathering cannot deadlock").
        let mut team_size = team_size;
        if formations.min_slot_separation_m() <= DEFENDER_MIN_SEPARATION_M
            && let Some(m) = largest_gatherable_team(team_size, scenario.rho_sn_m, max_edge_m, margin_m)
        {
            team_size = m;
            formations = simulation_formations(m)?;
        }
        let longest_sphere_edge_m = formations.sphere_max_edge_m();
        let planning_limits = scenario.defender_limits.scaled_accel(cfg.gathering.planning_margin)?;
        let k0 = FiniteTimeTracker::gain_rule_k0(
            &scenario.defender_limits,
            planning_limits.max_speed_mps(),
            cfg.tracker.alpha2,
        )?;
        let tracker = FiniteTimeTracker::new(
            cfg.tracker.alpha2,
            k0,
            cfg.tracker.position_saturation_mps2,
            cfg.tracker.velocity_saturation_mps2,
            &scenario.defender_limits,
        )?;
        let sk = &cfg.seeking;
        let cap = sk.cap_fraction_of_attacker_accel * cfg.attackers.max_accel_mps2;
        // Slot spacing vs avoidance (docs/paper_map.md, "Gathering cannot deadlock").
        let avoidance = AvoidanceParams::fitted_to_slots(formations.min_slot_separation_m())?;
        let morph_speed_mps = MORPH_SPEED_FRACTION * scenario.defender_limits.max_speed_mps();
        let morph_duration_s =
            cfg.enclosing.morph_s.max(formations.morph_duration_for_slot_speed_s(morph_speed_mps));
        let herding_keep_out_m = cfg.protected_area.radius_m
            + scenario.rho_sn_m
            + cfg.stringnet.tracking_error_m
            + HERDING_CLEARANCE_M;
        Ok(Derived {
            team_size,
            closing_tolerance_m: closing_tolerance_m(
                cfg.stringnet.tracking_error_m,
                cfg.stringnet.max_edge_m,
                longest_sphere_edge_m,
            ),
            longest_sphere_edge_m,
            formations,
            planning_limits,
            tracker,
            enclosing_pd: EnclosingPd::spec_default(&scenario.defender_limits)?,
            avoidance,
            morph_duration_s,
            herding_keep_out_m,
            seek_translation: SeekTranslationGains::new(sk.position_gain, sk.velocity_gain, cap, cap)?,
            seek_attitude: AttitudeGains::new(
                sk.attitude_gain,
                sk.attitude_damping,
                sk.max_angular_accel_radps2,
            )?,
            dt: TimeStep::new(cfg.time.dt_s)?,
            protected_centre_m: Vec3::from_array(cfg.protected_area.centre_m),
            safe_centre_m: Vec3::from_array(cfg.safe_area.centre_m),
        })
    }

    /// The gathering problem of paper §IV-1 for defenders at `defenders_m` (at rest) and a swarm
    /// centred at `attackers_centre_m`, with this scenario's limits and plane.
    pub fn gathering_problem<'a>(
        &'a self,
        scenario: &Scenario,
        defenders_m: &'a [Vec3],
        attackers_centre_m: Vec3,
    ) -> GatheringProblem<'a> {
        let cfg = &scenario.config;
        GatheringProblem {
            defenders_m,
            plane_slots_in_body: &self.formations.plane_in_body,
            attackers_centre_m,
            protected_centre_m: self.protected_centre_m,
            protected_radius_m: cfg.protected_area.radius_m,
            attackers_radius_m: cfg.stringnet.swarm_radius_m,
            attackers_max_speed_mps: scenario.attacker_limits.max_speed_mps(),
            defenders_max_accel_mps2: cfg.defenders.max_accel_mps2,
            drag_coeff: cfg.drag_coeff,
            plane_radius_m: self.formations.k_pl * scenario.rho_sn_m,
        }
    }

    /// The planner settings `run` uses (margin, lead ΔT_g, keep-out clearance from the scenario).
    pub fn gathering_settings(scenario: &Scenario) -> GatheringSettings {
        let g = &scenario.config.gathering;
        GatheringSettings {
            planning_margin: g.planning_margin,
            lead_time_s: g.lead_s,
            keep_out_clearance_m: g.keep_out_extra_m,
            ..GatheringSettings::default()
        }
    }

    /// The gathering plan for defenders at `defenders_m` and a swarm centred at
    /// `attackers_centre_m` (what the mission plans when it first senses the swarm).
    pub fn plan_gathering(
        &self,
        scenario: &Scenario,
        defenders_m: &[Vec3],
        attackers_centre_m: Vec3,
    ) -> Result<GatheringPlan, GatheringError> {
        plan_gathering(
            &self.gathering_problem(scenario, defenders_m, attackers_centre_m),
            &Self::gathering_settings(scenario),
        )
    }

    /// The start positions [m; relative to P's centre] of the defenders that form the net (the
    /// first `team_size` ids; the rest are reserves): the defenders of the dominance analysis.
    pub fn dominance_defenders_m(&self, scenario: &Scenario) -> Vec<Vec3> {
        scenario.config.defenders.positions_m[..self.team_size]
            .iter()
            .map(|p| Vec3::from_array(*p) - self.protected_centre_m)
            .collect()
    }

    /// The dominance regions' configuration (paper §V) for this scenario: with
    /// `paper_definition = false` the region of the planner `run` uses (gathering centres at least
    /// its keep-out `ρ_p + k_pl ρ_sn + clearance` from `P`), with `true` the paper's (centres
    /// anywhere beyond `ρ_p`); the same input bound (the planning margin), `ΔT_g` and plane in
    /// both (docs/paper_map.md, "Errors, validation and dominance (issue 9)").
    pub fn dominance_config(
        &self,
        scenario: &Scenario,
        paper_definition: bool,
        delta: f64,
        tolerance_m: f64,
    ) -> DominanceConfig {
        let c = &scenario.config;
        let plane_radius_m = self.formations.k_pl * scenario.rho_sn_m;
        let min_centre_distance_m = if paper_definition {
            c.protected_area.radius_m
        } else {
            gathering_keep_out_m(c.protected_area.radius_m, plane_radius_m, c.gathering.keep_out_extra_m)
        };
        DominanceConfig {
            delta,
            gathering_lead_s: c.gathering.lead_s,
            swarm_radius_m: c.stringnet.swarm_radius_m,
            attacker_max_speed_mps: scenario.attacker_limits.max_speed_mps(),
            defender_planning_accel_mps2: self.planning_limits.max_accel_mps2(),
            drag_coeff: c.drag_coeff,
            min_centre_distance_m,
            // The slots lie within k_pl ρ_sn; a hair more absorbs their rounding.
            plane_radius_m: plane_radius_m * (1.0 + 1e-12),
            tolerance_m,
        }
    }
}
