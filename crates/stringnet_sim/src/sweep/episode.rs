//! One episode: draw, validate, run the mission to its end, and reduce it to one row.
//!
//! Every read of a finished mission's results is in [`mission_results`], so a change of the mission's
//! outcome set or metrics is adapted in one place. A draw the scenario validator rejects, a mission
//! that cannot be set up, and a panic are rows with their own outcome; none stops the sweep.

use super::draw::{DrawnInputs, draw_episode, episode_seed};
use super::spec::SweepSpec;
use crate::mission::{Mission, Outcome};
use crate::outcome::Fate;
use crate::scenario::{Scenario, ScenarioConfig};
use crate::team::PhaseTimes;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// How an episode ended: the mission's outcome, or why there was none.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EpisodeOutcome {
    /// The mission ran to a termination reason.
    Mission(Outcome),
    /// The drawn scenario was rejected by the validator or could not be set up.
    Rejected,
    /// The episode panicked.
    Panicked,
}

impl EpisodeOutcome {
    /// The name written in `results.csv`.
    pub fn as_str(self) -> &'static str {
        match self {
            EpisodeOutcome::Mission(o) => o.as_str(),
            EpisodeOutcome::Rejected => "rejected",
            EpisodeOutcome::Panicked => "panicked",
        }
    }

    /// The outcome written as `name` in `results.csv`.
    pub fn from_name(name: &str) -> Option<EpisodeOutcome> {
        use Outcome::*;
        [Herded, Breached, Timeout, NonFinite]
            .into_iter()
            .map(EpisodeOutcome::Mission)
            .chain([EpisodeOutcome::Rejected, EpisodeOutcome::Panicked])
            .find(|o| o.as_str() == name)
    }

    /// How bad the outcome is for `--keep` (larger is worse): a panic, then non-finite state, a
    /// breach, a timeout, a herd; rejected draws are never kept.
    pub fn severity(self) -> u8 {
        match self {
            EpisodeOutcome::Panicked => 6,
            EpisodeOutcome::Mission(Outcome::NonFinite) => 5,
            EpisodeOutcome::Mission(Outcome::Breached) => 4,
            EpisodeOutcome::Mission(Outcome::Timeout) => 3,
            EpisodeOutcome::Mission(Outcome::Herded) => 1,
            EpisodeOutcome::Rejected => 0,
        }
    }
}

/// The mission's results of one episode (absent for rejected and panicked episodes).
#[derive(Debug, Clone, PartialEq)]
pub struct MissionResults {
    /// Entry times of the phases [s].
    pub phase_times: PhaseTimes,
    /// Steps taken.
    pub steps: u64,
    /// Attackers a closed net held at its closure (every team's).
    pub attackers_enclosed: usize,
    /// Attackers whose fate is `herded`.
    pub attackers_herded: usize,
    /// Attackers whose fate is `breached`.
    pub attackers_breached: usize,
    /// Attackers still `free` when the run ended.
    pub attackers_free: usize,
    /// Of those, the ones outside the defenders' sensing zone (`World::free_out_of_sight`).
    pub attackers_out_of_sight: usize,
    /// Of those, the ones in sight whose cluster no team takes (`World::free_untaken`).
    pub attackers_untaken: usize,
    /// Closest approach of any attacker to `P`'s surface [m].
    pub min_attacker_gap_to_p_m: f64,
    /// Longest attached edge seen [m].
    pub max_attached_edge_m: f64,
    /// Attacker–net contact episodes (onsets).
    pub net_contacts: u64,
    /// Condition 1 violations started.
    pub edge_violations: u64,
    /// Warning events (stalled phases, unresolved contacts).
    pub warnings: u64,
    /// No gathering centre gave the lead ΔT_g.
    pub gathering_infeasible: bool,
}

/// One row of `results.csv` (the wall time is the caller's: this crate has no clock).
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeRow {
    /// Episode index.
    pub episode: u64,
    /// Episode seed (also the scenario's seed).
    pub seed: u64,
    /// How it ended.
    pub outcome: EpisodeOutcome,
    /// What was drawn (absent only when the draw itself panicked).
    pub inputs: Option<DrawnInputs>,
    /// The mission's results.
    pub results: Option<MissionResults>,
    /// Why the episode was rejected or what the panic said (one line).
    pub error: String,
    /// Wall time of the episode [s].
    pub wall_time_s: f64,
}

/// Reduces a finished mission to its results: the one place that reads a mission's results.
pub fn mission_results(mission: &Mission) -> MissionResults {
    let w = &mission.world;
    let with_fate = |fate: Fate| w.fates.iter().filter(|f| f.fate == fate).count();
    MissionResults {
        phase_times: PhaseTimes::first_of(w.teams.iter().map(|t| &t.phase_times)),
        steps: w.steps,
        attackers_enclosed: w.teams.iter().map(|t| t.enclosed.len()).sum(),
        attackers_herded: with_fate(Fate::Herded),
        attackers_breached: with_fate(Fate::Breached),
        attackers_free: with_fate(Fate::Free),
        attackers_out_of_sight: w.free_out_of_sight().len(),
        attackers_untaken: w.free_untaken().len(),
        min_attacker_gap_to_p_m: w.metrics.min_attacker_gap_to_p_m,
        max_attached_edge_m: w.metrics.max_attached_edge_m,
        net_contacts: w.metrics.net_contacts,
        edge_violations: w.metrics.edge_violations,
        warnings: w.metrics.warnings,
        gathering_infeasible: w.gathering_infeasible,
    }
}

/// The validated scenario of an episode, or why it has none (for reruns with full outputs).
pub fn episode_scenario(
    base: &ScenarioConfig,
    spec: &SweepSpec,
    sweep_seed: u64,
    episode: u64,
) -> Result<(Scenario, DrawnInputs), String> {
    let (config, inputs) = draw_episode(base, spec, episode_seed(sweep_seed, episode));
    let scenario = config.validate().map_err(|e| e.to_string())?;
    Ok((scenario, inputs))
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| String::from("panic without a message"))
}

/// Runs episode `episode` of the sweep to its row (`wall_time_s` left 0 for the caller).
pub fn run_episode(base: &ScenarioConfig, spec: &SweepSpec, sweep_seed: u64, episode: u64) -> EpisodeRow {
    let seed = episode_seed(sweep_seed, episode);
    let mut row = EpisodeRow {
        episode,
        seed,
        outcome: EpisodeOutcome::Rejected,
        inputs: None,
        results: None,
        error: String::new(),
        wall_time_s: 0.0,
    };
    let drawn = catch_unwind(AssertUnwindSafe(|| -> Result<(Outcome, MissionResults), String> {
        let (config, inputs) = draw_episode(base, spec, seed);
        row.inputs = Some(inputs);
        let scenario = config.validate().map_err(|e| e.to_string())?;
        let mut mission = Mission::new(scenario).map_err(|e| format!("scenario cannot be set up: {e}"))?;
        let outcome = mission.run(|_, _| {});
        Ok((outcome, mission_results(&mission)))
    }));
    match drawn {
        Ok(Ok((outcome, results))) => {
            row.outcome = EpisodeOutcome::Mission(outcome);
            row.results = Some(results);
        }
        Ok(Err(message)) => row.error = message,
        Err(payload) => {
            row.outcome = EpisodeOutcome::Panicked;
            row.error = panic_message(payload.as_ref());
        }
    }
    row
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::spec::DistanceDist;

    fn short_base() -> ScenarioConfig {
        let mut c = Scenario::default_embedded().map(|s| s.config).unwrap_or_else(|e| panic!("{e}"));
        c.time.t_max_s = 2.0;
        c
    }

    #[test]
    fn a_short_episode_times_out_with_its_results() {
        let row = run_episode(&short_base(), &SweepSpec::default(), 1, 0);
        assert_eq!(row.outcome, EpisodeOutcome::Mission(Outcome::Timeout), "{}", row.error);
        let r = row.results.unwrap_or_else(|| panic!("no results"));
        assert_eq!(r.steps, 200);
        assert_eq!(r.phase_times.done, Some(2.0));
        assert!(r.min_attacker_gap_to_p_m.is_finite());
    }

    #[test]
    fn a_row_has_every_column_of_the_header_in_its_place() {
        use crate::sweep::table::{HEADER, column, csv_row, split_csv};
        let row = run_episode(&short_base(), &SweepSpec::default(), 1, 0);
        let fields = split_csv(&csv_row(&row));
        assert_eq!(fields.len(), HEADER.split(',').count());
        let r = row.results.as_ref().unwrap_or_else(|| panic!("no results"));
        let at = |name: &str| column(name).map(|k| fields[k].clone()).unwrap_or_default();
        assert_eq!(at("steps"), r.steps.to_string());
        assert_eq!(at("attackers_free"), r.attackers_free.to_string());
        assert_eq!(at("attackers_out_of_sight"), r.attackers_out_of_sight.to_string());
        assert_eq!(at("attackers_untaken"), r.attackers_untaken.to_string());
        assert_eq!(at("min_attacker_gap_to_p_m"), r.min_attacker_gap_to_p_m.to_string());
    }

    #[test]
    fn a_draw_the_validator_rejects_is_a_rejected_row_with_the_field() {
        // A start distance inside P is rejected by the scenario validator.
        let spec = SweepSpec { distance: DistanceDist::Range([1.0, 1.0]), ..SweepSpec::default() };
        let row = run_episode(&short_base(), &spec, 1, 3);
        assert_eq!(row.outcome, EpisodeOutcome::Rejected);
        assert!(row.error.contains("attackers.positions_m["), "{}", row.error);
        assert!(row.inputs.is_some() && row.results.is_none());
    }
}
