//! A sweep directory: `sweep.json` (what the sweep is: the manifest that `--resume` and `merge`
//! check), `scenario.toml` and `sweep.toml` (its inputs), `journal.tsv` while it runs, then
//! `results.csv` and `summary.json`, and `worst/` with `--keep`.

use crate::InputError;
use crate::output::{Staged, write_atomic};
use crate::run_writer::{FinishedRun, OutputOptions, write_run_files};
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;
use stringnet_sim::mission::Mission;
use stringnet_sim::scenario::ScenarioConfig;
use stringnet_sim::sweep::episode::{EpisodeOutcome, episode_scenario};
use stringnet_sim::sweep::table::{HEADER, column, fnv1a64, split_csv};
use stringnet_sim::sweep::{Shard, Summary, SweepSpec, summarise};

/// The journal of finished rows while a sweep runs.
pub const JOURNAL: &str = "journal.tsv";
/// The manifest's file name.
pub const MANIFEST: &str = "sweep.json";
/// The format tag, bumped whenever `results.csv`'s columns change, so that `--resume` never appends
/// rows of one layout to another (2: `attackers_out_of_sight`; 3: `attackers_untaken`).
const FORMAT: &str = "stringnet-sweep-3";

/// What a sweep directory holds: equal manifests (but for the shard) mean the same sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Format tag.
    pub format: String,
    /// The scenario's name.
    pub scenario: String,
    /// FNV-1a 64 of `scenario.toml` (the resolved base scenario), hex.
    pub scenario_fnv: String,
    /// FNV-1a 64 of `sweep.toml` (the sweep file's text), hex.
    pub sweep_fnv: String,
    /// The sweep seed.
    pub sweep_seed: u64,
    /// Episodes of the whole sweep.
    pub episodes: u64,
    /// This directory's shard K.
    pub shard_index: u64,
    /// Shards M.
    pub shard_count: u64,
}

fn scenario_toml(base: &ScenarioConfig) -> Result<String> {
    toml::to_string(base).context("writing the scenario as TOML")
}

impl Manifest {
    /// The manifest of a sweep.
    pub fn new(
        base: &ScenarioConfig,
        sweep_text: &str,
        sweep_seed: u64,
        episodes: u64,
        shard: Shard,
    ) -> Result<Self> {
        Ok(Self {
            format: FORMAT.to_owned(),
            scenario: base.name.clone(),
            scenario_fnv: format!("{:016x}", fnv1a64(&scenario_toml(base)?)),
            sweep_fnv: format!("{:016x}", fnv1a64(sweep_text)),
            sweep_seed,
            episodes,
            shard_index: shard.index,
            shard_count: shard.count,
        })
    }

    /// The shard of this directory.
    pub fn shard(&self) -> Shard {
        Shard { index: self.shard_index, count: self.shard_count }
    }

    /// Writes the inputs and then the manifest into `dir` (created).
    pub fn write(&self, dir: &Path, base: &ScenarioConfig, sweep_text: &str) -> Result<()> {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        write_atomic(&dir.join("scenario.toml"), scenario_toml(base)?.as_bytes())?;
        write_atomic(&dir.join("sweep.toml"), sweep_text.as_bytes())?;
        self.write_manifest_only(dir)
    }

    /// Writes `sweep.json` alone.
    pub fn write_manifest_only(&self, dir: &Path) -> Result<()> {
        let mut json = serde_json::to_string_pretty(self).context("serialising the manifest")?;
        json.push('\n');
        write_atomic(&dir.join(MANIFEST), json.as_bytes())
    }

    /// Fails naming the first field where `self` (found in `dir`) and `asked` differ,
    /// the shard included.
    pub fn check_same(&self, asked: &Manifest, dir: &Path) -> Result<(), InputError> {
        self.differs(asked, true).map_or(Ok(()), |(field, found, given)| {
            Err(InputError(format!(
                "{}: {field} = {found}, but this command gives {given} (resume with the same scenario, sweep file, seed, episodes and shard)",
                dir.join(MANIFEST).display()
            )))
        })
    }

    /// The first field that differs: (name, self's value, other's value).
    pub fn differs(&self, other: &Manifest, with_shard: bool) -> Option<(&'static str, String, String)> {
        let fields: [(&'static str, String, String); 8] = [
            ("format", self.format.clone(), other.format.clone()),
            ("scenario", self.scenario.clone(), other.scenario.clone()),
            ("scenario_fnv", self.scenario_fnv.clone(), other.scenario_fnv.clone()),
            ("sweep_fnv", self.sweep_fnv.clone(), other.sweep_fnv.clone()),
            ("sweep_seed", self.sweep_seed.to_string(), other.sweep_seed.to_string()),
            ("episodes", self.episodes.to_string(), other.episodes.to_string()),
            ("shard_index", self.shard_index.to_string(), other.shard_index.to_string()),
            ("shard_count", self.shard_count.to_string(), other.shard_count.to_string()),
        ];
        let n = if with_shard { 8 } else { 6 };
        fields.into_iter().take(n).find(|(_, a, b)| a != b)
    }
}

/// The manifest in `dir`, if it holds one; a malformed one is bad input.
pub fn read_manifest(dir: &Path) -> Result<Option<Manifest>> {
    let path = dir.join(MANIFEST);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
    };
    let m: Manifest = serde_json::from_str(&text)
        .map_err(|e| InputError(format!("{}: not a sweep manifest: {e}", path.display())))?;
    if !(1..=m.shard_count).contains(&m.shard_index) {
        return Err(InputError(format!(
            "{}: shard_index = {}: must be in 1..=shard_count = {}",
            path.display(),
            m.shard_index,
            m.shard_count
        ))
        .into());
    }
    Ok(Some(m))
}

/// Writes `summary.json`, then `results.csv` (the mark of a finished sweep), both atomically.
pub fn finish_table(dir: &Path, rows: &[&str]) -> Result<Summary> {
    let summary = summarise(rows.iter().copied());
    let mut json = serde_json::to_string_pretty(&summary).context("serialising the summary")?;
    json.push('\n');
    write_atomic(&dir.join("summary.json"), json.as_bytes())?;
    let mut csv = String::with_capacity(rows.iter().map(|r| r.len() + 1).sum::<usize>() + HEADER.len() + 1);
    csv.push_str(HEADER);
    csv.push('\n');
    for r in rows {
        csv.push_str(r);
        csv.push('\n');
    }
    write_atomic(&dir.join("results.csv"), csv.as_bytes())?;
    Ok(summary)
}

/// Reruns the `keep` worst episodes (worst outcome first, then the closest approach to `P`) with
/// full outputs into `DIR/worst/episode-NNNNNN/`: every file `stringnet run` writes (the same
/// writer, replay included) and its `scenario.toml`.
pub fn keep_worst(
    dir: &Path,
    base: &ScenarioConfig,
    spec: &SweepSpec,
    sweep_seed: u64,
    rows: &[&str],
    keep: usize,
) -> Result<()> {
    let (outcome_col, closest_col) =
        (column("outcome").unwrap_or(2), column("min_attacker_gap_to_p_m").unwrap_or(0));
    let mut ranked: Vec<(u8, f64, u64)> = rows
        .iter()
        .filter_map(|r| {
            let f = split_csv(r);
            let episode = f.first()?.parse::<u64>().ok()?;
            let severity = EpisodeOutcome::from_name(f.get(outcome_col)?)?.severity();
            let closest = f.get(closest_col).and_then(|c| c.parse::<f64>().ok()).unwrap_or(f64::INFINITY);
            (severity > 0).then_some((severity, closest, episode))
        })
        .collect();
    ranked.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
    for &(_, _, episode) in ranked.iter().take(keep) {
        let (scenario, _) = episode_scenario(base, spec, sweep_seed, episode)
            .map_err(|e| anyhow::anyhow!("episode {episode}: {e}"))?;
        let toml_text = scenario_toml(&scenario.config)?;
        let started = Instant::now();
        let mut mission = Mission::new(scenario)
            .map_err(|e| anyhow::anyhow!("episode {episode}: cannot be set up: {e}"))?;
        let options = OutputOptions::FULL_CSV;
        let mut recorder = options.recorder(&mission);
        let mut snapshots = options.snapshots(&mission);
        let outcome = mission.run(|m, report| {
            recorder.observe(m, report);
            if let Some(s) = snapshots.as_mut() {
                s.observe(m, report);
            }
        });
        let wall_time_s = started.elapsed().as_secs_f64();
        let mut staged = Staged::new(&dir.join("worst").join(format!("episode-{episode:06}")))?;
        staged.write("scenario.toml", toml_text.as_bytes())?;
        let run =
            FinishedRun { mission: &mission, outcome, wall_time_s, recorder, snapshots: snapshots.as_ref() };
        write_run_files(&mut staged, run, options)?;
        staged.commit()?;
    }
    Ok(())
}
