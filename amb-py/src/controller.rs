//! `amb.Controller`: the OF-MPC controller of the library's design pipeline
//! (Kalman predictor, eq 17 targets, the constrained MPC), the plain MPC
//! or the nonlinear OF-MPC, stepped from Python, one period per call, with
//! the GIL released and no Rust heap allocation.

use std::sync::{Mutex, PoisonError};

use amb::core::nonlinear::Rk4;
use amb::estimators::SteadyStateKalman;
use amb::mpc::nonlinear::NonlinearOfMpc;
use amb::mpc::{ControllerKind, OffsetFreeMpc};
use amb::nalgebra::DVector;
use amb::plants::one_dof::OneDofPrediction;
use amb_core::traits::{
    Control, EstimatorStatus, MeasurementFault, MpcBackend, SolveOutcome, TargetStatus,
};
use numpy::PyArray1;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::config::LoopConfig;
use crate::error::value_err;

/// The linear controller: Kalman predictor, eq (17) targets, a boxed
/// backend (`Send`: a step releases the GIL).
type LoopController = OffsetFreeMpc<SteadyStateKalman, Box<dyn MpcBackend + Send>>;

/// The 1-DOF controller of a configuration.
///
/// `Controller(config=None, backend="fast", kind=None)`: `config` is TOML
/// text (the defaults where it is silent), `backend` `"fast"` (the exact
/// active set) or `"clarabel"` (interior point, the reference), `kind`
/// `"of-mpc"`, `"mpc"` or `"nonlinear"` (default: the config's
/// `[controller] kind`, itself `"of-mpc"` by default). The nonlinear
/// OF-MPC (eq 2 in the prediction, an extended Kalman filter, one
/// real-time iteration a period) runs the fast backend only and has the
/// OF-MPC of the same config as its fallback.
#[pyclass(module = "amb._native")]
pub struct Controller {
    /// A Python object may be shared between threads (PyO3 requires
    /// `Sync`); the controller is `Send`, and `&mut self` reaches it
    /// through `Mutex::get_mut` without locking.
    inner: Mutex<Box<dyn Control + Send>>,
    kind: ControllerKind,
    r: DVector<f64>,
    y: DVector<f64>,
    u: DVector<f64>,
    ts: f64,
    u_max: f64,
}

fn measurement<'py>(py: Python<'py>, s: EstimatorStatus) -> &'py Bound<'py, PyString> {
    match s {
        EstimatorStatus::Corrected => intern!(py, "used"),
        EstimatorStatus::PredictedOnly(MeasurementFault::NonFinite) => {
            intern!(py, "rejected_non_finite")
        }
        EstimatorStatus::PredictedOnly(MeasurementFault::OutOfRange) => {
            intern!(py, "rejected_out_of_range")
        }
        EstimatorStatus::InputRejected => intern!(py, "input_rejected"),
    }
}

fn target<'py>(py: Python<'py>, s: TargetStatus) -> &'py Bound<'py, PyString> {
    match s {
        TargetStatus::Exact => intern!(py, "exact"),
        TargetStatus::LeastSquares => intern!(py, "least_squares"),
        TargetStatus::Saturated => intern!(py, "saturated"),
        TargetStatus::Rejected => intern!(py, "rejected"),
    }
}

fn solve<'py>(py: Python<'py>, s: SolveOutcome) -> &'py Bound<'py, PyString> {
    match s {
        SolveOutcome::Optimal => intern!(py, "optimal"),
        SolveOutcome::Unconstrained => intern!(py, "unconstrained"),
        SolveOutcome::IterationLimit => intern!(py, "iteration_limit"),
        SolveOutcome::Saturated => intern!(py, "saturated"),
        SolveOutcome::Failed => intern!(py, "failed"),
    }
}

/// A float from `v`: a Python float or int, a NumPy scalar, or an
/// array-like of one entry (a 1-element list, tuple or 1-D array). Reads
/// without a Rust heap allocation.
fn scalar(name: &str, v: &Bound<'_, PyAny>) -> PyResult<f64> {
    if let Ok(x) = v.extract::<f64>() {
        return Ok(x);
    }
    let type_err = || {
        PyTypeError::new_err(format!(
            "{name} must be a float or an array-like of one float, not {}",
            v.get_type()
                .name()
                .map_or_else(|_| "this type".to_string(), |n| n.to_string())
        ))
    };
    if v.is_instance_of::<PyString>() {
        return Err(type_err());
    }
    let n = v.len().map_err(|_| type_err())?;
    if n != 1 {
        return Err(PyValueError::new_err(format!(
            "{name} has {n} entries, the controller takes 1"
        )));
    }
    v.get_item(0)?.extract::<f64>().map_err(|_| type_err())
}

fn vector(name: &str, v: Vec<f64>, n: usize) -> PyResult<DVector<f64>> {
    if v.len() != n {
        return Err(PyValueError::new_err(format!(
            "{name} has {} entries, the controller's estimate {n}",
            v.len()
        )));
    }
    Ok(DVector::from_vec(v))
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (config=None, backend="fast", kind=None))]
    fn new(
        py: Python<'_>,
        config: Option<&str>,
        backend: &str,
        kind: Option<&str>,
    ) -> PyResult<Self> {
        let mut cfg = LoopConfig::from_toml(config)?;
        if !matches!(backend, "fast" | "clarabel") {
            return Err(PyValueError::new_err(format!(
                "backend {backend:?}: expected \"fast\" or \"clarabel\""
            )));
        }
        if let Some(k) = kind {
            cfg.controller.kind = match k {
                "of-mpc" => ControllerKind::OfMpc,
                "mpc" => ControllerKind::Mpc,
                "nonlinear" => ControllerKind::Nonlinear,
                other => {
                    return Err(PyValueError::new_err(format!(
                        "kind {other:?}: expected \"of-mpc\", \"mpc\" or \"nonlinear\""
                    )))
                }
            };
        }
        let kind = cfg.controller.kind;
        if kind == ControllerKind::Nonlinear && backend != "fast" {
            return Err(PyValueError::new_err(
                "kind \"nonlinear\" runs its own active set: use backend=\"fast\"",
            ));
        }
        let inner = py.detach(|| -> PyResult<Box<dyn Control + Send>> {
            let d = cfg.design()?;
            let backend: Box<dyn MpcBackend + Send> = if backend == "fast" {
                Box::new(d.mpc.active_set_backend().map_err(value_err)?)
            } else {
                Box::new(d.mpc.clarabel_backend().map_err(value_err)?)
            };
            let linear: LoopController = d.controller_with(backend).map_err(value_err)?;
            if kind != ControllerKind::Nonlinear {
                return Ok(Box::new(linear));
            }
            let p = &cfg.plant.params;
            let model = OneDofPrediction::new(p, p.bias_current, None)
                .and_then(|m| Rk4::new(m, cfg.controller.ts, 1))
                .map_err(value_err)?;
            let nl =
                NonlinearOfMpc::from_spec(model, &cfg.controller, p.nominal_gap, Box::new(linear))
                    .map_err(value_err)?;
            Ok(Box::new(nl))
        })?;
        let dims = inner.dims();
        Ok(Self {
            inner: Mutex::new(inner),
            kind,
            r: DVector::zeros(dims.ny),
            y: DVector::zeros(dims.ny),
            u: DVector::zeros(dims.nu),
            ts: cfg.controller.ts,
            u_max: cfg.controller.u_max,
        })
    }

    /// One control period: reference `r` and measured displacement `y`
    /// [m] in (each a float or an array-like of one entry, e.g.
    /// `np.zeros(1)`); the control current `u` [A] and the period's status
    /// out. A non-finite or out-of-range `y` is not an error: the
    /// estimator predicts without it and `status["measurement"]` says so.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        r: &Bound<'py, PyAny>,
        y: &Bound<'py, PyAny>,
    ) -> PyResult<(f64, Bound<'py, PyDict>)> {
        self.r[0] = scalar("r", r)?;
        self.y[0] = scalar("y", y)?;
        let inner = self.inner.get_mut().unwrap_or_else(PoisonError::into_inner);
        let (rv, yv, uv) = (&self.r, &self.y, &mut self.u);
        let status = py.detach(|| inner.step(rv, yv, uv));
        let d = PyDict::new(py);
        d.set_item(
            intern!(py, "measurement"),
            measurement(py, status.estimator),
        )?;
        d.set_item(intern!(py, "target"), target(py, status.target))?;
        d.set_item(intern!(py, "solve"), solve(py, status.solve.outcome))?;
        d.set_item(intern!(py, "iterations"), status.solve.iterations)?;
        d.set_item(intern!(py, "fallback_used"), status.fallback_used)?;
        d.set_item(
            intern!(py, "held_previous_input"),
            status.held_previous_input,
        )?;
        Ok((self.u[0], d))
    }

    /// Sets the estimate (bumpless start): `x_hat` = [q [m], v [m/s]],
    /// `d_hat` = [force [N]].
    fn reset(&mut self, x_hat: Vec<f64>, d_hat: Vec<f64>) -> PyResult<()> {
        let inner = self.inner.get_mut().unwrap_or_else(PoisonError::into_inner);
        let dims = inner.dims();
        let x = vector("x_hat", x_hat, dims.nx)?;
        let d = vector("d_hat", d_hat, dims.nd)?;
        inner
            .reset(&x, &d)
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The state estimate after the last period, [q [m], v [m/s]].
    #[getter]
    fn x_hat<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let inner = self.inner.lock().unwrap_or_else(PoisonError::into_inner);
        PyArray1::from_slice(py, inner.x_hat().as_slice())
    }

    /// The disturbance estimate after the last period, [force [N]].
    #[getter]
    fn d_hat<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let inner = self.inner.lock().unwrap_or_else(PoisonError::into_inner);
        PyArray1::from_slice(py, inner.d_hat().as_slice())
    }

    /// The sample time the controller was designed for [s].
    #[getter]
    fn ts(&self) -> f64 {
        self.ts
    }

    /// The bound on the control current, |u| <= u_max [A].
    #[getter]
    fn u_max(&self) -> f64 {
        self.u_max
    }

    /// Which controller this is: "of-mpc", "mpc" or "nonlinear".
    #[getter]
    fn kind(&self) -> &'static str {
        self.kind.name()
    }

    fn __repr__(&self) -> String {
        format!(
            "Controller(kind={}, ts={} s, u_max={} A)",
            self.kind.name(),
            self.ts,
            self.u_max
        )
    }
}
