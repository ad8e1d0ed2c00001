//! The steady-state Kalman estimator (eq 13 with constant gains).

use amb_core::augment::AugmentedModel;
use amb_core::linalg::all_finite;
use amb_core::traits::{Estimator, EstimatorStatus, MeasurementFault};
use amb_core::{CoreError, Dims};
use nalgebra::{DMatrix, DVector};

use crate::design::KalmanDesign;
use crate::error::Result;
use crate::estimate::AugmentedEstimate;
use crate::measurement::classify;
use crate::settings::{EstimatorForm, KalmanSettings};

/// Steady-state Kalman estimator of the augmented model (eq 10), with gains
/// from the filter Riccati equation.
///
/// Predictor form (eq 13, innovation sign as in a stable predictor):
///
/// ```text
/// z(k+1|k) = A z(k|k-1) + B u(k) + L (y(k) - C z(k|k-1)),   z = [x_hat; d_hat]
/// ```
///
/// Filter form:
///
/// ```text
/// z(k|k-1) = A z(k-1|k-1) + B u(k-1) + G e(k-1),    G = N (C S C' + V)^-1
/// z(k|k)   = z(k|k-1) + M e(k),                     e(k) = y(k) - C z(k|k-1)
/// ```
///
/// (`G = 0` without cross-covariance; then `z(k+1|k) = A z(k|k) + B u(k)`).
/// One `update` costs two or three matrix-vector products: `O(n^2)`, no
/// allocation.
#[derive(Debug, Clone)]
pub struct SteadyStateKalman {
    design: KalmanDesign,
    est: AugmentedEstimate,
    prior: DVector<f64>,
    /// Innovation of the last used measurement.
    innovation: DVector<f64>,
    /// Predictor form: the measurement of the last period, used in this one.
    pending_y: DVector<f64>,
    /// Whether `pending_y` (predictor) or `innovation` (filter) is usable.
    pending_valid: bool,
}

impl SteadyStateKalman {
    /// Designs the estimator for `model` with `settings`.
    ///
    /// ```
    /// use amb_core::prelude::*;
    /// use amb_estimators::{KalmanSettings, SteadyStateKalman};
    /// use nalgebra::{dmatrix, DMatrix, DVector};
    ///
    /// // eq (7) with Table 1: m = 3.41 kg, k_i = 13.65 N/A, k_q = 11400 N/m
    /// let (m, ki, kq) = (3.41, 13.65, 11400.0);
    /// let ss = StateSpace::new(dmatrix![0.0, 1.0; kq / m, 0.0], dmatrix![0.0; ki / m],
    ///                          dmatrix![0.0; 1.0 / m], dmatrix![1.0, 0.0], dmatrix![0.0])?;
    /// let plant = zoh(&ContinuousLti::new(ss), 1e-3)?;
    /// let model = AugmentedModel::new(plant)?;
    /// let w = DMatrix::from_diagonal(&nalgebra::dvector![4e-10, 4e-10, 1.0]);
    /// let mut kf = SteadyStateKalman::new(&model, KalmanSettings::new(w, dmatrix![4e-10]))?;
    /// // Table 2: L_d = 28325
    /// assert!((kf.design().predictor_gain()[(2, 0)] - 28325.0).abs() < 5.0);
    /// let status = kf.update(&DVector::zeros(1), &DVector::from_element(1, 1e-6));
    /// assert_eq!(status, EstimatorStatus::Corrected);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(model: &AugmentedModel, settings: KalmanSettings) -> Result<Self> {
        Ok(Self::from_design(KalmanDesign::new(model, settings)?))
    }

    /// Wraps an existing design.
    pub fn from_design(design: KalmanDesign) -> Self {
        let dims = design.dims();
        Self {
            est: AugmentedEstimate::zeros(dims),
            prior: DVector::zeros(dims.n_aug()),
            innovation: DVector::zeros(dims.ny),
            pending_y: DVector::zeros(dims.ny),
            pending_valid: false,
            design,
        }
    }

    /// The design (gains, covariances, settings).
    pub fn design(&self) -> &KalmanDesign {
        &self.design
    }

    /// The gain applied to the innovation in this form: `L` (predictor) or `M` (filter).
    pub fn gain(&self) -> &DMatrix<f64> {
        match self.design.settings.form {
            EstimatorForm::Predictor => self.design.predictor_gain(),
            EstimatorForm::Filter => self.design.filter_gain(),
        }
    }

    /// The full augmented estimate `[x_hat; d_hat]`.
    pub fn augmented_state(&self) -> &DVector<f64> {
        &self.est.z
    }

    /// `prior = A z + B u` (the input term dropped when `u` is not finite).
    fn predict(&mut self, u: &DVector<f64>, u_ok: bool) {
        self.prior.gemv(1.0, &self.design.a, &self.est.z, 0.0);
        if u_ok {
            self.prior.gemv(1.0, &self.design.b, u, 1.0);
        }
    }

    /// `innovation = y - C prior_like`.
    fn innovate(
        innovation: &mut DVector<f64>,
        c: &DMatrix<f64>,
        y: &DVector<f64>,
        z: &DVector<f64>,
    ) {
        innovation.copy_from(y);
        innovation.gemv(-1.0, c, z, 1.0);
    }
}

impl Estimator for SteadyStateKalman {
    fn dims(&self) -> Dims {
        self.design.dims()
    }

    #[track_caller]
    fn update(&mut self, u_prev: &DVector<f64>, y: &DVector<f64>) -> EstimatorStatus {
        let dims = self.design.dims();
        assert!(
            u_prev.len() == dims.nu && y.len() == dims.ny,
            "SteadyStateKalman::update: u_prev must have length {}, y length {}",
            dims.nu,
            dims.ny
        );
        let fault = classify(y, self.design.settings.max_abs_measurement);
        let u_ok = all_finite(u_prev);
        self.est.save();
        match self.design.settings.form {
            EstimatorForm::Predictor => {
                // z(k|k-1) from z(k-1|k-2), u(k-1) and y(k-1)
                self.predict(u_prev, u_ok);
                if self.pending_valid {
                    Self::innovate(
                        &mut self.innovation,
                        &self.design.c,
                        &self.pending_y,
                        &self.est.z,
                    );
                    self.prior
                        .gemv(1.0, &self.design.gains.l_predictor, &self.innovation, 1.0);
                }
                self.est.z.copy_from(&self.prior);
                self.pending_valid = fault.is_none();
                if self.pending_valid {
                    self.pending_y.copy_from(y);
                }
            }
            EstimatorForm::Filter => {
                self.predict(u_prev, u_ok);
                if self.pending_valid {
                    self.prior
                        .gemv(1.0, &self.design.g_innovation, &self.innovation, 1.0);
                }
                self.est.z.copy_from(&self.prior);
                self.pending_valid = fault.is_none();
                if self.pending_valid {
                    Self::innovate(&mut self.innovation, &self.design.c, y, &self.prior);
                    self.est
                        .z
                        .gemv(1.0, &self.design.gains.m_filter, &self.innovation, 1.0);
                }
            }
        }
        if !self.est.publish() {
            // overflow from an absurd (but finite and in-range) measurement
            self.pending_valid = false;
            return EstimatorStatus::PredictedOnly(MeasurementFault::OutOfRange);
        }
        match (fault, u_ok) {
            (Some(f), _) => EstimatorStatus::PredictedOnly(f),
            (None, false) => EstimatorStatus::InputRejected,
            (None, true) => EstimatorStatus::Corrected,
        }
    }

    fn x_hat(&self) -> &DVector<f64> {
        self.est.x()
    }

    fn d_hat(&self) -> &DVector<f64> {
        self.est.d()
    }

    fn reset(&mut self, x: &DVector<f64>, d: &DVector<f64>) -> Result<(), CoreError> {
        self.est.set(x, d)?;
        self.pending_valid = false;
        Ok(())
    }
}
