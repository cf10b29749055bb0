//! Python bindings of `slung-core`: conversion and error mapping only, no physics.

mod convert;
mod errors;
mod run;

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use slung_core::config::{read_at, schema as core_schema, to_value as core_to_value, Path};
use slung_core::control::{AdaptiveConfig, GeometricConfig, MsscConfig, PidConfig};
use slung_core::run_config::InitialState;
use slung_core::{ControllerSpec, Disturbance, Plant, PlantParams, RunConfig, SimSettings};

use convert::{field_info, to_python, to_value};

/// A configuration block that sits at `path` (`plant`, `controller`) from Python data.
fn read_block<T: slung_core::config::Config>(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    path: &str,
) -> PyResult<T> {
    read_at(&to_value(obj)?, &Path::root().key(path))
        .map_err(|e| errors::with_given_value(py, errors::to_py(py, e), obj, path))
}

fn build_plant(py: Python<'_>, plant: &Bound<'_, PyAny>) -> PyResult<Plant> {
    Plant::new(read_block::<PlantParams>(py, plant, "plant")?).map_err(|e| errors::to_py(py, e))
}

fn vector3(
    py: Python<'_>,
    values: Option<Vec<f64>>,
    name: &str,
) -> PyResult<nalgebra::Vector3<f64>> {
    match values {
        None => Ok(nalgebra::Vector3::zeros()),
        Some(v) if v.len() == 3 => Ok(nalgebra::Vector3::new(v[0], v[1], v[2])),
        Some(v) => Err(errors::parameter(
            py,
            name,
            &format!("{} values", v.len()),
            "3 values (x, y, z)",
        )),
    }
}

/// Checks a whole run configuration in one call, as `simulate` would, without running it.
/// Returns the configuration with every default filled in (`config`), the memory the run
/// would hold with its whole log kept (`memory_bytes`) and, for the FT-MSSC, the stability
/// theorem's conditions its settings break (`theory_violations`). `source` (a scenario
/// file) is named in errors, and set as their `file`.
#[pyfunction]
#[pyo3(signature = (config, source=None))]
fn validate_config(
    py: Python<'_>,
    config: &Bound<'_, PyAny>,
    source: Option<&str>,
) -> PyResult<PyObject> {
    let with_file = |e: PyErr| {
        let _ = e.value(py).setattr("file", source);
        e
    };
    let run: RunConfig = run::read_config(py, config, source).map_err(with_file)?;
    let normalised = core_to_value(&run);
    let violations = match &run.controller {
        ControllerSpec::Mssc(c) => c.theory_violations(),
        ControllerSpec::OpenLoop(_) | ControllerSpec::Geometric(_) | ControllerSpec::Pid(_) => {
            Vec::new()
        }
    };
    let sim = slung_core::Simulation::new(run).map_err(|e| {
        with_file(errors::with_given_value(
            py,
            errors::to_py_from(py, &e, source),
            config,
            "",
        ))
    })?;
    let out = PyDict::new(py);
    out.set_item("config", to_python(py, &normalised)?)?;
    out.set_item("memory_bytes", sim.memory_bytes())?;
    out.set_item("theory_violations", violations)?;
    Ok(out.into_any().unbind())
}

/// The default parameters of every configuration block, as plain dicts.
#[pyfunction]
fn defaults(py: Python<'_>) -> PyResult<PyObject> {
    let out = PyDict::new(py);
    out.set_item(
        "plant",
        to_python(py, &core_to_value(&PlantParams::default()))?,
    )?;
    out.set_item(
        "settings",
        to_python(py, &core_to_value(&SimSettings::default()))?,
    )?;
    out.set_item(
        "initial",
        to_python(py, &core_to_value(&InitialState::default()))?,
    )?;
    out.set_item(
        "controller",
        to_python(py, &core_to_value(&MsscConfig::default()))?,
    )?;
    out.set_item(
        "adaptive",
        to_python(py, &core_to_value(&AdaptiveConfig::default()))?,
    )?;
    out.set_item(
        "geometric",
        to_python(py, &core_to_value(&GeometricConfig::default()))?,
    )?;
    out.set_item("pid", to_python(py, &core_to_value(&PidConfig::default()))?)?;
    out.set_item(
        "nominal_hover_speed",
        slung_core::params::NOMINAL_HOVER_SPEED,
    )?;
    Ok(out.into_any().unbind())
}

/// Every field of the run configuration: path, kind, rule, unit, default, meaning.
#[pyfunction]
fn schema(py: Python<'_>) -> PyResult<Vec<PyObject>> {
    core_schema::<RunConfig>()
        .iter()
        .map(|f| field_info(py, f))
        .collect()
}

/// Checks an FT-MSSC configuration (the `[controller]` block without its `kind`);
/// returns the conditions of the stability theorem it breaks (empty when none).
#[pyfunction]
fn controller_violations(py: Python<'_>, controller: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    Ok(read_block::<MsscConfig>(py, controller, "controller")?.theory_violations())
}

/// The hover trim speed of a plant [rad/s].
#[pyfunction]
fn hover_speed(py: Python<'_>, plant: &Bound<'_, PyAny>) -> PyResult<f64> {
    Ok(build_plant(py, plant)?.hover_speed())
}

/// The plant state vector (17 + 3n values) of an initial-state description.
#[pyfunction]
fn initial_state<'py>(
    py: Python<'py>,
    plant: &Bound<'py, PyAny>,
    initial: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let plant = build_plant(py, plant)?;
    let init: InitialState = read_block(py, initial, "initial")?;
    let x = init
        .to_state(&plant, &Path::root().key("initial"))
        .map_err(|e| errors::to_py(py, e))?;
    Ok(PyArray1::from_vec(py, x))
}

/// The plant dynamics at one state: the state derivative under actuator rates `u`, a
/// disturbance (force [N], world; torque [N m], body) and wind [m/s], world, and the
/// derived quantities.
#[pyfunction]
#[pyo3(signature = (plant, state, u, force=None, torque=None, wind=None))]
fn plant_derivative<'py>(
    py: Python<'py>,
    plant: &Bound<'py, PyAny>,
    state: PyReadonlyArray1<'py, f64>,
    u: PyReadonlyArray1<'py, f64>,
    force: Option<Vec<f64>>,
    torque: Option<Vec<f64>>,
    wind: Option<Vec<f64>>,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyDict>)> {
    let plant = build_plant(py, plant)?;
    let x = state.as_slice()?;
    let u = u.as_slice()?;
    let count = |name: &str, got: usize, expected: usize| {
        errors::parameter(
            py,
            name,
            &format!("{got} values"),
            &format!("{expected} values"),
        )
    };
    if x.len() != plant.n_states() {
        return Err(count("state", x.len(), plant.n_states()));
    }
    if u.len() != plant.n_actuators() {
        return Err(count("u", u.len(), plant.n_actuators()));
    }
    let dist = Disturbance {
        force: vector3(py, force, "force")?,
        torque: vector3(py, torque, "torque")?,
        wind: vector3(py, wind, "wind")?,
    };
    let mut dx = vec![0.0; x.len()];
    let rates = plant.derivative(x, u, &dist, &mut dx);
    let extra = PyDict::new(py);
    extra.set_item("tension", rates.tension)?;
    extra.set_item("force_body", rates.force_body.as_slice().to_vec())?;
    extra.set_item("torque_body", rates.torque_body.as_slice().to_vec())?;
    extra.set_item("payload_accel", rates.payload_accel.as_slice().to_vec())?;
    extra.set_item("energy", plant.energy(x))?;
    extra.set_item("rotor_power", plant.rotor_power(x))?;
    Ok((PyArray1::from_vec(py, dx), extra))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Load numpy's C API now: loaded lazily, a pending Ctrl-C could fail it mid-run.
    PyArray1::<f64>::zeros(m.py(), 0, false).readonly();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(run::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(run::simulate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(run::run_statuses, m)?)?;
    m.add_class::<run::Run>()?;
    m.add_function(wrap_pyfunction!(validate_config, m)?)?;
    m.add_function(wrap_pyfunction!(defaults, m)?)?;
    m.add_function(wrap_pyfunction!(schema, m)?)?;
    m.add_function(wrap_pyfunction!(controller_violations, m)?)?;
    m.add_function(wrap_pyfunction!(hover_speed, m)?)?;
    m.add_function(wrap_pyfunction!(initial_state, m)?)?;
    m.add_function(wrap_pyfunction!(plant_derivative, m)?)?;
    Ok(())
}
