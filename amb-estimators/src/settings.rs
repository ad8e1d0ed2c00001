//! Validated settings of the Kalman estimators.

use amb_core::{validate, CoreError, Dims};
use nalgebra::DMatrix;

use crate::error::Result;

/// Which estimate `update` exposes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum EstimatorForm {
    /// One-step predictor of eq (13): after `update(u(k-1), y(k))` the
    /// estimate is `x_hat(k|k-1)`, built from measurements up to `y(k-1)`;
    /// `y(k)` is used in the next period. This is the paper's form, and it
    /// leaves a whole period for the computation.
    #[default]
    Predictor,
    /// Filter (current-estimator) form: after `update(u(k-1), y(k))` the
    /// estimate is `x_hat(k|k)`, corrected with `y(k)`.
    Filter,
}

/// Noise model and options of a Kalman estimator for the augmented model of
/// eq (10). Covariances are in the squared SI units of the states and outputs
/// (Table 2: `W = diag(4e-10 m^2, 4e-10 (m/s)^2, 1 N^2)`, `V = 4e-10 m^2`).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct KalmanSettings {
    /// Covariance of `[w_x; w_d]` (`(nx+nd) x (nx+nd)`, symmetric PSD).
    pub w: DMatrix<f64>,
    /// Covariance of the measurement noise `w_n` (`ny x ny`, symmetric PD).
    pub v: DMatrix<f64>,
    /// Cross-covariance `E[w w_n']` (`(nx+nd) x ny`); `None` for uncorrelated noise.
    pub cross: Option<DMatrix<f64>>,
    /// Predictor (eq 13) or filter form.
    pub form: EstimatorForm,
    /// A measurement with any `|y_i|` above this bound (units of `y`, e.g.
    /// \[m\]) is rejected as out of range, like a non-finite one. Default: no
    /// bound (infinity; `null` in JSON, which has no infinity).
    #[cfg_attr(feature = "serde", serde(with = "infinity_as_null"))]
    pub max_abs_measurement: f64,
    /// Initial covariance of the time-varying filter (`(nx+nd)^2`); `None`
    /// starts it at the steady-state covariance. Ignored by the steady-state
    /// estimator.
    pub initial_covariance: Option<DMatrix<f64>>,
}

impl KalmanSettings {
    /// Settings with process noise `w`, measurement noise `v`, the predictor
    /// form, no cross-covariance and no measurement bound.
    pub fn new(w: DMatrix<f64>, v: DMatrix<f64>) -> Self {
        Self {
            w,
            v,
            cross: None,
            form: EstimatorForm::Predictor,
            max_abs_measurement: f64::INFINITY,
            initial_covariance: None,
        }
    }

    /// Settings from the block-diagonal `W = diag(W_x, W_d)` of Table 2.
    pub fn from_blocks(w_x: &DMatrix<f64>, w_d: &DMatrix<f64>, v: DMatrix<f64>) -> Self {
        let (nx, nd) = (w_x.nrows(), w_d.nrows());
        let mut w = DMatrix::zeros(nx + nd, nx + nd);
        if w_x.is_square() && w_d.is_square() {
            w.view_mut((0, 0), (nx, nx)).copy_from(w_x);
            w.view_mut((nx, nx), (nd, nd)).copy_from(w_d);
        } else {
            // keep the bad shape visible to `validate`
            w = DMatrix::zeros(w_x.nrows() + w_d.nrows(), w_x.ncols() + w_d.ncols());
        }
        Self::new(w, v)
    }

    /// Returns `self` in the given form.
    pub fn with_form(mut self, form: EstimatorForm) -> Self {
        self.form = form;
        self
    }

    /// Checks every field against the dimensions of the augmented model.
    pub fn validate(&self, dims: Dims) -> Result<()> {
        let n = dims.n_aug();
        validate::psd("W", &self.w, n)?;
        validate::pd("V", &self.v, dims.ny)?;
        if let Some(c) = &self.cross {
            validate::matrix("cross-covariance N", c, n, dims.ny)?;
            // The joint covariance [W N; N' V] must be PSD.
            let mut joint = DMatrix::zeros(n + dims.ny, n + dims.ny);
            joint.view_mut((0, 0), (n, n)).copy_from(&self.w);
            joint.view_mut((0, n), (n, dims.ny)).copy_from(c);
            joint
                .view_mut((n, 0), (dims.ny, n))
                .copy_from(&c.transpose());
            joint
                .view_mut((n, n), (dims.ny, dims.ny))
                .copy_from(&self.v);
            validate::psd("joint noise covariance [W N; N' V]", &joint, n + dims.ny)?;
        }
        if self.max_abs_measurement.is_nan() || self.max_abs_measurement <= 0.0 {
            return Err(CoreError::InvalidParameter {
                what: "max_abs_measurement",
                value: self.max_abs_measurement,
                rule: "must be > 0 (use infinity for no bound)",
            }
            .into());
        }
        if let Some(p0) = &self.initial_covariance {
            validate::psd("initial covariance P0", p0, n)?;
        }
        Ok(())
    }
}

/// `+inf` as `null` (JSON has no infinity), any other number as itself.
#[cfg(feature = "serde")]
mod infinity_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if *v == f64::INFINITY {
            s.serialize_none()
        } else {
            s.serialize_f64(*v)
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
    }
}
