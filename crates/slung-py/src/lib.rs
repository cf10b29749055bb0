//! Python bindings of `slung-core`: conversion and error mapping only, no physics.

mod convert;
mod errors;
mod run;

use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use slung_core::config::Value;
use slung_core::config::{read_at, schema as core_schema, to_value as core_to_value, Path};
use slung_core::control::{AdaptiveConfig, GeometricConfig, MsscConfig, PidConfig};
use slung_core::reference::ShaperConfig;
use slung_core::run_config::InitialState;
use slung_core::schedule::LinearSchedule;
use slung_core::turbulence::{ComponentFilter, Dryden, NOISE_PER_SAMPLE};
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

/// Dryden turbulence about the wind `mean` [m/s] (world frame) with intensities `sigma`
/// (u, v, w) [m/s], length scales `length_scale` [m] and airspeed `airspeed` [m/s],
/// sampled every `step` [s]: one sample (x, y, z) [m/s] per row of `noise`, which holds 5
/// standard normal draws per row (u, v, v, w, w; row 0 draws the stationary first state).
#[pyfunction]
fn dryden_wind<'py>(
    py: Python<'py>,
    noise: PyReadonlyArray2<'py, f64>,
    mean: [f64; 3],
    sigma: [f64; 3],
    length_scale: [f64; 3],
    airspeed: f64,
    step: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    if noise.shape()[1] != NOISE_PER_SAMPLE {
        return Err(errors::parameter(
            py,
            "noise",
            &format!("an array of shape {:?}", noise.shape()),
            "an array of shape (N, 5)",
        ));
    }
    let dryden = Dryden {
        mean,
        sigma,
        length_scale,
        airspeed,
        step,
    };
    let noise = noise.as_slice()?;
    let rows = py.allow_threads(|| dryden.wind(noise));
    Ok(PyArray2::from_vec2(
        py,
        &rows.iter().map(|r| r.to_vec()).collect::<Vec<_>>(),
    )?)
}

/// The exact discrete filter of one Dryden component (`form`: "longitudinal" or
/// "transverse") with intensity `sigma` [m/s], length scale `length` [m], airspeed
/// `airspeed` [m/s] and step `step` [s]: `transition`, `noise_gain`, `initial_gain` (2x2)
/// and `output` (2) of s_{k+1} = transition s_k + noise_gain n_k, y_k = output . s_k,
/// s_0 = initial_gain n_0 (`dim` states used).
#[pyfunction]
fn dryden_filter(
    py: Python<'_>,
    form: &str,
    sigma: f64,
    length: f64,
    airspeed: f64,
    step: f64,
) -> PyResult<PyObject> {
    let f = match form {
        "longitudinal" => ComponentFilter::longitudinal(sigma, length, airspeed, step),
        "transverse" => ComponentFilter::transverse(sigma, length, airspeed, step),
        _ => {
            return Err(errors::parameter(
                py,
                "form",
                &format!("'{form}'"),
                "'longitudinal' or 'transverse'",
            ))
        }
    };
    let matrix =
        |m: &nalgebra::Matrix2<f64>| vec![vec![m[(0, 0)], m[(0, 1)]], vec![m[(1, 0)], m[(1, 1)]]];
    let out = PyDict::new(py);
    out.set_item("dim", f.dim)?;
    out.set_item("transition", matrix(&f.transition))?;
    out.set_item("noise_gain", matrix(&f.noise_gain))?;
    out.set_item("initial_gain", matrix(&f.initial_gain))?;
    out.set_item("output", vec![f.output[0], f.output[1]])?;
    Ok(out.into_any().unbind())
}

/// The wind schedule `wind` (a run configuration's `wind` block: times [s], rows (x, y, z)
/// [m/s], linear in between, held at the ends) at the times `t` [s]: the values a run sees.
#[pyfunction]
fn wind_values<'py>(
    py: Python<'py>,
    wind: &Bound<'py, PyAny>,
    t: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let schedule: LinearSchedule = read_block(py, wind, "wind")?;
    schedule
        .check_width(&Path::root().key("wind"), 3, "x, y, z [m/s]")
        .map_err(|e| errors::to_py(py, e))?;
    let t = t.as_slice()?;
    let mut values = vec![0.0; 3 * t.len()];
    for (&ti, w) in t.iter().zip(values.chunks_exact_mut(3)) {
        schedule.fill(ti, w);
    }
    PyArray1::from_vec(py, values).reshape([t.len(), 3])
}

/// The impulses of an input shaper (a `shaper` table): times [s] and amplitudes.
#[pyfunction]
fn shaper_impulses(py: Python<'_>, shaper: &Bound<'_, PyAny>) -> PyResult<(Vec<f64>, Vec<f64>)> {
    let impulses = read_block::<ShaperConfig>(py, shaper, "shaper")?.impulses();
    Ok((impulses.times, impulses.amplitudes))
}

/// A reference (a `reference` block, with its `kind`) evaluated at `times` [s]: arrays of
/// position, velocity, acceleration, jerk, snap (N, 3), yaw, yaw_rate, yaw_acceleration (N,).
#[pyfunction]
fn reference_samples<'py>(
    py: Python<'py>,
    reference: &Bound<'py, PyAny>,
    times: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    // Read as the `reference` block of a run configuration, so that errors name its path.
    let block = Value::Map(vec![("reference".to_string(), to_value(reference)?)]);
    let spec = RunConfig::from_value(&block)
        .map_err(|e| errors::with_given_value(py, errors::to_py(py, e), reference, "reference"))?
        .reference
        .ok_or_else(|| errors::parameter(py, "reference", "None", "a reference block"))?;
    let built = spec.build().map_err(|e| errors::to_py(py, e))?;
    let times = times.as_slice()?;
    let samples: Vec<_> = times.iter().map(|&t| built.sample(t)).collect();
    let triples = |f: &dyn Fn(&slung_core::reference::ReferenceSample) -> [f64; 3]| {
        let rows: Vec<Vec<f64>> = samples.iter().map(|s| f(s).to_vec()).collect();
        PyArray2::from_vec2(py, &rows)
    };
    let out = PyDict::new(py);
    let v3 = |v: &nalgebra::Vector3<f64>| [v.x, v.y, v.z];
    out.set_item("position", triples(&|s| v3(&s.position))?)?;
    out.set_item("velocity", triples(&|s| v3(&s.velocity))?)?;
    out.set_item("acceleration", triples(&|s| v3(&s.acceleration))?)?;
    out.set_item("jerk", triples(&|s| v3(&s.jerk))?)?;
    out.set_item("snap", triples(&|s| v3(&s.snap))?)?;
    let scalars = |f: &dyn Fn(&slung_core::reference::ReferenceSample) -> f64| {
        PyArray1::from_vec(py, samples.iter().map(f).collect())
    };
    out.set_item("yaw", scalars(&|s| s.yaw))?;
    out.set_item("yaw_rate", scalars(&|s| s.yaw_rate))?;
    out.set_item("yaw_acceleration", scalars(&|s| s.yaw_acceleration))?;
    Ok(out)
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
    m.add_function(wrap_pyfunction!(dryden_wind, m)?)?;
    m.add_function(wrap_pyfunction!(dryden_filter, m)?)?;
    m.add_function(wrap_pyfunction!(wind_values, m)?)?;
    m.add_function(wrap_pyfunction!(shaper_impulses, m)?)?;
    m.add_function(wrap_pyfunction!(reference_samples, m)?)?;
    Ok(())
}
