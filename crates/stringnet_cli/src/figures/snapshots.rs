//! `snapshots.png` of a run: four 3D panels like the paper's Fig. 7 — the planar net at the end of
//! gathering, the hemispherical net (when the morph to the sphere begins), the closed spherical net,
//! and the end of herding — with the agents' paths so far, the attached net, the swarm's
//! connectivity ball `B_ρac(r_ac)`, `P` and `S`.

use super::net3d::{Camera, FaceStyle, Framing, Scene3d, draw_scene};
use super::render_png;
use anyhow::Result;
use plotters::prelude::*;
use std::path::Path;
use stringnet_math::Vec3;
use stringnet_sim::mission::{Event, Mission, StepReport};
use stringnet_sim::phases::PhaseName;

/// Paths are sampled every this many simulated seconds.
const PATH_SAMPLE_S: f64 = 1.0;

/// The state drawn in one panel.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct Panel {
    /// Which of the four stages it shows (0 gathering … 3 end).
    stage: u8,
    title: String,
    defenders_m: Vec<Vec3>,
    attackers_m: Vec<Vec3>,
    /// Every team's net (edges, faces by defender id), one colour per team.
    nets: Vec<stringnet_math::mesh::NetTopology>,
    path_len: usize,
}

/// Net colours by team (cycled): the first is the one team's blue.
const TEAM_COLOURS: [RGBColor; 4] =
    [RGBColor(30, 60, 170), RGBColor(20, 140, 150), RGBColor(140, 60, 170), RGBColor(170, 110, 20)];

/// Collects paths and the four panel states while a mission runs (serialisable, for checkpoints).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct SnapshotCollector {
    attacker_paths: Vec<Vec<Vec3>>,
    defender_paths: Vec<Vec<Vec3>>,
    next_sample_s: f64,
    panels: Vec<Panel>,
}

impl SnapshotCollector {
    /// Starts collecting at the mission's initial state.
    pub fn new(mission: &Mission) -> Self {
        let mut c = Self {
            attacker_paths: vec![Vec::new(); mission.world.attackers.len()],
            defender_paths: vec![Vec::new(); mission.world.defenders.len()],
            next_sample_s: 0.0,
            panels: Vec::new(),
        };
        c.sample(mission);
        c
    }

    fn sample(&mut self, mission: &Mission) {
        let w = &mission.world;
        for (path, a) in self.attacker_paths.iter_mut().zip(&w.attackers) {
            path.push(a.position_m);
        }
        for (path, d) in self.defender_paths.iter_mut().zip(&w.defenders) {
            path.push(d.position_m);
        }
        self.next_sample_s = w.t_s + PATH_SAMPLE_S;
    }

    /// Captures stage `stage` (a later capture of the same stage replaces it: the closed-net panel
    /// shows the last team's closure, so every team's net is in it).
    fn capture(&mut self, mission: &Mission, stage: u8, title: String) {
        self.sample(mission);
        let w = &mission.world;
        let panel = Panel {
            stage,
            title,
            defenders_m: w.defenders.iter().map(|d| d.position_m).collect(),
            attackers_m: w.attackers.iter().map(|a| a.position_m).collect(),
            nets: w
                .teams
                .iter()
                .filter(|t| !t.net.topology.edges.is_empty())
                .map(|t| t.net.topology.clone())
                .collect(),
            path_len: self.attacker_paths.first().map_or(0, Vec::len),
        };
        match self.panels.iter_mut().find(|p| p.stage == stage) {
            Some(p) if stage == 2 => *p = panel,
            Some(_) => {}
            None => self.panels.push(panel),
        }
    }

    /// Observes one step.
    pub fn observe(&mut self, mission: &Mission, report: &StepReport) {
        let t = mission.world.t_s;
        for e in &report.events {
            match e {
                Event::PhaseChanged { to: PhaseName::Seeking, .. } => {
                    self.capture(mission, 0, format!("Gathering: planar StringNet (t = {t:.0} s)"));
                }
                Event::MorphStarted { .. } => {
                    self.capture(
                        mission,
                        1,
                        format!("Seeking/enclosing: hemispherical StringNet (t = {t:.0} s)"),
                    );
                }
                Event::PhaseChanged { to: PhaseName::Herding, .. } => {
                    self.capture(mission, 2, format!("Enclosing: closed spherical StringNet (t = {t:.0} s)"));
                }
                Event::Finished { outcome, .. } => {
                    self.capture(mission, 3, format!("End: {} (t = {t:.0} s)", outcome.as_str()));
                }
                _ => {}
            }
        }
        if t >= self.next_sample_s {
            self.sample(mission);
        }
    }

    /// Draws the panels (2 × 2) into a PNG at `path`.
    pub fn render(&self, mission: &Mission, path: &Path) -> Result<()> {
        let cfg = &mission.scenario.config;
        let p = Vec3::from_array(cfg.protected_area.centre_m);
        let s = Vec3::from_array(cfg.safe_area.centre_m);
        let camera = Camera::from_degrees(-58.0, 24.0);
        // One scale for all panels: the projected box of every path and of both spheres.
        let (mut lo, mut hi) = ((f64::INFINITY, f64::INFINITY), (f64::NEG_INFINITY, f64::NEG_INFINITY));
        let mut grow = |q: Vec3, r: f64| {
            let (x, y, _) = camera.project(q);
            lo = (lo.0.min(x - r), lo.1.min(y - r));
            hi = (hi.0.max(x + r), hi.1.max(y + r));
        };
        grow(p, cfg.protected_area.radius_m);
        grow(s, cfg.safe_area.radius_m);
        for q in self.attacker_paths.iter().chain(&self.defender_paths).flatten() {
            grow(*q, 0.0);
        }
        let centre = camera.unproject(0.5 * (lo.0 + hi.0), 0.5 * (lo.1 + hi.1));
        let half_extent = 0.5 * (hi.0 - lo.0).max(hi.1 - lo.1) * 1.04;
        let framing = Framing::Fixed { centre, half_extent };
        render_png(path, (1400, 1300), |root| {
            let cells = root.split_evenly((2, 2));
            for (cell, panel) in cells.iter().zip(&self.panels) {
                let mut scene = Scene3d::new();
                scene.wire_sphere(p, cfg.protected_area.radius_m, (6, 5), RGBColor(110, 110, 110));
                scene.label(p, "P", RGBColor(60, 60, 60));
                scene.wire_sphere(s, cfg.safe_area.radius_m, (8, 7), RGBColor(40, 160, 60));
                scene.label(s, "S", RGBColor(20, 120, 40));
                for path in &self.defender_paths {
                    scene.polyline(&path[..panel.path_len.min(path.len())], RGBColor(120, 150, 230), 1);
                }
                for path in &self.attacker_paths {
                    scene.polyline(&path[..panel.path_len.min(path.len())], RGBColor(230, 120, 120), 1);
                }
                for (k, net) in panel.nets.iter().enumerate() {
                    let colour = TEAM_COLOURS[k % TEAM_COLOURS.len()];
                    let light = RGBColor(
                        colour.0.saturating_add(60),
                        colour.1.saturating_add(70),
                        colour.2.saturating_add(60),
                    );
                    scene.faces(
                        &panel.defenders_m,
                        &net.faces,
                        FaceStyle { color: light, alpha: 0.25, shade: true },
                    );
                    scene.edges(&panel.defenders_m, &net.edges, colour, 1);
                }
                scene.points(&panel.defenders_m, RGBColor(20, 50, 200), 3);
                scene.points(&panel.attackers_m, RGBColor(210, 30, 30), 3);
                // The ρ_ac ball around the swarm's centre means something for one team only.
                if panel.nets.len() <= 1 {
                    let swarm_centre =
                        panel.attackers_m.iter().sum::<Vec3>() / panel.attackers_m.len().max(1) as f64;
                    scene.wire_sphere(
                        swarm_centre,
                        cfg.stringnet.swarm_radius_m,
                        (4, 3),
                        RGBColor(235, 160, 160),
                    );
                }
                draw_scene(cell, &scene, &camera, framing, Some(&panel.title), true)?;
            }
            Ok(())
        })
    }
}
