//! `stringnet run` end to end: the files it writes, determinism across runs, and bad scenarios
//! (one line naming the field, exit status 2, nothing written).

mod common;

use common::{stringnet, temp_dir};
use std::path::Path;

#[test]
fn run_writes_every_output_and_is_deterministic() {
    let (a, b) = (temp_dir("run-a"), temp_dir("run-b"));
    for dir in [&a, &b] {
        let out = stringnet(&["run", "twelve-vs-four", "--out", dir.to_str().unwrap()]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.contains("herded") && stdout.contains("wrote"), "{stdout}");
    }
    for f in ["summary.json", "trajectory.csv", "net.json", "events.json", "snapshots.png"] {
        assert!(a.join(f).is_file(), "{f} missing");
    }
    for f in ["trajectory.csv", "net.json", "events.json"] {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{f} differs");
    }
    let strip_wall = |p: &Path| -> String {
        std::fs::read_to_string(p).unwrap().lines().filter(|l| !l.contains("\"wall_time_s\"")).collect()
    };
    assert_eq!(strip_wall(&a.join("summary.json")), strip_wall(&b.join("summary.json")));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["outcome"], "herded");
    assert_eq!(summary["n_defenders"], 12);
    for key in [
        "phase_times",
        "min_attacker_gap_to_p_m",
        "attackers",
        "teams",
        "net_contact_steps",
        "warnings",
        "edge_violations",
        "max_attached_edge_m",
        "max_edge_limit_m",
        "rho_sn_m",
        "min_defenders",
        "min_defender_separation_m",
        "net_contacts",
        "steps",
        "sim_time_s",
        "wall_time_s",
        "scenario",
        "flags",
    ] {
        assert!(!summary[key].is_null(), "summary.json lacks {key}");
    }
    let header = std::fs::read_to_string(a.join("trajectory.csv")).unwrap();
    assert!(header.starts_with("t,phase,role,id,x,y,z,vx,vy,vz,ux,uy,uz,qw,qx,qy,qz\n"));
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

/// A free attacker held off beyond the defenders' sensing zone is named as such in the one-line
/// result and in `summary.json` (`free_out_of_sight`): in the bundled `altitude`, the four free
/// attackers end out of sight above the zone.
#[test]
fn free_attackers_beyond_the_sensing_zone_are_named_in_the_result_line_and_summary() {
    let dir = temp_dir("run-out-of-sight");
    let scenario = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/adversarial/altitude.toml");
    let out = stringnet(&["run", scenario, "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("4 free (0, 3, 4, 5; 4 beyond the sensing zone: 0, 3, 4, 5)"), "{stdout}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["free_out_of_sight"], serde_json::json!([0, 3, 4, 5]));
    assert_eq!(summary["free_in_closed_net"], serde_json::json!([]));
    assert_eq!(summary["free_untaken"], serde_json::json!([]));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Free attackers in a cluster that no team takes (too few defenders left for it) are named as
/// such in the one-line result and in `summary.json` (`free_untaken`): in the fixture, a swarm
/// split in three groups against 13 defenders, attackers 1 and 4.
#[test]
fn free_attackers_no_team_takes_are_named_in_the_result_line_and_summary() {
    let dir = temp_dir("run-untaken");
    let scenario = dir.join("too-few.toml");
    std::fs::write(&scenario, include_str!("../../stringnet_sim/tests/data/too-few.toml"))
        .expect("scenario file");
    let out_dir = dir.join("out");
    let out = stringnet(&["run", scenario.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("4 free (0, 1, 3, 4; 2 in a closed net: 0, 3; 2 in a cluster no team takes: 1, 4)"),
        "{stdout}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["free_untaken"], serde_json::json!([1, 4]));
    assert_eq!(summary["free_in_closed_net"], serde_json::json!([0, 3]));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A free attacker that a herding team's closed net holds is named as such in the one-line result
/// and in `summary.json` (`free_in_closed_net`): the bundled `evade` stopped at 400 s has attacker
/// 3 in a closed net on its way to `S`, the others herded.
#[test]
fn free_attackers_in_a_closed_net_are_named_in_the_result_line_and_summary() {
    let dir = temp_dir("run-in-closed-net");
    let text = include_str!("../../../scenarios/adversarial/evade.toml")
        .replace("t_max_s = 600.0", "t_max_s = 400.0");
    let scenario = dir.join("evade-400s.toml");
    std::fs::write(&scenario, text).expect("scenario file");
    let out_dir = dir.join("out");
    let out = stringnet(&["run", scenario.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("timeout at t = 400.0 s") && stdout.contains("1 free (3; 1 in a closed net: 3)"),
        "{stdout}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["free_in_closed_net"], serde_json::json!([3]));
    assert_eq!(summary["free_out_of_sight"], serde_json::json!([]));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The one-line result names the flag
/// `gathering_infeasible` and the defenders lost when they apply: the bundled `two-defenders-lost`
/// (infeasible gathering, defenders 3 and 11 lost) and `default` (neither).
#[test]
fn the_result_line_names_the_infeasible_gathering_and_the_defenders_lost() {
    let dir = temp_dir("run-flags");
    for (name, expected, absent) in [
        ("two-defenders-lost", vec!["; gathering infeasible (", "; 2 defenders lost: 3, 11"], vec![]),
        ("default", vec!["0 edge violations; 0 warnings;"], vec!["infeasible", "lost"]),
    ] {
        let out_dir = dir.join(name);
        let out = stringnet(&["run", name, "--out", out_dir.to_str().unwrap(), "--record", "summary"]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let stdout = String::from_utf8_lossy(&out.stdout);
        for e in expected {
            assert!(stdout.contains(e), "{name}: {e:?} in {stdout}");
        }
        for a in absent {
            assert!(!stdout.contains(a), "{name}: {a:?} in {stdout}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn assert_rejected(scenario_text: &str, field: &str) {
    let dir = temp_dir(&format!("run-bad-{}", field.replace('.', "_")));
    let file = dir.join("bad.toml");
    std::fs::write(&file, scenario_text).expect("scenario file");
    let out_dir = dir.join("out");
    let (file, out_dir_arg) = (file.display().to_string(), out_dir.display().to_string());
    let out = stringnet(&["run", &file, "--out", &out_dir_arg]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr}");
    assert!(stderr.contains(field), "{stderr} should name {field}");
    assert!(!out_dir.exists(), "nothing may be written");
    let leftovers: Vec<_> =
        std::fs::read_dir(&dir).expect("temp dir").filter_map(Result::ok).map(|e| e.file_name()).collect();
    assert_eq!(leftovers.len(), 1, "only the scenario file remains: {leftovers:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

fn default_text() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/default.toml"))
        .expect("the default scenario file")
}

#[test]
fn bad_scenarios_are_one_line_errors_with_status_2_and_nothing_written() {
    let d = default_text();
    assert_rejected(&d.replace("[time]\n", "[time]\nwarp = 1\n"), "warp");
    assert_rejected(&d.replace("dt_s = 0.01", "dt_s = \"x\""), "line 7");
    assert_rejected(&d.replace("max_accel_mps2 = 7.2", "max_accel_mps2 = 30.0"), "attackers.max_accel_mps2");
    assert_rejected(&d.replace("radius_m = 100.0", "radius_m = -1.0"), "safe_area.radius_m");
    assert_rejected(&d.replace("drag_coeff = 0.2", "drag_coeff = nan"), "drag_coeff");
    // Coordinates are exactly three numbers (extra ones were dropped without a word).
    assert_rejected(
        &d.replace("centre_m = [0.0, 0.0, 0.0]", "centre_m = [0.0, 0.0, 0.0, 99.0]"),
        "protected_area.centre_m",
    );
    assert_rejected(
        &d.replace("[-450.0, 125.0, 150.0],", "[-450.0, 125.0, 150.0, 1.0],"),
        "attackers.positions_m[1]",
    );
    // A step longer than the run, and a run of more than 10⁸ steps.
    assert_rejected(&d.replace("dt_s = 0.01", "dt_s = 700.0"), "time.dt_s");
    assert_rejected(&d.replace("dt_s = 0.01", "dt_s = 1e-6"), "time.dt_s");
    // A defender lost twice: the second loss would be ignored without a word.
    let twice = "\n[[faults]]\ndefender = 3\nat_s = 50.0\n\n[[faults]]\ndefender = 3\nat_s = 60.0\n";
    assert_rejected(&(d.clone() + twice), "faults[1].defender");
}

#[test]
fn missing_scenario_file_or_name_is_status_2() {
    let out = stringnet(&["run", "/nonexistent/x.toml"]);
    assert_eq!(out.status.code(), Some(2));
    let out = stringnet(&["run", "no-such-scenario"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr.contains("bundled scenarios: default"), "{stderr}");
    let out = stringnet(&["run", "--seed", "abc"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--seed"));
}

#[test]
fn resume_from_a_checkpoint_writes_the_uninterrupted_runs_files() {
    // issue 9: `run --checkpoint-at T` writes the world at T; `resume` continues it and writes
    // files byte-identical to the uninterrupted run's except wall_time_s.
    let (full, cut, resumed) = (temp_dir("run-full"), temp_dir("run-cut"), temp_dir("run-resumed"));
    let out = stringnet(&["run", "twelve-vs-four", "--out", full.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = stringnet(&["run", "twelve-vs-four", "--checkpoint-at", "100", "--out", cut.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let checkpoint = cut.join("checkpoint.json");
    assert!(checkpoint.is_file());
    let out = stringnet(&["resume", checkpoint.to_str().unwrap(), "--out", resumed.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("herded"));
    for f in ["trajectory.csv", "net.json", "events.json", "snapshots.png"] {
        let (a, b) = (std::fs::read(full.join(f)).unwrap(), std::fs::read(resumed.join(f)).unwrap());
        assert!(a == b, "{f} differs after resume");
    }
    let strip_wall = |p: &Path| -> String {
        std::fs::read_to_string(p).unwrap().lines().filter(|l| !l.contains("\"wall_time_s\"")).collect()
    };
    assert_eq!(strip_wall(&full.join("summary.json")), strip_wall(&resumed.join("summary.json")));
    // A damaged checkpoint is bad input: one line naming the file, exit 2, nothing written.
    std::fs::write(&checkpoint, "{\"mission\": 1}").unwrap();
    let bad_out = cut.join("bad");
    common::assert_input_error(
        &["resume", checkpoint.to_str().unwrap(), "--out", bad_out.to_str().unwrap()],
        "checkpoint.json",
    );
    assert!(!bad_out.exists());
    for d in [&full, &cut, &resumed] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Absurd but valid numbers end the run: measurement noise of 10¹⁵ m puts the gathering planner's
/// search at γ ≈ 10¹⁶ m, where floating point cannot halve an interval any more (the bisection
/// recursed until the stack overflowed).
#[test]
fn absurd_noise_ends_the_run_instead_of_overflowing_the_stack() {
    let dir = temp_dir("run-absurd-noise");
    let text = default_text()
        .replace("sensing_radius_m = 1000.0", "sensing_radius_m = 1000.0\nnoise = { position_std_m = 1e15 }");
    assert!(text.contains("1e15"));
    let file = dir.join("noise.toml");
    std::fs::write(&file, text).expect("scenario file");
    let out_dir = dir.join("out");
    let out =
        stringnet(&["run", file.to_str().unwrap(), "--out", out_dir.to_str().unwrap(), "--record", "none"]);
    assert!(out.status.success(), "{:?}: {}", out.status, String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains(" at t = "));
    let _ = std::fs::remove_dir_all(&dir);
}

/// An `--out` that cannot be a directory (an existing file, or a path under one) is bad input
/// before any work: exit 2, one line, for `run`, `sweep` and `merge` (it was exit 1 after the run).
#[test]
fn an_out_that_is_a_file_is_refused_before_the_run() {
    let dir = temp_dir("run-out-file");
    let file = dir.join("a-file");
    std::fs::write(&file, "x").expect("file");
    let under = file.join("sub");
    for out in [&file, &under] {
        let out = out.to_str().unwrap();
        for args in [
            vec!["run", "default", "--out", out],
            vec!["sweep", "default", "--episodes", "1", "--out", out],
            vec!["merge", out, "--out", out],
        ] {
            let o = stringnet(&args);
            let stderr = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
            assert!(
                stderr.contains("is not a directory") && stderr.trim_end().lines().count() == 1,
                "{stderr}"
            );
            assert!(o.stdout.is_empty(), "{args:?} ran: {}", String::from_utf8_lossy(&o.stdout));
        }
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
    let _ = std::fs::remove_dir_all(&dir);
}
