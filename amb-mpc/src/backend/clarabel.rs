use amb_core::traits::{MpcBackend, SolveOutcome, SolveStatus, Target};
use amb_core::Dims;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::DVector;

use crate::error::{MpcError, Result};
use crate::problem::{CondensedMpc, QpData};

/// The condensed QP of eq (15)-(16) solved by clarabel's interior-point
/// method: `min 1/2 z'Hz + q'z` s.t. `[I; -I] z + s = [ub; -lb]`, `s >= 0`.
///
/// The solver is built once; each period only `q` and `b` are overwritten
/// in place (`update_q`, `update_b`). It allocates inside clarabel and its
/// iteration count varies, so it is the accuracy reference, not the
/// real-time path.
pub struct ClarabelBackend {
    problem: CondensedMpc,
    solver: DefaultSolver<f64>,
    data: QpData,
    b: Vec<f64>,
}

impl core::fmt::Debug for ClarabelBackend {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("ClarabelBackend")
            .field("problem", &self.problem)
            .finish_non_exhaustive()
    }
}

impl ClarabelBackend {
    /// Builds the clarabel problem; the input bounds must be finite.
    pub fn new(problem: CondensedMpc) -> Result<Self> {
        let s = problem.settings();
        if let Some(v) = s
            .u_min
            .iter()
            .chain(s.u_max.iter())
            .find(|v| !v.is_finite())
        {
            return Err(amb_core::CoreError::InvalidParameter {
                what: "input bound for the clarabel backend",
                value: *v,
                rule: "must be finite",
            }
            .into());
        }
        let m = problem.hessian().nrows();
        // upper triangle of H, column by column
        let h = problem.hessian();
        let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
        for j in 0..m {
            for i in 0..=j {
                rowval.push(i);
                nzval.push(h[(i, j)]);
            }
            colptr.push(rowval.len());
        }
        let p = CscMatrix::new(m, m, colptr, rowval, nzval);
        // A = [I; -I]
        let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
        for j in 0..m {
            rowval.extend([j, m + j]);
            nzval.extend([1.0, -1.0]);
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(2 * m, m, colptr, rowval, nzval);
        let mut data = QpData::new(&problem);
        let zero = DVector::zeros(problem.dims().nx);
        let u0 = DVector::zeros(problem.dims().nu);
        data.fill(
            &problem,
            &zero,
            &DVector::zeros(problem.dims().nd),
            &zero,
            &u0,
        );
        let mut b = vec![0.0; 2 * m];
        fill_b(&mut b, &data.lb, &data.ub);
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .tol_gap_abs(1e-12)
            .tol_gap_rel(1e-12)
            .tol_feas(1e-12)
            .max_iter(100)
            .build()
            .map_err(|e| MpcError::Clarabel(e.to_string()))?;
        let cones = [SupportedConeT::NonnegativeConeT(2 * m)];
        let solver = DefaultSolver::new(&p, data.q.as_slice(), &a, &b, &cones, settings)
            .map_err(|e| MpcError::Clarabel(format!("{e:?}")))?;
        Ok(Self {
            problem,
            solver,
            data,
            b,
        })
    }

    /// The condensed problem.
    pub fn problem(&self) -> &CondensedMpc {
        &self.problem
    }

    /// The optimal deviation sequence of the last solve (`N nu`).
    pub fn last_deviation_sequence(&self) -> &DVector<f64> {
        &self.data.z
    }
}

fn fill_b(b: &mut [f64], lb: &DVector<f64>, ub: &DVector<f64>) {
    let m = lb.len();
    for i in 0..m {
        b[i] = ub[i];
        b[m + i] = -lb[i];
    }
}

impl MpcBackend for ClarabelBackend {
    fn dims(&self) -> Dims {
        self.problem.dims()
    }

    fn solve(
        &mut self,
        x_hat: &DVector<f64>,
        d_hat: &DVector<f64>,
        target: &Target,
        u: &mut DVector<f64>,
    ) -> SolveStatus {
        let failed = SolveStatus {
            outcome: SolveOutcome::Failed,
            iterations: 0,
        };
        if !self
            .data
            .fill(&self.problem, x_hat, d_hat, &target.x, &target.u)
        {
            return failed;
        }
        fill_b(&mut self.b, &self.data.lb, &self.data.ub);
        if self
            .solver
            .update_q(&self.data.q.as_slice().to_vec())
            .is_err()
            || self.solver.update_b(&self.b).is_err()
        {
            return failed;
        }
        self.solver.solve();
        let sol = &self.solver.solution;
        let outcome = match sol.status {
            SolverStatus::Solved => SolveOutcome::Optimal,
            SolverStatus::AlmostSolved | SolverStatus::MaxIterations | SolverStatus::MaxTime => {
                SolveOutcome::IterationLimit
            }
            _ => SolveOutcome::Failed,
        };
        if outcome != SolveOutcome::Failed {
            for (zi, xi) in self.data.z.iter_mut().zip(&sol.x) {
                *zi = *xi;
            }
            for i in 0..u.len() {
                u[i] = target.u[i] + self.data.z[i];
            }
        }
        SolveStatus {
            outcome,
            iterations: sol.iterations,
        }
    }
}
