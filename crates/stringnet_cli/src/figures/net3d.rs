//! 3D scenes — points, string edges, net faces, polylines (paths, axes) and wireframe spheres —
//! drawn through an orthographic camera with the painter's algorithm (far to near), so filled
//! faces hide what lies behind them and translucent ones tint it.
//!
//! Build a [`Scene3d`] from plain data (positions in any one frame, index lists for edges and
//! faces), choose a [`Camera`] (yaw, pitch) and a [`Framing`], and call [`draw_scene`] on a
//! plotters drawing area (a whole image or one panel of it).

use super::{FONT, draw_error};
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use stringnet_math::Vec3;

/// An orthographic camera looking at the scene from the direction
/// `(cos pitch cos yaw, cos pitch sin yaw, sin pitch)` (world `z` is up on screen for
/// `|pitch| < 90°`). Its screen axes are computed once, when it is made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// The screen's right unit vector in the world.
    right: Vec3,
    /// The screen's up unit vector in the world.
    up: Vec3,
    /// The unit vector from the scene toward the viewer (`right × up`).
    toward: Vec3,
}

impl Camera {
    /// A camera from yaw (azimuth of the viewing direction about world `z`) and pitch (its
    /// elevation above the `xy` plane) in degrees.
    pub fn from_degrees(yaw_deg: f64, pitch_deg: f64) -> Self {
        let (sy, cy) = yaw_deg.to_radians().sin_cos();
        let (sp, cp) = pitch_deg.to_radians().sin_cos();
        Self {
            right: Vec3::new(-sy, cy, 0.0),
            up: Vec3::new(-sp * cy, -sp * sy, cp),
            toward: Vec3::new(cp * cy, cp * sy, sp),
        }
    }

    /// The unit vector from the scene toward the viewer.
    pub fn toward_viewer(&self) -> Vec3 {
        self.toward
    }

    /// `(right, up, depth)` of `p`: screen coordinates in the scene's units and the distance
    /// toward the viewer (larger is nearer). `right × up = toward_viewer`.
    pub fn project(&self, p: Vec3) -> (f64, f64, f64) {
        (p.dot(self.right), p.dot(self.up), p.dot(self.toward))
    }

    /// A world point that projects to screen coordinates `(right, up)` (depth 0): the inverse of
    /// [`Camera::project`] on the screen plane, e.g. to centre a [`Framing::Fixed`] view.
    pub fn unproject(&self, right: f64, up: f64) -> Vec3 {
        right * self.right + up * self.up
    }
}

/// What part of the scene the panel shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Framing {
    /// A square view of half-width `half_extent` (scene units) around `centre` — use the same one
    /// in several panels to keep one scale.
    Fixed {
        /// The point shown at the centre of the panel.
        centre: Vec3,
        /// Half the side of the visible square.
        half_extent: f64,
    },
}

/// How a set of faces is filled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaceStyle {
    /// Base colour.
    pub color: RGBColor,
    /// Opacity in `[0, 1]` (1 = opaque).
    pub alpha: f64,
    /// Darken faces seen edge-on (a simple head-light shading) when true.
    pub shade: bool,
}

#[derive(Debug, Clone)]
enum Prim {
    Point { p: Vec3, color: RGBColor, radius_px: u32 },
    Segment { a: Vec3, b: Vec3, color: RGBColor, width_px: u32 },
    Triangle { v: [Vec3; 3], style: FaceStyle },
    Label { p: Vec3, text: String, color: RGBColor },
}

/// A list of primitives in one frame; the builders append and return `&mut Self` for chaining.
#[derive(Debug, Clone, Default)]
pub struct Scene3d {
    prims: Vec<Prim>,
}

impl Scene3d {
    /// An empty scene.
    pub fn new() -> Self {
        Self::default()
    }

    /// A dot of `radius_px` pixels at each point.
    pub fn points(&mut self, points: &[Vec3], color: RGBColor, radius_px: u32) -> &mut Self {
        self.prims.extend(points.iter().map(|&p| Prim::Point { p, color, radius_px }));
        self
    }

    /// A segment for each `[j, k]` of `edges` between `points[j]` and `points[k]` (indices out of
    /// range are skipped).
    pub fn edges(
        &mut self,
        points: &[Vec3],
        edges: &[[usize; 2]],
        color: RGBColor,
        width_px: u32,
    ) -> &mut Self {
        for &[j, k] in edges {
            if let (Some(&a), Some(&b)) = (points.get(j), points.get(k)) {
                self.prims.push(Prim::Segment { a, b, color, width_px });
            }
        }
        self
    }

    /// A filled triangle for each `[j, k, l]` of `faces` (indices out of range are skipped).
    pub fn faces(&mut self, points: &[Vec3], faces: &[[usize; 3]], style: FaceStyle) -> &mut Self {
        for &[j, k, l] in faces {
            if let (Some(&a), Some(&b), Some(&c)) = (points.get(j), points.get(k), points.get(l)) {
                self.prims.push(Prim::Triangle { v: [a, b, c], style });
            }
        }
        self
    }

    /// A polyline through `points` (a path, an axis, an arrow shaft).
    pub fn polyline(&mut self, points: &[Vec3], color: RGBColor, width_px: u32) -> &mut Self {
        for w in points.windows(2) {
            self.prims.push(Prim::Segment { a: w[0], b: w[1], color, width_px });
        }
        self
    }

    /// A wireframe sphere: `meridians` great circles through the poles (world `z`) and
    /// `parallels` circles of latitude, each drawn with 48 segments.
    pub fn wire_sphere(
        &mut self,
        centre: Vec3,
        radius: f64,
        (meridians, parallels): (usize, usize),
        color: RGBColor,
    ) -> &mut Self {
        const SEGMENTS: usize = 48;
        let circle = |f: &dyn Fn(f64) -> Vec3| -> Vec<Vec3> {
            (0..=SEGMENTS).map(|i| f(std::f64::consts::TAU * i as f64 / SEGMENTS as f64)).collect()
        };
        for m in 0..meridians {
            let phi = std::f64::consts::PI * m as f64 / meridians as f64;
            let (sf, cf) = phi.sin_cos();
            let pts = circle(&|t: f64| centre + radius * Vec3::new(t.cos() * cf, t.cos() * sf, t.sin()));
            self.polyline(&pts, color, 1);
        }
        for p in 1..=parallels {
            let lat = std::f64::consts::PI * (p as f64 / (parallels + 1) as f64 - 0.5);
            let (sl, cl) = lat.sin_cos();
            let pts = circle(&|t: f64| centre + radius * Vec3::new(cl * t.cos(), cl * t.sin(), sl));
            self.polyline(&pts, color, 1);
        }
        self
    }

    /// A text label anchored at `p`.
    pub fn label(&mut self, p: Vec3, text: &str, color: RGBColor) -> &mut Self {
        self.prims.push(Prim::Label { p, text: text.to_owned(), color });
        self
    }

    /// An arrow from `from` to `to` with a label at its tip (e.g. an orientation vector).
    pub fn arrow(&mut self, from: Vec3, to: Vec3, text: &str, color: RGBColor) -> &mut Self {
        self.polyline(&[from, to], color, 2);
        self.points(&[to], color, 3);
        self.label(to, text, color)
    }
}

/// Colour `c` scaled by `k` (shading) as an RGBA colour of opacity `alpha`.
fn shaded(c: RGBColor, k: f64, alpha: f64) -> RGBAColor {
    let s = |v: u8| (f64::from(v) * k).round().clamp(0.0, 255.0) as u8;
    RGBAColor(s(c.0), s(c.1), s(c.2), alpha.clamp(0.0, 1.0))
}

/// Draws `scene` into `area` seen by `camera`, with an optional title above it and, when
/// `axis_triad` is true, small world x/y/z arrows in the lower left corner.
pub fn draw_scene<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scene: &Scene3d,
    camera: &Camera,
    framing: Framing,
    title: Option<&str>,
    axis_triad: bool,
) -> Result<()> {
    let area = match title {
        Some(t) => area.titled(t, (FONT, 20)).map_err(draw_error)?,
        None => area.clone(),
    };
    let (w, h) = area.dim_in_pixel();
    let (centre_2d, half) = match framing {
        Framing::Fixed { centre, half_extent } => {
            let (x, y, _) = camera.project(centre);
            ((x, y), half_extent.abs().max(f64::MIN_POSITIVE))
        }
    };
    let scale = 0.5 * f64::from(w.min(h)) / half;
    let to_px = |p: Vec3| -> (i32, i32) {
        let (x, y, _) = camera.project(p);
        (
            (f64::from(w) / 2.0 + (x - centre_2d.0) * scale).round() as i32,
            (f64::from(h) / 2.0 - (y - centre_2d.1) * scale).round() as i32,
        )
    };
    let depth = |p: Vec3| camera.project(p).2;
    // Edges and points lying on a face must win the tie with it: bias them toward the viewer.
    let bias = 1e-3 * half;
    let view = camera.toward_viewer();
    let mut order: Vec<(f64, &Prim)> = scene
        .prims
        .iter()
        .map(|p| {
            let d = match p {
                Prim::Point { p, .. } => depth(*p) + 2.0 * bias,
                Prim::Label { .. } => f64::INFINITY,
                Prim::Segment { a, b, .. } => depth((*a + *b) / 2.0) + bias,
                Prim::Triangle { v, .. } => depth((v[0] + v[1] + v[2]) / 3.0),
            };
            (d, p)
        })
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (_, prim) in order {
        match prim {
            Prim::Point { p, color, radius_px } => {
                area.draw(&Circle::new(to_px(*p), *radius_px, color.filled())).map_err(draw_error)?;
            }
            Prim::Segment { a, b, color, width_px } => {
                area.draw(&PathElement::new(vec![to_px(*a), to_px(*b)], color.stroke_width(*width_px)))
                    .map_err(draw_error)?;
            }
            Prim::Triangle { v, style } => {
                let k = if style.shade {
                    let n = (v[1] - v[0]).cross(v[2] - v[0]).normalize_or_zero();
                    0.55 + 0.45 * n.dot(view).abs()
                } else {
                    1.0
                };
                let fill = shaded(style.color, k, style.alpha);
                area.draw(&Polygon::new(v.iter().map(|&q| to_px(q)).collect::<Vec<_>>(), fill.filled()))
                    .map_err(draw_error)?;
            }
            Prim::Label { p, text, color } => {
                let (x, y) = to_px(*p);
                area.draw(&Text::new(text.clone(), (x + 4, y - 16), (FONT, 15).into_font().color(color)))
                    .map_err(draw_error)?;
            }
        }
    }
    if axis_triad {
        draw_axis_triad(&area, camera, (45, h as i32 - 45), 30.0)?;
    }
    Ok(())
}

/// World x (red), y (green), z (blue) arrows of `len_px` pixels from `origin_px`, labelled.
fn draw_axis_triad<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    camera: &Camera,
    origin_px: (i32, i32),
    len_px: f64,
) -> Result<()> {
    let axes = [(Vec3::X, "x", RED), (Vec3::Y, "y", RGBColor(0, 150, 0)), (Vec3::Z, "z", BLUE)];
    for (axis, name, color) in axes {
        let (x, y, _) = camera.project(axis);
        let tip = (origin_px.0 + (x * len_px).round() as i32, origin_px.1 - (y * len_px).round() as i32);
        area.draw(&PathElement::new(vec![origin_px, tip], color.stroke_width(2))).map_err(draw_error)?;
        area.draw(&Text::new(name, (tip.0 + 2, tip.1 - 8), (FONT, 14).into_font().color(&color)))
            .map_err(draw_error)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camera_basis_is_right_handed_and_orthonormal() {
        let cam = Camera::from_degrees(37.0, 21.0);
        let (rx, ry, rz) = (cam.project(Vec3::X), cam.project(Vec3::Y), cam.project(Vec3::Z));
        let right = Vec3::new(rx.0, ry.0, rz.0);
        let up = Vec3::new(rx.1, ry.1, rz.1);
        let toward = Vec3::new(rx.2, ry.2, rz.2);
        assert!((right.length() - 1.0).abs() < 1e-12 && (up.length() - 1.0).abs() < 1e-12);
        assert!(right.dot(up).abs() < 1e-12);
        assert!((right.cross(up) - toward).length() < 1e-12);
        assert!((toward - cam.toward_viewer()).length() < 1e-12);
        // World z projects upward on screen for a camera above the horizon.
        assert!(cam.project(Vec3::Z).1 > 0.0);
    }

    #[test]
    fn builders_skip_out_of_range_indices() {
        let pts = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let mut s = Scene3d::new();
        s.edges(&pts, &[[0, 1], [1, 7]], BLACK, 1);
        let style = FaceStyle { color: BLUE, alpha: 0.3, shade: true };
        s.faces(&pts, &[[0, 1, 2], [0, 1, 9]], style);
        assert_eq!(s.prims.len(), 2);
        s.wire_sphere(Vec3::ZERO, 1.0, (3, 2), BLACK);
        assert_eq!(s.prims.len(), 2 + 5 * 48);
    }
}
