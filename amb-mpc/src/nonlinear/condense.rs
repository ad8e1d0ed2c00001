//! Condensing the real-time iteration's Gauss-Newton problem into the QP
//! over the input sequence, by adjoint sweeps over the stage Jacobians
//! (the sensitivity matrix `G` is never formed).

use amb_core::nonlinear::Jacobians;
use nalgebra::DVector;

/// `out = a x` for a column-major `n x n` `a`.
#[inline(always)]
fn mat_vec(out: &mut [f64], a: &[f64], x: &[f64], n: usize) {
    // exact lengths first: the bounds checks below then fold away
    let (a, x) = (&a[..n * n], &x[..n]);
    for (i, o) in out[..n].iter_mut().enumerate() {
        let mut v = 0.0;
        for l in 0..n {
            v += a[l * n + i] * x[l];
        }
        *o = v;
    }
}

/// `out = a' x` for a column-major `n x n` `a`.
#[inline(always)]
fn mat_t_vec(out: &mut [f64], a: &[f64], x: &[f64], n: usize) {
    let (a, x) = (&a[..n * n], &x[..n]);
    for (i, o) in out[..n].iter_mut().enumerate() {
        let col = &a[i * n..(i + 1) * n];
        let mut v = 0.0;
        for l in 0..n {
            v += col[l] * x[l];
        }
        *o = v;
    }
}

/// `b[:, r]' x` for a column-major `n x nu` `b`.
#[inline(always)]
fn col_dot(b: &[f64], r: usize, x: &[f64], n: usize) -> f64 {
    let (col, x) = (&b[r * n..(r + 1) * n], &x[..n]);
    let mut v = 0.0;
    for l in 0..n {
        v += col[l] * x[l];
    }
    v
}

/// The stage data of one condensing: the Jacobians `A_k`, `B_k` of
/// `x_{k+1} = F(x_k, u_k)` along the trajectory `x_0 .. x_N`, the stage
/// weight `Q` (on `x_1 .. x_{N-1}`) and the terminal one `P` (on `x_N`),
/// column-major `nx x nx`, and the state target.
pub(super) struct Stages<'a> {
    pub jac: &'a [Jacobians],
    pub xs: &'a [DVector<f64>],
    pub q: &'a [f64],
    pub p: &'a [f64],
    pub x_t: &'a [f64],
}

/// The buffers of [`Condenser::run`], made once.
#[derive(Debug, Clone)]
pub(super) struct Condenser {
    sens: Vec<f64>,
    weighted: Vec<f64>,
    adjoint: Vec<f64>,
    scratch: Vec<f64>,
}

impl Condenser {
    /// Buffers for `nx` states over a horizon of `n`.
    pub(super) fn new(nx: usize, n: usize) -> Self {
        Self {
            sens: vec![0.0; nx],
            weighted: vec![0.0; (n + 1) * nx],
            adjoint: vec![0.0; nx],
            scratch: vec![0.0; nx],
        }
    }

    /// Writes `H = G' Q_bar G` (`N nu x N nu`, column-major, both
    /// triangles; `R_bar` not added) into `h` and `G' Q_bar (x_bar - x_T)`
    /// into `grad`, for `nx` states and `nu` inputs. Column `j` of `H`:
    /// `s_m = G_{m,j}` forward from `s_{j+1} = B_j`, `s_{m+1} = A_m s_m`;
    /// the adjoint `l_N = P s_N`, `l_m = Q s_m + A_m' l_{m+1}` backward;
    /// `H_ij = B_i' l_{i+1}` for `i >= j`. The gradient is one adjoint
    /// sweep of the deviations. Specialised for the common sizes (the
    /// loops unrolled), allocation-free.
    pub(super) fn run(&mut self, st: &Stages<'_>, nu: usize, h: &mut [f64], grad: &mut [f64]) {
        match (st.x_t.len(), nu) {
            (2, 1) => self.kernel(st, (2, 1), h, grad),
            (3, 1) => self.kernel(st, (3, 1), h, grad),
            (4, 1) => self.kernel(st, (4, 1), h, grad),
            sizes => self.kernel(st, sizes, h, grad),
        }
    }

    #[inline(always)]
    fn kernel(
        &mut self,
        st: &Stages<'_>,
        (nx, nu): (usize, usize),
        h: &mut [f64],
        grad: &mut [f64],
    ) {
        let n = st.jac.len();
        let nz = n * nu;
        let weight = |m: usize| if m == n { st.p } else { st.q };
        let sens = &mut self.sens[..nx];
        let adjoint = &mut self.adjoint[..nx];
        let scratch = &mut self.scratch[..nx];
        for j in 0..n {
            for c in 0..nu {
                let col = j * nu + c;
                sens.copy_from_slice(&st.jac[j].b.as_slice()[c * nx..(c + 1) * nx]);
                for m in (j + 1)..=n {
                    if m > j + 1 {
                        mat_vec(scratch, st.jac[m - 1].a.as_slice(), sens, nx);
                        sens.copy_from_slice(scratch);
                    }
                    mat_vec(&mut self.weighted[m * nx..], weight(m), sens, nx);
                }
                adjoint.fill(0.0);
                for m in ((j + 1)..=n).rev() {
                    if m < n {
                        mat_t_vec(scratch, st.jac[m].a.as_slice(), adjoint, nx);
                        adjoint.copy_from_slice(scratch);
                    }
                    let w = &self.weighted[m * nx..(m + 1) * nx];
                    for l in 0..nx {
                        adjoint[l] += w[l];
                    }
                    let i = m - 1;
                    let bi = st.jac[i].b.as_slice();
                    for r in 0..nu {
                        h[col * nz + i * nu + r] = col_dot(bi, r, adjoint, nx);
                    }
                }
            }
        }
        for col in 0..nz {
            for row in 0..col {
                h[col * nz + row] = h[row * nz + col];
            }
        }
        // mu_N = P (x_N - x_T), mu_m = Q (x_m - x_T) + A_m' mu_{m+1},
        // g_i = B_i' mu_{i+1}
        adjoint.fill(0.0);
        for m in (1..=n).rev() {
            if m < n {
                mat_t_vec(scratch, st.jac[m].a.as_slice(), adjoint, nx);
                adjoint.copy_from_slice(scratch);
            }
            let x = st.xs[m].as_slice();
            for l in 0..nx {
                sens[l] = x[l] - st.x_t[l];
            }
            mat_vec(scratch, weight(m), sens, nx);
            for l in 0..nx {
                adjoint[l] += scratch[l];
            }
            let i = m - 1;
            let bi = st.jac[i].b.as_slice();
            for r in 0..nu {
                grad[i * nu + r] = col_dot(bi, r, adjoint, nx);
            }
        }
    }
}
