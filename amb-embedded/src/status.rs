//! What happened in one period (the same information as
//! `amb_core::controller::PeriodStatus`, in plain `Copy` types).

use crate::qp::QpStatus;

/// Whether the measurement was used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EstimatorStatus {
    /// Predicted and corrected with the measurement.
    Corrected,
    /// The last input was non-finite: predicted with zero input.
    InputRejected,
    /// A measurement entry was not finite: prediction only.
    NonFinite,
    /// A measurement entry exceeded the plausible range: prediction only.
    OutOfRange,
}

/// How the target was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TargetStatus {
    /// Eq (17) solved exactly.
    Exact,
    /// The least-squares steady state (more outputs than inputs).
    LeastSquares,
    /// The unconstrained target violated the bounds: the bounded one.
    Saturated,
    /// Non-finite reference or estimate: the last target kept.
    Rejected,
}

/// One period's status.
#[must_use = "a period's status says whether the measurement and the MPC solve were used"]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Status {
    /// The estimator.
    pub estimator: EstimatorStatus,
    /// The targets.
    pub target: TargetStatus,
    /// The MPC solve.
    pub solve: QpStatus,
    /// The backend gave no usable input; the clipped LQ law did.
    pub fallback_used: bool,
    /// Neither gave a usable input; the previous input was held.
    pub held_previous_input: bool,
}
