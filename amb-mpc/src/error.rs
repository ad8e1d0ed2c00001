//! The error type of `amb-mpc`.
//!
//! Policy: design-time constructors validate every number and return an
//! [`MpcError`] naming the bad value and the rule it broke. Run-time solves
//! never return errors: they report a [`SolveStatus`](amb_core::traits::SolveStatus)
//! or [`TargetStatus`](amb_core::traits::TargetStatus).

use amb_core::CoreError;
use thiserror::Error;

/// Errors raised when an MPC problem, target calculator or backend is built.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum MpcError {
    /// A model, weight or bound check failed.
    #[error(transparent)]
    Core(#[from] CoreError),
    /// A builder was not given a required field.
    #[error("MPC settings: `{0}` is required")]
    Incomplete(&'static str),
    /// A bound pair is empty: `u_min[index] >= u_max[index]`.
    #[error("input bounds: u_min[{index}] = {min} must be < u_max[{index}] = {max}")]
    EmptyBounds {
        /// Input index.
        index: usize,
        /// Lower bound \[A\].
        min: f64,
        /// Upper bound \[A\].
        max: f64,
    },
    /// The estimator of a composed design failed its checks.
    #[error(transparent)]
    Estimator(#[from] amb_estimators::EstimatorError),
    /// A diagonal weight or covariance has the wrong number of entries.
    #[error("{what}: {got} entries, the model needs {expected}")]
    WeightLength {
        /// Which diagonal.
        what: &'static str,
        /// Entries the model needs.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// The condensed problem would be too large to build.
    #[error("horizon N = {horizon} with nu = {nu} inputs gives N nu > {max} decision variables")]
    HorizonTooLong {
        /// The horizon.
        horizon: usize,
        /// Inputs per stage.
        nu: usize,
        /// The largest `N nu` accepted.
        max: usize,
    },
    /// The horizon is zero.
    #[error("horizon N = {0} must be >= 1")]
    Horizon(usize),
    /// The target problem is not solvable as posed.
    #[error("target calculation: {0}")]
    Target(&'static str),
    /// The backend does not support a feature of the problem.
    #[error("unsupported: {0}")]
    Unsupported(&'static str),
    /// clarabel refused the problem data.
    #[error("clarabel: {0}")]
    Clarabel(String),
    /// A design artefact whose sizes or matrices do not agree (a tampered
    /// or truncated design file).
    #[error("design artefact: {0}")]
    Artefact(String),
}

/// Result alias for `amb-mpc`.
pub type Result<T, E = MpcError> = core::result::Result<T, E>;
