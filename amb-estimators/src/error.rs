//! The error type of `amb-estimators`.
//!
//! Policy (as in `amb-core`): construction validates everything and returns
//! an [`EstimatorError`] naming the bad input; `update` never fails, it
//! reports bad data in its [`EstimatorStatus`](amb_core::traits::EstimatorStatus).

use amb_core::CoreError;
use thiserror::Error;

/// Errors raised when an estimator is designed or reset.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum EstimatorError {
    /// A model, covariance or gain check of `amb-core` failed (the variant
    /// names the matrix and the rule).
    #[error(transparent)]
    Core(#[from] CoreError),
    /// A builder was not given a required field.
    #[error("Kalman settings: `{0}` is required")]
    Incomplete(&'static str),
}

/// Result alias for `amb-estimators`.
pub type Result<T, E = EstimatorError> = core::result::Result<T, E>;
