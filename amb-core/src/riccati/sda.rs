//! The structure-preserving doubling iteration.

use nalgebra::DMatrix;

use crate::error::{CoreError, Result};
use crate::validate::symmetrise;

/// Largest number of doubling steps. Each step squares the closed-loop
/// contraction, so 60 steps cover spectral radii down to `1 - 1e-17`.
pub(super) const MAX_ITERATIONS: usize = 60;

/// Relative change of `H_k` below which the iteration stops.
const TOLERANCE: f64 = 1e-15;

/// Solves `X = A' X (I + G X)^-1 A + Q` (the DARE with `G = B R^-1 B'`) by
/// the doubling steps
///
/// ```text
/// A_{k+1} = A_k (I + G_k H_k)^-1 A_k
/// G_{k+1} = G_k + A_k (I + G_k H_k)^-1 G_k A_k'
/// H_{k+1} = H_k + A_k' H_k (I + G_k H_k)^-1 A_k
/// ```
///
/// with `A_0 = A`, `G_0 = B R^-1 B'`, `H_0 = Q`; `H_k` converges to the
/// stabilising solution `X`. Returns `(X, iterations)`.
pub(super) fn doubling(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, usize)> {
    let n = a.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let (mut ak, mut gk, mut hk) = (a.clone(), g.clone(), q.clone());
    let mut change = f64::INFINITY;
    for it in 1..=MAX_ITERATIONS {
        let w = &eye + &gk * &hk;
        let lu = w.lu();
        let w_inv_a = lu.solve(&ak).ok_or(CoreError::Singular {
            what: "I + G_k H_k in the doubling iteration",
        })?;
        let w_inv_g = lu.solve(&gk).ok_or(CoreError::Singular {
            what: "I + G_k H_k in the doubling iteration",
        })?;
        let a_next = &ak * &w_inv_a;
        let g_next = symmetrise(&(&gk + &ak * w_inv_g * ak.transpose()));
        let h_next = symmetrise(&(&hk + ak.transpose() * &hk * &w_inv_a));
        if !(h_next.iter().all(|v| v.is_finite()) && a_next.iter().all(|v| v.is_finite())) {
            return Err(CoreError::NoConvergence {
                what: "Riccati doubling iteration",
                iterations: it,
                change,
            });
        }
        let scale = h_next.norm().max(f64::MIN_POSITIVE);
        change = (&h_next - &hk).norm() / scale;
        ak = a_next;
        gk = g_next;
        hk = h_next;
        if change <= TOLERANCE || ak.norm() <= TOLERANCE {
            return Ok((hk, it));
        }
    }
    Err(CoreError::NoConvergence {
        what: "Riccati doubling iteration",
        iterations: MAX_ITERATIONS,
        change,
    })
}
