//! `stringnet merge DIR… --out DIR [--report]`: joins the finished shards of one sweep into the
//! table an unsharded sweep writes (`results.csv`, `summary.json`, `sweep.json`, `scenario.toml`,
//! `sweep.toml`). The shards must be of the same sweep (manifests equal but for the shard),
//! complete (each has its `results.csv` holding exactly its episodes, in this binary's columns)
//! and disjoint, and together cover every shard 1..M.

use crate::InputError;
use crate::commands::sweep::outputs::{Manifest, finish_table, read_manifest};
use crate::commands::sweep::report::write_report;
use anyhow::{Context, Result};
use std::collections::BTreeMap;
use std::path::PathBuf;
use stringnet_sim::scenario::ScenarioConfig;
use stringnet_sim::sweep::Shard;
use stringnet_sim::sweep::table::HEADER;

/// Arguments of `stringnet merge`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The shards' output directories.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// Output directory of the merged sweep.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write the success map of the merged table.
    #[arg(long)]
    pub report: bool,
}

/// Checks the shards and writes the merged sweep.
pub fn run(args: &Args) -> Result<()> {
    crate::output::refuse_unusable_out(&args.out)?;
    let mut first: Option<(PathBuf, Manifest)> = None;
    let mut by_shard: BTreeMap<u64, PathBuf> = BTreeMap::new();
    let mut rows: BTreeMap<u64, String> = BTreeMap::new();
    for dir in &args.shards {
        let m = read_manifest(dir)?
            .ok_or_else(|| InputError(format!("{}: not a sweep directory (no sweep.json)", dir.display())))?;
        if let Some((first_dir, f)) = &first {
            if let Some((field, a, b)) = f.differs(&m, false) {
                return Err(InputError(format!(
                    "{}: sweep.json {field} = {b}, but {} has {a}: not shards of the same sweep",
                    dir.display(),
                    first_dir.display()
                ))
                .into());
            }
            if m.shard_count != f.shard_count {
                return Err(InputError(format!(
                    "{}: sweep.json shard_count = {}, but {} has {}",
                    dir.display(),
                    m.shard_count,
                    first_dir.display(),
                    f.shard_count
                ))
                .into());
            }
        }
        if let Some(other) = by_shard.insert(m.shard_index, dir.clone()) {
            return Err(InputError(format!(
                "{}: shard {}/{} overlaps {} (the same shard twice)",
                dir.display(),
                m.shard_index,
                m.shard_count,
                other.display()
            ))
            .into());
        }
        let results = dir.join("results.csv");
        let text = std::fs::read_to_string(&results).map_err(|_| {
            InputError(format!(
                "{}: shard {}/{} is incomplete (no results.csv; finish it with --resume)",
                dir.display(),
                m.shard_index,
                m.shard_count
            ))
        })?;
        if text.lines().next() != Some(HEADER) {
            return Err(InputError(format!(
                "{}: its columns are not this binary's (format {}; run the shard again with this binary)",
                results.display(),
                m.format
            ))
            .into());
        }
        let expected = m.shard().episodes(m.episodes);
        let mut count = 0;
        for line in text.lines().skip(1) {
            let episode = line.split(',').next().and_then(|e| e.parse::<u64>().ok());
            match episode {
                Some(e) if expected.contains(&e) && !rows.contains_key(&e) => {
                    rows.insert(e, line.to_owned());
                    count += 1;
                }
                _ => {
                    return Err(InputError(format!(
                        "{}: row {line:.40}… is not an episode of shard {}/{} ({}..{}) or repeats one",
                        results.display(),
                        m.shard_index,
                        m.shard_count,
                        expected.start,
                        expected.end
                    ))
                    .into());
                }
            }
        }
        if count != expected.end - expected.start {
            return Err(InputError(format!(
                "{}: shard {}/{} holds {count} of its {} episodes",
                results.display(),
                m.shard_index,
                m.shard_count,
                expected.end - expected.start
            ))
            .into());
        }
        if first.is_none() {
            first = Some((dir.clone(), m));
        }
    }
    let Some((first_dir, manifest)) = first else {
        return Err(InputError("merge: give at least one shard directory".into()).into());
    };
    if let Some(missing) = (1..=manifest.shard_count).find(|k| !by_shard.contains_key(k)) {
        return Err(InputError(format!(
            "merge: shard {missing}/{} is missing (the sweep is incomplete)",
            manifest.shard_count
        ))
        .into());
    }

    let out = &args.out;
    if read_manifest(out)?.is_some() || out.join("results.csv").exists() {
        return Err(InputError(format!("--out {}: already holds a sweep", out.display())).into());
    }
    let read = |name: &str| {
        let p = first_dir.join(name);
        std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))
    };
    let scenario_text = read("scenario.toml")?;
    let sweep_text = read("sweep.toml")?;
    let base: ScenarioConfig = toml::from_str(&scenario_text)
        .map_err(|e| InputError(format!("{}: {}", first_dir.join("scenario.toml").display(), e.message())))?;
    let whole = Manifest { shard_index: Shard::WHOLE.index, shard_count: Shard::WHOLE.count, ..manifest };
    whole.write(out, &base, &sweep_text)?;
    let rows: Vec<&str> = rows.values().map(String::as_str).collect();
    if args.report {
        write_report(out, &base, &rows)?;
    }
    let summary = finish_table(out, &rows)?;
    crate::output::print_stdout(&format!(
        "merged {} shards: {} episodes, herded {:.1} % (95 % CI {:.1}–{:.1} %); wrote {}",
        by_shard.len(),
        summary.episodes,
        100.0 * summary.herded_rate,
        100.0 * summary.herded_rate_ci95[0],
        100.0 * summary.herded_rate_ci95[1],
        out.display()
    ))
}
