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
//! Both take any disturbance model the [`AugmentedModel`](amb_core::augment::AugmentedModel)
//! carries: input (`B_d != 0, C_d = 0`, the paper's, `d` a force in N),
//! output (`B_d = 0, C_d != 0`) or general; both are dimension-generic, never
//! allocate in `update`, and on a non-finite or out-of-range measurement
//! predict without correcting and say so in their status.
//!
//! Not here: the Riccati solver (`amb_core::riccati`) and plant models
//! (`amb-plants`); an estimator sees only the augmented model.

#![warn(missing_docs)]

mod design;
mod error;
mod estimate;
mod kernel;
mod measurement;
mod settings;
mod steady_state;
mod time_varying;

pub use design::KalmanDesign;
pub use error::{EstimatorError, Result};
pub use measurement::classify as classify_measurement;
pub use settings::{EstimatorForm, KalmanSettings};
pub use steady_state::SteadyStateKalman;
pub use time_varying::TimeVaryingKalman;
