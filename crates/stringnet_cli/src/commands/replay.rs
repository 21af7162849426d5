//! `stringnet replay DIR [--out FILE]`: rebuilds a run folder's `replay.html` from its files
//! (without `--out` it writes `DIR/replay.html`).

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
}

/// Runs `stringnet replay`.
pub fn run(args: &Args) -> Result<()> {
    let page = build_page(&args.dir)?;
    let out = args.out.clone().unwrap_or_else(|| args.dir.join("replay.html"));
    write_atomic(&out, page.as_bytes())?;
    print_stdout(&format!("wrote {} ({:.2} MB)", out.display(), page.len() as f64 / 1e6))
}
