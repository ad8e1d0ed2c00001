use nalgebra::DVector;

use crate::dims::Dims;

/// Steady-state targets `(x_T, u_T)` of eq (17).
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// State target `x_T` (`nx`, SI units of the state).
    pub x: DVector<f64>,
    /// Input target `u_T` (`nu`, e.g. \[A\]).
    pub u: DVector<f64>,
}

impl Target {
    /// Zero targets of the given sizes (the plain MPC of the paper's Fig. 5b
    /// uses these).
    pub fn zeros(nx: usize, nu: usize) -> Self {
        Self {
            x: DVector::zeros(nx),
            u: DVector::zeros(nu),
        }
    }
}

/// How a target was obtained.
#[must_use = "a target solve reports whether the target is exact, bounded or kept"]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TargetStatus {
    /// Eq (17) solved exactly.
    Exact,
    /// Non-square problem solved in the least-squares / optimisation sense.
    LeastSquares,
    /// The exact target violated the input bounds; the bounded one closest
    /// in the solver's metric was returned.
    Saturated,
    /// The reference or disturbance was not finite; the previous target was kept.
    Rejected,
}

/// Target calculation: `(r, d_hat) -> (x_T, u_T)` (eq 14 / 17).
///
/// Must not allocate. A minimal implementation for a plant whose targets are
/// always the origin (the plain MPC of the paper):
///
/// ```
/// use amb_core::prelude::*;
/// use nalgebra::DVector;
///
/// struct Origin;
/// impl TargetSolver for Origin {
///     fn dims(&self) -> Dims { Dims { nx: 2, nu: 1, ny: 1, nd: 1 } }
///     fn solve(&mut self, _r: &DVector<f64>, _d: &DVector<f64>, t: &mut Target) -> TargetStatus {
///         t.x.fill(0.0);
///         t.u.fill(0.0);
///         TargetStatus::Exact
///     }
/// }
/// let mut t = Target::zeros(2, 1);
/// assert_eq!(Origin.solve(&DVector::zeros(1), &DVector::zeros(1), &mut t), TargetStatus::Exact);
/// ```
pub trait TargetSolver {
    /// Dimensions of the model it was designed for.
    fn dims(&self) -> Dims;
    /// Computes targets for reference `r` (`ny`, e.g. \[m\]) and disturbance
    /// estimate `d_hat` (`nd`) into `target`.
    fn solve(
        &mut self,
        r: &DVector<f64>,
        d_hat: &DVector<f64>,
        target: &mut Target,
    ) -> TargetStatus;
}

impl<T: TargetSolver + ?Sized> TargetSolver for Box<T> {
    fn dims(&self) -> Dims {
        (**self).dims()
    }
    fn solve(
        &mut self,
        r: &DVector<f64>,
        d_hat: &DVector<f64>,
        target: &mut Target,
    ) -> TargetStatus {
        (**self).solve(r, d_hat, target)
    }
}
