//! JSON results as Python objects: objects as dicts, numeric arrays as
//! numpy arrays (a list of floats as 1-D, a list of equal-length float
//! lists as 2-D), integer lists and everything else as Python values.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::Value;

/// The floats of `v` if it is a list of numbers with at least one float
/// (integer lists stay lists of `int`).
fn floats(v: &[Value]) -> Option<Vec<f64>> {
    if v.is_empty() || !v.iter().all(Value::is_number) || !v.iter().any(Value::is_f64) {
        return None;
    }
    v.iter().map(Value::as_f64).collect()
}

/// The rows of `v` if it is a non-empty list of equal-length float lists.
fn matrix(v: &[Value]) -> Option<Vec<Vec<f64>>> {
    let rows: Vec<Vec<f64>> = v
        .iter()
        .map(|r| r.as_array().and_then(|r| floats(r)))
        .collect::<Option<_>>()?;
    let n = rows.first()?.len();
    rows.iter().all(|r| r.len() == n).then_some(rows)
}

/// `v` as a Python object.
pub fn to_py(py: Python<'_>, v: &Value) -> PyResult<Py<PyAny>> {
    Ok(match v {
        Value::Null => py.None(),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any().unbind(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any().unbind(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any().unbind(),
            _ => n
                .as_f64()
                .unwrap_or(f64::NAN)
                .into_pyobject(py)?
                .into_any()
                .unbind(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any().unbind(),
        Value::Array(items) => {
            if let Some(x) = floats(items) {
                PyArray1::from_vec(py, x).into_any().unbind()
            } else if let Some(rows) = matrix(items) {
                PyArray2::from_vec2(py, &rows)
                    .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?
                    .into_any()
                    .unbind()
            } else {
                let list = PyList::empty(py);
                for item in items {
                    list.append(to_py(py, item)?)?;
                }
                list.into_any().unbind()
            }
        }
        Value::Object(map) => {
            let d = PyDict::new(py);
            for (k, item) in map {
                d.set_item(k, to_py(py, item)?)?;
            }
            d.into_any().unbind()
        }
    })
}
