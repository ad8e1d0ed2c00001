//! Newton (Hewer) refinement of a stabilising DARE solution.
//!
//! The doubling iteration loses accuracy when `G = B R^-1 B'` and `Q` differ
//! by many orders of magnitude (for example a filter DARE with a disturbance
//! variance of 1 and state variances of 1e-10). From a stabilising estimate
//! `P_k`, one Newton step is the Stein equation
//!
//! ```text
//! K_k = (R + B' P_k B)^-1 (B' P_k A + N'),   A_k = A - B K_k
//! P_{k+1} = A_k' P_{k+1} A_k + Q - N K_k - K_k' N' + K_k' R K_k
//! ```
//!
//! which converges quadratically. The Stein equation is solved through its
//! Kronecker form `(I - A_k' (x) A_k') vec(P) = vec(Q_k)`, so refinement is
//! offered up to [`MAX_REFINE_DIM`] states.

use nalgebra::DMatrix;

use crate::validate::symmetrise;

/// Largest state dimension refined (the Kronecker system has `n^2` unknowns).
pub(super) const MAX_REFINE_DIM: usize = 30;

/// One Newton step from `p`; `None` if `R + B'PB` or the Stein system is singular.
pub(super) fn newton_step(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n_cross: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let btp = b.transpose() * p;
    let k = (r + &btp * b)
        .cholesky()?
        .solve(&(&btp * a + n_cross.transpose()));
    let ak = a - b * &k;
    let nk = n_cross * &k;
    let qk = q - &nk - nk.transpose() + k.transpose() * r * &k;
    // vec(A' X A) = (A' (x) A') vec(X) for column-major vec
    let akt = ak.transpose();
    let mut m = DMatrix::<f64>::identity(n * n, n * n);
    for j in 0..n {
        for i in 0..n {
            let f = akt[(i, j)];
            if f != 0.0 {
                for l in 0..n {
                    for kk in 0..n {
                        m[(i * n + kk, j * n + l)] -= f * akt[(kk, l)];
                    }
                }
            }
        }
    }
    let rhs = DMatrix::from_column_slice(n * n, 1, qk.as_slice());
    let x = m.lu().solve(&rhs)?;
    let p_next = DMatrix::from_column_slice(n, n, x.as_slice());
    Some(symmetrise(&p_next))
}
