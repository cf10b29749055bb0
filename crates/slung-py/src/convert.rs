//! Python data <-> the core's configuration values and outcomes.

use numpy::prelude::*;
use numpy::{PyArray1, PyArrayDescrMethods, PyArrayDyn, PyUntypedArray};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use slung_core::config::{FieldInfo, Value};
use slung_core::log::{FieldSpec, Log};

use crate::errors;

/// Deeper configurations are refused before conversion (a cyclic structure would
/// otherwise recurse without end).
const MAX_DEPTH: usize = 32;

/// A Python object as a configuration value: plain data only. Strings, bytes, sets and
/// other objects are kept as what they are, so that the core's checks refuse them by name.
pub fn to_value(obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    value_at(obj, 0)
}

fn value_at(obj: &Bound<'_, PyAny>, depth: usize) -> PyResult<Value> {
    let py = obj.py();
    if depth > MAX_DEPTH {
        return Err(errors::parameter(
            py,
            "configuration",
            "a structure nested deeper than 32 levels",
            "plain data nested at most 32 levels deep (is it cyclic?)",
        ));
    }
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.downcast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if let Ok(i) = obj.downcast::<PyInt>() {
        return Ok(match i.extract::<i64>() {
            Ok(v) => Value::Int(v),
            Err(_) => other(obj)?,
        });
    }
    if let Ok(f) = obj.downcast::<PyFloat>() {
        return Ok(Value::Float(f.value()));
    }
    if let Ok(s) = obj.downcast::<PyString>() {
        return Ok(Value::Str(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = obj.downcast::<PyDict>() {
        let mut entries = Vec::with_capacity(d.len());
        for (k, v) in d.iter() {
            let Ok(key) = k.downcast::<PyString>() else {
                return other(obj);
            };
            entries.push((key.to_cow()?.into_owned(), value_at(&v, depth + 1)?));
        }
        return Ok(Value::Map(entries));
    }
    if let Ok(l) = obj.downcast::<PyList>() {
        return l
            .iter()
            .map(|v| value_at(&v, depth + 1))
            .collect::<PyResult<_>>()
            .map(Value::List);
    }
    if let Ok(t) = obj.downcast::<PyTuple>() {
        return t
            .iter()
            .map(|v| value_at(&v, depth + 1))
            .collect::<PyResult<_>>()
            .map(Value::List);
    }
    if let Ok(array) = obj.downcast::<PyUntypedArray>() {
        if matches!(array.dtype().kind(), b'f' | b'i' | b'u') {
            let numpy = py.import("numpy")?;
            let floats = numpy.call_method1("ascontiguousarray", (obj, "float64"))?;
            let floats = floats.downcast::<PyArrayDyn<f64>>()?.readonly();
            return Ok(Value::Array {
                shape: floats.shape().to_vec(),
                data: floats.as_slice()?.to_vec(),
            });
        }
        return value_at(&obj.call_method0("tolist")?, depth + 1);
    }
    let numpy_scalar = py.import("numpy")?.getattr("generic")?;
    if obj.is_instance(&numpy_scalar)? {
        return value_at(&obj.call_method0("item")?, depth + 1);
    }
    other(obj)
}

fn other(obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    Ok(Value::Other {
        type_name: obj.get_type().name()?.to_string(),
        repr: obj.repr()?.to_string(),
    })
}

/// A configuration value as Python data.
pub fn to_python(py: Python<'_>, value: &Value) -> PyResult<PyObject> {
    Ok(match value {
        Value::Null => py.None(),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any().unbind(),
        Value::Int(i) => i.into_pyobject(py)?.into_any().unbind(),
        Value::Float(f) => f.into_pyobject(py)?.into_any().unbind(),
        Value::Str(s) => s.into_pyobject(py)?.into_any().unbind(),
        Value::List(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(to_python(py, item)?)?;
            }
            list.into_any().unbind()
        }
        Value::Array { shape, data } => PyArray1::from_slice(py, data)
            .reshape(shape.clone())?
            .into_any()
            .unbind(),
        Value::Map(entries) => {
            let dict = PyDict::new(py);
            for (k, v) in entries {
                dict.set_item(k, to_python(py, v)?)?;
            }
            dict.into_any().unbind()
        }
        Value::Other { repr, .. } => repr.into_pyobject(py)?.into_any().unbind(),
    })
}

/// One schema field as a dict.
pub fn field_info(py: Python<'_>, f: &FieldInfo) -> PyResult<PyObject> {
    let d = PyDict::new(py);
    d.set_item("path", &f.path)?;
    d.set_item("kind", f.kind)?;
    if let Some(r) = f.range {
        d.set_item("min", r.min)?;
        d.set_item("max", r.max)?;
        d.set_item("min_open", r.min_open)?;
        d.set_item("max_open", r.max_open)?;
    }
    d.set_item("count", f.count)?;
    d.set_item("non_empty", f.non_empty)?;
    d.set_item("integer_bounds", f.integer_bounds)?;
    d.set_item("choices", f.choices.clone())?;
    d.set_item("unit", f.unit)?;
    d.set_item("doc", f.doc)?;
    d.set_item("default", to_python(py, &f.default)?)?;
    d.set_item("expected", &f.expected)?;
    d.set_item("expected_each", &f.expected_each)?;
    d.set_item("when", f.when.clone())?;
    Ok(d.into_any().unbind())
}

/// A log field's description as a dict.
pub fn field_spec<'py>(py: Python<'py>, spec: &FieldSpec) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("shape", spec.shape.clone())?;
    d.set_item("unit", &spec.unit)?;
    d.set_item("labels", spec.labels.clone())?;
    d.set_item("flag", spec.flag)?;
    d.set_item("description", spec.description)?;
    Ok(d)
}

/// The descriptions of a log's fields, by name.
pub fn log_schema<'py>(py: Python<'py>, specs: &[FieldSpec]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for spec in specs {
        d.set_item(spec.name, field_spec(py, spec)?)?;
    }
    Ok(d)
}

/// A log's fields as numpy arrays of shape (rows, *field shape); flags as booleans.
pub fn log_arrays<'py>(py: Python<'py>, log: Log) -> PyResult<Bound<'py, PyDict>> {
    let rows = log.len();
    let out = PyDict::new(py);
    for (spec, data) in log.into_fields() {
        let mut shape = vec![rows];
        shape.extend(&spec.shape);
        let array = if spec.flag {
            let flags: Vec<bool> = data.iter().map(|&v| v > 0.5).collect();
            PyArray1::from_vec(py, flags).reshape(shape)?.into_any()
        } else {
            PyArray1::from_vec(py, data).reshape(shape)?.into_any()
        };
        out.set_item(spec.name, array)?;
    }
    Ok(out)
}
