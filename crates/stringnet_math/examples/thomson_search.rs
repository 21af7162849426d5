//! Precompute the best Thomson configurations shipped in `data/thomson_best.txt`.
//!
//! For each `N` in `--from..=--to` whose stored configuration does not yet reach the published
//! best-known energy (`data/thomson_published.tsv`, relative 1e-9), run basin hopping from random
//! starts (seeds 0, 1, 2, …: an L-BFGS minimum from `solve(n, seed, LocalLbfgs)`, then up to
//! `--hops` hops) until the published energy is reached or `--seeds` restarts are used; the stored
//! configuration (if any) is also hopped from first. The file is rewritten after every `N`.
//!
//! ```text
//! nice -n 19 cargo run --release -p stringnet_math --example thomson_search -- \
//!     --from 2 --to 200 --hops 300 --seeds 40 --threads 2
//! ```
//! Output per `N` (stdout): `N found published rel_gap seeds hops seconds`.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::Mutex;
use std::time::Instant;

use stringnet_math::Vec3;
use stringnet_math::thomson::{ThomsonMethod, basin_hop_points, energy, solve};

type Store = BTreeMap<usize, Vec<Vec3>>;

struct Args {
    from: usize,
    to: usize,
    hops: usize,
    seeds: u64,
    first_seed: u64,
    threads: usize,
    data: String,
    published: String,
}

fn parse_args() -> anyhow_free::Result<Args> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/data");
    let mut a = Args {
        from: 2,
        to: 200,
        hops: 300,
        seeds: 40,
        first_seed: 0,
        threads: 2,
        data: format!("{dir}/thomson_best.txt"),
        published: format!("{dir}/thomson_published.tsv"),
    };
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let mut it = argv.iter();
    while let Some(flag) = it.next() {
        let value = it.next().ok_or_else(|| format!("{flag} needs a value"))?;
        let num = || value.parse::<u64>().map_err(|e| format!("{flag} {value}: {e}"));
        match flag.as_str() {
            "--from" => a.from = num()? as usize,
            "--to" => a.to = num()? as usize,
            "--hops" => a.hops = num()? as usize,
            "--seeds" => a.seeds = num()?,
            "--first-seed" => a.first_seed = num()?,
            "--threads" => a.threads = num()?.max(1) as usize,
            "--data" => a.data = value.clone(),
            "--published" => a.published = value.clone(),
            _ => return Err(format!("unknown flag {flag}")),
        }
    }
    Ok(a)
}

/// Minimal error alias: this example has no error-crate dependency.
mod anyhow_free {
    pub type Result<T> = std::result::Result<T, String>;
}

fn read_published(path: &str) -> anyhow_free::Result<BTreeMap<usize, f64>> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let mut map = BTreeMap::new();
    for line in text.lines().skip(1) {
        let mut c = line.split_whitespace();
        if let (Some(n), Some(e)) = (c.next(), c.next()) {
            let n: usize = n.parse().map_err(|e| format!("{line}: {e}"))?;
            let e: f64 = e.parse().map_err(|e| format!("{line}: {e}"))?;
            map.insert(n, e);
        }
    }
    Ok(map)
}

fn read_store(path: &str) -> anyhow_free::Result<Store> {
    let Ok(text) = std::fs::read_to_string(path) else { return Ok(Store::new()) };
    let mut store = Store::new();
    let mut lines = text.lines();
    while let Some(header) = lines.next() {
        let n: usize = header
            .split_whitespace()
            .next()
            .ok_or("empty header")?
            .parse()
            .map_err(|e| format!("{header}: {e}"))?;
        let mut pts = Vec::with_capacity(n);
        for line in lines.by_ref().take(n) {
            let c: Vec<f64> = line
                .split_whitespace()
                .map(|t| t.parse::<f64>().map_err(|e| format!("{line}: {e}")))
                .collect::<Result<_, _>>()?;
            if c.len() != 3 {
                return Err(format!("bad point line {line}"));
            }
            pts.push(Vec3::new(c[0], c[1], c[2]).normalize());
        }
        store.insert(n, pts);
    }
    Ok(store)
}

fn write_store(path: &str, store: &Store) -> anyhow_free::Result<()> {
    let mut out = String::new();
    for (n, pts) in store {
        let _ = writeln!(out, "{n} {:.12}", energy(pts));
        for p in pts {
            let _ = writeln!(out, "{:.16e} {:.16e} {:.16e}", p.x, p.y, p.z);
        }
    }
    let tmp = format!("{path}.tmp");
    std::fs::write(&tmp, out).map_err(|e| format!("{tmp}: {e}"))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{path}: {e}"))
}

/// The energy to stop at: the published value plus its rounding (9 decimals) and 1e-10 relative.
fn target(published: f64) -> f64 {
    published + 6e-10 + 1e-10 * published
}

fn reaches(e: f64, published: f64) -> bool {
    (e - published).abs() <= 1e-9 * published || e <= published
}

fn search(n: usize, published: f64, stored: Option<Vec<Vec3>>, a: &Args) -> (Vec<Vec3>, String) {
    let t0 = Instant::now();
    let stop = target(published);
    let mut best: Option<(f64, Vec<Vec3>)> = None;
    let mut hops_total = 0usize;
    let mut seeds_used = 0u64;
    let consider = |pts: Vec<Vec3>, best: &mut Option<(f64, Vec<Vec3>)>| {
        let e = energy(&pts);
        if best.as_ref().is_none_or(|(b, _)| e < *b) {
            *best = Some((e, pts));
        }
    };
    if let Some(pts) = stored
        && let Ok(s) = basin_hop_points(&pts, a.hops, a.first_seed ^ 0x5eed, stop)
    {
        hops_total += s.local_minimisations - 1;
        consider(s.points, &mut best);
    }
    for seed in a.first_seed..a.first_seed + a.seeds {
        if best.as_ref().is_some_and(|(b, _)| *b <= stop) {
            break;
        }
        seeds_used += 1;
        let Ok(start) = solve(n, seed, &ThomsonMethod::LocalLbfgs) else { break };
        let Ok(s) = basin_hop_points(&start.points, a.hops, seed, stop) else { break };
        hops_total += s.local_minimisations - 1;
        consider(s.points, &mut best);
    }
    let (e, pts) = best.unwrap_or_default();
    let line = format!(
        "{n} {e:.9} {published:.9} {:+.2e} {} seeds={seeds_used} hops={hops_total} {:.1}s",
        (e - published) / published,
        if reaches(e, published) { "ok" } else { "MISS" },
        t0.elapsed().as_secs_f64()
    );
    (pts, line)
}

fn main() {
    let a = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("thomson_search: {e}");
            std::process::exit(2);
        }
    };
    let (published, store) = match (read_published(&a.published), read_store(&a.data)) {
        (Ok(p), Ok(s)) => (p, s),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("thomson_search: {e}");
            std::process::exit(2);
        }
    };
    let todo: Vec<usize> = (a.from..=a.to)
        .filter(|n| published.contains_key(n))
        .filter(|n| store.get(n).is_none_or(|p| !reaches(energy(p), published[n])))
        .collect();
    println!("# {} N to search", todo.len());
    let queue = Mutex::new(todo.into_iter());
    let store = Mutex::new(store);
    std::thread::scope(|scope| {
        for _ in 0..a.threads {
            scope.spawn(|| {
                loop {
                    let next = queue.lock().map(|mut q| q.next()).unwrap_or(None);
                    let Some(n) = next else { break };
                    let stored = store.lock().ok().and_then(|s| s.get(&n).cloned());
                    let (pts, line) = search(n, published[&n], stored, &a);
                    println!("{line}");
                    if let Ok(mut s) = store.lock() {
                        let better = s.get(&n).is_none_or(|old| energy(&pts) < energy(old));
                        if better && pts.len() == n {
                            s.insert(n, pts);
                            if let Err(e) = write_store(&a.data, &s) {
                                eprintln!("thomson_search: {e}");
                            }
                        }
                    }
                }
            });
        }
    });
}
