use nalgebra::DVector;

use super::target::Target;
use crate::dims::Dims;

/// How an MPC solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolveOutcome {
    /// Optimal to the backend's tolerance (constraints possibly active).
    Optimal,
    /// The unconstrained optimum was feasible (no constraint active).
    Unconstrained,
    /// The iteration cap was reached; `u` is the best feasible iterate.
    IterationLimit,
    /// A closed-form law (e.g. LQ) was clipped to the input bounds: feasible,
    /// but not the constrained optimum.
    Saturated,
    /// No usable solution (bad data, numerical failure); `u` is not
    /// meaningful and the caller must apply its fallback.
    Failed,
}

/// Outcome and cost of one MPC solve.
#[must_use = "an MPC solve reports whether its input is usable"]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SolveStatus {
    /// How the solve ended.
    pub outcome: SolveOutcome,
    /// Iterations used (0 for a closed-form answer).
    pub iterations: u32,
}

impl SolveStatus {
    /// `true` unless the outcome is [`SolveOutcome::Failed`].
    pub fn is_usable(&self) -> bool {
        self.outcome != SolveOutcome::Failed
    }
}

/// An MPC solver for eq (15)-(16): `(x_hat, d_hat, x_T, u_T) -> u = u_0*`.
///
/// Must not allocate and must run in bounded time. A minimal implementation
/// (a saturated LQ law `u = u_T - K (x_hat - x_T)`, which is what an MPC with
/// terminal cost `P` from eq (18) returns when no bound is active):
///
/// ```
/// use amb_core::prelude::*;
/// use nalgebra::{dvector, DVector};
///
/// struct SaturatedLq { k: [f64; 2], u_max: f64 }
/// impl MpcBackend for SaturatedLq {
///     fn dims(&self) -> Dims { Dims { nx: 2, nu: 1, ny: 1, nd: 1 } }
///     fn solve(&mut self, x: &DVector<f64>, _d: &DVector<f64>, t: &Target,
///              u: &mut DVector<f64>) -> SolveStatus {
///         let v = t.u[0] - self.k[0] * (x[0] - t.x[0]) - self.k[1] * (x[1] - t.x[1]);
///         if !v.is_finite() {
///             return SolveStatus { outcome: SolveOutcome::Failed, iterations: 0 };
///         }
///         u[0] = v.clamp(-self.u_max, self.u_max);
///         SolveStatus { outcome: SolveOutcome::Optimal, iterations: 0 }
///     }
/// }
/// let mut b = SaturatedLq { k: [2000.0, 20.0], u_max: 5.0 };
/// let mut u = DVector::zeros(1);
/// b.solve(&dvector![1e-3, 0.0], &dvector![0.0], &Target::zeros(2, 1), &mut u);
/// assert_eq!(u[0], -2.0);
/// ```
pub trait MpcBackend {
    /// Dimensions of the model it was designed for.
    fn dims(&self) -> Dims;
    /// The sample time its prediction model was discretised at \[s\], if
    /// it knows one (the default: `None`). A runner compares it with the
    /// period it steps at ([`closed_loop::try_run`](crate::closed_loop::try_run)).
    fn sample_time(&self) -> Option<f64> {
        None
    }
    /// Solves for the first input of the optimal sequence and writes it to `u`
    /// (`nu`, e.g. control current \[A\]).
    fn solve(
        &mut self,
        x_hat: &DVector<f64>,
        d_hat: &DVector<f64>,
        target: &Target,
        u: &mut DVector<f64>,
    ) -> SolveStatus;
}

impl<M: MpcBackend + ?Sized> MpcBackend for Box<M> {
    fn dims(&self) -> Dims {
        (**self).dims()
    }
    fn sample_time(&self) -> Option<f64> {
        (**self).sample_time()
    }
    fn solve(
        &mut self,
        x_hat: &DVector<f64>,
        d_hat: &DVector<f64>,
        target: &Target,
        u: &mut DVector<f64>,
    ) -> SolveStatus {
        (**self).solve(x_hat, d_hat, target, u)
    }
}
