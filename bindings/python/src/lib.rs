//! Python bindings of stringnet (module `stringnet._native`, wrapped by the `stringnet` package).
//!
//! The boundary converts errors to Python exceptions (`ScenarioError` naming the dotted field,
//! `ValueError` for bad arguments) and catches panics, so no input crashes the interpreter. Arrays
//! cross as little-endian `bytes` that the Python layer views with `numpy.frombuffer`. The mission
//! is reached through [`bridge`] only (docs/paper_map.md, "Python bindings (issue 13)").

pub mod analysis;
pub mod bridge;
pub mod observation;
pub mod reward;
pub mod vector;

use bridge::{BridgeError, EnvSettings, Learner, LearningWorld, ScenarioSource};
use observation::ObservationLayout;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::{Mutex, MutexGuard};
use stringnet_math::Vec3;
use vector::WorldBatch;

create_exception!(_native, ScenarioError, PyValueError, "A scenario field or file is bad input.");

/// Runs `f`, turning a panic into `RuntimeError` (an internal error, never a crash).
fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|_| {
        Err(PyRuntimeError::new_err("stringnet internal error (a panic was caught); please report it"))
    })
}

pub(crate) fn to_py_err(py: Python<'_>, e: BridgeError) -> PyErr {
    match e {
        BridgeError::Scenario { message, field } => {
            let err = ScenarioError::new_err(message);
            // Setting an attribute on a fresh exception object cannot fail in practice; the
            // message names the field either way.
            let _ = err.value(py).setattr("field", field);
            err
        }
    }
}

/// `kind` is `"name"` (bundled name or path) or `"json"` (a dict serialised by the Python layer).
pub(crate) fn source(kind: &str, value: &str) -> PyResult<ScenarioSource> {
    match kind {
        "name" => Ok(ScenarioSource::NameOrPath(value.to_owned())),
        "json" => {
            let json: serde_json::Value = serde_json::from_str(value)
                .map_err(|e| PyValueError::new_err(format!("scenario dict is not plain data: {e}")))?;
            let text = toml::to_string(&json)
                .map_err(|e| ScenarioError::new_err(format!("<dict>: cannot be written as TOML: {e}")))?;
            Ok(ScenarioSource::Toml { source_name: "<dict>".to_owned(), text })
        }
        other => Err(PyValueError::new_err(format!("scenario kind {other:?}: must be \"name\" or \"json\""))),
    }
}

fn f64_bytes<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyBytes> {
    let bytes: Vec<u8> = values.iter().flat_map(|x| x.to_le_bytes()).collect();
    PyBytes::new(py, &bytes)
}

fn vec3s_from_bytes(actions: &[u8], expected: usize) -> PyResult<Vec<Vec3>> {
    if actions.len() != expected * 24 {
        return Err(PyValueError::new_err(format!(
            "actions: expected {expected} commands of 3 float64 ({} bytes), got {} bytes",
            expected * 24,
            actions.len()
        )));
    }
    let values: Vec<f64> = actions
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
        .collect();
    if !values.iter().all(|x| x.is_finite()) {
        return Err(PyValueError::new_err("actions: every command must be finite"));
    }
    Ok(values.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect())
}

/// The bundled scenarios' names.
#[pyfunction]
fn bundled_scenarios() -> Vec<&'static str> {
    bridge::bundled_names()
}

/// Runs a scenario to its end; returns a dict of JSON texts and little-endian float64 bytes.
#[pyfunction]
#[pyo3(signature = (kind, value, seed=None))]
fn run<'py>(py: Python<'py>, kind: &str, value: &str, seed: Option<u64>) -> PyResult<Bound<'py, PyDict>> {
    guarded(|| {
        let src = source(kind, value)?;
        let arrays = py
            .detach(|| catch_unwind(AssertUnwindSafe(|| bridge::load(&src, seed).and_then(bridge::run))))
            .map_err(|_| PyRuntimeError::new_err("stringnet internal error (a panic was caught)"))?
            .map_err(|e| to_py_err(py, e))?;
        let d = PyDict::new(py);
        d.set_item("summary_json", arrays.summary_json)?;
        d.set_item("net_json", arrays.net_json)?;
        d.set_item("events_json", arrays.events_json)?;
        d.set_item("t", f64_bytes(py, &arrays.t_s))?;
        d.set_item("positions", f64_bytes(py, &arrays.positions_m))?;
        d.set_item("velocities", f64_bytes(py, &arrays.velocities_mps))?;
        d.set_item("inputs", f64_bytes(py, &arrays.inputs_mps2))?;
        d.set_item("roles", PyList::new(py, arrays.roles)?)?;
        d.set_item("ids", PyList::new(py, arrays.ids)?)?;
        Ok(d)
    })
}

/// K learning worlds of one scenario, stepped together (rayon).
#[pyclass(module = "stringnet._native")]
struct Batch {
    /// Behind a mutex so the class is `Sync` (a mission is `Send` only).
    batch: Mutex<WorldBatch>,
    dim: usize,
    n_learners: usize,
}

impl Batch {
    fn lock(&self) -> PyResult<MutexGuard<'_, WorldBatch>> {
        self.batch
            .lock()
            .map_err(|_| PyRuntimeError::new_err("stringnet internal error: a batch step panicked earlier"))
    }
}

#[pymethods]
impl Batch {
    #[new]
    #[pyo3(signature = (kind, value, seed, num_worlds, learner, steps_per_action, sensing_radius_m, max_neighbours, max_faces, auto_reset))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        kind: &str,
        value: &str,
        seed: Option<u64>,
        num_worlds: usize,
        learner: &str,
        steps_per_action: u32,
        sensing_radius_m: f64,
        max_neighbours: usize,
        max_faces: usize,
        auto_reset: bool,
    ) -> PyResult<Batch> {
        guarded(|| {
            let learner = match learner {
                "attackers" => Learner::Attackers,
                "defenders" => Learner::Defenders,
                other => {
                    return Err(PyValueError::new_err(format!(
                        "learner = {other:?}: must be \"attackers\" or \"defenders\""
                    )));
                }
            };
            if num_worlds == 0 || num_worlds > 4096 {
                return Err(PyValueError::new_err(format!("num_worlds = {num_worlds}: must be in 1..=4096")));
            }
            if steps_per_action == 0 {
                return Err(PyValueError::new_err("steps_per_action = 0: must be >= 1"));
            }
            if !(sensing_radius_m.is_finite() && sensing_radius_m > 0.0) {
                return Err(PyValueError::new_err(format!(
                    "sensing_radius_m = {sensing_radius_m}: must be finite and > 0"
                )));
            }
            if max_neighbours > 1024 || max_faces > 1024 {
                return Err(PyValueError::new_err("max_neighbours and max_faces: must be <= 1024"));
            }
            let layout = ObservationLayout { sensing_radius_m, max_neighbours, max_faces };
            let settings = EnvSettings { learner, steps_per_action, layout };
            let scenario = bridge::load(&source(kind, value)?, seed).map_err(|e| to_py_err(py, e))?;
            let worlds = (0..num_worlds)
                .map(|_| LearningWorld::new(scenario.clone(), settings))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| to_py_err(py, e))?;
            let batch = WorldBatch::new(worlds, auto_reset);
            let n_learners = batch.first().map_or(0, LearningWorld::n_learners);
            Ok(Batch { batch: Mutex::new(batch), dim: layout.dim(), n_learners })
        })
    }

    /// Resets every world (world k with seed `seed + k`).
    fn reset(&mut self, py: Python<'_>, seed: u64) -> PyResult<()> {
        guarded(|| self.lock()?.reset(seed).map_err(|e| to_py_err(py, e)))
    }

    /// One control step; `actions` is `K × n_learners × 3` float64 bytes. Returns
    /// `(rewards bytes, terminated, truncated, outcomes)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &[u8],
    ) -> PyResult<(Bound<'py, PyBytes>, Vec<bool>, Vec<bool>, Vec<Option<&'static str>>)> {
        guarded(|| {
            let mut guard = self.lock()?;
            let actions = vec3s_from_bytes(actions, guard.len() * self.n_learners)?;
            let batch = &mut *guard;
            let step = py
                .detach(|| catch_unwind(AssertUnwindSafe(|| batch.step(&actions))))
                .map_err(|_| PyRuntimeError::new_err("stringnet internal error (a panic was caught)"))?
                .map_err(|e| to_py_err(py, e))?;
            let rewards: Vec<f64> = step.steps.iter().flat_map(|s| s.rewards.iter().copied()).collect();
            Ok((
                f64_bytes(py, &rewards),
                step.steps.iter().map(|s| s.terminated).collect(),
                step.steps.iter().map(|s| s.truncated).collect(),
                step.steps.iter().map(|s| s.outcome).collect(),
            ))
        })
    }

    /// Observations, `K × n_learners × obs_dim` float32 little-endian bytes.
    fn observe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        guarded(|| {
            let mut guard = self.lock()?;
            let mut out = vec![0.0f32; guard.len() * self.n_learners * self.dim];
            let (batch, dim) = (&mut *guard, self.dim);
            py.detach(|| batch.observe(dim, &mut out));
            let bytes: Vec<u8> = out.iter().flat_map(|x| x.to_le_bytes()).collect();
            Ok(PyBytes::new(py, &bytes))
        })
    }

    /// Simulated time [s] of every world.
    fn times_s(&self) -> PyResult<Vec<f64>> {
        Ok(self.lock()?.times_s())
    }

    /// Number of worlds K.
    #[getter]
    fn num_worlds(&self) -> PyResult<usize> {
        Ok(self.lock()?.len())
    }

    /// Learning agents per world.
    #[getter]
    fn n_learners(&self) -> usize {
        self.n_learners
    }

    /// Agents of the other side per world.
    #[getter]
    fn n_others(&self) -> PyResult<usize> {
        Ok(self.lock()?.first().map_or(0, LearningWorld::n_others))
    }

    /// Floats per observation.
    #[getter]
    fn obs_dim(&self) -> usize {
        self.dim
    }

    /// The learning side's input bound ū [m/s²].
    #[getter]
    fn max_accel_mps2(&self) -> PyResult<f64> {
        Ok(self.lock()?.first().map_or(0.0, LearningWorld::max_accel_mps2))
    }
}

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add_function(wrap_pyfunction!(bundled_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::formation, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::min_defenders, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::dominance, m)?)?;
    m.add_class::<Batch>()?;
    Ok(())
}
