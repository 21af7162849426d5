//! `stringnet sweep` and `stringnet merge` end to end on a short scenario (t_max = 6 s): shards
//! merged equal the unsharded table, thread counts do not change results, resume after a torn
//! write or a killed process neither loses nor repeats an episode, merge rejects incomplete and
//! overlapping shards and shards of another binary's columns, and a bad sweep file is exit 2
//! naming the field.

mod common;

use common::{assert_input_error, stringnet, temp_dir};
use std::path::{Path, PathBuf};
use stringnet_sim::sweep::table::journal_line;

const EPISODES: &str = "12";

/// The default scenario cut to `t_max_s` (every episode times out quickly).
fn short_scenario(dir: &Path, t_max_s: f64) -> String {
    let text = include_str!("../../../scenarios/default.toml")
        .replace("t_max_s = 600.0", &format!("t_max_s = {t_max_s:?}"))
        .replace("name = \"default\"", "name = \"short\"");
    assert!(text.contains(&format!("t_max_s = {t_max_s:?}")), "default.toml changed its t_max_s line");
    let path = dir.join("short.toml");
    std::fs::write(&path, text).expect("test setup");
    path.to_str().expect("test setup").to_owned()
}

fn sweep(scenario: &str, out: &Path, extra: &[&str]) {
    let mut args = vec![
        "sweep",
        scenario,
        "--episodes",
        EPISODES,
        "--seed",
        "5",
        "--out",
        out.to_str().expect("test setup"),
    ];
    args.extend_from_slice(extra);
    let o = stringnet(&args);
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
}

/// `results.csv` without its wall-time columns.
fn table_without_wall(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("results.csv")).expect("test setup");
    let header: Vec<&str> = text.lines().next().expect("test setup").split(',').collect();
    let wall: Vec<usize> =
        header.iter().enumerate().filter(|(_, c)| c.contains("wall")).map(|(i, _)| i).collect();
    assert_eq!(wall, vec![header.len() - 1], "the wall time is the last column and the only one");
    text.lines().map(|l| l.rsplit_once(',').expect("test setup").0.to_owned() + "\n").collect()
}

fn assert_same_sweep(a: &Path, b: &Path) {
    assert_eq!(table_without_wall(a), table_without_wall(b), "{} vs {}", a.display(), b.display());
    for f in ["summary.json", "sweep.json", "scenario.toml", "sweep.toml"] {
        assert_eq!(
            std::fs::read(a.join(f)).expect("test setup"),
            std::fs::read(b.join(f)).expect("test setup"),
            "{f} differs"
        );
    }
}

fn path_str(p: &Path) -> &str {
    p.to_str().expect("test setup")
}

#[test]
fn shards_merged_equal_the_unsharded_sweep_for_any_thread_count() {
    let dir = temp_dir("sweep-shards");
    let scenario = short_scenario(&dir, 6.0);
    let whole = dir.join("whole");
    sweep(&scenario, &whole, &["--jobs", "2"]);
    let rows = table_without_wall(&whole);
    assert_eq!(rows.lines().count(), 13, "header + 12 rows");
    for (i, l) in rows.lines().skip(1).enumerate() {
        assert!(l.starts_with(&format!("{i},")), "not sorted by episode: {l}");
        assert!(l.contains(",timeout,"), "{l}");
    }
    let one_thread = dir.join("one-thread");
    sweep(&scenario, &one_thread, &["--jobs", "1"]);
    assert_same_sweep(&whole, &one_thread);

    let shards: Vec<PathBuf> = (1..=3).map(|k| dir.join(format!("shard{k}"))).collect();
    for (k, s) in shards.iter().enumerate() {
        sweep(&scenario, s, &["--shard", &format!("{}/3", k + 1), "--jobs", "1"]);
    }
    let merged = dir.join("merged");
    let mut args = vec!["merge"];
    args.extend(shards.iter().map(|s| path_str(s)));
    args.extend(["--out", path_str(&merged)]);
    let o = stringnet(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_same_sweep(&whole, &merged);

    // Overlapping, incomplete and foreign shards are refused.
    let o2 = dir.join("o2");
    assert_input_error(
        &["merge", path_str(&shards[0]), path_str(&shards[0]), path_str(&shards[2]), "--out", path_str(&o2)],
        "overlaps",
    );
    assert_input_error(
        &["merge", path_str(&shards[0]), path_str(&shards[2]), "--out", path_str(&o2)],
        "shard 2/3 is missing",
    );
    // A shard whose table has another binary's columns (one column fewer) is refused.
    let table = std::fs::read_to_string(shards[1].join("results.csv")).unwrap();
    let older = table.replacen(",attackers_out_of_sight", "", 1);
    assert_ne!(older, table);
    std::fs::write(shards[1].join("results.csv"), older).unwrap();
    assert_input_error(
        &["merge", path_str(&shards[0]), path_str(&shards[1]), path_str(&shards[2]), "--out", path_str(&o2)],
        "its columns are not this binary's",
    );
    std::fs::remove_file(shards[1].join("results.csv")).unwrap();
    assert_input_error(
        &["merge", path_str(&shards[0]), path_str(&shards[1]), path_str(&shards[2]), "--out", path_str(&o2)],
        "incomplete",
    );
    let other = dir.join("other-seed");
    let o = stringnet(&[
        "sweep",
        &scenario,
        "--episodes",
        EPISODES,
        "--seed",
        "6",
        "--shard",
        "2/3",
        "--out",
        path_str(&other),
    ]);
    assert!(o.status.success());
    assert_input_error(
        &["merge", path_str(&shards[0]), path_str(&other), path_str(&shards[2]), "--out", path_str(&o2)],
        "sweep_seed",
    );
    assert!(!o2.exists(), "a refused merge wrote its output");
}

#[test]
fn resume_after_a_torn_write_or_a_killed_process_loses_and_repeats_nothing() {
    let dir = temp_dir("sweep-resume");
    let scenario = short_scenario(&dir, 6.0);
    let reference = dir.join("reference");
    sweep(&scenario, &reference, &[]);

    // A journal of five intact episodes (out of order) and a torn sixth line.
    let torn = dir.join("torn");
    sweep(&scenario, &torn, &[]);
    let text = std::fs::read_to_string(torn.join("results.csv")).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    let mut journal: String = [3, 0, 7, 1, 11].iter().map(|&i| journal_line(rows[i])).collect();
    journal.push_str(&journal_line(rows[5])[..40]);
    for f in ["results.csv", "summary.json"] {
        std::fs::remove_file(torn.join(f)).unwrap();
    }
    std::fs::write(torn.join("journal.tsv"), journal).unwrap();
    sweep(&scenario, &torn, &["--resume"]);
    assert_same_sweep(&reference, &torn);
    assert!(!torn.join("journal.tsv").exists());

    // On a finished sweep, --resume does nothing and succeeds.
    let before = std::fs::read(torn.join("results.csv")).unwrap();
    let o = stringnet(&[
        "sweep",
        &scenario,
        "--episodes",
        EPISODES,
        "--seed",
        "5",
        "--resume",
        "--out",
        path_str(&torn),
    ]);
    assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).contains("nothing to do"));
    assert_eq!(std::fs::read(torn.join("results.csv")).unwrap(), before);
    // Resuming with other arguments is refused, naming the field.
    assert_input_error(
        &["sweep", &scenario, "--episodes", "13", "--seed", "5", "--resume", "--out", path_str(&torn)],
        "episodes = 12",
    );
    assert_input_error(&["sweep", &scenario, "--episodes", EPISODES, "--out", path_str(&torn)], "--resume");

    // kill -9 in the middle of a sweep of longer episodes, then resume.
    let long = short_scenario(&dir, 40.0);
    let killed = dir.join("killed");
    let args =
        ["sweep", &long, "--episodes", EPISODES, "--seed", "5", "--jobs", "2", "--out", path_str(&killed)];
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_stringnet")).args(args).spawn().unwrap();
    let journal = killed.join("journal.tsv");
    let started = std::time::Instant::now();
    while std::fs::read_to_string(&journal).map(|t| t.lines().count()).unwrap_or(0) < 3 {
        assert!(started.elapsed().as_secs() < 120, "the sweep made no progress");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let finished_before_kill = killed.join("results.csv").exists();
    let mut resumed = args.to_vec();
    resumed.push("--resume");
    let o = stringnet(&resumed);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let long_reference = dir.join("long-reference");
    let o = stringnet(&[
        "sweep",
        &long,
        "--episodes",
        EPISODES,
        "--seed",
        "5",
        "--out",
        path_str(&long_reference),
    ]);
    assert!(o.status.success());
    assert_same_sweep(&long_reference, &killed);
    assert!(!finished_before_kill, "the sweep finished before it was killed: the test proved nothing");
}

#[test]
fn a_bad_sweep_file_is_exit_2_naming_the_field_and_writes_nothing() {
    let dir = temp_dir("sweep-bad");
    let scenario = short_scenario(&dir, 6.0);
    let out = dir.join("out");
    for (text, field) in [
        ("[distance]\nscale = [1.3, 0.7]\n", "distance.scale[1]"),
        ("[direction]\nkind = \"cone\"\nhalf_angle_deg = 200\n", "direction.half_angle_deg"),
        ("[defenders]\ncount = [4, 40]\n", "defenders.count[1]"),
        ("[attackers]\nmodels = [{ kind = \"leader_follower\", nonsense = 1 }]\n", "attackers.models[0]"),
        ("[faults]\nmotor = 0.1\n", "faults.motor"),
        ("[faults]\ncount = [0, 30]\n", "faults.count[1]"),
        ("[faults]\nat_s = [5.0, -1.0]\n", "faults.at_s[1]"),
    ] {
        let file = dir.join("bad.toml");
        std::fs::write(&file, text).unwrap();
        assert_input_error(
            &["sweep", &scenario, "--episodes", "2", "--sweep", path_str(&file), "--out", path_str(&out)],
            &format!("bad.toml: {field}"),
        );
        assert!(!out.exists(), "{text}: wrote output");
    }
    assert_input_error(
        &["sweep", &scenario, "--episodes", "2", "--shard", "3/2", "--out", path_str(&out)],
        "--shard",
    );
    assert_input_error(&["sweep", &scenario, "--episodes", "0", "--out", path_str(&out)], "--episodes");
    // An unbounded thread count would spawn threads until memory runs out.
    assert_input_error(
        &["sweep", &scenario, "--episodes", "1", "--jobs", "1000000", "--out", path_str(&out)],
        "--jobs",
    );
    // A jitter whose range [−j, j] is not finite panicked the draw.
    std::fs::write(dir.join("jitter.toml"), "[defenders]\njitter_m = 1e308\n").unwrap();
    let jitter = dir.join("jitter.toml");
    assert_input_error(
        &["sweep", &scenario, "--episodes", "1", "--sweep", path_str(&jitter), "--out", path_str(&out)],
        "defenders.jitter_m",
    );
    assert!(!out.exists());
    // A hand-edited manifest with shard 0 is bad input, not a panic.
    let forged = dir.join("forged");
    std::fs::create_dir_all(&forged).unwrap();
    std::fs::write(
        forged.join("sweep.json"),
        r#"{"format":"stringnet-sweep-3","scenario":"short","scenario_fnv":"0","sweep_fnv":"0","sweep_seed":5,"episodes":12,"shard_index":0,"shard_count":2}"#,
    )
    .unwrap();
    assert_input_error(&["merge", path_str(&forged), "--out", path_str(&out)], "shard_index = 0");
}

#[test]
fn a_sweep_file_draws_team_size_models_and_noise_and_keep_reruns_the_worst() {
    let dir = temp_dir("sweep-file");
    let scenario = short_scenario(&dir, 6.0);
    let file = dir.join("s.toml");
    std::fs::write(
        &file,
        "[direction]\nkind = \"cone\"\nhalf_angle_deg = 10\n[defenders]\ncount = [17, 18]\njitter_m = 1.0\n\
         [attackers]\nmodels = [{ kind = \"leader_follower\" }, { kind = \"straight_to_goal\" }]\n\
         [noise]\nposition_std_m = [0.1, 0.3]\n[faults]\ncount = [0, 2]\nat_s = [1.0, 4.0]\n",
    )
    .unwrap();
    let out = dir.join("out");
    sweep(&scenario, &out, &["--sweep", path_str(&file), "--keep", "2", "--report"]);
    let table = table_without_wall(&out);
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let rows: Vec<Vec<&str>> = table.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let models: std::collections::BTreeSet<&str> = rows.iter().map(|r| r[col("attacker_model")]).collect();
    assert_eq!(models.into_iter().collect::<Vec<_>>(), vec!["leader_follower", "straight_to_goal"]);
    for r in &rows {
        let kind =
            ["leader_follower", "straight_to_goal"][r[col("attacker_model_index")].parse::<usize>().unwrap()];
        assert_eq!(r[col("attacker_model")], kind, "{r:?}");
    }
    assert!(rows.iter().all(|r| ["17", "18"].contains(&r[col("n_defenders")])));
    // 17 defenders break Condition 1 on their own sphere: the team nets the largest admissible
    // subset (16) and keeps one reserve, so those draws run like the others.
    assert!(rows.iter().any(|r| r[col("n_defenders")] == "17"));
    assert!(rows.iter().all(|r| r[col("outcome")] != "rejected"), "{rows:?}");
    assert!(rows.iter().all(|r| r[col("noise_position_std_m")].parse::<f64>().unwrap() >= 0.1));
    // Faults: 0..=2 distinct defenders of the team, each lost within [1, 4] s, `;`-separated.
    for r in &rows {
        let n: usize = r[col("faults")].parse().unwrap();
        let split = |c: &str| -> Vec<String> {
            r[col(c)].split(';').filter(|x| !x.is_empty()).map(str::to_owned).collect()
        };
        let (defenders, times) = (split("fault_defenders"), split("fault_times_s"));
        assert!(n <= 2 && defenders.len() == n && times.len() == n, "{r:?}");
        let team: usize = r[col("n_defenders")].parse().unwrap();
        let ids: std::collections::BTreeSet<usize> = defenders.iter().map(|d| d.parse().unwrap()).collect();
        assert!(ids.len() == n && ids.iter().all(|&d| d < team), "{r:?}");
        assert!(times.iter().all(|t| (1.0..=4.0).contains(&t.parse::<f64>().unwrap())), "{r:?}");
    }
    assert!(rows.iter().any(|r| r[col("faults")] != "0"), "no episode drew a fault");
    let kept: Vec<_> = std::fs::read_dir(out.join("worst")).unwrap().collect();
    assert_eq!(kept.len(), 2);
    for k in kept {
        let k = k.unwrap().path();
        for f in ["scenario.toml", "summary.json", "trajectory.csv", "events.json", "net.json"] {
            assert!(k.join(f).is_file(), "{} has no {f}", k.display());
        }
        // The kept scenario holds its episode's faults and reruns as a plain `run`.
        let kept_scenario = std::fs::read_to_string(k.join("scenario.toml")).unwrap();
        let episode: u64 = k.file_name().unwrap().to_str().unwrap()["episode-".len()..].parse().unwrap();
        let row = rows.iter().find(|r| r[0] == episode.to_string()).unwrap();
        assert_eq!(kept_scenario.matches("[[faults]]").count(), row[col("faults")].parse::<usize>().unwrap());
        let again =
            stringnet(&["run", path_str(&k.join("scenario.toml")), "--out", path_str(&dir.join("again"))]);
        assert!(again.status.success(), "{}", String::from_utf8_lossy(&again.stderr));
    }
    let map = std::fs::read_to_string(out.join("report/success_map.csv")).unwrap();
    assert_eq!(
        map.lines().count(),
        1 + rows.iter().filter(|r| !r[col("direction_theta_deg")].is_empty()).count()
    );
    assert!(out.join("report/success_map.png").is_file());
}
