//! An exact primal active-set method for small dense box-constrained QPs,
//! with every buffer preallocated: the iteration of
//! [`amb_embedded::solve_slices`], the same code the `no_std` run time
//! runs, over buffers sized at run time.
//!
//! The iterate is always feasible. Each iteration solves the
//! equality-constrained problem with the working set fixed, through the
//! smaller of two systems (the `b x b` block of `H^-1` with `b` bounds
//! active, or the free block of `H`; an `LDL'` of at most `n/2`
//! variables), then either steps to it, stopping at the first bound it
//! would cross (that bound joins the working set), or, when it is
//! feasible, releases the bound whose multiplier has the wrong sign. With
//! a positive definite `H` the method terminates in finitely many
//! iterations at the exact optimum; an iteration cap bounds the run time,
//! and if it is hit the current (feasible) iterate is returned with
//! [`BoxQpOutcome::IterationLimit`].
//!
//! Memory: `3 n^2 + 6 n` floats and `3 n` indices and flags, allocated in
//! [`BoxQp::new`].

use std::sync::Arc;

use amb_embedded::{BoundState, QpOutcome, Workspace};
use nalgebra::{DMatrix, DVector};

/// How a box-QP solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoxQpOutcome {
    /// The unconstrained minimiser was feasible.
    Unconstrained,
    /// Optimal with at least one bound active.
    Optimal,
    /// The iteration cap was hit; the returned point is feasible.
    IterationLimit,
    /// Non-finite data, or a block of `H` not positive definite.
    Failed,
}

/// Outcome and iteration count of a box-QP solve.
#[must_use = "a QP solve reports whether its point is optimal"]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoxQpStatus {
    /// How the solve ended.
    pub outcome: BoxQpOutcome,
    /// Active-set iterations (0 when unconstrained).
    pub iterations: u32,
}

/// The design data of a [`BoxQp`]: `H`, its inverse and the iteration cap,
/// shared between solvers of the same problem.
#[derive(Debug)]
pub struct BoxQpFactors {
    n: usize,
    h: DMatrix<f64>,
    /// `H` row-major (symmetric: the same as column-major).
    h_flat: Vec<f64>,
    h_inv: DMatrix<f64>,
    /// `H^-1` row-major.
    h_inv_rows: Vec<f64>,
    max_iterations: u32,
}

/// Solver for `min 1/2 z'Hz + q'z` s.t. `lb <= z <= ub` with a fixed
/// positive definite `H`. The factors of `H` are shared ([`BoxQpFactors`]
/// behind an [`Arc`]); the solver owns only its scratch, so
/// [`swap_factors`](Self::swap_factors) exchanges the problem of a running
/// solver without allocating.
#[derive(Debug, Clone)]
pub struct BoxQp {
    f: Arc<BoxQpFactors>,
    n: usize,
    // scratch
    state: Vec<BoundState>,
    fixed: Vec<usize>,
    free: Vec<usize>,
    ldl: Vec<f64>,
    vectors: Vec<f64>,
    z_u: Vec<f64>,
}

impl BoxQp {
    /// Prepares the solver for `H` (`n x n`, symmetric positive definite,
    /// checked by the caller) and an iteration cap.
    ///
    /// Returns `None` if `H` cannot be inverted.
    pub fn new(h: DMatrix<f64>, max_iterations: u32) -> Option<Self> {
        let n = h.nrows();
        let h_inv = h.clone().cholesky()?.inverse();
        let h_flat = h.as_slice().to_vec();
        let h_inv_rows = h_inv.transpose().as_slice().to_vec();
        Some(Self {
            f: Arc::new(BoxQpFactors {
                n,
                h,
                h_flat,
                h_inv,
                h_inv_rows,
                max_iterations,
            }),
            n,
            state: vec![BoundState::Free; n],
            fixed: vec![0; n],
            free: vec![0; n],
            ldl: vec![0.0; n * n],
            vectors: vec![0.0; 5 * n],
            z_u: vec![0.0; n],
        })
    }

    /// The Hessian `H`.
    pub fn hessian(&self) -> &DMatrix<f64> {
        &self.f.h
    }

    /// The iteration cap.
    pub fn max_iterations(&self) -> u32 {
        self.f.max_iterations
    }

    /// `H^-1`.
    pub fn hessian_inverse(&self) -> &DMatrix<f64> {
        &self.f.h_inv
    }

    /// The shared factors.
    pub fn factors(&self) -> &Arc<BoxQpFactors> {
        &self.f
    }

    /// Uses `f` (of the same size; shared, not copied) and returns `true`,
    /// or returns `false` and changes nothing when the sizes differ. No
    /// allocation.
    pub fn set_factors(&mut self, f: &Arc<BoxQpFactors>) -> bool {
        if f.n != self.n {
            return false;
        }
        self.f = Arc::clone(f);
        true
    }

    /// Exchanges the factors for `f` (of the same size; the old ones are
    /// left in `f`) and returns `true`, or returns `false` and changes
    /// nothing when the sizes differ. No allocation.
    pub fn swap_factors(&mut self, f: &mut Arc<BoxQpFactors>) -> bool {
        if f.n != self.n {
            return false;
        }
        core::mem::swap(&mut self.f, f);
        true
    }

    /// Solves for `z` (written in place). Allocation-free.
    ///
    /// # Panics
    /// If a vector length differs from `n`.
    #[track_caller]
    pub fn solve(
        &mut self,
        q: &DVector<f64>,
        lb: &DVector<f64>,
        ub: &DVector<f64>,
        z: &mut DVector<f64>,
    ) -> BoxQpStatus {
        assert!(q.len() == self.n && z.len() == self.n);
        if q.iter().any(|v| !v.is_finite()) {
            return BoxQpStatus {
                outcome: BoxQpOutcome::Failed,
                iterations: 0,
            };
        }
        // unconstrained minimiser z = -H^-1 q
        z.gemv(-1.0, &self.f.h_inv, q, 0.0);
        self.solve_from_unconstrained(q, lb, ub, z)
    }

    /// As [`solve`](Self::solve), with `z` already holding the unconstrained
    /// minimiser `-H^-1 q` (callers that can form it more cheaply than
    /// `H^-1 q` do so, e.g. the MPC backend from precomputed `H^-1 F`).
    /// `q` is only checked to be finite.
    #[track_caller]
    pub fn solve_from_unconstrained(
        &mut self,
        q: &DVector<f64>,
        lb: &DVector<f64>,
        ub: &DVector<f64>,
        z: &mut DVector<f64>,
    ) -> BoxQpStatus {
        let n = self.n;
        assert!(q.len() == n && lb.len() == n && ub.len() == n && z.len() == n);
        if q.iter().any(|v| !v.is_finite()) {
            return BoxQpStatus {
                outcome: BoxQpOutcome::Failed,
                iterations: 0,
            };
        }
        self.z_u.copy_from_slice(z.as_slice());
        let mut ws = Workspace {
            state: &mut self.state,
            fixed: &mut self.fixed,
            free: &mut self.free,
            ldl: &mut self.ldl,
            vectors: &mut self.vectors,
        };
        let st = amb_embedded::solve_slices(
            n,
            &self.f.h_flat,
            &self.f.h_inv_rows,
            &self.z_u,
            lb.as_slice(),
            ub.as_slice(),
            self.f.max_iterations,
            z.as_mut_slice(),
            &mut ws,
        );
        BoxQpStatus {
            outcome: match st.outcome {
                QpOutcome::Unconstrained => BoxQpOutcome::Unconstrained,
                QpOutcome::Optimal => BoxQpOutcome::Optimal,
                QpOutcome::IterationLimit => BoxQpOutcome::IterationLimit,
                QpOutcome::Failed => BoxQpOutcome::Failed,
            },
            iterations: st.iterations,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::qp::kkt_residual;
    use nalgebra::{dmatrix, dvector};

    #[test]
    fn two_dimensional_cases_with_known_answers() {
        let h = dmatrix![2.0, 0.5; 0.5, 1.0];
        let mut qp = BoxQp::new(h.clone(), 20).unwrap();
        let mut z = DVector::zeros(2);
        // unconstrained optimum inside the box
        let q = dvector![-1.0, -1.0];
        let (lb, ub) = (dvector![-10.0, -10.0], dvector![10.0, 10.0]);
        let st = qp.solve(&q, &lb, &ub, &mut z);
        assert_eq!(st.outcome, BoxQpOutcome::Unconstrained);
        let exact = -h.clone().try_inverse().unwrap() * &q;
        assert!((&z - exact).norm() < 1e-14);
        // z1 capped at 0.1: then z2 = (1 - 0.5*0.1)/1 = 0.95
        let ub = dvector![0.1, 10.0];
        let st = qp.solve(&q, &lb, &ub, &mut z);
        assert_eq!(st.outcome, BoxQpOutcome::Optimal);
        assert!(
            (z[0] - 0.1).abs() < 1e-15 && (z[1] - 0.95).abs() < 1e-14,
            "{z}"
        );
        assert!(kkt_residual(&h, &q, &lb, &ub, &z, 1e-12) < 1e-14);
    }

    #[test]
    fn non_finite_data_fails_cleanly() {
        let mut qp = BoxQp::new(DMatrix::identity(2, 2), 20).unwrap();
        let mut z = DVector::zeros(2);
        let st = qp.solve(
            &dvector![f64::NAN, 0.0],
            &dvector![-1.0, -1.0],
            &dvector![1.0, 1.0],
            &mut z,
        );
        assert_eq!(st.outcome, BoxQpOutcome::Failed);
    }
}
