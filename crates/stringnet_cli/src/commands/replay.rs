//! `stringnet replay DIR [--out FILE]`: rebuilds a run folder's `replay.html` from its files
//! (without `--out` it writes `DIR/replay.html`); with the `mcap` feature, `--mcap FILE` also
//! writes the positions for Foxglove.

use crate::output::{print_stdout, write_atomic};
use crate::replay::build_page;
use anyhow::Result;
use std::path::PathBuf;

/// Arguments of `stringnet replay`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A run folder written by `stringnet run`.
    pub dir: PathBuf,
    /// The page to write [default: DIR/replay.html].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the run's positions as an MCAP file for Foxglove (feature `mcap`).
    #[cfg(feature = "mcap")]
    #[arg(long)]
    pub mcap: Option<PathBuf>,
}

/// Runs `stringnet replay`.
pub fn run(args: &Args) -> Result<()> {
    let page = build_page(&args.dir)?;
    let out = args.out.clone().unwrap_or_else(|| args.dir.join("replay.html"));
    write_atomic(&out, page.as_bytes())?;
    #[cfg(feature = "mcap")]
    if let Some(path) = &args.mcap {
        let n = crate::replay::mcap_export::write_mcap(&args.dir, path)?;
        print_stdout(&format!(
            "wrote {} ({n} samples on {})",
            path.display(),
            crate::replay::mcap_export::TOPIC
        ))?;
    }
    print_stdout(&format!("wrote {} ({:.2} MB)", out.display(), page.len() as f64 / 1e6))
}
