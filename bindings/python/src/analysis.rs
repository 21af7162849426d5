//! `formation`, `min_defenders` and `dominance` as Python functions, mirroring the CLI's
//! `stringnet formation`, `stringnet min-defenders` and `stringnet dominance --paper` (same library
//! calls, same argument checks, dicts of the same keys as their `--json` output).

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use stringnet_math::Vec3;
use stringnet_math::dominance::{
    DominanceParams, direction_angles_rad, estimated_boundaries, fibonacci_directions, true_boundaries,
};
use stringnet_math::formation::Formations;
use stringnet_math::mesh::{NetTopology, max_edge_length, mean_edge_length};
use stringnet_math::min_defenders::{
    RadiusRule, StartRule, TABLE_MAX_N, min_defenders as algorithm_1, sphere_radius_m,
};
use stringnet_math::param::{ParamError, non_negative, positive};
use stringnet_math::thomson;

/// Fewer points have no closed net; more make the stored configurations run out.
const DEFENDERS_RANGE: std::ops::RangeInclusive<usize> = 4..=1000;

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn param(e: ParamError) -> PyErr {
    value_error(e)
}

/// A formation of `defenders` slots (`shape`: sphere, hemisphere or plane) at radius `radius_m`;
/// with `max_edge_m` the plane takes the Lemma 1 bound `k_pl = R̄_sb / R_hs^max` and the result
/// says whether Condition 1 holds.
#[pyfunction]
#[pyo3(signature = (shape, defenders, radius_m=1.0, max_edge_m=None))]
pub fn formation<'py>(
    py: Python<'py>,
    shape: &str,
    defenders: usize,
    radius_m: f64,
    max_edge_m: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    if !DEFENDERS_RANGE.contains(&defenders) {
        return Err(value_error(format!("defenders = {defenders}: must be in 4..=1000")));
    }
    positive("radius_m", radius_m).map_err(param)?;
    if let Some(r) = max_edge_m {
        positive("max_edge_m", r).map_err(param)?;
    }
    let unit = thomson::configuration(defenders).map_err(value_error)?;
    let f = Formations::from_unit_sphere(&unit.points, radius_m, 1.0).map_err(value_error)?;
    let k_pl_bound = max_edge_m.map(|r| f.k_pl_bound(r)).transpose().map_err(value_error)?;
    let k_pl = k_pl_bound.unwrap_or(1.0);
    let f = f.with_k_pl(k_pl).map_err(value_error)?;
    let (points, net): (&[Vec3], &NetTopology) = match shape {
        "sphere" => (&f.sphere_in_body, &f.closed_net),
        "hemisphere" => (&f.hemisphere_in_body, &f.open_net),
        "plane" => (&f.plane_in_body, &f.open_net),
        other => {
            return Err(value_error(format!(
                "shape = {other:?}: must be \"sphere\", \"hemisphere\" or \"plane\""
            )));
        }
    };
    let no_edges = || value_error(format!("the {shape} net of {defenders} defenders has no edges"));
    let max_edge = max_edge_length(points, &net.edges).ok_or_else(no_edges)?;
    let mean_edge = mean_edge_length(points, &net.edges).ok_or_else(no_edges)?;
    let d = PyDict::new(py);
    d.set_item("shape", shape)?;
    d.set_item("n", defenders)?;
    d.set_item("radius_m", radius_m)?;
    d.set_item("k_pl", (shape == "plane").then_some(k_pl))?;
    d.set_item("k_pl_bound", k_pl_bound)?;
    d.set_item("energy", (shape == "sphere").then_some(f.energy_unit))?;
    d.set_item("positions", points.iter().map(|p| p.to_array()).collect::<Vec<_>>())?;
    d.set_item("edges", net.edges.clone())?;
    d.set_item("faces", net.faces.clone())?;
    d.set_item("max_edge_m", max_edge)?;
    d.set_item("mean_edge_m", mean_edge)?;
    d.set_item("max_edge_limit_m", max_edge_m)?;
    d.set_item("condition1_holds", max_edge_m.map(|r| max_edge < r))?;
    Ok(d)
}

/// Algorithm 1: the fewest defenders whose closed net keeps every edge below `max_edge_m` around a
/// swarm of radius `rho_ac_m` (`start`: four, fit or table; `radius_rule`: conservative or paper).
#[pyfunction]
#[pyo3(signature = (rho_ac_m, max_edge_m, tracking_error_m=10.0, start="fit", radius_rule="conservative"))]
pub fn min_defenders<'py>(
    py: Python<'py>,
    rho_ac_m: f64,
    max_edge_m: f64,
    tracking_error_m: f64,
    start: &str,
    radius_rule: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let rho_ac = positive("rho_ac_m", rho_ac_m).map_err(param)?;
    let max_edge = positive("max_edge_m", max_edge_m).map_err(param)?;
    let b_d = non_negative("tracking_error_m", tracking_error_m).map_err(param)?;
    let rule = match radius_rule {
        "conservative" => RadiusRule::Conservative,
        "paper" => RadiusRule::Paper,
        other => {
            return Err(value_error(format!(
                "radius_rule = {other:?}: must be \"conservative\" or \"paper\""
            )));
        }
    };
    let (start_rule, max_n) = match start {
        "four" => (StartRule::Four, *DEFENDERS_RANGE.end()),
        "fit" => (StartRule::MeanEdgeFit, *DEFENDERS_RANGE.end()),
        "table" => (StartRule::Table, TABLE_MAX_N),
        other => {
            return Err(value_error(format!("start = {other:?}: must be \"four\", \"fit\" or \"table\"")));
        }
    };
    let rho_sn = sphere_radius_m(rule, rho_ac, b_d, max_edge).map_err(param)?;
    let m = algorithm_1(max_edge, rho_sn, start_rule, max_n).map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("n_defenders", m.n_defenders)?;
    d.set_item("rho_sn_m", m.rho_sn_m)?;
    d.set_item("max_edge_ratio", m.max_edge_ratio)?;
    d.set_item("limit_ratio", m.limit_ratio)?;
    d.set_item("formations_evaluated", m.formations_evaluated)?;
    d.set_item("start", m.start)?;
    d.set_item("start_rule", start)?;
    d.set_item("radius_rule", radius_rule)?;
    d.set_item("rho_ac_m", rho_ac)?;
    d.set_item("max_edge_m", max_edge)?;
    d.set_item("tracking_error_m", b_d)?;
    Ok(d)
}

/// The dominance region `Dom` and its estimate `Dom_est` (paper §V) of a scenario, per direction of
/// a Fibonacci sphere of `directions` points: the region of `run`'s planner (its keep-out), or with
/// `paper` the paper's definition, as `stringnet dominance [--paper]`. `scenario` is the (kind,
/// value) pair of the Python layer.
#[pyfunction]
#[pyo3(signature = (kind, value, directions=64, delta=8.0, tolerance_m=0.1, paper=false))]
pub fn dominance<'py>(
    py: Python<'py>,
    kind: &str,
    value: &str,
    directions: usize,
    delta: f64,
    tolerance_m: f64,
    paper: bool,
) -> PyResult<Bound<'py, PyDict>> {
    if !(1..=100_000).contains(&directions) {
        return Err(value_error(format!("directions = {directions}: must be in 1..=100000")));
    }
    let scenario =
        crate::bridge::load(&crate::source(kind, value)?, None).map_err(|e| crate::to_py_err(py, e))?;
    let (defenders, slots, config) = crate::bridge::dominance_inputs(&scenario, paper, delta, tolerance_m)
        .map_err(|e| crate::to_py_err(py, e))?;
    let params = DominanceParams::new(&config).map_err(param)?;
    let dirs = fibonacci_directions(directions).map_err(param)?;
    let (est, tru) = py
        .detach(|| {
            let est = estimated_boundaries(&dirs, &defenders, &params)?;
            let tru = true_boundaries(&dirs, &defenders, &slots, &params)?;
            Ok::<_, ParamError>((est, tru))
        })
        .map_err(param)?;
    let (theta, phi): (Vec<f64>, Vec<f64>) = dirs.iter().map(|u| direction_angles_rad(*u)).unzip();
    let d = PyDict::new(py);
    d.set_item("scenario", &scenario.config.name)?;
    d.set_item("mode", if paper { "paper" } else { "planner" })?;
    d.set_item("n_defenders", defenders.len())?;
    d.set_item("directions", dirs.iter().map(|u| u.to_array()).collect::<Vec<_>>())?;
    d.set_item("theta_rad", theta)?;
    d.set_item("phi_rad", phi)?;
    d.set_item("r_est_m", est.iter().map(|e| e.boundary_m).collect::<Vec<_>>())?;
    d.set_item("r_true_m", tru.iter().map(|t| t.boundary_m).collect::<Vec<_>>())?;
    d.set_item("r_true_lower_m", tru.iter().map(|t| t.lower_bound_m).collect::<Vec<_>>())?;
    d.set_item("certified", tru.iter().map(|t| t.certified).collect::<Vec<_>>())?;
    Ok(d)
}
