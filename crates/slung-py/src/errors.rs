//! The one place where core errors become Python exceptions: the classes of
//! `slung.errors`, imported as types.

use pyo3::prelude::*;
use pyo3::IntoPyObjectExt;
use slung_core::SlungError;

pyo3::import_exception!(slung.errors, ParameterError);
pyo3::import_exception!(slung.errors, DivergenceError);
pyo3::import_exception!(slung.errors, SwingSingularityError);
pyo3::import_exception!(slung.errors, SlackCableError);
pyo3::import_exception!(slung.errors, LostReferenceError);
pyo3::import_exception!(slung.errors, SimulationInterrupted);

/// `err` with attributes set from `attrs` (name, value) pairs.
fn with_attrs(py: Python<'_>, err: PyErr, attrs: &[(&str, PyObject)]) -> PyErr {
    let value = err.value(py);
    for (name, v) in attrs {
        if let Err(e) = value.setattr(*name, v) {
            return e;
        }
    }
    err
}

fn obj<'py, T: IntoPyObjectExt<'py>>(py: Python<'py>, v: T) -> PyObject {
    v.into_py_any(py).unwrap_or_else(|_| py.None())
}

/// A core error as the matching `slung.errors` exception, attributes set; `context`
/// (a scenario file, a run of a batch) is named in front of the message.
pub fn to_py_from(py: Python<'_>, err: &SlungError, context: Option<&str>) -> PyErr {
    let message = match context {
        Some(context) => format!("{context}: {err}"),
        None => err.to_string(),
    };
    match err {
        SlungError::InvalidParameter {
            name,
            value,
            expected,
        } => with_attrs(
            py,
            ParameterError::new_err(message),
            &[
                ("parameter", obj(py, name)),
                ("value", obj(py, value)),
                ("expected", obj(py, expected)),
            ],
        ),
        SlungError::UnknownKey { name, allowed, .. } => with_attrs(
            py,
            ParameterError::new_err(message),
            &[
                ("parameter", obj(py, name)),
                ("value", obj(py, name.rsplit('.').next().unwrap_or(name))),
                ("expected", obj(py, format!("one of {allowed}"))),
            ],
        ),
        SlungError::Diverged { time, state, value } => with_attrs(
            py,
            DivergenceError::new_err(message),
            &[
                ("time", obj(py, time)),
                ("state", obj(py, state)),
                ("value", obj(py, value)),
            ],
        ),
        SlungError::SwingSingularity { time, angle_deg } => with_attrs(
            py,
            SwingSingularityError::new_err(message),
            &[
                ("time", obj(py, time)),
                ("state", obj(py, "theta_y")),
                ("value", obj(py, angle_deg.to_radians())),
            ],
        ),
        SlungError::SlackCable { time, tension } => with_attrs(
            py,
            SlackCableError::new_err(message),
            &[
                ("time", obj(py, time)),
                ("state", obj(py, "tension")),
                ("value", obj(py, tension)),
            ],
        ),
        SlungError::Lost { time, distance, .. } => with_attrs(
            py,
            LostReferenceError::new_err(message),
            &[
                ("time", obj(py, time)),
                ("state", obj(py, "position")),
                ("value", obj(py, distance)),
            ],
        ),
        SlungError::Interrupted { time } => with_attrs(
            py,
            SimulationInterrupted::new_err(message),
            &[("time", obj(py, time))],
        ),
    }
}

/// `err` with `context` (a scenario file, a run of a batch) named in front of its message.
pub fn in_context(py: Python<'_>, err: PyErr, context: Option<&str>) -> PyErr {
    if let Some(context) = context {
        let message = format!("{context}: {}", err.value(py));
        if let Err(e) = err.value(py).setattr("args", (message,)) {
            return e;
        }
    }
    err
}

/// A core error as the matching `slung.errors` exception.
pub fn to_py(py: Python<'_>, err: SlungError) -> PyErr {
    to_py_from(py, &err, None)
}

/// A parameter error raised by the binding itself.
pub fn parameter(py: Python<'_>, name: &str, value: &str, expected: &str) -> PyErr {
    to_py(
        py,
        SlungError::InvalidParameter {
            name: name.to_string(),
            value: value.to_string(),
            expected: expected.to_string(),
        },
    )
}

/// A ParameterError raised while reading `config` (whose path in the run configuration
/// is `at`: empty for a whole run), with `value` set to the value as given in `config`
/// when the parameter names one (the message shows it as the core prints it).
pub fn with_given_value(py: Python<'_>, err: PyErr, config: &Bound<'_, PyAny>, at: &str) -> PyErr {
    if !err.is_instance_of::<ParameterError>(py) {
        return err;
    }
    let value = err.value(py);
    let Ok(parameter) = value
        .getattr("parameter")
        .and_then(|p| p.extract::<String>())
    else {
        return err;
    };
    let relative = if at.is_empty() {
        Some(parameter.as_str())
    } else {
        parameter.strip_prefix(at).and_then(|p| p.strip_prefix('.'))
    };
    if let Some(given) = relative.and_then(|path| lookup(config, path)) {
        let _ = value.setattr("value", given);
    }
    err
}

/// The item at `path` (`plant.vehicle.inertia[1]`) of nested dicts and sequences.
fn lookup<'py>(obj: &Bound<'py, PyAny>, path: &str) -> Option<Bound<'py, PyAny>> {
    let mut current = obj.clone();
    for segment in path.split('.') {
        let (key, indices) = match segment.find('[') {
            Some(i) => (&segment[..i], &segment[i..]),
            None => (segment, ""),
        };
        if !key.is_empty() {
            current = current.get_item(key).ok()?;
        }
        for index in indices.split(['[', ']']).filter(|s| !s.is_empty()) {
            current = current.get_item(index.parse::<usize>().ok()?).ok()?;
        }
    }
    Some(current)
}
