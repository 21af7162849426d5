//! Progress on stderr for work that takes more than a second (a large run, `table`,
//! `figures --all`, sweeps): an indicatif bar drawn only when stderr is a terminal and `--quiet`
//! is off, and only once the work has taken [`SHOW_AFTER`]. Results stay on stdout; `--quiet`
//! also silences them ([`crate::output::print_stdout`]), leaving only errors
//! (`docs/paper_map.md`, "Replay, figures, progress").
//!
//! ```ignore
//! let progress = Progress::bar(n_items, "simulating");
//! for item in items { work(item); progress.inc(1); }
//! progress.finish();
//! ```

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal as _;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// A bar appears once the work has run this long.
pub const SHOW_AFTER: Duration = Duration::from_secs(1);

static QUIET: AtomicBool = AtomicBool::new(false);

/// Sets the global `--quiet` (from `main`, before any command runs).
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

/// Whether `--quiet` is on.
pub fn is_quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// A progress bar or spinner that may never be drawn.
#[derive(Debug)]
pub struct Progress {
    bar: ProgressBar,
    /// Whether the bar may be drawn at all (stderr is a terminal and not `--quiet`).
    enabled: bool,
    /// Whether it is drawn yet.
    shown: AtomicBool,
    started: Instant,
}

impl Progress {
    /// A bar over `len` units of work, labelled `what`.
    pub fn bar(len: u64, what: &str) -> Self {
        let style = ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({elapsed}, ~{eta} left)")
            .map(|s| s.progress_chars("=> "))
            .unwrap_or_else(|_| ProgressStyle::default_bar());
        Self::new(ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::hidden()), style, what)
    }

    /// A bar over `len` episodes (or any counted items) with their rate, labelled `what`: a
    /// sweep's `sweep [====>   ] 120/1000 (15s, 8.0312/s, ~2m left)`.
    pub fn episodes(len: u64, what: &str) -> Self {
        let style =
            ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({elapsed}, {per_sec}, ~{eta} left)")
                .map(|s| s.progress_chars("=> "))
                .unwrap_or_else(|_| ProgressStyle::default_bar());
        Self::new(ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::hidden()), style, what)
    }

    /// A spinner for work of unknown length, labelled `what`; it ticks by itself.
    pub fn spinner(what: &str) -> Self {
        let style = ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_spinner());
        let p = Self::new(ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden()), style, what);
        if p.enabled {
            // A spinner has no updates to wait for: it is shown at once.
            p.show();
            p.bar.enable_steady_tick(Duration::from_millis(120));
        }
        p
    }

    fn new(bar: ProgressBar, style: ProgressStyle, what: &str) -> Self {
        bar.set_style(style);
        bar.set_message(what.to_owned());
        let enabled = !is_quiet() && std::io::stderr().is_terminal();
        Self { bar, enabled, shown: AtomicBool::new(false), started: Instant::now() }
    }

    fn show(&self) {
        if !self.shown.swap(true, Ordering::Relaxed) {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    }

    fn maybe_show(&self) {
        if self.enabled && !self.shown.load(Ordering::Relaxed) && self.started.elapsed() >= SHOW_AFTER {
            self.show();
        }
    }

    /// Advances by `n` units.
    pub fn inc(&self, n: u64) {
        self.maybe_show();
        self.bar.inc(n);
    }

    /// Sets the position to `pos` units.
    pub fn set_position(&self, pos: u64) {
        if pos != self.bar.position() {
            self.maybe_show();
            self.bar.set_position(pos);
        }
    }

    /// Changes the label.
    pub fn set_message(&self, what: &str) {
        self.bar.set_message(what.to_owned());
    }

    /// Removes the bar from the terminal.
    pub fn finish(self) {
        self.bar.finish_and_clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_off_a_terminal_is_never_drawn() {
        // Tests run with stderr captured (not a terminal): nothing is drawn.
        for p in [Progress::bar(10, "test"), Progress::episodes(10, "sweep")] {
            std::thread::sleep(SHOW_AFTER + Duration::from_millis(20));
            p.inc(5);
            assert!(!p.shown.load(Ordering::Relaxed) || std::io::stderr().is_terminal());
            assert_eq!(p.bar.position(), 5);
            p.finish();
        }
    }
}
