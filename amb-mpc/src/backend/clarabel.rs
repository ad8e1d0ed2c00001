use amb_core::traits::{MpcBackend, SolveOutcome, SolveStatus, Target};
use amb_core::Dims;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, DVector};

use crate::error::{MpcError, Result};
use crate::problem::{CondensedMpc, QpData};

/// One softened state bound: `sign x_i(stage) <= sign bound + e`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SoftRow {
    /// Prediction stage `j` (1-based).
    stage: usize,
    /// State index `i`.
    state: usize,
    /// `+1` for an upper bound, `-1` for a lower one.
    sign: f64,
    /// The bound (units of the state).
    bound: f64,
}

/// The condensed QP of eq (15)-(16) solved by clarabel's interior-point
/// method: `min 1/2 z'Hz + q'z` s.t. `[I; -I] z + s = [ub; -lb]`, `s >= 0`,
/// plus, when [`MpcSettings::state_bounds`](crate::settings::MpcSettings::state_bounds)
/// is set, the soft state bounds with their slack variables and exact penalty.
///
/// The solver is built once; each period only `q` and `b` are overwritten
/// in place (`update_q`, `update_b`). It allocates inside clarabel and its
/// iteration count varies, so it is the accuracy reference and the backend
/// for problems the active-set backend does not cover, not the real-time path.
pub struct ClarabelBackend {
    problem: CondensedMpc,
    solver: DefaultSolver<f64>,
    data: QpData,
    /// The softened state bounds, one slack variable each.
    soft_rows: Vec<SoftRow>,
    /// `Phi dx0 + Lambda c` (stacked predicted deviations without inputs).
    free_response: DVector<f64>,
    q_full: Vec<f64>,
    b: Vec<f64>,
    slack: DVector<f64>,
}

impl core::fmt::Debug for ClarabelBackend {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("ClarabelBackend")
            .field("problem", &self.problem)
            .finish_non_exhaustive()
    }
}

/// Column-compressed form of a dense matrix, all entries stored (or the
/// upper triangle only).
fn csc(m: &DMatrix<f64>, upper_only: bool) -> CscMatrix<f64> {
    let (rows, cols) = m.shape();
    let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
    for j in 0..cols {
        let last = if upper_only { j + 1 } else { rows };
        for i in 0..last {
            if upper_only || m[(i, j)] != 0.0 {
                rowval.push(i);
                nzval.push(m[(i, j)]);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(rows, cols, colptr, rowval, nzval)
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
        let (nx, n) = (problem.dims().nx, problem.horizon());
        let m = problem.hessian().nrows();
        let mut soft_rows = Vec::new();
        let (mut rho, mut rho_q) = (0.0, 0.0);
        if let Some(sb) = &s.state_bounds {
            (rho, rho_q) = (sb.rho, sb.rho_quadratic);
            for j in 1..=n {
                for i in 0..nx {
                    for (sign, bound) in [(1.0, sb.x_max[i]), (-1.0, sb.x_min[i])] {
                        if bound.is_finite() {
                            soft_rows.push(SoftRow {
                                stage: j,
                                state: i,
                                sign,
                                bound,
                            });
                        }
                    }
                }
            }
        }
        let ns = soft_rows.len();
        // P = diag(H, rho_q I)
        let mut p = DMatrix::zeros(m + ns, m + ns);
        p.view_mut((0, 0), (m, m)).copy_from(problem.hessian());
        for k in 0..ns {
            p[(m + k, m + k)] = rho_q;
        }
        // A: z <= ub, -z <= -lb, +-Gamma_row z - e <= ..., -e <= 0
        let gamma = &problem.gamma;
        let mut a = DMatrix::zeros(2 * m + 2 * ns, m + ns);
        for k in 0..m {
            a[(k, k)] = 1.0;
            a[(m + k, k)] = -1.0;
        }
        for (k, sr) in soft_rows.iter().enumerate() {
            let row = (sr.stage - 1) * nx + sr.state;
            for c in 0..m {
                a[(2 * m + k, c)] = sr.sign * gamma[(row, c)];
            }
            a[(2 * m + k, m + k)] = -1.0;
            a[(2 * m + ns + k, m + k)] = -1.0;
        }
        let mut q_full = vec![0.0; m + ns];
        for v in &mut q_full[m..] {
            *v = rho;
        }
        let b = vec![1.0; 2 * m + 2 * ns];
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .tol_gap_abs(1e-12)
            .tol_gap_rel(1e-12)
            .tol_feas(1e-12)
            .max_iter(100)
            .build()
            .map_err(|e| MpcError::Clarabel(e.to_string()))?;
        let cones = [SupportedConeT::NonnegativeConeT(2 * m + 2 * ns)];
        let solver = DefaultSolver::new(
            &csc(&p, true),
            &q_full,
            &csc(&a, false),
            &b,
            &cones,
            settings,
        )
        .map_err(|e| MpcError::Clarabel(format!("{e:?}")))?;
        let data = QpData::new(&problem);
        Ok(Self {
            free_response: DVector::zeros(n * nx),
            slack: DVector::zeros(ns),
            problem,
            solver,
            data,
            soft_rows,
            q_full,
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

    /// The soft-bound violations of the last solve (one per bounded state
    /// and stage; empty without state bounds).
    pub fn last_violations(&self) -> &DVector<f64> {
        &self.slack
    }

    fn fill_b(&mut self, x_t: &DVector<f64>) {
        let (lb, ub) = (&self.data.lb, &self.data.ub);
        let m = lb.len();
        for i in 0..m {
            self.b[i] = ub[i];
            self.b[m + i] = -lb[i];
        }
        let nx = self.problem.dims().nx;
        let ns = self.soft_rows.len();
        for (k, sr) in self.soft_rows.iter().enumerate() {
            // x_j = x_T + free + Gamma z: sign (x_T + free + Gamma z) <= sign bound + e
            let predicted = x_t[sr.state] + self.free_response[(sr.stage - 1) * nx + sr.state];
            self.b[2 * m + k] = sr.sign * (sr.bound - predicted);
            self.b[2 * m + ns + k] = 0.0;
        }
    }
}

impl MpcBackend for ClarabelBackend {
    fn dims(&self) -> Dims {
        self.problem.dims()
    }

    fn sample_time(&self) -> Option<f64> {
        Some(self.problem.sample_time())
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
        if !self.soft_rows.is_empty() {
            let (phi, _, lambda) = self.problem.prediction();
            self.free_response.gemv(1.0, phi, &self.data.dx0, 0.0);
            self.free_response.gemv(1.0, lambda, &self.data.c, 1.0);
        }
        self.fill_b(&target.x);
        let m = self.data.q.len();
        self.q_full[..m].copy_from_slice(self.data.q.as_slice());
        if self.solver.update_q(&self.q_full).is_err() || self.solver.update_b(&self.b).is_err() {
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
            let m = self.data.z.len();
            for (zi, xi) in self.data.z.iter_mut().zip(&sol.x) {
                *zi = *xi;
            }
            for (e, xi) in self.slack.iter_mut().zip(&sol.x[m..]) {
                *e = *xi;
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
