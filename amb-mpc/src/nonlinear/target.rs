//! The nonlinear target calculation: the steady state of the prediction
//! model at the reference with the disturbance estimate (eq 17 with eq (2)
//! in place of the linear model).

use amb_core::linalg::lu_solve_in_place;
use amb_core::nonlinear::{DiscreteModel, Jacobians};
use amb_core::traits::TargetStatus;
use nalgebra::{DMatrix, DVector};

/// Solves `F(x_T, u_T, d) = x_T`, `C x_T + C_d d = r` for `(x_T, u_T)` by
/// a fixed number of Newton steps from the last target (square: `nu =
/// ny`), then bounds `u_T` to `[u_min, u_max]`:
///
/// ```text
/// [dF/dx - I  dF/du] [dx]     [F(x, u, d) - x ]
/// [C          0    ] [du] = - [C x + C_d d - r]
/// ```
///
/// For the rig: `x_T = [r, 0]` and `u_T` the control current whose eq (2)
/// force holds the load `-d_hat` at `q = r` (with one coil off beyond the
/// bias). [`TargetStatus::Exact`] when the residual is below `1e-9` of the
/// scale of the equations, [`TargetStatus::LeastSquares`] when the steps
/// leave a larger one (not yet converged: the next call goes on from
/// here), [`TargetStatus::Saturated`] when `u_T` was bounded,
/// [`TargetStatus::Rejected`] (the last target kept) when a step fails or
/// leaves non-finite values, or `nu != ny`. No allocation.
#[derive(Debug, Clone)]
pub struct NonlinearTarget<M> {
    model: M,
    iterations: usize,
    x: DVector<f64>,
    u: DVector<f64>,
    // Newton system and scratch
    jac: Jacobians,
    m: DMatrix<f64>,
    rhs: DVector<f64>,
    next: DVector<f64>,
    x_try: DVector<f64>,
    u_try: DVector<f64>,
}

impl<M: DiscreteModel> NonlinearTarget<M> {
    /// The target calculation of `model` with `iterations` Newton steps a
    /// call, starting from `(x0, u0)`.
    pub fn new(model: M, iterations: usize, x0: &DVector<f64>, u0: &DVector<f64>) -> Self {
        let dims = model.dims();
        let n = dims.nx + dims.nu;
        Self {
            iterations,
            x: x0.clone(),
            u: u0.clone(),
            jac: Jacobians::zeros(dims),
            m: DMatrix::zeros(n, n),
            rhs: DVector::zeros(n),
            next: DVector::zeros(dims.nx),
            x_try: DVector::zeros(dims.nx),
            u_try: DVector::zeros(dims.nu),
            model,
        }
    }

    /// The last target state `x_T`.
    pub fn x(&self) -> &DVector<f64> {
        &self.x
    }

    /// The last target input `u_T` \[A\].
    pub fn u(&self) -> &DVector<f64> {
        &self.u
    }

    /// Sets the starting point of the next solve.
    pub fn reset(&mut self, x: &DVector<f64>, u: &DVector<f64>) {
        self.x.copy_from(x);
        self.u.copy_from(u);
    }

    /// The residual norm `|[F(x,u,d) - x; C x + C_d d - r]|_inf` at the
    /// current `(x_try, u_try)`, its negative in `rhs`; with `newton` the
    /// Newton matrix too (else the model step skips its sensitivities).
    fn assemble(&mut self, r: &DVector<f64>, d: &DVector<f64>, newton: bool) -> f64 {
        let dims = self.model.dims();
        let (nx, nu) = (dims.nx, dims.nu);
        let jac = if newton { Some(&mut self.jac) } else { None };
        self.model
            .step(&self.x_try, &self.u_try, d, &mut self.next, jac);
        if newton {
            self.m.fill(0.0);
            self.m.view_mut((0, 0), (nx, nx)).copy_from(&self.jac.a);
            for i in 0..nx {
                self.m[(i, i)] -= 1.0;
            }
            self.m.view_mut((0, nx), (nx, nu)).copy_from(&self.jac.b);
            self.m
                .view_mut((nx, 0), (dims.ny, nx))
                .copy_from(self.model.c());
        }
        let mut worst: f64 = 0.0;
        for i in 0..nx {
            self.rhs[i] = -(self.next[i] - self.x_try[i]);
            worst = worst.max(self.rhs[i].abs());
        }
        for i in 0..dims.ny {
            let mut y = 0.0;
            for j in 0..nx {
                y += self.model.c()[(i, j)] * self.x_try[j];
            }
            for j in 0..dims.nd {
                y += self.model.cd()[(i, j)] * d[j];
            }
            self.rhs[nx + i] = -(y - r[i]);
            worst = worst.max(self.rhs[nx + i].abs());
        }
        worst
    }

    /// One call: the target for reference `r` and disturbance `d`, bounded
    /// to `[u_min, u_max]`.
    pub fn solve(
        &mut self,
        r: &DVector<f64>,
        d: &DVector<f64>,
        u_min: &DVector<f64>,
        u_max: &DVector<f64>,
    ) -> TargetStatus {
        let dims = self.model.dims();
        let (nx, nu) = (dims.nx, dims.nu);
        if nu != dims.ny || r.iter().chain(d.iter()).any(|v| !v.is_finite()) {
            return TargetStatus::Rejected;
        }
        self.x_try.copy_from(&self.x);
        self.u_try.copy_from(&self.u);
        let scale_r: f64 = r.amax().max(1e-6);
        for _ in 0..self.iterations {
            self.assemble(r, d, true);
            if !lu_solve_in_place(&mut self.m, &mut self.rhs) {
                return TargetStatus::Rejected;
            }
            for i in 0..nx {
                self.x_try[i] += self.rhs[i];
            }
            for i in 0..nu {
                self.u_try[i] += self.rhs[nx + i];
            }
        }
        let residual = self.assemble(r, d, false);
        let scale = scale_r.max(self.x_try.amax());
        if !(residual.is_finite()
            && self
                .x_try
                .iter()
                .chain(self.u_try.iter())
                .all(|v| v.is_finite()))
        {
            return TargetStatus::Rejected;
        }
        let mut saturated = false;
        for i in 0..nu {
            let v = self.u_try[i].clamp(u_min[i], u_max[i]);
            saturated |= v != self.u_try[i];
            self.u_try[i] = v;
        }
        self.x.copy_from(&self.x_try);
        self.u.copy_from(&self.u_try);
        if saturated {
            TargetStatus::Saturated
        } else if residual <= 1e-9 * scale {
            TargetStatus::Exact
        } else {
            TargetStatus::LeastSquares
        }
    }
}
