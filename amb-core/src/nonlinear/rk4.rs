//! The classical Runge-Kutta scheme over one period with its exact forward
//! sensitivities.

use nalgebra::{DMatrix, DVector};

use super::{ContinuousModel, DiscreteModel, Jacobians};
use crate::{validate, Dims, Result};

/// A [`ContinuousModel`] discretised over `ts` by `substeps` steps of the
/// classical fourth-order Runge-Kutta scheme, `u` and `d` held over the
/// period (zero-order hold).
///
/// The Jacobians are those of this discrete map exactly (not of the
/// continuous flow): with `k_1 = f(x)`, `k_2 = f(x + h k_1 / 2)`,
/// `k_3 = f(x + h k_2 / 2)`, `k_4 = f(x + h k_3)` and
/// `x+ = x + h (k_1 + 2 k_2 + 2 k_3 + k_4) / 6`, each stage's derivative
/// follows by the chain rule, e.g.
/// `dk_2/dx = f_x(X_2) (I + h/2 dk_1/dx)` and
/// `dk_2/du = f_x(X_2) h/2 dk_1/du + f_u(X_2)`, and the substeps multiply.
/// A gradient-based solver on this model therefore sees the derivative of
/// the function it evaluates.
///
/// Scratch buffers are made in [`new`](Self::new): [`step`](DiscreteModel::step)
/// allocates nothing.
#[derive(Debug, Clone)]
pub struct Rk4<M> {
    model: M,
    ts: f64,
    substeps: usize,
    dims: Dims,
    // stage values and the point they are evaluated at
    k: [DVector<f64>; 4],
    stage: DVector<f64>,
    x: DVector<f64>,
    // the model's Jacobians at the current stage
    j: Jacobians,
    // stage sensitivities dk_i/d(x, u, d)
    dk: [Jacobians; 4],
    // sensitivity of the stage point, and of the state so far
    ds: Jacobians,
    dx: Jacobians,
    tmp: Jacobians,
}

impl<M: ContinuousModel> Rk4<M> {
    /// `model` over the period `ts` \[s\] in `substeps` RK4 steps. Errors on
    /// a non-positive or non-finite `ts` or zero substeps.
    pub fn new(model: M, ts: f64, substeps: usize) -> Result<Self> {
        validate::positive("RK4 period ts [s]", ts)?;
        if substeps == 0 || substeps > 10_000 {
            return Err(crate::CoreError::InvalidParameter {
                what: "RK4 substeps per period",
                value: substeps as f64,
                rule: "must be in 1..=10000",
            });
        }
        let dims = model.dims();
        let z = || DVector::zeros(dims.nx);
        let jz = || Jacobians::zeros(dims);
        Ok(Self {
            model,
            ts,
            substeps,
            dims,
            k: [z(), z(), z(), z()],
            stage: z(),
            x: z(),
            j: jz(),
            dk: [jz(), jz(), jz(), jz()],
            ds: jz(),
            dx: jz(),
            tmp: jz(),
        })
    }

    /// The continuous model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// Substeps per period.
    pub fn substeps(&self) -> usize {
        self.substeps
    }
}

/// `out = f_x * ds + (f_u, f_d)` for one stage's sensitivity.
fn chain(out: &mut Jacobians, j: &Jacobians, ds: &Jacobians) {
    out.a.gemm(1.0, &j.a, &ds.a, 0.0);
    out.b.copy_from(&j.b);
    out.b.gemm(1.0, &j.a, &ds.b, 1.0);
    out.bd.copy_from(&j.bd);
    out.bd.gemm(1.0, &j.a, &ds.bd, 1.0);
}

/// `out = base + alpha * k` entrywise over the three blocks.
fn axpy(out: &mut Jacobians, base: &Jacobians, alpha: f64, k: &Jacobians) {
    out.a.copy_from(&base.a);
    out.a.zip_apply(&k.a, |o, v| *o += alpha * v);
    out.b.copy_from(&base.b);
    out.b.zip_apply(&k.b, |o, v| *o += alpha * v);
    out.bd.copy_from(&base.bd);
    out.bd.zip_apply(&k.bd, |o, v| *o += alpha * v);
}

/// `out = src` over the three blocks (no allocation, unlike `clone_from`).
fn copy(out: &mut Jacobians, src: &Jacobians) {
    out.a.copy_from(&src.a);
    out.b.copy_from(&src.b);
    out.bd.copy_from(&src.bd);
}

/// `out += alpha * k` over the three blocks.
fn accumulate(out: &mut Jacobians, alpha: f64, k: &Jacobians) {
    out.a.zip_apply(&k.a, |o, v| *o += alpha * v);
    out.b.zip_apply(&k.b, |o, v| *o += alpha * v);
    out.bd.zip_apply(&k.bd, |o, v| *o += alpha * v);
}

impl<M: ContinuousModel> DiscreteModel for Rk4<M> {
    fn dims(&self) -> Dims {
        self.dims
    }

    fn ts(&self) -> f64 {
        self.ts
    }

    fn step(
        &mut self,
        x: &DVector<f64>,
        u: &DVector<f64>,
        d: &DVector<f64>,
        x_next: &mut DVector<f64>,
        jac: Option<&mut Jacobians>,
    ) {
        let h = self.ts / self.substeps as f64;
        let with_jac = jac.is_some();
        self.x.copy_from(x);
        if with_jac {
            // d x / d(x0, u, d) at the start: (I, 0, 0)
            self.dx.a.fill_with_identity();
            self.dx.b.fill(0.0);
            self.dx.bd.fill(0.0);
        }
        let (us, ds_) = (u.as_slice(), d.as_slice());
        for _ in 0..self.substeps {
            // stage i at X_i = x + c_i h k_{i-1}; c = (0, 1/2, 1/2, 1)
            for i in 0..4 {
                let c = [0.0, 0.5, 0.5, 1.0][i];
                self.stage.copy_from(&self.x);
                if i > 0 {
                    let (prev, _) = self.k.split_at_mut(i);
                    self.stage.axpy(c * h, &prev[i - 1], 1.0);
                }
                let j = if with_jac { Some(&mut self.j) } else { None };
                self.model
                    .rhs(self.stage.as_slice(), us, ds_, self.k[i].as_mut_slice(), j);
                if with_jac {
                    // dX_i = dx + c h dk_{i-1}
                    if i == 0 {
                        copy(&mut self.ds, &self.dx);
                    } else {
                        let (prev, _) = self.dk.split_at_mut(i);
                        axpy(&mut self.ds, &self.dx, c * h, &prev[i - 1]);
                    }
                    chain(&mut self.dk[i], &self.j, &self.ds);
                }
            }
            // x += h/6 (k1 + 2 k2 + 2 k3 + k4)
            for (i, w) in [1.0, 2.0, 2.0, 1.0].into_iter().enumerate() {
                self.x.axpy(h * w / 6.0, &self.k[i], 1.0);
            }
            if with_jac {
                axpy(&mut self.tmp, &self.dx, h / 6.0, &self.dk[0]);
                for (i, w) in [2.0, 2.0, 1.0].into_iter().enumerate() {
                    accumulate(&mut self.tmp, h * w / 6.0, &self.dk[i + 1]);
                }
                std::mem::swap(&mut self.dx, &mut self.tmp);
            }
        }
        x_next.copy_from(&self.x);
        if let Some(out) = jac {
            copy(out, &self.dx);
        }
    }

    fn c(&self) -> &DMatrix<f64> {
        self.model.c()
    }

    fn cd(&self) -> &DMatrix<f64> {
        self.model.cd()
    }
}
