//! The extended Kalman filter on a nonlinear model augmented with the
//! input disturbance of eq (10) (the paper's Section 6: "the replacement of
//! the Kalman filter with a nonlinear observer").

use amb_core::augment::AugmentedModel;
use amb_core::linalg::all_finite;
use amb_core::nonlinear::{DiscreteModel, Jacobians};
use amb_core::traits::{Estimator, EstimatorStatus, MeasurementFault};
use amb_core::{CoreError, Dims};
use nalgebra::{DMatrix, DVector, DVectorView};

use crate::design::KalmanDesign;
use crate::error::Result;
use crate::estimate::AugmentedEstimate;
use crate::joseph::{finish_period, JosephUpdate};
use crate::measurement::{check_lengths, classify};
use crate::settings::{EstimatorForm, KalmanSettings};

/// The point a nonlinear design is linearised at: `x` (`nx`), `u` (`nu`)
/// and `d` (`nd`) in the model's units (for the rig `[q [m], v [m/s]]`,
/// `i_c` \[A\], a force \[N\]).
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingPoint {
    /// State.
    pub x: DVector<f64>,
    /// Input.
    pub u: DVector<f64>,
    /// Disturbance.
    pub d: DVector<f64>,
}

impl OperatingPoint {
    /// The origin of a model of dimensions `dims` (the rig centred, no
    /// control current, no load).
    pub fn origin(dims: Dims) -> Self {
        Self {
            x: DVector::zeros(dims.nx),
            u: DVector::zeros(dims.nu),
            d: DVector::zeros(dims.nd),
        }
    }
}

/// Extended Kalman filter of `z = [x; d]` with
/// `x(k+1) = F(x, u, d) + w_x`, `d(k+1) = d + w_d`, `y = C x + C_d d + w_n`
/// ([`DiscreteModel`], e.g. eq (2) through [`amb_core::nonlinear::Rk4`]).
/// Each period:
///
/// ```text
/// measurement update:  S = H P H' + V,  M = P H' S^-1,  z += M (y - H z),   H = [C C_d]
///                      P = (I - M H) P (I - M H)' + M V M'                   (Joseph form)
/// time update:         x = F(x, u, d),  d = d,
///                      P = Phi P Phi' + W,   Phi = [dF/dx dF/dd; 0 I] at the estimate
/// ```
///
/// An *extended* filter, not an unscented one: the prediction model's
/// Jacobians are exact for the discrete map (the RK4 sensitivities), the
/// output is linear (so the measurement update is the linear one, exact),
/// and the cost is one model step with sensitivities and `O(n^3)` products
/// a period, the same every period; an unscented filter needs `2n + 1`
/// model steps and a matrix square root a period for a model this mildly
/// nonlinear over one 200 us period.
///
/// The forms are those of the linear filters ([`EstimatorForm`]): the
/// predictor exposes `z(k|k-1)`, the filter `z(k|k)`. At the operating
/// point the model is its linearisation, and the recursion's gain tends to
/// the steady-state one of that linear design ([`linear_design`](Self::linear_design));
/// the covariance starts there unless `settings.initial_covariance` says
/// otherwise. [`update`](Estimator::update) allocates nothing, and a
/// non-finite measurement or an overflow leaves the last good estimate and
/// covariance.
#[derive(Debug, Clone)]
pub struct ExtendedKalman<M> {
    model: M,
    linear: KalmanDesign,
    dims: Dims,
    est: AugmentedEstimate,
    p: DMatrix<f64>,
    p_initial: DMatrix<f64>,
    p_backup: DMatrix<f64>,
    joseph: JosephUpdate,
    h: DMatrix<f64>,
    h_t: DMatrix<f64>,
    phi: DMatrix<f64>,
    phi_t: DMatrix<f64>,
    jac: Jacobians,
    x: DVector<f64>,
    d: DVector<f64>,
    x_next: DVector<f64>,
    u_zero: DVector<f64>,
    pending_y: DVector<f64>,
    pending_valid: bool,
}

impl<M: DiscreteModel> ExtendedKalman<M> {
    /// The filter of `model` with the noise of `settings` (its `w` of
    /// `[x; d]`, `v`, form, measurement bound, initial covariance),
    /// linearised at `at` for the initial covariance and the steady-state
    /// reference. Refused: a cross-covariance (not supported by this
    /// filter), and everything [`KalmanDesign::new`] refuses for the
    /// linearisation (sizes, PSD, detectability of eq 12).
    pub fn new(mut model: M, settings: KalmanSettings, at: &OperatingPoint) -> Result<Self> {
        if settings.cross.is_some() {
            return Err(CoreError::InvalidParameter {
                what: "cross-covariance of the extended Kalman filter",
                value: f64::NAN,
                rule: "must be None: the extended filter takes uncorrelated process and measurement noise",
            }
            .into());
        }
        let plant = model.linearise(&at.x, &at.u, &at.d)?;
        let linear = KalmanDesign::new(&AugmentedModel::new(plant)?, settings)?;
        let dims = model.dims();
        let (n, ny) = (dims.n_aug(), dims.ny);
        let mut h = DMatrix::zeros(ny, n);
        h.view_mut((0, 0), (ny, dims.nx)).copy_from(model.c());
        h.view_mut((0, dims.nx), (ny, dims.nd))
            .copy_from(model.cd());
        let p_initial = linear
            .settings
            .initial_covariance
            .clone()
            .unwrap_or_else(|| match linear.settings.form {
                EstimatorForm::Predictor => linear.gains.s.clone(),
                EstimatorForm::Filter => {
                    let ikc = DMatrix::identity(n, n) - &linear.gains.m_filter * &h;
                    amb_core::validate::symmetrise(&(ikc * &linear.gains.s))
                }
            });
        let mut est = AugmentedEstimate::zeros(dims);
        est.set(&at.x, &at.d)?;
        let mut phi = DMatrix::identity(n, n);
        phi.view_mut((0, 0), (dims.nx, dims.nx)).fill(0.0);
        Ok(Self {
            est,
            p: p_initial.clone(),
            p_backup: p_initial.clone(),
            p_initial,
            joseph: JosephUpdate::new(linear.gains.m_filter.clone()),
            h_t: h.transpose(),
            h,
            phi_t: phi.transpose(),
            phi,
            jac: Jacobians::zeros(dims),
            x: DVector::zeros(dims.nx),
            d: DVector::zeros(dims.nd),
            x_next: DVector::zeros(dims.nx),
            u_zero: DVector::zeros(dims.nu),
            pending_y: DVector::zeros(ny),
            pending_valid: false,
            linear,
            dims,
            model,
        })
    }

    /// The linear design at the operating point (its steady-state gains
    /// are the limit of this filter's there).
    pub fn linear_design(&self) -> &KalmanDesign {
        &self.linear
    }

    /// The prediction model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// Error covariance of the exposed estimate (`P(k|k-1)` in predictor
    /// form, `P(k|k)` in filter form).
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.p
    }

    /// Filter gain `M_k = P H' S^-1` of the last measurement update.
    pub fn filter_gain(&self) -> &DMatrix<f64> {
        &self.joseph.gain
    }

    /// The augmented estimate `[x_hat; d_hat]`.
    pub fn augmented_state(&self) -> DVectorView<'_, f64> {
        self.est.z.as_view()
    }

    fn measurement_update(&mut self, y: &DVector<f64>) -> bool {
        self.joseph.apply(
            &mut self.p,
            &mut self.est.z,
            &self.h,
            &self.h_t,
            &self.linear.settings.v,
            y,
        )
    }

    fn time_update(&mut self, u: &DVector<f64>, u_ok: bool) {
        let (nx, nd) = (self.dims.nx, self.dims.nd);
        self.x.copy_from(&self.est.z.rows(0, nx));
        self.d.copy_from(&self.est.z.rows(nx, nd));
        let u = if u_ok { u } else { &self.u_zero };
        self.model
            .step(&self.x, u, &self.d, &mut self.x_next, Some(&mut self.jac));
        self.est.z.rows_mut(0, nx).copy_from(&self.x_next);
        self.phi.view_mut((0, 0), (nx, nx)).copy_from(&self.jac.a);
        self.phi.view_mut((0, nx), (nx, nd)).copy_from(&self.jac.bd);
        self.phi_t.tr_copy_from(&self.phi);
        self.joseph
            .propagate(&mut self.p, &self.phi, &self.phi_t, &self.linear.settings.w);
    }
}

impl<M: DiscreteModel> Estimator for ExtendedKalman<M> {
    fn dims(&self) -> Dims {
        self.dims
    }

    #[track_caller]
    fn update(&mut self, u_prev: &DVector<f64>, y: &DVector<f64>) -> EstimatorStatus {
        check_lengths("ExtendedKalman", self.dims, u_prev, y);
        let mut fault = classify(y, self.linear.settings.max_abs_measurement);
        let u_ok = all_finite(u_prev);
        self.est.save();
        self.p_backup.copy_from(&self.p);
        match self.linear.settings.form {
            EstimatorForm::Predictor => {
                if self.pending_valid {
                    // move the stored y(k-1) out for the call (a zero-length
                    // vector does not allocate)
                    let y_prev = std::mem::replace(&mut self.pending_y, DVector::zeros(0));
                    self.measurement_update(&y_prev);
                    self.pending_y = y_prev;
                }
                self.time_update(u_prev, u_ok);
                self.pending_valid = fault.is_none();
                if self.pending_valid {
                    self.pending_y.copy_from(y);
                }
            }
            EstimatorForm::Filter => {
                self.time_update(u_prev, u_ok);
                if fault.is_none() && !self.measurement_update(y) {
                    fault = Some(MeasurementFault::OutOfRange);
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
