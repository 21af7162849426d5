//! What a mission derives once from its scenario: the whole-swarm team's geometry (its `k_pl`,
//! formations and nets, closing tolerance, morph), the planning limits, the controllers' gains and the
//! gathering problem. One place, used by `Mission::new`, the `dominance` command, the benchmarks
//! and the tests, so that every consumer plans with the same numbers (`docs/paper_map.md`,
//! "Derived quantities").

use crate::mission::MissionError;
use crate::scenario::Scenario;
use crate::team_geometry::{TeamDesign, TeamGeometry};
use crate::tracking::{EnclosingPd, FiniteTimeTracker};
use crate::virtual_body::{AttitudeGains, SeekTranslationGains};
use stringnet_math::Vec3;
use stringnet_math::avoidance::AvoidanceParams;
use stringnet_math::dominance::DominanceConfig;
use stringnet_math::dynamics::{AgentLimits, TimeStep};
use stringnet_math::gathering::{
    GatheringError, GatheringPlan, GatheringProblem, GatheringSettings, gathering_keep_out_m, plan_gathering,
};

/// Share of the planning bound `ū_plan` the chase gives the seeking body's position term; its
/// velocity term, which also compensates drag (paper §IV-2 eq. 8), gets the rest. The drag then
/// sets the chasing plane's speed, `√(c2/C_D)`: `√(0.85 · 16.8 / 0.2)` ≈ 8.5 m/s in the default
/// scenario against the swarm's 6 m/s, where an even split (`c2 = ū_plan/2`) gave 6.5 m/s
/// (`docs/paper_map.md`, "Closed-loop defence", Chase).
pub const CHASE_POSITION_SHARE: f64 = 0.15;

/// Quantities derived once from the scenario (nothing here changes during a run).
#[derive(Debug, Clone, PartialEq)]
pub struct Derived {
    /// The whole-swarm team's net (all defenders, designed for ρ_ac): the paper's one team, and
    /// the team of a swarm that stays together (`docs/paper_map.md`, "Teams").
    pub geometry: TeamGeometry,
    /// The defenders' limits with the planning margin applied to ū_d (gathering references).
    pub planning_limits: AgentLimits,
    /// The finite-time tracker (gathering, seeking, herding).
    pub tracker: FiniteTimeTracker,
    /// The enclosing PD.
    pub enclosing_pd: EnclosingPd,
    /// Defender–defender avoidance, fitted to the whole-swarm formations' slot spacing.
    pub avoidance: AvoidanceParams,
    /// Seeking translation gains.
    pub seek_translation: SeekTranslationGains,
    /// Seeking translation gains while the cluster recedes from the plane: the two terms share the
    /// planning bound, [`CHASE_POSITION_SHARE`] to the position term, so that the plane can catch
    /// a swarm that flies away at full speed (`docs/paper_map.md`, "Closed-loop defence", Chase).
    pub seek_chase: SeekTranslationGains,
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
        let design = TeamDesign {
            swarm_radius_m: cfg.stringnet.swarm_radius_m,
            defenders: scenario.n_defenders(),
            beaters: 0,
        };
        // The validator refuses a scenario with fewer defenders than Algorithm 1's minimum, so an
        // admissible subset exists.
        let geometry = TeamGeometry::new(scenario, design)?.ok_or_else(|| {
            MissionError::Checkpoint(String::from("no admissible subset of the defenders meets Condition 1"))
        })?;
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
        let chase_bound = planning_limits.max_accel_mps2();
        // Slot spacing vs avoidance (docs/paper_map.md, "Gathering cannot deadlock").
        let avoidance = AvoidanceParams::fitted_to_slots(geometry.formations.min_slot_separation_m())?;
        Ok(Derived {
            geometry,
            planning_limits,
            tracker,
            enclosing_pd: EnclosingPd::spec_default(&scenario.defender_limits)?,
            avoidance,
            seek_translation: SeekTranslationGains::new(sk.position_gain, sk.velocity_gain, cap, cap)?,
            seek_chase: SeekTranslationGains::new(
                sk.position_gain,
                sk.velocity_gain,
                CHASE_POSITION_SHARE * chase_bound,
                ((1.0 - CHASE_POSITION_SHARE) * chase_bound).max(cap),
            )?,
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
    /// centred at `attackers_centre_m`, with this scenario's limits and the plane of `geometry`.
    pub fn gathering_problem<'a>(
        &self,
        scenario: &Scenario,
        geometry: &'a TeamGeometry,
        defenders_m: &'a [Vec3],
        attackers_centre_m: Vec3,
    ) -> GatheringProblem<'a> {
        let cfg = &scenario.config;
        GatheringProblem {
            defenders_m,
            plane_slots_in_body: &geometry.formations.plane_in_body,
            attackers_centre_m,
            protected_centre_m: self.protected_centre_m,
            protected_radius_m: cfg.protected_area.radius_m,
            attackers_radius_m: geometry.design.swarm_radius_m,
            attackers_max_speed_mps: scenario.attacker_limits.max_speed_mps(),
            defenders_max_accel_mps2: cfg.defenders.max_accel_mps2,
            drag_coeff: cfg.drag_coeff,
            plane_radius_m: geometry.formations.k_pl * geometry.rho_sn_m,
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

    /// The gathering plan of a team with `geometry` for defenders at `defenders_m` and a swarm
    /// centred at `attackers_centre_m` (what the mission plans when it senses the swarm, and the
    /// closed-loop defence when it re-plans).
    pub fn plan_gathering(
        &self,
        scenario: &Scenario,
        geometry: &TeamGeometry,
        defenders_m: &[Vec3],
        attackers_centre_m: Vec3,
    ) -> Result<GatheringPlan, GatheringError> {
        plan_gathering(
            &self.gathering_problem(scenario, geometry, defenders_m, attackers_centre_m),
            &Self::gathering_settings(scenario),
        )
    }

    /// The start positions [m; relative to P's centre] of the defenders that form the net (the
    /// first `geometry.net_size` ids; the rest are reserves): the defenders of the dominance analysis.
    pub fn dominance_defenders_m(&self, scenario: &Scenario) -> Vec<Vec3> {
        scenario.config.defenders.positions_m[..self.geometry.net_size]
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
        let plane_radius_m = self.geometry.formations.k_pl * scenario.rho_sn_m;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::virtual_body::{VirtualBody, seek_translation_accel};
    use stringnet_math::Quat;

    /// The gap [m] left after 30 s between a seeking body with `gains` and a target that starts
    /// `gap_m` ahead of it and flies away at `speed_mps` (both moving at that speed at first).
    fn gap_after_chase_m(
        d: &Derived,
        gains: &SeekTranslationGains,
        cd: f64,
        gap_m: f64,
        speed_mps: f64,
    ) -> f64 {
        let mut body = VirtualBody::at_rest(Vec3::ZERO, Quat::IDENTITY);
        body.velocity_mps = Vec3::X * speed_mps;
        let mut target_m = Vec3::X * gap_m;
        let target_v = Vec3::X * speed_mps;
        let steps = (30.0 / d.dt.dt_s()).round() as usize;
        for _ in 0..steps {
            let accel = seek_translation_accel(&body, target_m, target_v, gains, cd);
            body.step(accel, Vec3::ZERO, cd, d.dt);
            target_m += d.dt.dt_s() * target_v;
        }
        target_m.x - body.position_m.x
    }

    #[test]
    fn the_chasing_plane_outruns_a_swarm_at_full_speed() {
        let s = Scenario::default_embedded().unwrap();
        let d = Derived::from_scenario(&s).unwrap();
        let (cd, v_a) = (s.config.drag_coeff, s.attacker_limits.max_speed_mps());
        let plan = d.planning_limits.max_accel_mps2();
        // The velocity term alone (drag compensation within its cap) holds the plane 2 m/s above
        // the swarm's top speed; an even split of the bound did not.
        assert!((d.seek_chase.c2_max_mps2 / cd).sqrt() > v_a + 2.0);
        assert!((0.5 * plan / cd).sqrt() < v_a + 1.0);
        assert!(d.seek_chase.c1_max_mps2 + d.seek_chase.c2_max_mps2 <= plan + 1e-12);
        // In 30 s the plane closes at least 60 m of a 150 m gap on a swarm fleeing at v̄_a, 20 m
        // more than with the even split.
        let even =
            SeekTranslationGains::new(d.seek_chase.k1, d.seek_chase.k2, 0.5 * plan, 0.5 * plan).unwrap();
        let chase_gap = gap_after_chase_m(&d, &d.seek_chase, cd, 150.0, v_a);
        let even_gap = gap_after_chase_m(&d, &even, cd, 150.0, v_a);
        assert!(
            chase_gap < 90.0 && chase_gap < even_gap - 20.0,
            "chase {chase_gap:.1} m, even split {even_gap:.1} m"
        );
    }
}
