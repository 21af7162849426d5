//! `results.csv`, its journal, shards and `summary.json`'s statistics.
//!
//! Rows are CSV with a fixed header ([`HEADER`]); numbers use Rust's shortest round-trip format,
//! so the same episode writes the same bytes. While a sweep runs, each finished row is appended
//! to a journal as one line `row<TAB>checksum` ([`journal_line`]); a line without its newline or
//! with a wrong checksum is a torn write and is redone ([`parse_journal`]). A list (the lost
//! defenders and their times) is one field with `;` between items, so no field needs quotes.

use super::episode::{EpisodeOutcome, EpisodeRow};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The columns of `results.csv`. Only `wall_time_s` contains `wall`: it is the one column that
/// differs between two sweeps of the same inputs.
pub const HEADER: &str = "episode,seed,outcome,direction_theta_deg,direction_phi_deg,start_distance_m,\
distance_scale,spread_scale,defender_jitter_m,n_defenders,attacker_model,attacker_model_index,noise_position_std_m,\
noise_velocity_std_mps,faults,fault_defenders,fault_times_s,t_seeking_s,t_enclosing_s,t_closed_s,t_herding_s,t_end_s,steps,\
attackers_enclosed,attackers_herded,attackers_breached,attackers_free,attackers_out_of_sight,attackers_untaken,min_attacker_gap_to_p_m,\
max_attached_edge_m,net_contacts,edge_violations,warnings,gathering_infeasible,error,wall_time_s";

/// Index of a column of [`HEADER`].
pub fn column(name: &str) -> Option<usize> {
    HEADER.split(',').position(|c| c == name)
}

fn opt<T: std::fmt::Display>(v: Option<T>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// Items joined by `;` (one CSV field; empty for none).
fn list<T: std::fmt::Display>(items: impl Iterator<Item = T>) -> String {
    items.map(|x| x.to_string()).collect::<Vec<_>>().join(";")
}

/// A field quoted when it holds a comma or a quote; control characters become spaces.
fn quoted(text: &str) -> String {
    let clean: String = text.chars().map(|c| if c.is_control() { ' ' } else { c }).collect();
    if clean.contains([',', '"']) { format!("\"{}\"", clean.replace('"', "\"\"")) } else { clean }
}

/// The row as a `results.csv` line (no newline).
pub fn csv_row(row: &EpisodeRow) -> String {
    let mut s = format!("{},{},{}", row.episode, row.seed, row.outcome.as_str());
    let i = row.inputs.as_ref();
    let fields = [
        opt(i.map(|i| i.direction_theta_deg)),
        opt(i.map(|i| i.direction_phi_deg)),
        opt(i.map(|i| i.start_distance_m)),
        opt(i.map(|i| i.distance_scale)),
        opt(i.map(|i| i.spread_scale)),
        opt(i.map(|i| i.defender_jitter_m)),
        opt(i.map(|i| i.n_defenders)),
        opt(i.map(|i| i.attacker_model.clone())),
        opt(i.and_then(|i| i.attacker_model_index)),
        opt(i.map(|i| i.noise_position_std_m)),
        opt(i.map(|i| i.noise_velocity_std_mps)),
        opt(i.map(|i| i.faults.len())),
        opt(i.map(|i| list(i.faults.iter().map(|f| f.defender)))),
        opt(i.map(|i| list(i.faults.iter().map(|f| f.at_s)))),
    ];
    let r = row.results.as_ref();
    let t = r.map(|r| &r.phase_times);
    let results = [
        opt(t.and_then(|t| t.seeking)),
        opt(t.and_then(|t| t.enclosing)),
        opt(t.and_then(|t| t.closed)),
        opt(t.and_then(|t| t.herding)),
        opt(t.and_then(|t| t.done)),
        opt(r.map(|r| r.steps)),
        opt(r.map(|r| r.attackers_enclosed)),
        opt(r.map(|r| r.attackers_herded)),
        opt(r.map(|r| r.attackers_breached)),
        opt(r.map(|r| r.attackers_free)),
        opt(r.map(|r| r.attackers_out_of_sight)),
        opt(r.map(|r| r.attackers_untaken)),
        opt(r.map(|r| r.min_attacker_gap_to_p_m)),
        opt(r.map(|r| r.max_attached_edge_m)),
        opt(r.map(|r| r.net_contacts)),
        opt(r.map(|r| r.edge_violations)),
        opt(r.map(|r| r.warnings)),
        opt(r.map(|r| u8::from(r.gathering_infeasible))),
    ];
    for f in fields.iter().chain(&results) {
        s.push(',');
        s.push_str(&quoted(f));
    }
    // Writing into a String cannot fail.
    let _ = write!(s, ",{},{}", quoted(&row.error), row.wall_time_s);
    s
}

/// Splits a CSV line into fields (double quotes escape commas; `""` is a quote).
pub fn split_csv(line: &str) -> Vec<String> {
    let mut fields = vec![String::new()];
    let mut in_quotes = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        let field = fields.last_mut().map(|f| f as &mut String);
        let Some(field) = field else { break };
        match (c, in_quotes) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => in_quotes = !in_quotes,
            (',', false) => fields.push(String::new()),
            _ => field.push(c),
        }
    }
    fields
}

/// FNV-1a 64 of `text`, the journal's per-line checksum.
pub fn fnv1a64(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// A journal line: the CSV row, a tab, its checksum in hex, a newline.
pub fn journal_line(csv: &str) -> String {
    format!("{csv}\t{:016x}\n", fnv1a64(csv))
}

/// What a journal holds: the intact rows by episode, and the byte length of its intact prefix
/// (everything after it is a torn write to truncate before appending).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Journal {
    /// CSV rows by episode (the first of duplicates is kept).
    pub rows: BTreeMap<u64, String>,
    /// Length [bytes] of the prefix made of intact lines.
    pub intact_len: usize,
}

/// Reads a journal; a line that does not end in a newline or fails its checksum ends the intact
/// prefix (only the last line can be torn by a killed process).
pub fn parse_journal(text: &str) -> Journal {
    let mut journal = Journal::default();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let Some(body) = line.strip_suffix('\n') else { break };
        let Some((csv, sum)) = body.rsplit_once('\t') else { break };
        if u64::from_str_radix(sum, 16).ok() != Some(fnv1a64(csv)) {
            break;
        }
        let Some(episode) = csv.split(',').next().and_then(|e| e.parse::<u64>().ok()) else { break };
        journal.rows.entry(episode).or_insert_with(|| csv.to_owned());
        offset += line.len();
    }
    journal.intact_len = offset;
    journal
}

/// A shard `K/M` (K = 1..=M): the contiguous block of episodes
/// `[⌊N(K−1)/M⌋, ⌊NK/M⌋)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Shard {
    /// K, 1-based.
    pub index: u64,
    /// M.
    pub count: u64,
}

impl Shard {
    /// The whole sweep.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Parses `K/M` with `1 ≤ K ≤ M`.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let parsed = text
            .split_once('/')
            .and_then(|(k, m)| Some((k.trim().parse::<u64>().ok()?, m.trim().parse::<u64>().ok()?)));
        match parsed {
            Some((index, count)) if index >= 1 && index <= count => Ok(Shard { index, count }),
            _ => Err(format!("{text}: must be K/M with 1 <= K <= M")),
        }
    }

    /// The shard's episodes of a sweep of `episodes`.
    pub fn episodes(self, episodes: u64) -> std::ops::Range<u64> {
        let at = |k: u64| ((u128::from(episodes) * u128::from(k)) / u128::from(self.count)) as u64;
        at(self.index - 1)..at(self.index)
    }
}

/// Quantiles of the time to herd [s] (linear interpolation between order statistics).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Quantiles {
    /// 10 %.
    pub p10: f64,
    /// 25 %.
    pub p25: f64,
    /// Median.
    pub p50: f64,
    /// 75 %.
    pub p75: f64,
    /// 90 %.
    pub p90: f64,
    /// Largest.
    pub max: f64,
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Episodes in the table.
    pub episodes: u64,
    /// Episodes herded.
    pub herded: u64,
    /// herded / episodes (0 for an empty table).
    pub herded_rate: f64,
    /// Wilson score interval at 95 % `[low, high]`.
    pub herded_rate_ci95: [f64; 2],
    /// Episodes per outcome name (sorted).
    pub outcomes: BTreeMap<String, u64>,
    /// Quantiles of the herded episodes' end time [s]; `null` when none was herded.
    pub time_to_herd_s: Option<Quantiles>,
}

/// The Wilson score interval of `k` successes in `n` trials at z = 1.96 (95 %).
///
/// ```
/// use stringnet_sim::sweep::table::wilson_ci95;
/// let [lo, hi] = wilson_ci95(50, 100);
/// assert!((lo - 0.4038).abs() < 1e-4 && (hi - 0.5962).abs() < 1e-4);
/// assert_eq!(wilson_ci95(0, 0), [0.0, 1.0]);
/// assert_eq!(wilson_ci95(0, 1000)[0], 0.0);
/// assert_eq!(wilson_ci95(1000, 1000)[1], 1.0);
/// ```
pub fn wilson_ci95(k: u64, n: u64) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let z = 1.959_963_984_540_054_f64;
    let (n, p) = (n as f64, k as f64 / n as f64);
    let denom = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denom;
    let half = z / denom * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    // At k = 0 (k = n) the exact bound is 0 (1); the formula leaves round-off there.
    let low = if k == 0 { 0.0 } else { (centre - half).max(0.0) };
    let high = if k as f64 == n { 1.0 } else { (centre + half).min(1.0) };
    [low, high]
}

/// The `q` quantile of sorted values (linear interpolation, `q` in [0, 1]).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let pos = q * (sorted.len() - 1) as f64;
    let (i, frac) = (pos.floor() as usize, pos.fract());
    let next = sorted.get(i + 1).copied().unwrap_or(sorted[i]);
    sorted[i] + frac * (next - sorted[i])
}

/// The summary of `results.csv` rows (in any order).
pub fn summarise<'a>(rows: impl IntoIterator<Item = &'a str>) -> Summary {
    let (outcome_col, end_col) = (column("outcome").unwrap_or(2), column("t_end_s").unwrap_or(21));
    let herded_name = EpisodeOutcome::Mission(crate::mission::Outcome::Herded).as_str();
    let mut outcomes = BTreeMap::new();
    let mut times = Vec::new();
    let mut episodes = 0;
    for row in rows {
        let f = split_csv(row);
        let outcome = f.get(outcome_col).cloned().unwrap_or_default();
        if let Some(t) = f.get(end_col).and_then(|t| t.parse::<f64>().ok()).filter(|_| outcome == herded_name)
        {
            times.push(t);
        }
        *outcomes.entry(outcome).or_insert(0) += 1;
        episodes += 1;
    }
    times.sort_by(f64::total_cmp);
    let herded = outcomes.get(herded_name).copied().unwrap_or(0);
    Summary {
        episodes,
        herded,
        herded_rate: if episodes == 0 { 0.0 } else { herded as f64 / episodes as f64 },
        herded_rate_ci95: wilson_ci95(herded, episodes),
        outcomes,
        time_to_herd_s: (!times.is_empty()).then(|| Quantiles {
            p10: quantile(&times, 0.1),
            p25: quantile(&times, 0.25),
            p50: quantile(&times, 0.5),
            p75: quantile(&times, 0.75),
            p90: quantile(&times, 0.9),
            max: times[times.len() - 1],
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_episodes_in_order() {
        for n in [0, 1, 7, 12, 1000] {
            for m in 1..=5 {
                let mut next = 0;
                for k in 1..=m {
                    let r = Shard { index: k, count: m }.episodes(n);
                    assert_eq!(r.start, next);
                    next = r.end;
                }
                assert_eq!(next, n);
            }
        }
        assert_eq!(Shard::parse("2/4"), Ok(Shard { index: 2, count: 4 }));
        assert!(Shard::parse("0/4").is_err() && Shard::parse("5/4").is_err() && Shard::parse("x").is_err());
    }

    #[test]
    fn a_torn_last_line_ends_the_intact_prefix() {
        let a = journal_line("0,11,herded");
        let b = journal_line("1,12,\"a, b\"");
        let whole = format!("{a}{b}");
        let j = parse_journal(&whole);
        assert_eq!(j.rows.len(), 2);
        assert_eq!(j.intact_len, whole.len());
        for cut in 0..b.len() {
            let torn = format!("{a}{}", &b[..cut]);
            let j = parse_journal(&torn);
            assert_eq!(j.rows.keys().copied().collect::<Vec<_>>(), vec![0], "cut {cut}");
            assert_eq!(j.intact_len, a.len());
        }
        let corrupt = whole.replace("12,", "13,");
        assert_eq!(parse_journal(&corrupt).rows.len(), 1);
    }

    #[test]
    fn csv_quoting_round_trips() {
        let f = split_csv(&format!("1,{},x", quoted("a \"b\", c")));
        assert_eq!(f, vec!["1", "a \"b\", c", "x"]);
    }

    #[test]
    fn summary_counts_outcomes_and_herd_time_quantiles() {
        let end = column("t_end_s").unwrap_or_else(|| panic!("no t_end_s"));
        assert_eq!(end, 21, "the fallback index in summarise");
        let herded = |t: &str| format!("0,1,herded{}{t}", ",".repeat(end - 2));
        let rows = [herded("100"), "1,1,timeout".to_owned(), herded("200")];
        let s = summarise(rows.iter().map(String::as_str));
        assert_eq!((s.episodes, s.herded), (3, 2));
        assert_eq!(s.outcomes.get("timeout"), Some(&1));
        let q = s.time_to_herd_s.unwrap_or_else(|| panic!("no quantiles"));
        assert_eq!((q.p50, q.p10, q.max), (150.0, 110.0, 200.0));
        let [lo, hi] = s.herded_rate_ci95;
        assert!(lo < 2.0 / 3.0 && 2.0 / 3.0 < hi);
    }
}
