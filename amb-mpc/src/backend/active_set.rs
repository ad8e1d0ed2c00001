use std::sync::Arc;

use amb_core::traits::{
    incompatible_design, MpcBackend, Redesign, SolveOutcome, SolveStatus, Target,
};
use amb_core::Dims;
use nalgebra::DVector;

use crate::error::{MpcError, Result};
use crate::problem::{CondensedMpc, QpData};
use crate::qp::{BoxQp, BoxQpFactors, BoxQpOutcome};

/// The fast backend: the condensed QP of eq (15)-(16) solved exactly by the
/// primal active-set method of [`BoxQp`], allocation-free.
///
/// A period costs `O(N nu nx)` for the linear term and `O((N nu)^2)` for the
/// unconstrained check; only when a bound is active does the active set run
/// (each iteration at most `(N nu)^3 / 6` flops). The iteration cap defaults
/// to `4 N nu`; if it is hit, the best feasible iterate is applied and the
/// status says [`SolveOutcome::IterationLimit`].
///
/// The condensed problem and the factors of `H` are shared (design data);
/// the backend owns only its per-solve vectors and the active-set scratch,
/// so [`Redesign::swap_design`] changes the problem of a running backend
/// without allocating.
#[derive(Debug, Clone)]
pub struct ActiveSetBackend {
    problem: Arc<CondensedMpc>,
    qp: BoxQp,
    data: QpData,
}

/// The design data of an [`ActiveSetBackend`].
#[derive(Debug, Clone)]
pub struct ActiveSetDesign {
    problem: Arc<CondensedMpc>,
    factors: Arc<BoxQpFactors>,
}

impl Redesign for ActiveSetBackend {
    type Design = ActiveSetDesign;

    fn into_design(self) -> ActiveSetDesign {
        ActiveSetDesign {
            factors: self.qp.factors().clone(),
            problem: self.problem,
        }
    }

    fn accepts(&self, d: &ActiveSetDesign) -> bool {
        d.problem.dims() == self.problem.dims() && d.problem.horizon() == self.problem.horizon()
    }

    fn swap_design(&mut self, d: &mut ActiveSetDesign) -> amb_core::Result<()> {
        if !self.accepts(d) || !self.qp.swap_factors(&mut d.factors) {
            return Err(incompatible_design("active-set backend design"));
        }
        core::mem::swap(&mut self.problem, &mut d.problem);
        Ok(())
    }
}

impl ActiveSetBackend {
    /// Builds the backend for `problem` with the default iteration cap.
    pub fn new(problem: CondensedMpc) -> Result<Self> {
        let cap = 4 * (problem.horizon() * problem.dims().nu) as u32;
        Self::with_iteration_cap(problem, cap)
    }

    /// Builds the backend with an explicit iteration cap (>= 1).
    pub fn with_iteration_cap(problem: CondensedMpc, cap: u32) -> Result<Self> {
        if problem.settings().state_bounds.is_some() {
            return Err(MpcError::Unsupported(
                "soft state bounds make the QP more than box-constrained: use the clarabel backend",
            ));
        }
        if cap == 0 {
            return Err(amb_core::CoreError::InvalidParameter {
                what: "active-set iteration cap",
                value: 0.0,
                rule: "must be >= 1",
            }
            .into());
        }
        let qp = BoxQp::new(problem.hessian().clone(), cap).ok_or(MpcError::Core(
            amb_core::CoreError::Singular {
                what: "condensed Hessian H",
            },
        ))?;
        let data = QpData::new(&problem);
        Ok(Self {
            problem: Arc::new(problem),
            qp,
            data,
        })
    }

    /// The condensed problem.
    pub fn problem(&self) -> &CondensedMpc {
        &self.problem
    }

    /// The whole optimal input sequence of the last solve, as deviations
    /// `du_j = u_j - u_T` (`N nu`).
    pub fn last_deviation_sequence(&self) -> &DVector<f64> {
        &self.data.z
    }

    /// The QP vectors `(q, lb, ub)` of the last solve (for checks). `q` is
    /// only formed when a bound was active; after an unconstrained solve it
    /// is NaN.
    pub fn last_qp(&self) -> (&DVector<f64>, &DVector<f64>, &DVector<f64>) {
        (&self.data.q, &self.data.lb, &self.data.ub)
    }
}

impl MpcBackend for ActiveSetBackend {
    fn dims(&self) -> Dims {
        self.problem.dims()
    }

    fn sample_time(&self) -> Option<f64> {
        Some(self.problem.sample_time())
    }

    #[track_caller]
    fn solve(
        &mut self,
        x_hat: &DVector<f64>,
        d_hat: &DVector<f64>,
        target: &Target,
        u: &mut DVector<f64>,
    ) -> SolveStatus {
        let nu = self.problem.dims().nu;
        assert_eq!(
            u.len(),
            nu,
            "ActiveSetBackend::solve: u must have length nu"
        );
        if !self
            .data
            .fill_unconstrained(&self.problem, x_hat, d_hat, &target.x, &target.u)
        {
            return SolveStatus {
                outcome: SolveOutcome::Failed,
                iterations: 0,
            };
        }
        if self.data.unconstrained_feasible() {
            // no bound active: the first move is the LQ law (cheap path)
            for i in 0..nu {
                u[i] = target.u[i] + self.data.z[i];
            }
            self.data.q.fill(f64::NAN); // not formed on this path
            return SolveStatus {
                outcome: SolveOutcome::Unconstrained,
                iterations: 0,
            };
        }
        self.data.fill_q(&self.problem);
        let st = self.qp.solve_from_unconstrained(
            &self.data.q,
            &self.data.lb,
            &self.data.ub,
            &mut self.data.z,
        );
        let outcome = match st.outcome {
            BoxQpOutcome::Unconstrained => SolveOutcome::Unconstrained,
            BoxQpOutcome::Optimal => SolveOutcome::Optimal,
            BoxQpOutcome::IterationLimit => SolveOutcome::IterationLimit,
            BoxQpOutcome::Failed => SolveOutcome::Failed,
        };
        if outcome != SolveOutcome::Failed {
            for i in 0..nu {
                u[i] = target.u[i] + self.data.z[i];
            }
        }
        SolveStatus {
            outcome,
            iterations: st.iterations,
        }
    }
}
