//! The classical Runge-Kutta scheme over one period with its exact forward
//! sensitivities.

use nalgebra::{DMatrix, DVector};

use super::{ContinuousModel, DiscreteModel, Jacobians, RhsJacobian};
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
/// allocates nothing. The scheme runs in plain loops over those buffers,
/// specialised at compile time for models of 1 to 6 states with one input
/// and one disturbance (the sizes' loops unrolled); other sizes run the
/// same loops with their lengths read at run time.
#[derive(Debug, Clone)]
pub struct Rk4<M> {
    model: M,
    ts: f64,
    substeps: usize,
    dims: Dims,
    scratch: Scratch,
}

/// The buffers of one step. The sensitivities are `nx x m`, `m = nx + nu
/// + nd`, column-major, the columns `d/dx0 | d/du | d/dd` side by side.
#[derive(Debug, Clone)]
struct Scratch {
    /// The state so far (`nx`).
    x: Vec<f64>,
    /// The stage point `X_i` (`nx`).
    stage: Vec<f64>,
    /// The four stage values `k_i` (`4 nx`).
    k: Vec<f64>,
    /// The model's Jacobian at the stage point (`nx m`).
    fj: Vec<f64>,
    /// The stage sensitivities `dk_i` (`4 nx m`).
    dk: Vec<f64>,
    /// The stage point's sensitivity `dX_i` (`nx m`).
    ds: Vec<f64>,
    /// The state's sensitivity so far (`nx m`).
    dx: Vec<f64>,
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
        let (n, nm) = (dims.nx, dims.nx * (dims.nx + dims.nu + dims.nd));
        Ok(Self {
            model,
            ts,
            substeps,
            dims,
            scratch: Scratch {
                x: vec![0.0; n],
                stage: vec![0.0; n],
                k: vec![0.0; 4 * n],
                fj: vec![0.0; nm],
                dk: vec![0.0; 4 * nm],
                ds: vec![0.0; nm],
                dx: vec![0.0; nm],
            },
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

/// Stage nodes `c_i` and weights `b_i 6` of the classical scheme.
const C: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
const W: [f64; 4] = [1.0, 2.0, 2.0, 1.0];

/// `substeps` RK4 steps of `h` from `s.x` (and, `with_jac`, from the
/// sensitivity `s.dx = [I | 0 | 0]`), `u` and `d` held. Inlined into
/// each size's arm of [`Rk4::step`], so `n`, `nu`, `nd` are constants
/// there and the loops unroll.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn integrate<M: ContinuousModel>(
    model: &M,
    (n, nu, nd): (usize, usize, usize),
    h: f64,
    substeps: usize,
    u: &[f64],
    d: &[f64],
    s: &mut Scratch,
    with_jac: bool,
) {
    let dims = Dims {
        nx: n,
        nu,
        ny: 0,
        nd,
    };
    let m = n + nu + nd;
    let nm = n * m;
    let x = &mut s.x[..n];
    let stage = &mut s.stage[..n];
    let k = &mut s.k[..4 * n];
    let fj = &mut s.fj[..nm];
    let dk = &mut s.dk[..4 * nm];
    let ds = &mut s.ds[..nm];
    let dx = &mut s.dx[..nm];
    if with_jac {
        dx.fill(0.0);
        for i in 0..n {
            dx[i * n + i] = 1.0;
        }
    }
    for _ in 0..substeps {
        for i in 0..4 {
            // the stage point X_i = x + c_i h k_{i-1}
            let (k_prev, k_rest) = k.split_at_mut(i * n);
            if i == 0 {
                stage.copy_from_slice(x);
            } else {
                let kp = &k_prev[(i - 1) * n..];
                for r in 0..n {
                    stage[r] = x[r] + C[i] * h * kp[r];
                }
            }
            let ki = &mut k_rest[..n];
            if !with_jac {
                model.rhs(stage, u, d, ki, None);
                continue;
            }
            fj.fill(0.0);
            model.rhs(stage, u, d, ki, Some(&mut RhsJacobian::new(fj, dims)));
            // dX_i = dx + c_i h dk_{i-1}
            let (dk_prev, dk_rest) = dk.split_at_mut(i * nm);
            if i == 0 {
                ds.copy_from_slice(dx);
            } else {
                let dkp = &dk_prev[(i - 1) * nm..];
                for e in 0..nm {
                    ds[e] = dx[e] + C[i] * h * dkp[e];
                }
            }
            // dk_i = f_x(X_i) dX_i + [0 | f_u | f_d]
            let dki = &mut dk_rest[..nm];
            for col in 0..m {
                for r in 0..n {
                    let mut v = if col >= n { fj[col * n + r] } else { 0.0 };
                    for l in 0..n {
                        v += fj[l * n + r] * ds[col * n + l];
                    }
                    dki[col * n + r] = v;
                }
            }
        }
        // x += h/6 (k1 + 2 k2 + 2 k3 + k4), and its sensitivity alike
        for r in 0..n {
            x[r] += h / 6.0
                * (W[0] * k[r] + W[1] * k[n + r] + W[2] * k[2 * n + r] + W[3] * k[3 * n + r]);
        }
        if with_jac {
            for e in 0..nm {
                dx[e] += h / 6.0
                    * (W[0] * dk[e]
                        + W[1] * dk[nm + e]
                        + W[2] * dk[2 * nm + e]
                        + W[3] * dk[3 * nm + e]);
            }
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
        let h = self.ts / self.substeps as f64;
        let with_jac = jac.is_some();
        let s = &mut self.scratch;
        s.x.copy_from_slice(x.as_slice());
        let (m, steps) = (&self.model, self.substeps);
        let (u, d) = (u.as_slice(), d.as_slice());
        let Dims { nx, nu, nd, .. } = self.dims;
        match (nx, nu, nd) {
            (1, 1, 1) => integrate(m, (1, 1, 1), h, steps, u, d, s, with_jac),
            (2, 1, 1) => integrate(m, (2, 1, 1), h, steps, u, d, s, with_jac),
            (3, 1, 1) => integrate(m, (3, 1, 1), h, steps, u, d, s, with_jac),
            (4, 1, 1) => integrate(m, (4, 1, 1), h, steps, u, d, s, with_jac),
            (5, 1, 1) => integrate(m, (5, 1, 1), h, steps, u, d, s, with_jac),
            (6, 1, 1) => integrate(m, (6, 1, 1), h, steps, u, d, s, with_jac),
            sizes => integrate(m, sizes, h, steps, u, d, s, with_jac),
        }
        x_next.as_mut_slice().copy_from_slice(&s.x);
        if let Some(out) = jac {
            out.copy_from_columns(&s.dx);
        }
    }

    fn c(&self) -> &DMatrix<f64> {
        self.model.c()
    }

    fn cd(&self) -> &DMatrix<f64> {
        self.model.cd()
    }
}
