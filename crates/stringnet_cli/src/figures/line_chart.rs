//! 2D line charts: several labelled series of `(x, y)` points on linear axes with a legend.

use super::{FONT, draw_error};
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::ops::Range;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// A polyline through the points.
    Line,
    /// A filled dot at each point.
    Dots,
    /// A polyline and a dot at each point.
    LineAndDots,
}

/// One labelled series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// The points `(x, y)` in drawing order.
    pub points: Vec<(f64, f64)>,
    /// Line and dot colour.
    pub color: RGBColor,
    /// How the points are drawn.
    pub marker: Marker,
    /// Line width [px].
    pub width_px: u32,
}

/// A chart: title, axis labels, series, and optional fixed axis ranges.
#[derive(Debug, Clone)]
pub struct LineChart {
    /// Caption above the plot.
    pub title: String,
    /// Description of the x axis.
    pub x_label: String,
    /// Description of the y axis.
    pub y_label: String,
    /// The series, drawn in order (later ones on top).
    pub series: Vec<Series>,
    /// The x range; `None` fits the data.
    pub x_range: Option<Range<f64>>,
    /// The y range; `None` fits the data (with 5 % padding).
    pub y_range: Option<Range<f64>>,
}

/// The range of `values` padded by `pad` of its width on both sides (`0..1` when empty, a range
/// around the value when all are equal).
fn fitted_range(values: impl Iterator<Item = f64>, pad: f64) -> Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    if hi > lo {
        let width = hi - lo;
        (lo - pad * width)..(hi + pad * width)
    } else {
        // One value: centre it in a range of width max(|v|, 1).
        let half = 0.5 * lo.abs().max(1.0);
        (lo - half)..(hi + half)
    }
}

/// A tick label: the shortest of `v` to 6 decimals (`50`, `0.35`), never `50.0` or
/// `0.30000000000000004`.
fn tick_label(v: &f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_owned() } else { s.to_owned() }
}

/// Draws `chart` into `area` (axes, grid, series, legend in the upper right).
pub fn draw_line_chart<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, chart: &LineChart) -> Result<()> {
    let all = || chart.series.iter().flat_map(|s| s.points.iter().copied());
    let x_range = chart.x_range.clone().unwrap_or_else(|| fitted_range(all().map(|p| p.0), 0.0));
    let y_range = chart.y_range.clone().unwrap_or_else(|| fitted_range(all().map(|p| p.1), 0.05));
    let mut ctx = ChartBuilder::on(area)
        .caption(&chart.title, (FONT, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(x_range, y_range)
        .map_err(draw_error)?;
    ctx.configure_mesh()
        .x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .light_line_style(RGBColor(235, 235, 235))
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .draw()
        .map_err(draw_error)?;
    for s in &chart.series {
        let color = s.color;
        let points: Vec<(f64, f64)> =
            s.points.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
        let legend =
            move |(x, y): (i32, i32)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2));
        if matches!(s.marker, Marker::Line | Marker::LineAndDots) {
            ctx.draw_series(LineSeries::new(points.iter().copied(), color.stroke_width(s.width_px)))
                .map_err(draw_error)?
                .label(&s.label)
                .legend(legend);
        }
        if matches!(s.marker, Marker::Dots | Marker::LineAndDots) {
            let dots = ctx
                .draw_series(points.iter().map(|&p| Circle::new(p, 2, color.filled())))
                .map_err(draw_error)?;
            if s.marker == Marker::Dots {
                dots.label(&s.label).legend(move |(x, y)| Circle::new((x + 10, y), 3, color.filled()));
            }
        }
    }
    ctx.configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 15))
        .draw()
        .map_err(draw_error)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fitted_range_pads_and_survives_degenerate_input() {
        let r = fitted_range([1.0, 3.0].into_iter(), 0.05);
        assert!((r.start - 0.9).abs() < 1e-12 && (r.end - 3.1).abs() < 1e-12);
        assert_eq!(fitted_range(std::iter::empty(), 0.05), 0.0..1.0);
        assert_eq!(
            (tick_label(&50.0), tick_label(&0.30000000000000004), tick_label(&-0.0)),
            ("50".into(), "0.3".into(), "0".into())
        );
        let single = fitted_range([2.0, f64::NAN].into_iter(), 0.0);
        assert!(single.start < single.end);
    }
}
