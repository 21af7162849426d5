//! End-to-end tests of `stringnet dominance`: output files, JSON, and bad input (exit status 2,
//! one stderr line naming the argument or field).

// Test helpers (outside `#[test]` functions) may unwrap too.
#![allow(clippy::unwrap_used)]

mod common;

use common::{assert_input_error, stringnet, temp_dir};
use serde_json::Value;

#[test]
fn dominance_writes_json_csv_png() {
    let dir = temp_dir("dominance-out");
    let out_dir = dir.join("dom");
    let out = stringnet(&["dominance", "--directions", "30", "--out", out_dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("dominance.json")).unwrap()).unwrap();
    assert_eq!(v["rows"].as_array().unwrap().len(), 30);
    assert_eq!(v["summary"]["theorem3_violations"], 0);
    let csv = std::fs::read_to_string(out_dir.join("dominance.csv")).unwrap();
    assert_eq!(csv.lines().count(), 31);
    let png = std::fs::read(out_dir.join("dominance.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn dominance_json_to_stdout() {
    let out = stringnet(&["dominance", "default", "--directions", "5", "--delta", "4", "--json"]);
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["parameters"]["delta"], 4.0);
    for row in v["rows"].as_array().unwrap() {
        assert!(row["r_true_m"].as_f64().unwrap() <= row["r_est_m"].as_f64().unwrap() + 0.1);
    }
}

#[test]
fn dominance_bad_input_exits_2() {
    assert_input_error(&["dominance", "--delta", "1.5"], "--delta");
    assert_input_error(&["dominance", "--directions", "0"], "--directions");
    assert_input_error(&["dominance", "no-such-scenario.toml"], "no-such-scenario.toml");
    let dir = temp_dir("dominance-bad");
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/default.toml"))
        .unwrap();
    let start = text.find("positions_m = [\n  [45.0").unwrap();
    let end = start + text[start..].find("]\n\n").unwrap() + 2;
    let path = dir.join("no-defenders.toml");
    std::fs::write(&path, format!("{}positions_m = []\n{}", &text[..start], &text[end..])).unwrap();
    assert_input_error(&["dominance", path.to_str().unwrap()], "defenders");
    // Nothing is written when the input is bad.
    let out_dir = dir.join("never");
    assert_input_error(&["dominance", "--delta", "0", "--out", out_dir.to_str().unwrap()], "--delta");
    assert!(!out_dir.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The default mode is the planner's (centres beyond its keep-out); `--paper` is the paper's
/// (centres beyond ρ_p). Both name their mode in the JSON and the CSV and keep Theorem 3.
#[test]
fn dominance_modes_planner_by_default_and_paper_on_request() {
    let dir = temp_dir("dominance-modes");
    let mut boundaries = Vec::new();
    for (flag, mode) in [(None, "planner"), (Some("--paper"), "paper")] {
        let out_dir = dir.join(mode);
        let mut args = vec!["dominance", "--directions", "20", "--out", out_dir.to_str().unwrap()];
        args.extend(flag);
        let out = stringnet(&args);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        assert!(String::from_utf8_lossy(&out.stdout).contains(&format!("dominance regions ({mode}")));
        let v: Value =
            serde_json::from_str(&std::fs::read_to_string(out_dir.join("dominance.json")).unwrap()).unwrap();
        assert_eq!(v["parameters"]["mode"], mode);
        assert_eq!(v["summary"]["theorem3_violations"], 0);
        let csv = std::fs::read_to_string(out_dir.join("dominance.csv")).unwrap();
        assert!(csv.lines().skip(1).all(|l| l.starts_with(&format!("{mode},"))), "{csv}");
        boundaries.push(v["parameters"]["min_centre_distance_m"].as_f64().unwrap());
    }
    // Default scenario: keep-out ρ_p + k_pl ρ_sn + 10 m ≈ 135 m against ρ_p = 40 m.
    assert!(boundaries[0] > 130.0 && boundaries[1] == 40.0, "{boundaries:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
