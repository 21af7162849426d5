//! What `stringnet run --record …` and `--trajectory-format …` write, `resume` with the same
//! flags, and `sweep --keep` writing every output a run writes (issue 14).

mod common;

use common::{assert_input_error, stringnet, temp_dir};
use std::path::Path;

fn path_str(p: &Path) -> &str {
    p.to_str().expect("test paths are UTF-8")
}

fn run_ok(args: &[&str]) -> String {
    let out = stringnet(args);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("the run folder")
        .filter_map(Result::ok)
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn record_levels_write_what_they_promise() {
    let dir = temp_dir("outputs-levels");
    let full = dir.join("full");
    let stdout = run_ok(&["run", "twelve-vs-four", "--out", path_str(&full)]);
    assert!(stdout.contains("herded"), "{stdout}");
    assert_eq!(
        files_in(&full),
        ["events.json", "net.json", "replay.html", "snapshots.png", "summary.json", "trajectory.csv"]
    );
    let summary = dir.join("summary");
    let stdout = run_ok(&["run", "twelve-vs-four", "--record", "summary", "--out", path_str(&summary)]);
    assert!(stdout.contains("herded") && stdout.contains("wrote"), "{stdout}");
    assert_eq!(files_in(&summary), ["events.json", "net.json", "summary.json"]);
    let none = dir.join("none");
    run_ok(&["run", "twelve-vs-four", "--record", "none", "--out", path_str(&none)]);
    assert_eq!(files_in(&none), ["summary.json"]);
    // Less recording changes nothing in what is written.
    for f in ["events.json", "net.json"] {
        assert!(std::fs::read(full.join(f)).unwrap() == std::fs::read(summary.join(f)).unwrap(), "{f}");
    }
    let strip_wall = |p: &Path| -> String {
        std::fs::read_to_string(p).unwrap().lines().filter(|l| !l.contains("\"wall_time_s\"")).collect()
    };
    assert_eq!(strip_wall(&full.join("summary.json")), strip_wall(&none.join("summary.json")));
    assert_input_error(
        &["run", "twelve-vs-four", "--record", "most", "--out", path_str(&dir.join("x"))],
        "--record",
    );
    assert!(!dir.join("x").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn parquet_runs_hold_the_csv_table_and_replay_the_same_page() {
    let dir = temp_dir("outputs-parquet");
    let (csv, parquet) = (dir.join("csv"), dir.join("parquet"));
    run_ok(&["run", "twelve-vs-four", "--out", path_str(&csv)]);
    run_ok(&["run", "twelve-vs-four", "--trajectory-format", "parquet", "--out", path_str(&parquet)]);
    assert_eq!(
        files_in(&parquet),
        ["events.json", "net.json", "replay.html", "snapshots.png", "summary.json", "trajectory.parquet"]
    );
    let bytes = std::fs::read(parquet.join("trajectory.parquet")).unwrap();
    assert!(bytes.starts_with(b"PAR1") && bytes.ends_with(b"PAR1"));
    let csv_len = std::fs::metadata(csv.join("trajectory.csv")).unwrap().len();
    assert!((bytes.len() as u64) < csv_len, "parquet {} B vs csv {csv_len} B", bytes.len());
    for f in ["replay.html", "snapshots.png", "events.json", "net.json"] {
        assert!(
            std::fs::read(csv.join(f)).unwrap() == std::fs::read(parquet.join(f)).unwrap(),
            "{f} differs"
        );
    }
    // `stringnet replay` rebuilds the same page from either folder's files, so the run's page
    // built in memory is the page of its files.
    for d in [&csv, &parquet] {
        let page = dir.join(format!("{}.html", d.file_name().unwrap().to_string_lossy()));
        run_ok(&["replay", path_str(d), "--out", path_str(&page)]);
        assert!(std::fs::read(&page).unwrap() == std::fs::read(csv.join("replay.html")).unwrap());
    }
    // A second parquet run writes the same bytes.
    let again = dir.join("again");
    run_ok(&["run", "twelve-vs-four", "--trajectory-format", "parquet", "--out", path_str(&again)]);
    assert!(bytes == std::fs::read(again.join("trajectory.parquet")).unwrap());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn resume_takes_the_record_and_format_flags() {
    let dir = temp_dir("outputs-resume");
    let (full, cut) = (dir.join("full"), dir.join("cut"));
    run_ok(&["run", "twelve-vs-four", "--out", path_str(&full)]);
    run_ok(&["run", "twelve-vs-four", "--checkpoint-at", "100", "--out", path_str(&cut)]);
    let checkpoint = cut.join("checkpoint.json");
    let parquet = dir.join("parquet");
    run_ok(&["resume", path_str(&checkpoint), "--trajectory-format", "parquet", "--out", path_str(&parquet)]);
    assert!(parquet.join("trajectory.parquet").is_file() && !parquet.join("trajectory.csv").exists());
    assert!(
        std::fs::read(full.join("replay.html")).unwrap()
            == std::fs::read(parquet.join("replay.html")).unwrap()
    );
    let summary = dir.join("summary");
    run_ok(&["resume", path_str(&checkpoint), "--record", "summary", "--out", path_str(&summary)]);
    assert_eq!(files_in(&summary), ["events.json", "net.json", "summary.json"]);
    // A checkpoint of a `--record summary` run never sampled its first part: `full` is bad input.
    let cut_summary = dir.join("cut-summary");
    run_ok(&[
        "run",
        "twelve-vs-four",
        "--record",
        "summary",
        "--checkpoint-at",
        "100",
        "--out",
        path_str(&cut_summary),
    ]);
    let refused = dir.join("refused");
    assert_input_error(
        &[
            "resume",
            path_str(&cut_summary.join("checkpoint.json")),
            "--record",
            "full",
            "--out",
            path_str(&refused),
        ],
        "--record full",
    );
    assert!(!refused.exists());
    let resumed = dir.join("resumed-summary");
    run_ok(&["resume", path_str(&cut_summary.join("checkpoint.json")), "--out", path_str(&resumed)]);
    assert_eq!(files_in(&resumed), ["events.json", "net.json", "summary.json"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sweep_keep_writes_every_output_of_a_run() {
    let dir = temp_dir("outputs-keep");
    // A 6 s horizon times out: every episode is a worst one.
    let text = include_str!("../../../scenarios/default.toml")
        .replace("t_max_s = 600.0", "t_max_s = 6.0")
        .replace("name = \"default\"", "name = \"short\"");
    assert!(text.contains("t_max_s = 6.0"), "default.toml changed its t_max_s line");
    let scenario = dir.join("short.toml");
    std::fs::write(&scenario, text).unwrap();
    let out = dir.join("sweep");
    let o = stringnet(&[
        "sweep",
        path_str(&scenario),
        "--episodes",
        "2",
        "--seed",
        "3",
        "--keep",
        "1",
        "--out",
        path_str(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let kept: Vec<_> = std::fs::read_dir(out.join("worst")).unwrap().filter_map(Result::ok).collect();
    assert_eq!(kept.len(), 1);
    let episode = kept[0].path();
    assert_eq!(
        files_in(&episode),
        [
            "events.json",
            "net.json",
            "replay.html",
            "scenario.toml",
            "snapshots.png",
            "summary.json",
            "trajectory.csv"
        ]
    );
    // The kept episode's files are what `stringnet run` writes for its scenario.
    let rerun = dir.join("rerun");
    run_ok(&["run", path_str(&episode.join("scenario.toml")), "--out", path_str(&rerun)]);
    for f in ["trajectory.csv", "replay.html", "snapshots.png", "net.json", "events.json"] {
        assert!(
            std::fs::read(episode.join(f)).unwrap() == std::fs::read(rerun.join(f)).unwrap(),
            "{f} differs"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
