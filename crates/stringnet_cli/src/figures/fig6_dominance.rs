//! Fig. 6 of `figures --all`: the dominance regions `Dom_est ⊆ Dom` of the default scenario
//! (paper §V, Theorem 3), computed and drawn exactly as `stringnet dominance` does with its
//! default arguments.

use crate::commands::dominance;
use anyhow::{Context, Result};
use clap::Parser;
use std::path::Path;

/// `stringnet dominance`'s arguments at their defaults (parsed, so every default is the
/// command's own).
#[derive(Debug, Parser)]
struct Defaults {
    #[command(flatten)]
    args: dominance::Args,
}

/// Computes Fig. 6 and returns its CSV; draws the PNG at `png_path`.
pub fn fig6(png_path: &Path) -> Result<String> {
    let defaults = Defaults::try_parse_from(["fig6"]).context("the dominance command's defaults")?;
    let report = dominance::compute(&defaults.args)?;
    dominance::draw_figure(png_path, &report)?;
    Ok(dominance::csv(&report))
}
