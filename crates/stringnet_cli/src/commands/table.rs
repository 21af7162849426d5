//! `stringnet table`: regenerates the table `R_rel(N) = R_sb^max/ρ_sn` (with the mean edge and the
//! hemisphere's longest edge) for `N = 4..=max_n`, in the format of the stored
//! `crates/stringnet_math/data/r_rel_table.tsv` (paper §III-A: "the data of R_rel ... can be
//! pre-calculated").

use crate::InputError;
use crate::commands::formation::{MAX_DEFENDERS, MIN_DEFENDERS};
use crate::output::{print_stdout, write_atomic};
use crate::progress::{Progress, is_quiet};
use anyhow::{Result, anyhow};
use std::path::PathBuf;
use stringnet_math::min_defenders::{TABLE_MAX_N, r_rel_table, r_rel_table_tsv};

/// Arguments of `stringnet table`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The largest N in the table (4 ≤ max-n ≤ 1000). N > 200 has no stored Thomson
    /// configuration and takes a local search each (about 30 s of CPU for 500, in parallel).
    #[arg(long, default_value_t = TABLE_MAX_N, allow_negative_numbers = true)]
    pub max_n: usize,
    /// File to write (atomically); without it the table goes to stdout. To refresh the stored
    /// table: `--out crates/stringnet_math/data/r_rel_table.tsv`.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `stringnet table`.
pub fn run(args: &Args) -> Result<()> {
    if !(MIN_DEFENDERS..=MAX_DEFENDERS).contains(&args.max_n) {
        return Err(InputError(format!(
            "--max-n = {}: must be in {MIN_DEFENDERS}..={MAX_DEFENDERS}",
            args.max_n
        ))
        .into());
    }
    let progress = Progress::spinner(&format!("R_rel(N) for N = 4..={}", args.max_n));
    let rows = r_rel_table(args.max_n).map_err(|e| anyhow!("building the table: {e}"))?;
    progress.finish();
    let tsv = r_rel_table_tsv(&rows);
    match &args.out {
        Some(path) => {
            write_atomic(path, tsv.as_bytes())?;
            if !is_quiet() {
                eprintln!("wrote R_rel for N = 4..={} to {}", args.max_n, path.display());
            }
        }
        None => print_stdout(tsv.trim_end())?,
    }
    Ok(())
}
