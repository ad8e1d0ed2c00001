//! [`KalmanSettings`] by named fields.
//!
//! ```
//! use amb_estimators::{EstimatorForm, KalmanSettings};
//! use nalgebra::{dmatrix, dvector, DMatrix};
//!
//! // Table 2: W = diag(4e-10 m^2, 4e-10 (m/s)^2, 1 N^2), V = 4e-10 m^2
//! let s = KalmanSettings::builder()
//!     .process_noise(DMatrix::from_diagonal(&dvector![4e-10, 4e-10, 1.0]))
//!     .measurement_noise(dmatrix![4e-10])
//!     .form(EstimatorForm::Predictor)
//!     .max_abs_measurement(0.6e-3) // readings beyond the 0.6 mm air gap are rejected
//!     .build()?;
//! assert_eq!(s.max_abs_measurement, 0.6e-3);
//! # Ok::<(), amb_estimators::EstimatorError>(())
//! ```

use nalgebra::DMatrix;

use crate::error::{EstimatorError, Result};
use crate::settings::{EstimatorForm, KalmanSettings};

/// Builds [`KalmanSettings`]; the process and measurement noise are
/// required, the rest defaults as in [`KalmanSettings::new`] (predictor
/// form, no cross-covariance, no measurement bound).
#[derive(Debug, Clone, Default)]
#[must_use = "a builder does nothing until build()"]
pub struct KalmanSettingsBuilder {
    w: Option<DMatrix<f64>>,
    v: Option<DMatrix<f64>>,
    cross: Option<DMatrix<f64>>,
    form: EstimatorForm,
    max_abs_measurement: Option<f64>,
    initial_covariance: Option<DMatrix<f64>>,
}

impl KalmanSettings {
    /// A builder with named fields (see [`KalmanSettingsBuilder`]).
    pub fn builder() -> KalmanSettingsBuilder {
        KalmanSettingsBuilder::default()
    }
}

impl KalmanSettingsBuilder {
    /// Covariance `W` of `[w_x; w_d]` (`(nx+nd) x (nx+nd)`, squared SI
    /// units of the augmented states).
    pub fn process_noise(mut self, w: DMatrix<f64>) -> Self {
        self.w = Some(w);
        self
    }

    /// Covariance `V` of the measurement noise (`ny x ny`, squared units
    /// of `y`, e.g. \[m^2\]).
    pub fn measurement_noise(mut self, v: DMatrix<f64>) -> Self {
        self.v = Some(v);
        self
    }

    /// Cross-covariance `E[w w_n']` (`(nx+nd) x ny`).
    pub fn cross_covariance(mut self, n: DMatrix<f64>) -> Self {
        self.cross = Some(n);
        self
    }

    /// Predictor (eq 13) or filter form.
    pub fn form(mut self, form: EstimatorForm) -> Self {
        self.form = form;
        self
    }

    /// Readings with any `|y_i|` above this (units of `y`) are rejected.
    pub fn max_abs_measurement(mut self, limit: f64) -> Self {
        self.max_abs_measurement = Some(limit);
        self
    }

    /// Initial covariance of the time-varying filter.
    pub fn initial_covariance(mut self, p0: DMatrix<f64>) -> Self {
        self.initial_covariance = Some(p0);
        self
    }

    /// The settings, or [`EstimatorError::Incomplete`] naming a missing
    /// field. The matrices are checked against a model when a design uses
    /// them ([`KalmanSettings::validate`]).
    pub fn build(self) -> Result<KalmanSettings> {
        let w = self.w.ok_or(EstimatorError::Incomplete("process_noise"))?;
        let v = self
            .v
            .ok_or(EstimatorError::Incomplete("measurement_noise"))?;
        let mut s = KalmanSettings::new(w, v).with_form(self.form);
        s.cross = self.cross;
        if let Some(limit) = self.max_abs_measurement {
            s.max_abs_measurement = limit;
        }
        s.initial_covariance = self.initial_covariance;
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{dmatrix, dvector};

    #[test]
    fn the_builder_gives_what_new_gives_and_names_what_is_missing() {
        let w = DMatrix::from_diagonal(&dvector![4e-10, 4e-10, 1.0]);
        let built = KalmanSettings::builder()
            .process_noise(w.clone())
            .measurement_noise(dmatrix![4e-10])
            .build()
            .unwrap();
        assert_eq!(built, KalmanSettings::new(w.clone(), dmatrix![4e-10]));
        let missing = KalmanSettings::builder().process_noise(w).build();
        assert!(matches!(
            missing,
            Err(EstimatorError::Incomplete("measurement_noise"))
        ));
    }
}
