//! Progress with ETA on stderr, only when stderr is a terminal (a tiny private helper until the
//! shared `progress` module lands).

use std::io::IsTerminal as _;
use std::sync::Mutex;
use std::time::Instant;

/// Counts finished episodes and redraws one status line at most every 0.5 s.
pub struct Progress {
    total: u64,
    started: Instant,
    state: Option<Mutex<(u64, Instant)>>,
}

impl Progress {
    /// A progress line for `total` episodes (silent unless stderr is a terminal).
    pub fn new(total: u64) -> Self {
        let now = Instant::now();
        let state = std::io::stderr().is_terminal().then(|| Mutex::new((0, now)));
        Self { total, started: now, state }
    }

    /// One more episode finished.
    pub fn tick(&self) {
        let Some(state) = &self.state else { return };
        let Ok(mut s) = state.lock() else { return };
        s.0 += 1;
        if s.1.elapsed().as_secs_f64() < 0.5 && s.0 < self.total {
            return;
        }
        s.1 = Instant::now();
        let elapsed_s = self.started.elapsed().as_secs_f64();
        let rate = s.0 as f64 / elapsed_s.max(1e-9);
        let eta_s = (self.total - s.0.min(self.total)) as f64 / rate.max(1e-9);
        eprint!("\rsweep: {}/{} episodes, {rate:.1}/s, ETA {eta_s:.0} s   ", s.0, self.total);
    }

    /// Ends the status line.
    pub fn finish(&self) {
        if self.state.is_some() {
            eprintln!();
        }
    }
}
