//! `stringnet figures [--all] --out DIR`: the paper's formation figures as PNG, each with its data
//! as CSV beside it; `--all` adds Fig. 6 (dominance regions) and Fig. 7 (the four phases of the
//! default run) and an `index.html` showing every figure (paper §III-A, Figs. 3–4, and §III-B's
//! "Spherical, hemispherical, and planar formation" figure, which is the paper's Fig. 2 but Fig. 5
//! in the numbering and is drawn here as `fig5_formations`).
//!
//! - `fig3_edge_lengths`: `R_max/ρ_sn` and `R_av/ρ_sn` of the closed net against N, with the
//!   mean-edge fit `f_N(N)` (paper eq. 4), from the stored table `R_rel(N)`, N = 4..=500.
//! - `fig4_formations_evaluated`: how many formations Algorithm 1 evaluates from the two starts
//!   (N₀ = 4 and N₀ = ⌈f_N⁻¹(R̄_sb/ρ_sn)⌉) against `R̄_sb/ρ_sn` = 0.30, 0.31, …, 1.60. Algorithm 1
//!   is replayed over the stored table's rows (the same first-passing-N rule, no formation built),
//!   so the figure takes milliseconds.
//! - `fig5_formations`: the sphere, hemisphere and plane of 20 defenders with their nets, at the
//!   default scenario's `ρ_sn` (ρ_ac = 45 m, b_d = 10 m, R̄_sb = 84.6 m) and the Lemma 1 scale
//!   `k_pl = R̄_sb/R_hs^max`, in the body frame (+z_body points at the attackers).

use crate::figures::fig6_dominance::fig6;
use crate::figures::fig7_phases::fig7;
use crate::figures::index_page::{IndexEntry, index_html};
use crate::figures::line_chart::{LineChart, Marker, Series, draw_line_chart};
use crate::figures::net3d::{Camera, FaceStyle, Framing, Scene3d, draw_scene};
use crate::figures::{FONT, draw_error, render_png};
use crate::output::{Staged, print_stdout};
use crate::progress::Progress;
use anyhow::{Result, anyhow};
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use stringnet_math::Vec3;
use stringnet_math::formation::{Formations, formations};
use stringnet_math::mesh::NetTopology;
use stringnet_math::min_defenders::{
    RRelRow, RadiusRule, mean_edge_fit, mean_edge_fit_inverse, sphere_radius_m, stored_r_rel_table,
};

/// Arguments of `stringnet figures`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Directory to write the PNG and CSV files into (created if missing; files of the same
    /// names are replaced).
    #[arg(long, default_value = "figures")]
    pub out: PathBuf,
    /// Every figure the project makes: also Fig. 6 (dominance regions of the default scenario)
    /// and Fig. 7 (the four phases of the default run), with an `index.html` showing them all.
    #[arg(long)]
    pub all: bool,
}

/// Fig. 5's default-scenario swarm radius ρ_ac [m].
const FIG5_RHO_AC_M: f64 = 45.0;
/// Fig. 5's default-scenario tracking error b_d [m].
const FIG5_TRACKING_ERROR_M: f64 = 10.0;
/// Fig. 5's default-scenario edge limit R̄_sb [m].
const FIG5_MAX_EDGE_M: f64 = 84.6;
/// Fig. 5's number of defenders.
const FIG5_DEFENDERS: usize = 20;

/// One row of Fig. 3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeLengthRow {
    /// Number of defenders.
    pub n: usize,
    /// `R_max/ρ_sn`.
    pub r_max_rel: f64,
    /// `R_av/ρ_sn`.
    pub r_mean_rel: f64,
    /// `f_N(N)`.
    pub f_n: f64,
}

/// Fig. 3's data from the stored table.
pub fn fig3_data(table: &[RRelRow]) -> Result<Vec<EdgeLengthRow>> {
    table
        .iter()
        .map(|r| {
            Ok(EdgeLengthRow {
                n: r.n,
                r_max_rel: r.r_max_rel,
                r_mean_rel: r.r_mean_rel,
                f_n: mean_edge_fit(r.n)?,
            })
        })
        .collect()
}

/// One row of Fig. 4: Algorithm 1 from both starts for one limit ratio.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvaluatedRow {
    /// `R̄_sb/ρ_sn`.
    pub limit_ratio: f64,
    /// The minimum N found from N₀ = 4.
    pub n_from_four: usize,
    /// Formations evaluated from N₀ = 4 (first and last included).
    pub evaluated_from_four: usize,
    /// `N₀ = ⌈f_N⁻¹(R̄_sb/ρ_sn)⌉`.
    pub fit_start: usize,
    /// The minimum N found from the fit start.
    pub n_from_fit: usize,
    /// Formations evaluated from the fit start.
    pub evaluated_from_fit: usize,
}

/// Algorithm 1 replayed over table rows: the first row with `N ≥ start` whose closed net passes
/// Condition 1 at `R̄_sb/ρ_sn = limit_ratio` (`R_rel(N) < limit_ratio`, strict, as in
/// `stringnet_math::min_defenders`), with the number of rows tried.
pub fn algorithm1_over_table(table: &[RRelRow], limit_ratio: f64, start: usize) -> Option<(usize, usize)> {
    table
        .iter()
        .filter(|r| r.n >= start)
        .enumerate()
        .find(|(_, r)| r.r_max_rel < limit_ratio)
        .map(|(tried, r)| (r.n, tried + 1))
}

/// The limit ratios of Fig. 4: 0.30, 0.31, …, 1.60.
pub fn fig4_ratios() -> Vec<f64> {
    (30..=160).map(|i| f64::from(i) / 100.0).collect()
}

/// Fig. 4's data over `ratios` (a ratio no table row passes is left out).
pub fn fig4_data(table: &[RRelRow], ratios: &[f64]) -> Result<Vec<EvaluatedRow>> {
    let mut rows = Vec::with_capacity(ratios.len());
    for &limit_ratio in ratios {
        let fit_start = mean_edge_fit_inverse(limit_ratio)?;
        let (Some((n_from_four, evaluated_from_four)), Some((n_from_fit, evaluated_from_fit))) = (
            algorithm1_over_table(table, limit_ratio, 4),
            algorithm1_over_table(table, limit_ratio, fit_start),
        ) else {
            continue;
        };
        rows.push(EvaluatedRow {
            limit_ratio,
            n_from_four,
            evaluated_from_four,
            fit_start,
            n_from_fit,
            evaluated_from_fit,
        });
    }
    Ok(rows)
}

/// One formation drawn in Fig. 5: its name, slot positions (body frame) and net.
#[derive(Debug, Clone)]
pub struct NetPanel {
    /// Formation name (`sphere`, `hemisphere`, `plane`), also the CSV's `shape` column.
    pub shape: &'static str,
    /// Panel title.
    pub title: String,
    /// Slot positions in the body frame [m].
    pub points: Vec<Vec3>,
    /// Edges and faces of the net.
    pub net: NetTopology,
}

/// Fig. 5's formations: 20 defenders at the default scenario's ρ_sn, plane at the Lemma 1 k_pl.
pub fn fig5_data() -> Result<(Vec<NetPanel>, f64)> {
    let rho_sn =
        sphere_radius_m(RadiusRule::Conservative, FIG5_RHO_AC_M, FIG5_TRACKING_ERROR_M, FIG5_MAX_EDGE_M)?;
    let f: Formations = formations(FIG5_DEFENDERS, rho_sn, 1.0).map_err(|e| anyhow!("{e}"))?;
    let k_pl = f.k_pl_bound(FIG5_MAX_EDGE_M)?;
    let f = f.with_k_pl(k_pl)?;
    let panels = vec![
        NetPanel {
            shape: "sphere",
            title: format!(
                "sphere, closed net: {} edges, R_max {:.1} m",
                f.closed_net.edges.len(),
                f.sphere_max_edge_m()
            ),
            points: f.sphere_in_body.clone(),
            net: f.closed_net.clone(),
        },
        NetPanel {
            shape: "hemisphere",
            title: format!(
                "hemisphere, open net: {} edges, R_max {:.1} m",
                f.open_net.edges.len(),
                f.hemisphere_max_edge_m()
            ),
            points: f.hemisphere_in_body.clone(),
            net: f.open_net.clone(),
        },
        NetPanel {
            shape: "plane",
            title: format!("plane, k_pl = {k_pl:.3}: R_max {:.1} m", f.plane_max_edge_m()),
            points: f.plane_in_body.clone(),
            net: f.open_net.clone(),
        },
    ];
    Ok((panels, rho_sn * k_pl.max(1.0)))
}

/// Draws Fig. 3 into `path`.
fn draw_fig3(path: &Path, rows: &[EdgeLengthRow]) -> Result<()> {
    let series = |label: &str, color: RGBColor, width_px: u32, f: fn(&EdgeLengthRow) -> f64| Series {
        label: label.to_owned(),
        points: rows.iter().map(|r| (r.n as f64, f(r))).collect(),
        color,
        marker: Marker::Line,
        width_px,
    };
    let chart = LineChart {
        title: "Fig. 3: relative edge lengths of the spherical formation".into(),
        x_label: "number of defenders N".into(),
        y_label: "edge length / ρ_sn".into(),
        series: vec![
            series("R_max / ρ_sn (longest hull edge)", BLACK, 1, |r| r.r_max_rel),
            series("R_av / ρ_sn (mean hull edge)", RED, 4, |r| r.r_mean_rel),
            series("f_N(N) (fit, eq. 4)", BLUE, 1, |r| r.f_n),
        ],
        x_range: None,
        y_range: Some(0.0..1.8),
    };
    render_png(path, (1000, 650), |root| draw_line_chart(root, &chart))
}

/// Draws Fig. 4 into `path`.
fn draw_fig4(path: &Path, rows: &[EvaluatedRow]) -> Result<()> {
    let chart = LineChart {
        title: "Fig. 4: formations evaluated by Algorithm 1".into(),
        x_label: "edge limit / sphere radius,  Rbar_sb / ρ_sn".into(),
        y_label: "formations evaluated".into(),
        series: vec![
            Series {
                label: "Algorithm 1 from N0 = 4".into(),
                points: rows.iter().map(|r| (r.limit_ratio, r.evaluated_from_four as f64)).collect(),
                color: BLACK,
                marker: Marker::LineAndDots,
                width_px: 2,
            },
            Series {
                label: "Algorithm 1 from N0 = ceil(f_N^-1(Rbar_sb / ρ_sn))".into(),
                points: rows.iter().map(|r| (r.limit_ratio, r.evaluated_from_fit as f64)).collect(),
                color: RED,
                marker: Marker::LineAndDots,
                width_px: 2,
            },
        ],
        x_range: None,
        y_range: None,
    };
    render_png(path, (1000, 650), |root| draw_line_chart(root, &chart))
}

/// Draws the Fig. 5 panels side by side into `path`, all at one scale (`half_extent_m` is about
/// the largest formation's radius).
fn draw_fig5(path: &Path, panels: &[NetPanel], half_extent_m: f64) -> Result<()> {
    let camera = Camera::from_degrees(-60.0, 25.0);
    let framing = Framing::Fixed { centre: Vec3::ZERO, half_extent: 1.15 * half_extent_m };
    render_png(path, (1650, 620), |root| {
        let (title, body) = root.split_vertically(56);
        title
            .margin(10, 0, 0, 0)
            .titled(
                "Fig. 5 (paper Fig. 2): the three formations of 20 defenders with their nets (body frame)",
                (FONT, 24),
            )
            .map_err(draw_error)?;
        for (cell, panel) in body.split_evenly((1, panels.len().max(1))).iter().zip(panels) {
            let mut scene = Scene3d::new();
            let style = FaceStyle { color: RGBColor(70, 130, 200), alpha: 0.35, shade: true };
            scene
                .faces(&panel.points, &panel.net.faces, style)
                .edges(&panel.points, &panel.net.edges, RGBColor(20, 40, 90), 1)
                .points(&panel.points, RGBColor(200, 30, 30), 4)
                .arrow(
                    Vec3::ZERO,
                    Vec3::new(0.0, 0.0, half_extent_m),
                    "+z body (to attackers)",
                    RGBColor(0, 120, 0),
                );
            draw_scene(cell, &scene, &camera, framing, Some(&panel.title), true)?;
        }
        Ok(())
    })
}

/// Fig. 3's CSV.
fn fig3_csv(rows: &[EdgeLengthRow]) -> String {
    let mut s = String::from("n,r_max_rel,r_mean_rel,f_n\n");
    for r in rows {
        let _ = writeln!(s, "{},{},{},{}", r.n, r.r_max_rel, r.r_mean_rel, r.f_n);
    }
    s
}

/// Fig. 4's CSV.
fn fig4_csv(rows: &[EvaluatedRow]) -> String {
    let mut s =
        String::from("limit_ratio,n_from_four,evaluated_from_four,fit_start,n_from_fit,evaluated_from_fit\n");
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{}",
            r.limit_ratio,
            r.n_from_four,
            r.evaluated_from_four,
            r.fit_start,
            r.n_from_fit,
            r.evaluated_from_fit
        );
    }
    s
}

/// Fig. 5's CSV, long format: a `slot` row per defender (`j` = slot, `x_m,y_m,z_m` in the body
/// frame), an `edge` row per string (`j,k`) and a `face` row per net face (`j,k,l`).
fn fig5_csv(panels: &[NetPanel]) -> String {
    let mut s = String::from("shape,kind,j,k,l,x_m,y_m,z_m\n");
    for p in panels {
        for (l, q) in p.points.iter().enumerate() {
            let _ = writeln!(s, "{},slot,{l},,,{},{},{}", p.shape, q.x, q.y, q.z);
        }
        for [j, k] in &p.net.edges {
            let _ = writeln!(s, "{},edge,{j},{k},,,,", p.shape);
        }
        for [j, k, l] in &p.net.faces {
            let _ = writeln!(s, "{},face,{j},{k},{l},,,", p.shape);
        }
    }
    s
}

/// Runs `stringnet figures`: stages every file, then moves them into `--out` together.
pub fn run(args: &Args) -> Result<()> {
    let table = stored_r_rel_table();
    if table.is_empty() {
        return Err(anyhow!("the stored R_rel table is empty or malformed"));
    }
    let mut staged = Staged::new(&args.out)?;
    let progress = Progress::bar(if args.all { 5 } else { 3 }, "figures");
    let mut index = Vec::new();
    let mut figure =
        |staged: &mut Staged, name: &str, caption: &str, draw: &dyn Fn(&Path) -> Result<String>| {
            progress.set_message(caption);
            let csv = draw(&staged.path(&format!("{name}.png")))?;
            staged.write(&format!("{name}.csv"), csv.as_bytes())?;
            index.push(IndexEntry {
                png: format!("{name}.png"),
                csv: format!("{name}.csv"),
                caption: caption.to_owned(),
            });
            progress.inc(1);
            Ok::<(), anyhow::Error>(())
        };

    let fig3_caption = "Fig. 3: relative edge lengths of the spherical formation against N";
    figure(&mut staged, "fig3_edge_lengths", fig3_caption, &|png| {
        let rows = fig3_data(table)?;
        draw_fig3(png, &rows)?;
        Ok(fig3_csv(&rows))
    })?;
    let fig4_caption = "Fig. 4: formations evaluated by Algorithm 1 from the two starts";
    figure(&mut staged, "fig4_formations_evaluated", fig4_caption, &|png| {
        let rows = fig4_data(table, &fig4_ratios())?;
        draw_fig4(png, &rows)?;
        Ok(fig4_csv(&rows))
    })?;
    let fig5_caption = "Fig. 5 (paper Fig. 2): sphere, hemisphere and plane of 20 defenders with their nets";
    figure(&mut staged, "fig5_formations", fig5_caption, &|png| {
        let (panels, half_extent_m) = fig5_data()?;
        draw_fig5(png, &panels, half_extent_m)?;
        Ok(fig5_csv(&panels))
    })?;
    if args.all {
        let fig6_caption = "Fig. 6: dominance regions Dom_est ⊆ Dom of the default scenario (paper §V)";
        figure(&mut staged, "fig6_dominance", fig6_caption, &fig6)?;
        let fig7_caption = "Fig. 7: the four phases of the default run";
        figure(&mut staged, "fig7_phases", fig7_caption, &fig7)?;
        staged.write("index.html", index_html(&index).as_bytes())?;
    }
    progress.finish();

    let dir = staged.commit()?;
    let which =
        if args.all { "Figs. 3, 4, 5, 6, 7 (PNG + CSV) and index.html" } else { "Figs. 3, 4, 5 (PNG + CSV)" };
    print_stdout(&format!("wrote {which} to {}", dir.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use stringnet_math::min_defenders::{StartRule, min_defenders};

    #[test]
    fn algorithm1_over_table_from_four_matches_the_library_table_search() {
        let table = stored_r_rel_table();
        for ratio in [0.3, 0.55, 0.8, 1.0, 1.1501, 1.5] {
            let lib = min_defenders(ratio, 1.0, StartRule::Table, 500).unwrap();
            let ours = algorithm1_over_table(table, ratio, 4).unwrap();
            assert_eq!(ours, (lib.n_defenders, lib.formations_evaluated), "ratio {ratio}");
        }
    }

    #[test]
    fn fit_start_never_skips_the_minimum_on_the_stored_table() {
        // f_N is a lower bound of R_rel (paper §III-A), so both starts find the same N.
        let rows = fig4_data(stored_r_rel_table(), &fig4_ratios()).unwrap();
        assert_eq!(rows.len(), fig4_ratios().len());
        for r in &rows {
            assert_eq!(r.n_from_four, r.n_from_fit, "ratio {}", r.limit_ratio);
            assert!(r.evaluated_from_fit <= r.evaluated_from_four);
        }
    }
}
