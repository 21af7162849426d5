//! The success map (`--report`): each episode's outcome at its start distance along its start
//! direction, with the boundaries `∂Dom_est` (eq. 16) and `∂Dom` (exact, paper §V) of the base
//! scenario's defender layout along the same direction (as `stringnet dominance` computes them).
//! Writes `DIR/report/success_map.csv` and `DIR/report/success_map.png`.

use crate::commands::dominance::{Mode, region_inputs};
use crate::figures::{FONT, draw_error, render_png};
use crate::output::Staged;
use anyhow::{Context, Result, anyhow};
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::Path;
use stringnet_math::Vec3;
use stringnet_math::dominance::{estimated_boundaries, true_boundaries};
use stringnet_sim::scenario::ScenarioConfig;
use stringnet_sim::sweep::table::{column, split_csv};

/// One episode on the map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPoint {
    /// Episode index.
    pub episode: u64,
    /// Outcome name.
    pub outcome: String,
    /// Start direction's polar angle from +z [deg].
    pub theta_deg: f64,
    /// Start direction's azimuth [deg].
    pub phi_deg: f64,
    /// Swarm centre's start distance from `P` [m].
    pub start_distance_m: f64,
    /// `∂Dom_est` along the direction [m].
    pub dom_est_m: f64,
    /// `∂Dom` along the direction [m].
    pub dom_m: f64,
}

/// The map's points: every row with a drawn start, with the boundaries along its direction.
pub fn success_map(base: &ScenarioConfig, rows: &[&str]) -> Result<Vec<MapPoint>> {
    let scenario = base.validate().map_err(|e| anyhow!("the sweep's scenario: {e}"))?;
    // The region of the planner that the episodes run (its keep-out and margin), as
    // `stringnet dominance` reports it by default.
    let inputs = region_inputs(&scenario, Mode::Planner, 8.0, 0.1)?;
    let col = |name: &str| column(name).ok_or_else(|| anyhow!("results.csv has no column {name}"));
    let (outcome, theta, phi, dist) =
        (col("outcome")?, col("direction_theta_deg")?, col("direction_phi_deg")?, col("start_distance_m")?);
    let mut points = Vec::new();
    for r in rows {
        let f = split_csv(r);
        let num = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok());
        let (Some(episode), Some(t), Some(ph), Some(d)) =
            (f.first().and_then(|e| e.parse::<u64>().ok()), num(theta), num(phi), num(dist))
        else {
            continue;
        };
        points.push(MapPoint {
            episode,
            outcome: f.get(outcome).cloned().unwrap_or_default(),
            theta_deg: t,
            phi_deg: ph,
            start_distance_m: d,
            dom_est_m: f64::NAN,
            dom_m: f64::NAN,
        });
    }
    let dirs: Vec<Vec3> = points
        .iter()
        .map(|q| {
            let (t, ph) = (q.theta_deg.to_radians(), q.phi_deg.to_radians());
            Vec3::new(t.sin() * ph.cos(), t.sin() * ph.sin(), t.cos())
        })
        .collect();
    let est = estimated_boundaries(&dirs, &inputs.defenders_m, &inputs.params)?;
    let tru = true_boundaries(&dirs, &inputs.defenders_m, &inputs.plane_slots_in_body, &inputs.params)?;
    for (q, (e, t)) in points.iter_mut().zip(est.iter().zip(&tru)) {
        q.dom_est_m = e.boundary_m;
        q.dom_m = t.boundary_m;
    }
    Ok(points)
}

/// The map as CSV.
pub fn csv(points: &[MapPoint]) -> String {
    let mut s = String::from(
        "episode,outcome,direction_theta_deg,direction_phi_deg,start_distance_m,dom_est_boundary_m,dom_boundary_m,in_dom_est,in_dom\n",
    );
    for q in points {
        // Writing into a String cannot fail.
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{}",
            q.episode,
            q.outcome,
            q.theta_deg,
            q.phi_deg,
            q.start_distance_m,
            q.dom_est_m,
            q.dom_m,
            u8::from(q.start_distance_m >= q.dom_est_m),
            u8::from(q.start_distance_m >= q.dom_m)
        );
    }
    s
}

fn outcome_colour(outcome: &str) -> RGBColor {
    match outcome {
        "herded" => RGBColor(30, 150, 60),
        "breached" => RGBColor(210, 30, 30),
        "timeout" => RGBColor(240, 150, 0),
        "rejected" => RGBColor(150, 150, 150),
        _ => RGBColor(140, 40, 170),
    }
}

/// Draws the map: start distance against the direction's azimuth, one dot per episode coloured
/// by outcome, and the two boundaries along each episode's direction.
pub fn draw(path: &Path, title: &str, points: &[MapPoint]) -> Result<()> {
    let y_max = points
        .iter()
        .flat_map(|q| [q.start_distance_m, q.dom_est_m, q.dom_m])
        .filter(|v| v.is_finite())
        .fold(100.0_f64, f64::max)
        * 1.05;
    render_png(path, (1400, 800), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(-180.0..180.0, 0.0..y_max)
            .map_err(draw_error)?;
        chart
            .configure_mesh()
            .x_desc("azimuth φ of the start direction from P [deg]")
            .y_desc("start distance of the swarm centre from P [m]")
            .label_style((FONT, 16))
            .draw()
            .map_err(draw_error)?;
        let est = RGBColor(40, 80, 220);
        chart
            .draw_series(
                points.iter().map(|q| TriangleMarker::new((q.phi_deg, q.dom_est_m), 4, est.filled())),
            )
            .map_err(draw_error)?
            .label("∂Dom_est along the direction (eq. 16)")
            .legend(move |(x, y)| TriangleMarker::new((x, y), 5, est.filled()));
        chart
            .draw_series(points.iter().map(|q| Cross::new((q.phi_deg, q.dom_m), 4, BLACK.stroke_width(1))))
            .map_err(draw_error)?
            .label("∂Dom along the direction (exact)")
            .legend(|(x, y)| Cross::new((x, y), 5, BLACK.stroke_width(1)));
        let mut names: Vec<&str> = points.iter().map(|q| q.outcome.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        for name in names {
            let colour = outcome_colour(name);
            let count = points.iter().filter(|q| q.outcome == name).count();
            chart
                .draw_series(
                    points
                        .iter()
                        .filter(|q| q.outcome == name)
                        .map(|q| Circle::new((q.phi_deg, q.start_distance_m), 4, colour.filled())),
                )
                .map_err(draw_error)?
                .label(format!("{name} ({count})"))
                .legend(move |(x, y)| Circle::new((x, y), 5, colour.filled()));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 16))
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(draw_error)?;
        Ok(())
    })
}

/// Writes `DIR/report/success_map.{csv,png}` for `rows` of the sweep of `base`.
pub fn write_report(dir: &Path, base: &ScenarioConfig, rows: &[&str]) -> Result<()> {
    let points = success_map(base, rows)?;
    let herded = points.iter().filter(|q| q.outcome == "herded").count();
    let title = format!(
        "Success map, scenario '{}': {} episodes, {} herded; boundaries of the defenders' layout",
        base.name,
        points.len(),
        herded
    );
    let mut staged = Staged::new(&dir.join("report"))?;
    staged.write("success_map.csv", csv(&points).as_bytes())?;
    let png = staged.path("success_map.png");
    draw(&png, &title, &points).context("drawing success_map.png")?;
    staged.commit()?;
    Ok(())
}
