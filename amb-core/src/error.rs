//! The error type of `amb-core`.
//!
//! # Policy
//!
//! * Design-time functions (model construction, discretisation, Riccati
//!   equations, augmentation) return [`CoreError`], whose variants carry the
//!   name of the offending quantity and the rule it broke.
//! * Run-time methods (one control period) never return `CoreError` for bad
//!   sensor data: they report it in a status value and keep running.
//! * Shape misuse in a hot path (a buffer of the wrong length handed to a
//!   run-time method) is a programming error and panics at the caller's line
//!   (`#[track_caller]`).

use thiserror::Error;

use crate::dims::Dims;

/// Errors raised by design-time code in `amb-core`.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CoreError {
    /// A matrix or vector does not have the shape its role requires.
    #[error("{what}: expected a {expected_rows}x{expected_cols} matrix, got {rows}x{cols}")]
    DimensionMismatch {
        /// Name of the matrix (e.g. `"B_d"`).
        what: &'static str,
        /// Rows required.
        expected_rows: usize,
        /// Columns required.
        expected_cols: usize,
        /// Rows given.
        rows: usize,
        /// Columns given.
        cols: usize,
    },
    /// An entry is NaN or infinite.
    #[error("{what}[{row},{col}] = {value} is not finite")]
    NonFinite {
        /// Name of the matrix.
        what: &'static str,
        /// Row of the bad entry.
        row: usize,
        /// Column of the bad entry.
        col: usize,
        /// The bad value.
        value: f64,
    },
    /// A scalar parameter is outside its admissible range.
    #[error("{what} = {} is invalid: {rule}", readable(*value))]
    InvalidParameter {
        /// Name of the parameter (with its unit).
        what: &'static str,
        /// The value given.
        value: f64,
        /// The rule it broke (e.g. `"must be finite and > 0"`).
        rule: &'static str,
    },
    /// A weight or covariance matrix is not symmetric.
    #[error(
        "{what} is not symmetric: |{what}[{row},{col}] - {what}[{col},{row}]| = {asymmetry:e}"
    )]
    NotSymmetric {
        /// Name of the matrix.
        what: &'static str,
        /// Row of the worst entry.
        row: usize,
        /// Column of the worst entry.
        col: usize,
        /// Absolute asymmetry of that entry.
        asymmetry: f64,
    },
    /// A matrix that must be positive semidefinite has a negative eigenvalue.
    #[error("{what} must be positive semidefinite, its smallest eigenvalue is {min_eigenvalue:e}")]
    NotPositiveSemidefinite {
        /// Name of the matrix.
        what: &'static str,
        /// Its smallest eigenvalue.
        min_eigenvalue: f64,
    },
    /// A matrix that must be positive definite is not.
    #[error("{what} must be positive definite, its smallest eigenvalue is {min_eigenvalue:e}")]
    NotPositiveDefinite {
        /// Name of the matrix.
        what: &'static str,
        /// Its smallest eigenvalue.
        min_eigenvalue: f64,
    },
    /// `(A, B)` has an uncontrollable mode on or outside the unit circle
    /// (discrete time) or in the closed right half plane (continuous time).
    #[error("(A, B) is not stabilisable: the mode at {re} + {im}i is uncontrollable")]
    NotStabilisable {
        /// Real part of the uncontrollable eigenvalue.
        re: f64,
        /// Imaginary part of the uncontrollable eigenvalue.
        im: f64,
    },
    /// `(C, A)` has an unobservable mode on or outside the unit circle.
    #[error("({pair}) is not detectable: the mode at {re} + {im}i is unobservable")]
    NotDetectable {
        /// Which pair was tested, e.g. `"C, A"` or `"Q^1/2, A"`.
        pair: &'static str,
        /// Real part of the unobservable eigenvalue.
        re: f64,
        /// Imaginary part of the unobservable eigenvalue.
        im: f64,
    },
    /// The rank condition of eq (12) fails for the augmented model.
    #[error(
        "eq (12): rank [A - I, B_d; C, C_d] = {rank}, needs nx + nd = {required} \
         (nd = {nd} disturbances, ny = {ny} outputs; nd <= ny is necessary)"
    )]
    RankCondition {
        /// Numerical rank found.
        rank: usize,
        /// Rank required (nx + nd).
        required: usize,
        /// Number of disturbances.
        nd: usize,
        /// Number of measured outputs.
        ny: usize,
    },
    /// A harmonic disturbance state cannot be part of the model.
    #[error("harmonic {order}x on the {side} side at {} Hz {rule}", readable(*frequency_hz))]
    Harmonic {
        /// The harmonic's order `h`.
        order: u32,
        /// `input` or `output`.
        side: &'static str,
        /// Its frequency `h f` \[Hz\].
        frequency_hz: f64,
        /// The rule it broke.
        rule: &'static str,
    },
    /// Two plug-ins composed into one controller disagree on dimensions.
    #[error("{what} has dimensions {got:?}, the estimator has {expected:?}")]
    IncompatibleDims {
        /// Which plug-in disagrees.
        what: &'static str,
        /// Dimensions of the reference plug-in (the estimator).
        expected: Dims,
        /// Dimensions of the disagreeing plug-in.
        got: Dims,
    },
    /// A matrix that must be inverted is singular to working precision.
    #[error("{what} is singular to working precision")]
    Singular {
        /// Name of the matrix.
        what: &'static str,
    },
    /// An iterative design-time algorithm did not converge.
    #[error(
        "{what} did not converge in {iterations} iterations (last relative change {change:e})"
    )]
    NoConvergence {
        /// Name of the algorithm.
        what: &'static str,
        /// Iterations performed.
        iterations: usize,
        /// Last relative change between iterates.
        change: f64,
    },
    /// A computed solution failed its verification (residual or stability).
    #[error("{what} failed verification: {detail}")]
    Verification {
        /// Name of the algorithm.
        what: &'static str,
        /// What failed, with numbers.
        detail: String,
    },
}

/// Result alias for `amb-core`.
pub type Result<T, E = CoreError> = core::result::Result<T, E>;

/// A number as a person reads it: plain between 1e-3 and 1e6, otherwise
/// in scientific notation (`1e300`, not three hundred digits).
pub fn readable(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-3..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}
