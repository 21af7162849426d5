//! `stringnet sweep [SCENARIO] --episodes N [--sweep FILE] [--seed S] [--shard K/M] [--resume]
//! [--jobs J] [--keep N] [--report] --out DIR`: a Monte Carlo sweep of the scenario
//! (docs/sweeps.md).
//!
//! Each episode draws its start from the sweep file's distributions (default: a uniformly random
//! direction around `P` at 0.7–1.3 × the scenario's own start distance) with a seed derived from
//! (sweep seed, episode index), runs the mission with recording off and appends its row to
//! `DIR/journal.tsv` (one fsynced line per episode, with a checksum). When every episode of the
//! shard is in the journal, `results.csv` (sorted by episode) and `summary.json` are written
//! atomically and the journal is removed. `--resume` continues an interrupted sweep (a torn last
//! line is dropped and redone); on a finished sweep it does nothing.

pub mod outputs;
pub mod report;

use crate::InputError;
use crate::commands::run::scenario_from_args;
use crate::progress::Progress;
use anyhow::{Context, Result, anyhow};
use outputs::{JOURNAL, Manifest, finish_table, keep_worst, read_manifest};
use rayon::prelude::*;
use std::io::Write as _;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;
use stringnet_sim::sweep::table::{csv_row, journal_line, parse_journal};
use stringnet_sim::sweep::{Shard, SweepSpec, run_episode};

/// The most episodes a sweep accepts (the pending list is held in memory).
pub const MAX_EPISODES: u64 = 1_000_000_000;

/// Arguments of `stringnet sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A bundled scenario's name or a TOML file's path.
    #[arg(default_value = "default")]
    pub scenario: String,
    /// Number of episodes N of the whole sweep (all shards), 1 ≤ N ≤ 10⁹.
    #[arg(long)]
    pub episodes: u64,
    /// Sweep file (TOML) declaring the distributions; default: random direction, 0.7–1.3 × distance.
    #[arg(long)]
    pub sweep: Option<PathBuf>,
    /// Sweep seed [default: the scenario's seed]; episode seeds derive from it.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Run only shard K of M (K = 1..M): episodes ⌊N(K−1)/M⌋ .. ⌊NK/M⌋.
    #[arg(long)]
    pub shard: Option<String>,
    /// Continue an interrupted sweep in DIR (a finished one is left as it is).
    #[arg(long)]
    pub resume: bool,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Keep the full run outputs of the N worst episodes in DIR/worst/.
    #[arg(long, default_value_t = 0)]
    pub keep: usize,
    /// Also write the success map (DIR/report/success_map.png and .csv).
    #[arg(long)]
    pub report: bool,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

/// The most worker threads a sweep takes (each holds one mission; more than the machine's cores
/// only adds memory, and an unbounded count would spawn threads until memory runs out).
pub const MAX_JOBS: usize = 1024;

/// Runs (or resumes) the sweep and writes its outputs.
pub fn run(args: &Args) -> Result<()> {
    crate::output::refuse_unusable_out(&args.out)?;
    if !(1..=MAX_EPISODES).contains(&args.episodes) {
        return Err(
            InputError(format!("--episodes = {}: must be in 1..={MAX_EPISODES}", args.episodes)).into()
        );
    }
    if let Some(jobs) = args.jobs
        && !(1..=MAX_JOBS).contains(&jobs)
    {
        return Err(InputError(format!("--jobs = {jobs}: must be in 1..={MAX_JOBS}")).into());
    }
    let shard = match &args.shard {
        Some(s) => Shard::parse(s).map_err(|e| InputError(format!("--shard = {e}")))?,
        None => Shard::WHOLE,
    };
    let scenario = scenario_from_args(&args.scenario, None)?;
    let base = scenario.config;
    let sweep_seed = args.seed.unwrap_or(base.seed);
    let (sweep_name, sweep_text) = match &args.sweep {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| InputError(format!("{}: cannot read sweep file: {e}", path.display())))?;
            (path.display().to_string(), text)
        }
        None => ("<default>".to_owned(), String::new()),
    };
    let spec =
        SweepSpec::from_toml(&sweep_name, &sweep_text, &base).map_err(|e| InputError(e.to_string()))?;
    let manifest = Manifest::new(&base, &sweep_text, sweep_seed, args.episodes, shard)?;
    let dir = &args.out;

    match read_manifest(dir)? {
        Some(existing) => {
            if !args.resume {
                return Err(InputError(format!(
                    "--out {}: already holds a sweep (use --resume to continue it, or another directory)",
                    dir.display()
                ))
                .into());
            }
            existing.check_same(&manifest, dir)?;
            if dir.join("results.csv").exists() {
                return crate::output::print_stdout(&format!(
                    "{}: the sweep is finished; nothing to do",
                    dir.display()
                ));
            }
        }
        None => {
            if dir.exists() && std::fs::read_dir(dir).map(|mut d| d.next().is_some()).unwrap_or(false) {
                return Err(InputError(format!(
                    "--out {}: exists and is not a sweep directory (give an empty or new directory)",
                    dir.display()
                ))
                .into());
            }
            manifest.write(dir, &base, &sweep_text)?;
        }
    }

    let journal_path = dir.join(JOURNAL);
    let text = match std::fs::read(&journal_path) {
        Ok(bytes) => String::from_utf8_lossy(&bytes).into_owned(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => return Err(e).with_context(|| format!("reading {}", journal_path.display())),
    };
    let journal = parse_journal(&text);
    let range = shard.episodes(args.episodes);
    let pending: Vec<u64> = range.clone().filter(|e| !journal.rows.contains_key(e)).collect();
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&journal_path)
        .with_context(|| format!("opening {}", journal_path.display()))?;
    if journal.intact_len < text.len() {
        // A torn last line (killed mid-write): drop it; its episode is pending again.
        file.set_len(journal.intact_len as u64)
            .with_context(|| format!("truncating {}", journal_path.display()))?;
    }

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs.unwrap_or(0))
        .build()
        .map_err(|e| anyhow!("starting the worker threads: {e}"))?;
    let progress = Progress::episodes(pending.len() as u64, "sweep");
    let journal_file = Mutex::new(file);
    pool.install(|| {
        pending.par_iter().with_max_len(1).try_for_each(|&episode| -> Result<()> {
            let started = Instant::now();
            let mut row = run_episode(&base, &spec, sweep_seed, episode);
            row.wall_time_s = started.elapsed().as_secs_f64();
            let line = journal_line(&csv_row(&row));
            let mut f = journal_file.lock().map_err(|_| anyhow!("the journal's lock was poisoned"))?;
            f.write_all(line.as_bytes())
                .and_then(|()| f.sync_data())
                .with_context(|| format!("appending to {}", journal_path.display()))?;
            drop(f);
            progress.inc(1);
            Ok(())
        })
    })?;
    progress.finish();

    let text = std::fs::read_to_string(&journal_path)
        .with_context(|| format!("reading {}", journal_path.display()))?;
    let journal = parse_journal(&text);
    let rows: Vec<&str> = range.clone().filter_map(|e| journal.rows.get(&e).map(String::as_str)).collect();
    if rows.len() as u64 != range.end - range.start {
        return Err(anyhow!(
            "{}: {} of {} episodes recorded",
            journal_path.display(),
            rows.len(),
            range.end - range.start
        ));
    }
    if args.keep > 0 {
        keep_worst(dir, &base, &spec, sweep_seed, &rows, args.keep)?;
    }
    if args.report {
        report::write_report(dir, &base, &rows)?;
    }
    let summary = finish_table(dir, &rows)?;
    std::fs::remove_file(&journal_path).with_context(|| format!("removing {}", journal_path.display()))?;
    crate::output::print_stdout(&format!(
        "{}: {} episodes, herded {:.1} % (95 % CI {:.1}–{:.1} %); wrote {}",
        base.name,
        summary.episodes,
        100.0 * summary.herded_rate,
        100.0 * summary.herded_rate_ci95[0],
        100.0 * summary.herded_rate_ci95[1],
        dir.display()
    ))
}
