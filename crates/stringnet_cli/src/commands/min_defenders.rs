//! (subcommand under construction)

/// Arguments (under construction).
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the subcommand (under construction).
pub fn run(_args: &Args) -> anyhow::Result<()> {
    anyhow::bail!("not implemented yet")
}
