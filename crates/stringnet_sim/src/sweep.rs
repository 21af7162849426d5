//! Monte Carlo sweeps: many episodes of one scenario, each with its start drawn from declared
//! distributions (docs/sweeps.md, docs/paper_map.md "Sweeps (issue 12)").
//!
//! An episode is a pure function of (base scenario, sweep spec, sweep seed, episode index): its
//! seed is SplitMix64 of the sweep seed and the index ([`episode_seed`]), its draws come from a
//! ChaCha8 stream of that seed, so results never depend on threads, shards or resumes.
//!
//! - [`spec`]: the sweep file (`--sweep FILE`), checked once, errors naming the dotted field;
//! - [`draw`]: the episode seed and the drawn scenario;
//! - [`episode`]: one episode run to its row (a panic or a rejected draw is the row's outcome);
//! - [`table`]: rows as CSV and journal lines, shards, and the summary statistics.

pub mod draw;
pub mod episode;
pub mod spec;
pub mod table;

pub use draw::{DrawnInputs, draw_episode, episode_seed};
pub use episode::{EpisodeOutcome, EpisodeRow, run_episode};
pub use spec::{SweepError, SweepSpec};
pub use table::{Shard, Summary, summarise};
