//! Rust errors as Python exceptions: bad input (configuration values,
//! unknown scenarios, unsupported combinations, wrong lengths, a trace that
//! cannot be identified) as `ValueError`, everything else as
//! `RuntimeError`, with the Rust text.

use pyo3::exceptions::PyValueError;
use pyo3::PyErr;

/// A library's error about the user's input, as `ValueError`.
pub fn value_err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The Python exception of a rig error.
#[cfg(feature = "rig")]
pub fn to_py_err(e: amb_rig::error::RigError) -> PyErr {
    use amb_rig::error::RigError;
    use pyo3::exceptions::PyRuntimeError;
    let text = e.to_string();
    match e {
        RigError::Config(_)
        | RigError::UnknownScenario(..)
        | RigError::Unsupported(_)
        | RigError::Usage(_)
        | RigError::Budget(_)
        | RigError::Core(_)
        | RigError::Estimator(_)
        | RigError::Mpc(_)
        | RigError::Data { .. } => PyValueError::new_err(text),
        _ => PyRuntimeError::new_err(text),
    }
}
