use amb_core::traits::{MpcBackend, SolveOutcome, SolveStatus, Target};
use amb_core::Dims;
use nalgebra::{DMatrix, DVector};

use crate::problem::CondensedMpc;

/// The explicit LQ law `u = u_T - K (x_hat - x_T)` (eq 18's gain), clipped to
/// the input bounds. Without active bounds it equals the MPC with terminal
/// cost `P` exactly; it is the reference for tests and for frequency-domain
/// analysis, and the fallback law.
#[derive(Debug, Clone)]
pub struct LqBackend {
    dims: Dims,
    ts: f64,
    k: DMatrix<f64>,
    u_min: DVector<f64>,
    u_max: DVector<f64>,
    dx: DVector<f64>,
}

impl LqBackend {
    /// The LQ law of `problem` (its `K` and bounds).
    pub fn new(problem: &CondensedMpc) -> Self {
        let s = problem.settings();
        Self {
            dims: problem.dims(),
            ts: problem.sample_time(),
            k: problem.lq_gain().clone(),
            u_min: s.u_min.clone(),
            u_max: s.u_max.clone(),
            dx: DVector::zeros(problem.dims().nx),
        }
    }

    /// The gain `K` (`nu x nx`, \[A/m, A s/m\] for the rig).
    pub fn gain(&self) -> &DMatrix<f64> {
        &self.k
    }
}

impl MpcBackend for LqBackend {
    fn dims(&self) -> Dims {
        self.dims
    }

    fn sample_time(&self) -> Option<f64> {
        Some(self.ts)
    }

    fn solve(
        &mut self,
        x_hat: &DVector<f64>,
        _d_hat: &DVector<f64>,
        target: &Target,
        u: &mut DVector<f64>,
    ) -> SolveStatus {
        self.dx.copy_from(x_hat);
        self.dx -= &target.x;
        u.copy_from(&target.u);
        u.gemv(-1.0, &self.k, &self.dx, 1.0);
        if u.iter().any(|v| !v.is_finite()) {
            return SolveStatus {
                outcome: SolveOutcome::Failed,
                iterations: 0,
            };
        }
        let mut clipped = false;
        for i in 0..u.len() {
            let c = u[i].clamp(self.u_min[i], self.u_max[i]);
            clipped |= c != u[i];
            u[i] = c;
        }
        SolveStatus {
            outcome: if clipped {
                SolveOutcome::Saturated
            } else {
                SolveOutcome::Unconstrained
            },
            iterations: 0,
        }
    }
}
