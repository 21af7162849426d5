//! Stalled phases (`docs/paper_map.md`, "Stalled phases"): each phase reports a progress measure
//! (a distance in metres that shrinks as the phase advances); when it has not shrunk by
//! [`PROGRESS_M`] for `time.stall_s`, the phase is stalled: a `warning` event is raised once and
//! the phase takes its documented fallback.

use serde::{Deserialize, Serialize};

/// The least decrease [m] of a phase's progress measure that counts as progress.
pub const PROGRESS_M: f64 = 0.5;

/// Watches one phase's progress measure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StallMonitor {
    /// The smallest progress measure seen [m] (`None` before the first observation).
    pub best_m: Option<f64>,
    /// When the measure last improved by at least [`PROGRESS_M`] [s].
    pub since_s: f64,
    /// Whether the phase has been declared stalled.
    pub stalled: bool,
}

impl StallMonitor {
    /// A monitor for a phase entered at `t_s`.
    pub fn new(t_s: f64) -> StallMonitor {
        StallMonitor { best_m: None, since_s: t_s, stalled: false }
    }

    /// Observes the measure `progress_m` at `t_s`; returns `true` exactly once, on the step the
    /// phase becomes stalled.
    ///
    /// ```
    /// use stringnet_sim::phases::stall::StallMonitor;
    /// let mut m = StallMonitor::new(0.0);
    /// assert!(!m.observe(100.0, 0.0, 20.0));
    /// assert!(!m.observe(50.0, 10.0, 20.0)); // progress
    /// assert!(!m.observe(49.9, 29.0, 20.0)); // too little, but not yet 20 s
    /// assert!(m.observe(49.9, 30.0, 20.0)); // 20 s without progress
    /// assert!(!m.observe(49.9, 31.0, 20.0)); // only once
    /// ```
    pub fn observe(&mut self, progress_m: f64, t_s: f64, stall_s: f64) -> bool {
        match self.best_m {
            Some(best) if progress_m > best - PROGRESS_M => {}
            _ => {
                self.best_m = Some(progress_m);
                self.since_s = t_s;
            }
        }
        if !self.stalled && t_s - self.since_s >= stall_s {
            self.stalled = true;
            return true;
        }
        false
    }
}
