//! Rust errors as Python exceptions: bad input (configuration values,
//! unknown scenarios, unsupported combinations, wrong lengths) as
//! `ValueError`, everything else as `RuntimeError`, with the Rust text.

use amb_rig::error::RigError;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::PyErr;

/// The Python exception of `e`.
pub fn to_py_err(e: RigError) -> PyErr {
    let text = e.to_string();
    match e {
        RigError::Config(_)
        | RigError::UnknownScenario(..)
        | RigError::Unsupported(_)
        | RigError::Budget(_)
        | RigError::Core(_)
        | RigError::Estimator(_)
        | RigError::Mpc(_)
        | RigError::Data { .. } => PyValueError::new_err(text),
        _ => PyRuntimeError::new_err(text),
    }
}
