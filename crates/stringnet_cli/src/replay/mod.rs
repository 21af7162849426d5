//! `replay.html`: one self-contained page that replays a run in 3D from its folder's files
//! (`summary.json`, `trajectory.csv` or `trajectory.parquet`, `net.json`, `events.json`). The page embeds the vendored
//! three.js bundle and the run's data, loads nothing, and opens from `file://` offline
//! (`docs/paper_map.md`, "Replay, figures, progress").
//!
//! - [`run_files`] reads and checks the run's files into the page's data;
//! - [`json_field`] names the file and dotted field of a malformed value;
//! - [`page`] assembles the HTML with the data embedded safely;
//! - `mcap_export` (feature `mcap`) writes the positions as an MCAP file for Foxglove.

pub mod json_field;
#[cfg(feature = "mcap")]
pub mod mcap_export;
pub mod page;
pub mod run_files;

use anyhow::Result;
use std::path::Path;

/// The replay page of the run folder `dir`.
pub fn build_page(dir: &Path) -> Result<String> {
    page::render_page(&run_files::read_run(dir)?)
}

/// Writes the replay page of a finished run from its outputs in memory to `out` (how `stringnet
/// run` adds its page without reading its own files back). The outputs are this program's own,
/// so any failure is internal (exit status 1).
pub fn write_page_from_outputs(
    summary_json: &str,
    net_json: &str,
    events_json: &str,
    rows: &[stringnet_sim::trajectory::TrajectoryRow],
    out: &mut impl std::io::Write,
) -> Result<()> {
    run_files::from_outputs(summary_json, net_json, events_json, rows)
        .and_then(|data| page::write_page(&data, out))
        .map_err(|e| anyhow::anyhow!("building replay.html: {e:#}"))
}
