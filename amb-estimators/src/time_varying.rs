//! The time-varying Kalman filter (covariance propagated every period).

use amb_core::augment::AugmentedModel;
use amb_core::linalg::all_finite;
use amb_core::traits::{Estimator, EstimatorStatus, MeasurementFault};
use amb_core::{CoreError, Dims};
use nalgebra::{DMatrix, DVector, DVectorView};

use crate::design::KalmanDesign;
use crate::error::Result;
use crate::estimate::AugmentedEstimate;
use crate::joseph::{finish_period, JosephUpdate};
use crate::measurement::{check_lengths, classify};
use crate::settings::{EstimatorForm, KalmanSettings};

/// Time-varying Kalman filter of the augmented model (eq 10).
///
/// Correlated noise (`E[w v'] = N`) is removed first by writing
/// `w = N V^-1 v + w~`, which gives the equivalent uncorrelated model
/// `z(k+1) = A~ z + B u + N V^-1 y + w~` with `A~ = A - N V^-1 C`,
/// `cov(w~) = W - N V^-1 N'` (the plain `A`, `W` when `N = 0` or when the
/// measurement is missing). Each period:
///
/// ```text
/// measurement update:  S = C P C' + V,  M = P C' S^-1,  z += M (y - C z)
///                      P = (I - M C) P (I - M C)' + M V M'      (Joseph form)
/// time update:         z = A~ z + B u + N V^-1 y,   P = A~ P A~' + W~
/// ```
///
/// The predictor form exposes `z(k|k-1)` (measurement update with `y(k-1)`
/// then time update); the filter form exposes `z(k|k)`. `P` is symmetrised
/// after every step so it stays symmetric PSD. Cost `O(n^3)` per update, no
/// allocation; its gains converge to [`SteadyStateKalman`](crate::SteadyStateKalman)'s.
#[derive(Debug, Clone)]
pub struct TimeVaryingKalman {
    design: KalmanDesign,
    est: AugmentedEstimate,
    /// Covariance of the exposed estimate's error.
    p: DMatrix<f64>,
    p_initial: DMatrix<f64>,
    p_backup: DMatrix<f64>,
    /// The measurement update's buffers and the current filter gain `M_k`.
    joseph: JosephUpdate,
    // Transposes kept so that products need no temporaries.
    c_t: DMatrix<f64>,
    a_t: DMatrix<f64>,
    a_dec_t: DMatrix<f64>,
    zbuf: DVector<f64>,
    /// The last measurement (used by the predictor form and by the
    /// correlated-noise term).
    pending_y: DVector<f64>,
    pending_valid: bool,
}

impl TimeVaryingKalman {
    /// Designs the filter for `model` with `settings`; the covariance
    /// starts at `settings.initial_covariance` or the steady-state one.
    pub fn new(model: &AugmentedModel, settings: KalmanSettings) -> Result<Self> {
        let design = KalmanDesign::new(model, settings)?;
        let dims = design.dims();
        let (n, ny) = (dims.n_aug(), dims.ny);
        let p_initial = design
            .settings
            .initial_covariance
            .clone()
            .unwrap_or_else(|| match design.settings.form {
                EstimatorForm::Predictor => design.gains.s.clone(),
                // posterior covariance (I - M C) S
                EstimatorForm::Filter => {
                    let ikc = DMatrix::identity(n, n) - &design.gains.m_filter * &design.c;
                    amb_core::validate::symmetrise(&(ikc * &design.gains.s))
                }
            });
        Ok(Self {
            est: AugmentedEstimate::zeros(dims),
            p: p_initial.clone(),
            p_backup: p_initial.clone(),
            p_initial,
            joseph: JosephUpdate::new(design.gains.m_filter.clone()),
            c_t: design.c.transpose(),
            a_t: design.a.transpose(),
            a_dec_t: design.a_decorrelated.transpose(),
            zbuf: DVector::zeros(n),
            pending_y: DVector::zeros(ny),
            pending_valid: false,
            design,
        })
    }

    /// The design (steady-state gains, settings).
    pub fn design(&self) -> &KalmanDesign {
        &self.design
    }
    /// Current error covariance of the exposed estimate (`P(k|k-1)` in
    /// predictor form, `P(k|k)` in filter form).
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.p
    }
    /// Filter gain `M_k = P C' S^-1` of the last measurement update.
    pub fn filter_gain(&self) -> &DMatrix<f64> {
        &self.joseph.gain
    }
    /// Predictor gain `L_k = A~ M_k + N V^-1` of the last measurement update
    /// (design time: allocates).
    pub fn predictor_gain(&self) -> DMatrix<f64> {
        &self.design.a_decorrelated * &self.joseph.gain + &self.design.g_measurement
    }
    /// The full augmented estimate `[x_hat; d_hat]`.
    pub fn augmented_state(&self) -> DVectorView<'_, f64> {
        self.est.z.as_view()
    }

    /// Measurement update with `y` (valid). Returns `false` (state and
    /// covariance untouched) if `C P C' + V` is not positive definite.
    fn measurement_update(&mut self, y: &DVector<f64>) -> bool {
        let d = &self.design;
        self.joseph.apply(
            &mut self.p,
            &mut self.est.z,
            &d.c,
            &self.c_t,
            &d.settings.v,
            y,
        )
    }

    /// Time update with input `u`; `y` is the measurement just used (for the
    /// correlated-noise term) or `None`.
    fn time_update(&mut self, u: &DVector<f64>, u_ok: bool, y_used: bool) {
        let d = &self.design;
        let correlated = d.settings.cross.is_some() && y_used;
        let (a, a_t, w) = if correlated {
            (&d.a_decorrelated, &self.a_dec_t, &d.w_decorrelated)
        } else {
            (&d.a, &self.a_t, &d.settings.w)
        };
        self.zbuf.gemv(1.0, a, &self.est.z, 0.0);
        if u_ok {
            self.zbuf.gemv(1.0, &d.b, u, 1.0);
        }
        if correlated {
            self.zbuf.gemv(1.0, &d.g_measurement, &self.pending_y, 1.0);
        }
        self.est.z.copy_from(&self.zbuf);
        self.joseph.propagate(&mut self.p, a, a_t, w);
    }
}

impl Estimator for TimeVaryingKalman {
    fn dims(&self) -> Dims {
        self.design.dims()
    }

    #[track_caller]
    fn update(&mut self, u_prev: &DVector<f64>, y: &DVector<f64>) -> EstimatorStatus {
        check_lengths("TimeVaryingKalman", self.design.dims(), u_prev, y);
        let mut fault = classify(y, self.design.settings.max_abs_measurement);
        let u_ok = all_finite(u_prev);
        self.est.save();
        self.p_backup.copy_from(&self.p);
        match self.design.settings.form {
            EstimatorForm::Predictor => {
                let used = self.pending_valid && {
                    // move the stored y(k-1) out for the call (no allocation)
                    let y_prev = std::mem::replace(&mut self.pending_y, DVector::zeros(0));
                    let ok = self.measurement_update(&y_prev);
                    self.pending_y = y_prev;
                    ok
                };
                self.time_update(u_prev, u_ok, used);
                self.pending_valid = fault.is_none();
                if self.pending_valid {
                    self.pending_y.copy_from(y);
                }
            }
            EstimatorForm::Filter => {
                self.time_update(u_prev, u_ok, self.pending_valid);
                self.pending_valid = false;
                if fault.is_none() {
                    if self.measurement_update(y) {
                        self.pending_y.copy_from(y);
                        self.pending_valid = true;
                    } else {
                        fault = Some(MeasurementFault::OutOfRange);
                    }
                }
            }
        }
        finish_period(
            &mut self.est,
            &mut self.p,
            &self.p_backup,
            &mut self.pending_valid,
            fault,
            u_ok,
        )
    }

    fn x_hat(&self) -> &DVector<f64> {
        self.est.x()
    }

    fn d_hat(&self) -> &DVector<f64> {
        self.est.d()
    }

    fn reset(&mut self, x: &DVector<f64>, d: &DVector<f64>) -> Result<(), CoreError> {
        self.est.set(x, d)?;
        self.p.copy_from(&self.p_initial);
        self.pending_valid = false;
        Ok(())
    }
}
