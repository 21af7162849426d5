//! End-to-end tests of the `formation`, `min-defenders`, `table` and `figures` subcommands: they
//! run the built binary and check its output, exit status and files.

// Test helpers (outside `#[test]` functions) may unwrap too.
#![allow(clippy::unwrap_used)]

mod common;

use common::{assert_input_error, stringnet, temp_dir};
use serde_json::Value;
use std::path::PathBuf;

fn json_of(args: &[&str]) -> Value {
    let out = stringnet(args);
    assert!(out.status.success(), "{args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn positions(v: &Value) -> Vec<[f64; 3]> {
    serde_json::from_value(v["positions"].clone()).unwrap()
}

fn norm(p: [f64; 3]) -> f64 {
    (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt()
}

#[test]
fn formation_sphere_20_has_hull_counts_and_unit_radius() {
    let v = json_of(&["formation", "--shape", "sphere", "--defenders", "20", "--json"]);
    assert_eq!(v["shape"], "sphere");
    assert_eq!(v["n"], 20);
    assert_eq!(v["edges"].as_array().unwrap().len(), 54);
    assert_eq!(v["faces"].as_array().unwrap().len(), 36);
    let pos = positions(&v);
    assert_eq!(pos.len(), 20);
    assert!(pos.iter().all(|&p| (norm(p) - 1.0).abs() < 1e-9));
    assert!((v["energy"].as_f64().unwrap() - 150.881568334).abs() < 1e-6);
    // docs/paper_map.md: the longest edge of the 20-point Thomson net is 1.084 ρ_sn.
    assert!((v["max_edge_m"].as_f64().unwrap() - 1.084).abs() < 1e-3);
    assert!(v["mean_edge_m"].as_f64().unwrap() < v["max_edge_m"].as_f64().unwrap());
}

#[test]
fn formation_hemisphere_keeps_radius_and_drops_cut_edges() {
    let v = json_of(&["formation", "--shape", "hemisphere", "--defenders", "20", "--radius", "60", "--json"]);
    let pos = positions(&v);
    assert_eq!(pos.len(), 20);
    assert!(pos.iter().all(|&p| (norm(p) - 60.0).abs() < 1e-6));
    let edges = v["edges"].as_array().unwrap().len();
    let faces = v["faces"].as_array().unwrap().len();
    assert!(edges < 54 && faces < 36 && faces > 0);
    // An open disk: V − E + F = 1.
    assert_eq!(20 - edges as i64 + faces as i64, 1);
    // The apex is on the defenders' side: every slot at z_body ≤ 0.
    assert!(pos.iter().all(|p| p[2] <= 1e-9));
    assert!(v.get("energy").is_none() && v.get("k_pl").is_none());
    assert!(v["max_edge_m"].as_f64().unwrap() < 60.0 * 1.0845, "hemisphere edges ≤ sphere edges");
    assert!(v["mean_edge_m"].as_f64().unwrap() > 0.0);
}

#[test]
fn formation_plane_lies_in_body_xy_and_uses_lemma1_k_pl() {
    let v = json_of(&["formation", "--shape", "plane", "--defenders", "20", "--json"]);
    assert_eq!(v["k_pl"].as_f64(), Some(1.0));
    let pos = positions(&v);
    assert!(pos.iter().all(|p| p[2].abs() < 1e-9));
    assert!(pos.iter().all(|&p| norm(p) <= 1.0 + 1e-9));

    let hs =
        json_of(&["formation", "--shape", "hemisphere", "--defenders", "20", "--radius", "73.56", "--json"]);
    let r_hs_max = hs["max_edge_m"].as_f64().unwrap();
    let v = json_of(&[
        "formation",
        "--shape",
        "plane",
        "--defenders",
        "20",
        "--radius",
        "73.56",
        "--max-edge",
        "84.6",
        "--json",
    ]);
    let k = v["k_pl"].as_f64().unwrap();
    assert!((k - 84.6 / r_hs_max).abs() < 1e-9, "k_pl {k} vs bound {}", 84.6 / r_hs_max);
    assert!(k > 1.0, "Lemma 1: the bound exceeds 1");
    assert_eq!(v["k_pl_bound"].as_f64(), Some(k));
    // Lemma 1: every planar edge within the limit.
    assert!(v["max_edge_m"].as_f64().unwrap() <= 84.6 + 1e-9);
    assert_eq!(v["condition1_holds"], true);
}

#[test]
fn formation_summary_without_json_is_short() {
    let out = stringnet(&["formation", "--shape", "sphere", "--defenders", "12"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("12 defenders") && text.contains("30 edges"), "{text}");
    assert!(text.lines().count() < 10);
}

#[test]
fn formation_seeded_search_is_deterministic() {
    let args = ["formation", "--shape", "sphere", "--defenders", "30", "--seed", "7", "--json"];
    let a = json_of(&args);
    let b = json_of(&args);
    assert_eq!(a, b);
    assert_eq!(a["configuration"], "seeded_search");
    assert_eq!(a["edges"].as_array().unwrap().len(), 84);
    assert_eq!(a["seed"], 7);
    let other = json_of(&["formation", "--shape", "sphere", "--defenders", "30", "--seed", "8", "--json"]);
    assert_ne!(a["positions"], other["positions"], "another seed, another start");
}

#[test]
fn bad_arguments_exit_2_with_one_line_naming_the_argument() {
    assert_input_error(&["formation", "--shape", "sphere", "--defenders", "3"], "--defenders");
    assert_input_error(
        &["formation", "--shape", "sphere", "--defenders", "20", "--radius", "-1"],
        "--radius",
    );
    assert_input_error(&["formation", "--shape", "sphere", "--defenders", "abc"], "--defenders");
    assert_input_error(&["formation", "--shape", "cube", "--defenders", "20"], "--shape");
    assert_input_error(
        &["formation", "--shape", "plane", "--defenders", "20", "--max-edge", "nan"],
        "--max-edge",
    );
    assert_input_error(&["min-defenders", "--rho-ac", "-45", "--max-edge", "84.6"], "--rho-ac");
    assert_input_error(&["min-defenders", "--rho-ac", "45", "--max-edge", "abc"], "--max-edge");
    assert_input_error(
        &["min-defenders", "--rho-ac", "45", "--max-edge", "84.6", "--tracking-error", "-1"],
        "--tracking-error",
    );
    assert_input_error(&["table", "--max-n", "3"], "--max-n");
    // N < 4 for the open nets too, a non-number radius, a zero radius.
    assert_input_error(&["formation", "--shape", "hemisphere", "--defenders", "3"], "--defenders");
    assert_input_error(&["formation", "--shape", "plane", "--defenders", "2"], "--defenders");
    assert_input_error(
        &["formation", "--shape", "sphere", "--defenders", "20", "--radius", "abc"],
        "--radius",
    );
    assert_input_error(&["formation", "--shape", "sphere", "--defenders", "20", "--radius", "0"], "--radius");
    assert_input_error(
        &["min-defenders", "--rho-ac", "45", "--max-edge", "84.6", "--start", "five"],
        "--start",
    );
    assert_input_error(&["table", "--max-n", "-5"], "--max-n");
}

#[test]
fn missing_required_arguments_exit_2_naming_the_argument() {
    assert_input_error(&["formation", "--shape", "sphere"], "--defenders");
    assert_input_error(&["formation", "--defenders", "20"], "--shape");
    assert_input_error(&["min-defenders", "--max-edge", "84.6"], "--rho-ac");
    assert_input_error(&["min-defenders", "--rho-ac", "45"], "--max-edge");
    // --hops only makes sense with a seeded search.
    assert_input_error(&["formation", "--shape", "sphere", "--defenders", "20", "--hops", "3"], "--seed");
    // Nothing is printed on stdout for a rejected run.
    let out = stringnet(&["formation", "--shape", "sphere", "--defenders", "3", "--json"]);
    assert!(out.stdout.is_empty());
}

#[test]
fn min_defenders_default_scenario_numbers() {
    // ρ_ac = 45 m, R̄_sb = 84.6 m, b_d = 10 m: ρ_sn = sqrt(55² + 84.6²/3) = 73.558 m, R̄/ρ = 1.150;
    // the icosahedron (R_rel = 1.0515) is the first N that passes (docs/paper_map.md).
    let args = ["min-defenders", "--rho-ac", "45", "--max-edge", "84.6", "--json"];
    let v = json_of(&args);
    assert_eq!(v["n_defenders"], 12);
    assert!((v["rho_sn_m"].as_f64().unwrap() - 73.5576).abs() < 1e-3);
    assert!((v["max_edge_ratio"].as_f64().unwrap() - 1.0515).abs() < 1e-4);
    assert_eq!(v["start_rule"], "fit");
    // f_N⁻¹(1.150) = 10: N = 10, 11, 12 evaluated.
    assert_eq!((v["start"].as_u64(), v["formations_evaluated"].as_u64()), (Some(10), Some(3)));
    for start in ["four", "table"] {
        let v = json_of(&[&args[..], &["--start", start]].concat());
        assert_eq!(v["n_defenders"], 12, "{start}");
        assert_eq!((v["start"].as_u64(), v["formations_evaluated"].as_u64()), (Some(4), Some(9)), "{start}");
    }
    // The paper's radius rule gives a smaller sphere: max(sqrt(45² + 84.6²/3), 55) = 66.413 m.
    let paper = json_of(&[&args[..], &["--radius-rule", "paper"]].concat());
    assert!((paper["rho_sn_m"].as_f64().unwrap() - 66.413).abs() < 1e-3);
}

#[test]
fn min_defenders_summary_names_the_result() {
    let out = stringnet(&["min-defenders", "--rho-ac", "45", "--max-edge", "84.6"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("minimum number of defenders: 12"), "{text}");
}

fn parse_table(text: &str) -> Vec<Vec<f64>> {
    text.lines().skip(1).map(|l| l.split('\t').map(|c| c.trim().parse().unwrap()).collect()).collect()
}

#[test]
fn table_regenerates_the_stored_first_rows() {
    let dir = temp_dir("table");
    let file = dir.join("r_rel.tsv");
    let out = stringnet(&["table", "--max-n", "30", "--out", file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let ours = std::fs::read_to_string(&file).unwrap();
    let stored_path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../stringnet_math/data/r_rel_table.tsv");
    let stored = std::fs::read_to_string(stored_path).unwrap();
    assert_eq!(ours.lines().next(), stored.lines().next(), "header");
    let (ours, stored) = (parse_table(&ours), parse_table(&stored));
    assert_eq!(ours.len(), 27, "N = 4..=30");
    for (a, b) in ours.iter().zip(&stored) {
        assert_eq!(a.len(), b.len());
        assert_eq!(a[0], b[0], "N");
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() < 1e-9, "N = {}: {x} vs stored {y}", a[0]);
        }
    }
}

#[test]
fn figures_writes_three_png_and_three_csv() {
    let dir = temp_dir("figures");
    let out_dir = dir.join("figs");
    let out = stringnet(&["figures", "--out", out_dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for (stem, header, rows) in [
        ("fig3_edge_lengths", "n,r_max_rel,r_mean_rel,f_n", 497),
        ("fig4_formations_evaluated", "limit_ratio,n_from_four", 131),
        ("fig5_formations", "shape,kind,j,k,l,x_m,y_m,z_m", 3 * 20 + 54 + 36 + 2 * (46 + 27)),
    ] {
        let png = std::fs::read(out_dir.join(format!("{stem}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 10_000, "{stem}.png");
        let csv = std::fs::read_to_string(out_dir.join(format!("{stem}.csv"))).unwrap();
        assert!(csv.starts_with(header), "{stem}.csv header");
        assert_eq!(csv.lines().count(), rows + 1, "{stem}.csv rows");
    }
    // Nothing but the six files (no staging leftovers beside or inside).
    assert_eq!(std::fs::read_dir(&out_dir).unwrap().count(), 6);
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
}

/// Every command that reads a scenario (`run`, `dominance`) names the file and the field's full
/// dotted path, exit 2, nothing written. Regression: a missing `protected_area.radius_m` was
/// reported as `time.record_every_s: missing field radius_m`, and a file with only `name`
/// blamed `name`.
#[test]
fn scenario_errors_name_the_file_and_the_full_dotted_path() {
    let dir = temp_dir("scenario-errors");
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/default.toml"))
        .unwrap();
    let cases = [
        ("no-radius.toml", text.replacen("radius_m = 40.0\n", "", 1), "protected_area.radius_m: missing"),
        ("only-name.toml", "name = \"x\"\n".to_owned(), "only-name.toml: protected_area: missing"),
        ("typo.toml", text.replace("[time]\n", "[time]\nwarp = 2\n"), "time.warp: unknown key"),
        ("type.toml", text.replace("dt_s = 0.01", "dt_s = \"fast\""), "time.dt_s: invalid type"),
        ("nan.toml", text.replace("lead_s = 16.0", "lead_s = nan"), "gathering.lead_s = NaN"),
        ("overlap.toml", text.replace("radius_m = 100.0", "radius_m = 290.0"), "safe_area.centre_m"),
        (
            "slow.toml",
            text.replace("max_accel_mps2 = 7.2", "max_accel_mps2 = 30.0"),
            "attackers.max_accel_mps2",
        ),
    ];
    for (file, body, needle) in cases {
        let path = dir.join(file);
        std::fs::write(&path, body).unwrap();
        for command in ["run", "dominance"] {
            let out_dir = dir.join(format!("out-{command}-{file}"));
            let args = [command, path.to_str().unwrap(), "--out", out_dir.to_str().unwrap()];
            assert_input_error(&args, needle);
            assert_input_error(&args, file);
            assert!(!out_dir.exists(), "{command} {file} wrote {}", out_dir.display());
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
