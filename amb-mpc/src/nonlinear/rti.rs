//! The real-time iteration: one Gauss-Newton SQP step a period on the
//! shifted previous solution (Diehl's RTI, as acados runs it), condensed
//! into a box QP over the input sequence.

use amb_core::linalg::{cholesky_in_place, cholesky_solve_columns_in_place, mul_nn, mul_tn_acc};
use amb_core::nonlinear::{DiscreteModel, Jacobians};
use amb_core::traits::{SolveOutcome, SolveStatus};
use nalgebra::{DMatrix, DVector};

use super::condense::{Condenser, Stages};
use super::spec::NonlinearMpcSpec;
use crate::qp::{BoxQp, BoxQpOutcome};

/// The RTI of [`NonlinearMpcSpec`]'s problem. A period
/// ([`iterate`](Self::iterate)):
///
/// 1. `P` takes [`NonlinearMpcSpec::riccati_iterations`] steps of the
///    Riccati recursion (eq 18) at the target's linearisation;
/// 2. simulate `x_{k+1} = F(x_k, u_k, d)` from `x_0 = x_hat` along the
///    current input guess `u_bar`, with the Jacobians `A_k`, `B_k`;
/// 3. condense: `x_{k+1} = x_bar_{k+1} + sum_{j<=k} G_{k+1,j} du_j` with
///    `G_{k+1,k} = B_k`, `G_{k+1,j} = A_k G_{k,j}`;
/// 4. the Gauss-Newton QP in `du`: `H = G' Q_bar G + R_bar`,
///    `g = G' Q_bar (x_bar - x_T) + R_bar (u_bar - u_T)` (`Q_bar` is `Q`
///    on `x_1 .. x_{N-1}` and `P` on `x_N`), bounds
///    `u_min - u_bar <= du <= u_max - u_bar`, solved by the exact active
///    set of [`BoxQp`] with the spec's iteration cap. `G` is never formed:
///    column `j` of `H` comes from `G_{.,j}` forward and its adjoint
///    `l_m = Q_bar_m G_{m,j} + A_m' l_{m+1}` backward
///    (`H_ij = B_i' l_{i+1}`), and `g` from one adjoint sweep of the
///    deviations, `O(N^2 nx^2 nu)` work in all;
/// 5. the full step `u_bar += du`.
///
/// [`shift`](Self::shift) moves the solution one period on for the next
/// one. The work is the same every period apart from the capped
/// active-set iterations; every buffer is made in [`new`](Self::new).
#[derive(Debug, Clone)]
pub struct Rti<M> {
    model: M,
    spec: NonlinearMpcSpec,
    u_bar: DVector<f64>,
    du: DVector<f64>,
    uk: DVector<f64>,
    xs: Vec<DVector<f64>>,
    jac: Vec<Jacobians>,
    condenser: Condenser,
    h: DMatrix<f64>,
    grad: DVector<f64>,
    dev: DVector<f64>,
    lb: DVector<f64>,
    ub: DVector<f64>,
    qp: BoxQp,
    // terminal cost and its Riccati step
    p: DMatrix<f64>,
    p_next: DMatrix<f64>,
    t_jac: Jacobians,
    t_next: DVector<f64>,
    pa: DMatrix<f64>,
    pb: DMatrix<f64>,
    s: DMatrix<f64>,
    kr: DMatrix<f64>,
    k: DMatrix<f64>,
    cost: f64,
}

impl<M: DiscreteModel> Rti<M> {
    /// The iteration of `spec` (validated by the caller) on `model`, its
    /// terminal weight starting at `p0` (`nx x nx`, e.g. eq (18)'s at the
    /// design point) and its input guess `u0` over the horizon. `None`
    /// when the QP cannot be set up (a non-positive-definite `R`).
    pub fn new(
        model: M,
        spec: NonlinearMpcSpec,
        p0: &DMatrix<f64>,
        u0: &DVector<f64>,
    ) -> Option<Self> {
        let dims = model.dims();
        let (nx, nu, n) = (dims.nx, dims.nu, spec.horizon);
        let nz = n * nu;
        let mut u_bar = DVector::zeros(nz);
        let mut h0 = DMatrix::zeros(nz, nz);
        for k in 0..n {
            u_bar.rows_mut(k * nu, nu).copy_from(u0);
            h0.view_mut((k * nu, k * nu), (nu, nu)).copy_from(&spec.r);
        }
        let qp = BoxQp::new(h0, spec.max_iterations)?;
        Some(Self {
            u_bar,
            du: DVector::zeros(nz),
            uk: DVector::zeros(nu),
            xs: (0..=n).map(|_| DVector::zeros(nx)).collect(),
            jac: (0..n).map(|_| Jacobians::zeros(dims)).collect(),
            condenser: Condenser::new(nx, n),
            h: DMatrix::zeros(nz, nz),
            grad: DVector::zeros(nz),
            dev: DVector::zeros(nx),
            lb: DVector::zeros(nz),
            ub: DVector::zeros(nz),
            qp,
            p: p0.clone(),
            p_next: p0.clone(),
            t_jac: Jacobians::zeros(dims),
            t_next: DVector::zeros(nx),
            pa: DMatrix::zeros(nx, nx),
            pb: DMatrix::zeros(nx, nu),
            s: DMatrix::zeros(nu, nu),
            kr: DMatrix::zeros(nu, nx),
            k: DMatrix::zeros(nu, nx),
            cost: f64::NAN,
            model,
            spec,
        })
    }

    /// The input sequence `u_bar` (`N nu`) \[A\]: after
    /// [`iterate`](Self::iterate), its solution; `u_0` is applied.
    pub fn inputs(&self) -> &DVector<f64> {
        &self.u_bar
    }

    /// Sets the input guess (`N nu`), bounded to the spec's box.
    pub fn set_inputs(&mut self, u: &DVector<f64>) {
        self.u_bar.copy_from(u);
        self.clamp_inputs();
    }

    /// The terminal weight `P` in use.
    pub fn terminal_weight(&self) -> &DMatrix<f64> {
        &self.p
    }

    /// Sets the terminal weight (`nx x nx`).
    pub fn set_terminal_weight(&mut self, p: &DMatrix<f64>) {
        self.p.copy_from(p);
    }

    /// The spec.
    pub fn spec(&self) -> &NonlinearMpcSpec {
        &self.spec
    }

    /// The nonlinear cost of the trajectory the last
    /// [`iterate`](Self::iterate) linearised at (before its step).
    pub fn cost_before_step(&self) -> f64 {
        self.cost
    }

    fn clamp_inputs(&mut self) {
        let nu = self.spec.u_min.len();
        for (i, v) in self.u_bar.iter_mut().enumerate() {
            *v = v.clamp(self.spec.u_min[i % nu], self.spec.u_max[i % nu]);
        }
    }

    /// Moves the solution one period on: `u_bar = [u_1, ..., u_{N-1},
    /// u_{N-1}]`.
    pub fn shift(&mut self) {
        let nu = self.spec.u_min.len();
        let nz = self.u_bar.len();
        for i in 0..nz - nu {
            self.u_bar[i] = self.u_bar[i + nu];
        }
    }

    /// `(x - x_T)' W (x - x_T)` \[-\], `dev` as scratch.
    fn quadratic(
        dev: &mut DVector<f64>,
        x: &DVector<f64>,
        x_t: &DVector<f64>,
        w: &DMatrix<f64>,
    ) -> f64 {
        let n = dev.len();
        let (dv, w) = (dev.as_mut_slice(), w.as_slice());
        for ((d, &xv), &tv) in dv.iter_mut().zip(x.as_slice()).zip(x_t.as_slice()) {
            *d = xv - tv;
        }
        let mut c = 0.0;
        for j in 0..n {
            let col: f64 = w[j * n..(j + 1) * n]
                .iter()
                .zip(&*dv)
                .map(|(a, b)| a * b)
                .sum();
            c += col * dv[j];
        }
        c
    }

    /// Rolls the model out from `x0` along `u_bar` (the Jacobians stored
    /// when asked) and returns the nonlinear cost of the problem (NaN for
    /// a non-finite trajectory).
    pub fn rollout(
        &mut self,
        x0: &DVector<f64>,
        d: &DVector<f64>,
        x_t: &DVector<f64>,
        u_t: &DVector<f64>,
        with_jacobians: bool,
    ) -> f64 {
        let nu = self.uk.len();
        let n = self.spec.horizon;
        self.xs[0].copy_from(x0);
        let mut cost = 0.0;
        for k in 0..n {
            self.uk.copy_from(&self.u_bar.rows(k * nu, nu));
            let (head, tail) = self.xs.split_at_mut(k + 1);
            let jac = if with_jacobians {
                Some(&mut self.jac[k])
            } else {
                None
            };
            self.model.step(&head[k], &self.uk, d, &mut tail[0], jac);
            cost += Self::quadratic(&mut self.dev, &head[k], x_t, &self.spec.q);
            // (u_k - u_T)' R (u_k - u_T)
            for j in 0..nu {
                for i in 0..nu {
                    cost += (self.uk[i] - u_t[i]) * self.spec.r[(i, j)] * (self.uk[j] - u_t[j]);
                }
            }
        }
        cost += Self::quadratic(&mut self.dev, &self.xs[n], x_t, &self.p);
        if cost.is_finite() {
            cost
        } else {
            f64::NAN
        }
    }

    /// The nonlinear cost of the input sequence `u_bar` from `x0`.
    pub fn cost(
        &mut self,
        x0: &DVector<f64>,
        d: &DVector<f64>,
        x_t: &DVector<f64>,
        u_t: &DVector<f64>,
    ) -> f64 {
        self.rollout(x0, d, x_t, u_t, false)
    }

    /// Riccati steps of the terminal weight at `(x_T, u_T, d)`; `P` is kept
    /// when a step fails.
    fn terminal_update(&mut self, d: &DVector<f64>, x_t: &DVector<f64>, u_t: &DVector<f64>) {
        self.model
            .step(x_t, u_t, d, &mut self.t_next, Some(&mut self.t_jac));
        let (a, b) = (self.t_jac.a.as_slice(), self.t_jac.b.as_slice());
        let nx = self.p.nrows();
        for _ in 0..self.spec.riccati_iterations {
            // P+ = Q + A'PA - (B'PA)' (R + B'PB)^-1 (B'PA)
            mul_nn(self.pa.as_mut_slice(), self.p.as_slice(), a, nx);
            mul_nn(self.pb.as_mut_slice(), self.p.as_slice(), b, nx);
            self.s.copy_from(&self.spec.r);
            mul_tn_acc(self.s.as_mut_slice(), 1.0, b, self.pb.as_slice(), nx);
            self.kr.fill(0.0);
            mul_tn_acc(self.kr.as_mut_slice(), 1.0, self.pb.as_slice(), a, nx);
            if cholesky_in_place(&mut self.s).is_err() {
                return;
            }
            self.k.copy_from(&self.kr);
            cholesky_solve_columns_in_place(&self.s, &mut self.k);
            self.p_next.copy_from(&self.spec.q);
            mul_tn_acc(self.p_next.as_mut_slice(), 1.0, a, self.pa.as_slice(), nx);
            let nu = self.k.nrows();
            mul_tn_acc(
                self.p_next.as_mut_slice(),
                -1.0,
                self.kr.as_slice(),
                self.k.as_slice(),
                nu,
            );
            if !self.p_next.iter().all(|v| v.is_finite()) {
                return;
            }
            for j in 0..nx {
                for i in 0..nx {
                    self.p[(i, j)] = 0.5 * (self.p_next[(i, j)] + self.p_next[(j, i)]);
                }
            }
        }
    }

    /// The condensed Hessian `H = G' Q_bar G + R_bar` and gradient
    /// `g = G' Q_bar (x_bar - x_T) + R_bar (u_bar - u_T)` from the stored
    /// Jacobians and trajectory ([`Condenser`]).
    fn condense(&mut self, x_t: &DVector<f64>, u_t: &DVector<f64>) {
        let (nu, n) = (self.uk.len(), self.spec.horizon);
        let stages = Stages {
            jac: &self.jac,
            xs: &self.xs,
            q: self.spec.q.as_slice(),
            p: self.p.as_slice(),
            x_t: x_t.as_slice(),
        };
        self.condenser
            .run(&stages, nu, self.h.as_mut_slice(), self.grad.as_mut_slice());
        for k in 0..n {
            for j in 0..nu {
                for i in 0..nu {
                    let r = self.spec.r[(i, j)];
                    self.h[(k * nu + i, k * nu + j)] += r;
                    self.grad[k * nu + i] += r * (self.u_bar[k * nu + j] - u_t[j]);
                }
            }
        }
    }

    /// One real-time iteration at the estimate `x0`, disturbance `d` and
    /// target `(x_T, u_T)`; [`inputs`](Self::inputs) then holds the new
    /// sequence. [`SolveOutcome::Failed`] (the guess unchanged) on a
    /// non-finite trajectory or QP.
    pub fn iterate(
        &mut self,
        x0: &DVector<f64>,
        d: &DVector<f64>,
        x_t: &DVector<f64>,
        u_t: &DVector<f64>,
    ) -> SolveStatus {
        let failed = SolveStatus {
            outcome: SolveOutcome::Failed,
            iterations: 0,
        };
        let (nu, n) = (self.uk.len(), self.spec.horizon);
        if x0
            .iter()
            .chain(d.iter())
            .chain(x_t.iter())
            .chain(u_t.iter())
            .any(|v| !v.is_finite())
        {
            return failed;
        }
        self.terminal_update(d, x_t, u_t);
        self.cost = self.rollout(x0, d, x_t, u_t, true);
        if self.cost.is_nan() {
            return failed;
        }
        self.condense(x_t, u_t);
        let nz = n * nu;
        for i in 0..nz {
            self.lb[i] = self.spec.u_min[i % nu] - self.u_bar[i];
            self.ub[i] = self.spec.u_max[i % nu] - self.u_bar[i];
        }
        if !self.qp.refactor(&self.h) {
            return failed;
        }
        let st = self.qp.solve(&self.grad, &self.lb, &self.ub, &mut self.du);
        let outcome = match st.outcome {
            BoxQpOutcome::Unconstrained => SolveOutcome::Unconstrained,
            BoxQpOutcome::Optimal => SolveOutcome::Optimal,
            BoxQpOutcome::IterationLimit => SolveOutcome::IterationLimit,
            BoxQpOutcome::Failed => return failed,
        };
        self.u_bar += &self.du;
        self.clamp_inputs();
        SolveStatus {
            outcome,
            iterations: st.iterations,
        }
    }
}
