//! # amb-estimators
//!
//! Estimators of the state `x` and the lumped disturbance `d` of the
//! augmented model (eq 10), implementing [`amb_core::traits::Estimator`].
//!
//! * [`SteadyStateKalman`]: constant gains from the filter Riccati equation,
//!   in the one-step predictor form of eq (13) (the paper's) or the filter form;
//!   `O(n^2)` per update.
//! * [`TimeVaryingKalman`]: covariance propagated every period with the
//!   Joseph-form update; its gain converges to the steady-state one.
//!
//! The predictor form is eq (13) with the innovation sign of a stable
//! predictor (the paper prints it reversed):
//!
//! $$ \hat z_{k+1|k} = A_a \hat z_{k|k-1} + B_a u_k + L \left(y_k - C_a \hat z_{k|k-1}\right),
//!    \qquad L = \left(A_a S C_a^\top + N\right)\left(C_a S C_a^\top + V\right)^{-1} $$
//!
//! with \\( \hat z = [\hat x; \hat d] \\) and \\(S\\) the stabilising solution of
//! the filter Riccati equation; the filter form corrects with
//! \\( M = S C_a^\top (C_a S C_a^\top + V)^{-1} \\). The time-varying filter
//! propagates \\(P_k\\) with the Joseph form
//! \\( P^+ = (I - M C) P (I - M C)^\top + M V M^\top \\).
//!
//! ```
//! use amb_core::prelude::*;
//! use amb_estimators::{KalmanSettings, SteadyStateKalman};
//! use nalgebra::{dmatrix, dvector, DMatrix, DVector};
//!
//! // eq (7) of the paper's rig at 5 kHz, Table 2's covariances
//! let ss = StateSpace::new(dmatrix![0.0, 1.0; 3343.1, 0.0], dmatrix![0.0; 4.003],
//!     dmatrix![0.0; 0.2933], dmatrix![1.0, 0.0], dmatrix![0.0])?;
//! let model = AugmentedModel::new(zoh(&ContinuousLti::new(ss), 200e-6)?)?;
//! let w = DMatrix::from_diagonal(&dvector![4e-10, 4e-10, 1.0]);
//! let mut kf = SteadyStateKalman::new(&model, KalmanSettings::new(w, dmatrix![4e-10]))?;
//! let status = kf.update(&DVector::zeros(1), &dvector![f64::NAN]);
//! assert_eq!(status, EstimatorStatus::PredictedOnly(MeasurementFault::NonFinite));
//! assert!(kf.x_hat().iter().all(|v| v.is_finite()));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Both take any disturbance model the [`AugmentedModel`](amb_core::augment::AugmentedModel)
//! carries: input (`B_d != 0, C_d = 0`, the paper's, `d` a force in N),
//! output (`B_d = 0, C_d != 0`) or general; both are dimension-generic, never
//! allocate in `update`, and on a non-finite or out-of-range measurement
//! predict without correcting and say so in their status.
//!
//! Not here: the Riccati solver (`amb_core::riccati`) and plant models
//! (`amb-plants`); an estimator sees only the augmented model.

#![warn(missing_docs)]

mod builder;
mod design;
mod error;
mod estimate;
mod extended;
mod joseph;
mod kernel;
mod measurement;
mod settings;
mod steady_state;
mod time_varying;

pub use builder::KalmanSettingsBuilder;
pub use design::KalmanDesign;
pub use error::{EstimatorError, Result};
pub use extended::{ExtendedKalman, OperatingPoint};
pub use measurement::classify as classify_measurement;
pub use settings::{EstimatorForm, KalmanSettings};
pub use steady_state::{KalmanRuntime, SteadyStateKalman};
pub use time_varying::TimeVaryingKalman;
