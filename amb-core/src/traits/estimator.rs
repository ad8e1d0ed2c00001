use nalgebra::DVector;

use crate::dims::Dims;
use crate::error::Result;

/// Why a measurement was not used for the correction step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeasurementFault {
    /// An entry of `y` was NaN or infinite.
    NonFinite,
    /// An entry of `y` was outside the estimator's admissible range.
    OutOfRange,
}

/// Outcome of one [`Estimator::update`].
#[must_use = "an estimator update reports whether the measurement was used"]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EstimatorStatus {
    /// Prediction and correction with the measurement.
    Corrected,
    /// The measurement was rejected; the estimate was only predicted
    /// forward with the model (the state stays finite).
    PredictedOnly(MeasurementFault),
    /// The previous input `u_prev` was not finite: its contribution to the
    /// prediction was dropped for this period (the measurement was used).
    InputRejected,
}

/// A state and disturbance estimator (the Kalman filter of eq 13, or any
/// observer): consumes `(u(k-1), y(k))` each period and exposes `x_hat`,
/// `d_hat` for the target calculation and the MPC.
///
/// Contract of [`update`](Estimator::update): called once per control
/// period with the input applied during the last period and the newest
/// measurement; must not allocate; must never let a non-finite value into the
/// state (a bad `y` gives [`EstimatorStatus::PredictedOnly`]).
///
/// A minimal implementation (an estimator that trusts the sensor for the
/// position and assumes no disturbance):
///
/// ```
/// use amb_core::prelude::*;
/// use nalgebra::DVector;
///
/// struct Passthrough { x: DVector<f64>, d: DVector<f64> }
///
/// impl Estimator for Passthrough {
///     fn dims(&self) -> Dims { Dims { nx: 2, nu: 1, ny: 1, nd: 1 } }
///     fn update(&mut self, _u_prev: &DVector<f64>, y: &DVector<f64>) -> EstimatorStatus {
///         if !y[0].is_finite() {
///             return EstimatorStatus::PredictedOnly(MeasurementFault::NonFinite);
///         }
///         self.x[0] = y[0];
///         EstimatorStatus::Corrected
///     }
///     fn x_hat(&self) -> &DVector<f64> { &self.x }
///     fn d_hat(&self) -> &DVector<f64> { &self.d }
///     fn reset(&mut self, x: &DVector<f64>, d: &DVector<f64>) -> Result<(), CoreError> {
///         self.x.copy_from(x);
///         self.d.copy_from(d);
///         Ok(())
///     }
/// }
///
/// let mut e = Passthrough { x: DVector::zeros(2), d: DVector::zeros(1) };
/// let u = DVector::zeros(1);
/// assert_eq!(e.update(&u, &DVector::from_element(1, 1e-5)), EstimatorStatus::Corrected);
/// assert!(matches!(e.update(&u, &DVector::from_element(1, f64::NAN)),
///                  EstimatorStatus::PredictedOnly(_)));
/// assert_eq!(e.x_hat()[0], 1e-5);
/// ```
pub trait Estimator {
    /// Dimensions of the model it estimates.
    fn dims(&self) -> Dims;
    /// One estimator period with the previous input `u_prev` (`nu`, e.g. \[A\])
    /// and the new measurement `y` (`ny`, e.g. \[m\]).
    fn update(&mut self, u_prev: &DVector<f64>, y: &DVector<f64>) -> EstimatorStatus;
    /// State estimate `x_hat` (`nx`, e.g. `[q [m], v [m/s]]`).
    fn x_hat(&self) -> &DVector<f64>;
    /// Disturbance estimate `d_hat` (`nd`, e.g. a force \[N\]).
    fn d_hat(&self) -> &DVector<f64>;
    /// Sets the estimate (bumpless start). Errors on wrong lengths or
    /// non-finite values.
    fn reset(&mut self, x: &DVector<f64>, d: &DVector<f64>) -> Result<()>;
    /// Lets the oscillators of harmonic disturbance states turn at `h f_hz`
    /// (`f_hz` \[Hz\]: a measured spin frequency) instead of the design's
    /// frequency, from the next [`update`](Estimator::update). `false` (the
    /// default): the estimator has no such states, or refuses `f_hz` (not
    /// finite and > 0, or a harmonic at or beyond Nyquist) and keeps the
    /// last one. Must not allocate.
    fn follow(&mut self, f_hz: f64) -> bool {
        let _ = f_hz;
        false
    }
}

impl<E: Estimator + ?Sized> Estimator for Box<E> {
    fn dims(&self) -> Dims {
        (**self).dims()
    }
    fn update(&mut self, u_prev: &DVector<f64>, y: &DVector<f64>) -> EstimatorStatus {
        (**self).update(u_prev, y)
    }
    fn x_hat(&self) -> &DVector<f64> {
        (**self).x_hat()
    }
    fn d_hat(&self) -> &DVector<f64> {
        (**self).d_hat()
    }
    fn reset(&mut self, x: &DVector<f64>, d: &DVector<f64>) -> Result<()> {
        (**self).reset(x, d)
    }
    fn follow(&mut self, f_hz: f64) -> bool {
        (**self).follow(f_hz)
    }
}
