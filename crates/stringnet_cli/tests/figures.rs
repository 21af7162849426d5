//! `stringnet figures --all`: every figure with its data CSV and an `index.html` showing them
//! all, written together; `--quiet` prints nothing.

#![allow(clippy::unwrap_used)]

mod common;

use common::{stringnet, temp_dir};

#[test]
fn figures_all_writes_every_figure_with_its_data_and_an_index() {
    let dir = temp_dir("figures-all");
    let out = stringnet(&["figures", "--all", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 1, "one result line");
    let index = std::fs::read_to_string(dir.join("index.html")).unwrap();
    let figures = [
        "fig3_edge_lengths",
        "fig4_formations_evaluated",
        "fig5_formations",
        "fig6_dominance",
        "fig7_phases",
    ];
    for name in figures {
        let png = std::fs::read(dir.join(format!("{name}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG") && png.len() > 10_000, "{name}.png");
        let csv = std::fs::read_to_string(dir.join(format!("{name}.csv"))).unwrap();
        assert!(csv.lines().count() > 10, "{name}.csv has too few rows");
        assert!(index.contains(&format!("src=\"{name}.png\"")), "index lacks {name}.png");
        assert!(index.contains(&format!("href=\"{name}.csv\"")), "index lacks {name}.csv");
    }
    // Fig. 7's data: the default run, sampled every second from t = 0, every agent each time.
    let fig7 = std::fs::read_to_string(dir.join("fig7_phases.csv")).unwrap();
    assert!(
        fig7.starts_with(
            "t_s,role,id,x_m,y_m,z_m,net_state\n0.00,attacker,0,-450.000,100.000,150.000,none\n"
        )
    );
    assert!(fig7.contains(",closed\n"), "the closed net is in Fig. 7's data");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn quiet_prints_nothing_but_still_writes() {
    let dir = temp_dir("figures-quiet");
    let out = stringnet(&["--quiet", "figures", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success());
    assert!(out.stdout.is_empty() && out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stdout));
    assert!(dir.join("fig3_edge_lengths.png").is_file());
    assert!(!dir.join("index.html").exists(), "without --all there is no index");
    let bad = stringnet(&["--quiet", "replay", dir.to_str().unwrap()]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("summary.json"), "errors still print");
    let _ = std::fs::remove_dir_all(&dir);
}
