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

/// `out += a * b` for column-major `a` (`n x n`) and `b`, `out` (`n x
/// cols`): the small products of a stage, in plain loops (several times
/// faster than a general `gemm` at these sizes).
#[inline]
fn mul_acc(out: &mut [f64], a: &[f64], b: &[f64], n: usize) {
    let cols = b.len() / n.max(1);
    for c in 0..cols {
        for k in 0..n {
            let bkc = b[c * n + k];
            if bkc != 0.0 {
                let col = &a[k * n..(k + 1) * n];
                for (o, &aik) in out[c * n..(c + 1) * n].iter_mut().zip(col) {
                    *o += aik * bkc;
                }
            }
        }
    }
}

/// `out = f_x * ds + (0, f_u, f_d)` for one stage's sensitivity.
fn chain(out: &mut Jacobians, j: &Jacobians, ds: &Jacobians) {
    let n = j.a.nrows();
    out.a.as_mut_slice().fill(0.0);
    mul_acc(out.a.as_mut_slice(), j.a.as_slice(), ds.a.as_slice(), n);
    out.b.as_mut_slice().copy_from_slice(j.b.as_slice());
    mul_acc(out.b.as_mut_slice(), j.a.as_slice(), ds.b.as_slice(), n);
    out.bd.as_mut_slice().copy_from_slice(j.bd.as_slice());
    mul_acc(out.bd.as_mut_slice(), j.a.as_slice(), ds.bd.as_slice(), n);
}

/// `out = base + alpha * k` entrywise over the three blocks.
fn axpy(out: &mut Jacobians, base: &Jacobians, alpha: f64, k: &Jacobians) {
    for (o, (x, y)) in [
        (&mut out.a, (&base.a, &k.a)),
        (&mut out.b, (&base.b, &k.b)),
        (&mut out.bd, (&base.bd, &k.bd)),
    ] {
        for (o, (&x, &y)) in o
            .as_mut_slice()
            .iter_mut()
            .zip(x.as_slice().iter().zip(y.as_slice()))
        {
            *o = x + alpha * y;
        }
    }
}

/// `out = src` over the three blocks (no allocation, unlike `clone_from`).
fn copy(out: &mut Jacobians, src: &Jacobians) {
    out.a.as_mut_slice().copy_from_slice(src.a.as_slice());
    out.b.as_mut_slice().copy_from_slice(src.b.as_slice());
    out.bd.as_mut_slice().copy_from_slice(src.bd.as_slice());
}

/// `out += alpha * k` over the three blocks.
fn accumulate(out: &mut Jacobians, alpha: f64, k: &Jacobians) {
    for (o, y) in [(&mut out.a, &k.a), (&mut out.b, &k.b), (&mut out.bd, &k.bd)] {
        for (o, &y) in o.as_mut_slice().iter_mut().zip(y.as_slice()) {
            *o += alpha * y;
        }
    }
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
        // plain loops over slices throughout: at these sizes nalgebra's
        // per-call overhead is most of the cost
        let h = self.ts / self.substeps as f64;
        let with_jac = jac.is_some();
        self.x.as_mut_slice().copy_from_slice(x.as_slice());
        if with_jac {
            // d x / d(x0, u, d) at the start: (I, 0, 0)
            self.dx.a.fill_with_identity();
            self.dx.b.fill(0.0);
            self.dx.bd.fill(0.0);
        }
        let (us, ds_) = (u.as_slice(), d.as_slice());
        const C: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
        const W: [f64; 4] = [1.0, 2.0, 2.0, 1.0];
        for _ in 0..self.substeps {
            // stage i at X_i = x + c_i h k_{i-1}
            for i in 0..4 {
                let (prev, rest) = self.k.split_at_mut(i);
                let stage = self.stage.as_mut_slice();
                let xs = self.x.as_slice();
                if i == 0 {
                    stage.copy_from_slice(xs);
                } else {
                    let kp = prev[i - 1].as_slice();
                    for ((s, &xv), &kv) in stage.iter_mut().zip(xs).zip(kp) {
                        *s = xv + C[i] * h * kv;
                    }
                }
                let j = if with_jac { Some(&mut self.j) } else { None };
                self.model.rhs(stage, us, ds_, rest[0].as_mut_slice(), j);
                if with_jac {
                    // dX_i = dx + c h dk_{i-1}
                    if i == 0 {
                        copy(&mut self.ds, &self.dx);
                    } else {
                        let (prev, _) = self.dk.split_at_mut(i);
                        axpy(&mut self.ds, &self.dx, C[i] * h, &prev[i - 1]);
                    }
                    chain(&mut self.dk[i], &self.j, &self.ds);
                }
            }
            // x += h/6 (k1 + 2 k2 + 2 k3 + k4)
            let xs = self.x.as_mut_slice();
            for (i, w) in W.into_iter().enumerate() {
                for (xv, &kv) in xs.iter_mut().zip(self.k[i].as_slice()) {
                    *xv += h * w / 6.0 * kv;
                }
            }
            if with_jac {
                axpy(&mut self.tmp, &self.dx, h / 6.0, &self.dk[0]);
                for (i, w) in [2.0, 2.0, 1.0].into_iter().enumerate() {
                    accumulate(&mut self.tmp, h * w / 6.0, &self.dk[i + 1]);
                }
                std::mem::swap(&mut self.dx, &mut self.tmp);
            }
        }
        x_next.as_mut_slice().copy_from_slice(self.x.as_slice());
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
