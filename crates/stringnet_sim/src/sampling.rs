//! When a run's trajectory is sampled: every `record_every_s / dt_s` steps (rounded, at least 1),
//! plus the initial state and the final step. Shared by the recorder (`trajectory.csv`) and the
//! Python bindings' arrays, so both sample the same observer stream (docs/paper_map.md, "Python
//! bindings (issue 13)").

use crate::scenario::TimeConfig;

/// The sampling schedule of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SampleSchedule {
    every_steps: u64,
}

impl SampleSchedule {
    /// The schedule of a scenario's clock: a sample every `record_every_s / dt_s` steps.
    pub fn new(time: &TimeConfig) -> SampleSchedule {
        SampleSchedule { every_steps: ((time.record_every_s / time.dt_s).round() as u64).max(1) }
    }

    /// Steps between two samples (≥ 1).
    pub fn every_steps(&self) -> u64 {
        self.every_steps
    }

    /// Whether the state after step number `steps` is sampled (`finished`: the run ended there).
    pub fn is_due(&self, steps: u64, finished: bool) -> bool {
        finished || steps.is_multiple_of(self.every_steps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_every_record_period_and_the_last_step() {
        let time = TimeConfig { dt_s: 0.01, t_max_s: 10.0, record_every_s: 0.1, stall_s: 20.0 };
        let s = SampleSchedule::new(&time);
        assert_eq!(s.every_steps(), 10);
        assert!(s.is_due(10, false) && s.is_due(20, false));
        assert!(!s.is_due(15, false));
        assert!(s.is_due(15, true));
        let fine = TimeConfig { record_every_s: 0.001, ..time };
        assert_eq!(SampleSchedule::new(&fine).every_steps(), 1);
    }
}
