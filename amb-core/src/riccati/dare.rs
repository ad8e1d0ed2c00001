use nalgebra::DMatrix;

use super::{refine, sda};
use crate::error::{CoreError, Result};
use crate::structure::{check_detectable, check_stabilisable, spectral_radius};
use crate::validate::{self, symmetrise};

/// A solution is rejected when its relative residual exceeds this bound.
pub const RESIDUAL_LIMIT: f64 = 1e-8;

/// The stabilising solution of the control DARE (eq 18).
#[derive(Debug, Clone, PartialEq)]
pub struct DareSolution {
    /// Stabilising solution `P = P' >= 0` (`nx x nx`), the LQ terminal cost of eq (15).
    pub p: DMatrix<f64>,
    /// LQ gain `K = (R + B'PB)^-1 (B'PA + N')` (`nu x nx`); the law is `u = -K x`.
    pub k: DMatrix<f64>,
    /// Relative residual `||P - Ric(P)||_F / ||P||_F` of the returned `P`.
    pub residual: f64,
    /// Spectral radius of the closed loop `A - B K` (< 1).
    pub closed_loop_radius: f64,
    /// Doubling iterations used.
    pub iterations: usize,
}

impl DareSolution {
    /// Closed-loop matrix `A - B K`.
    pub fn closed_loop(&self, a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
        a - b * &self.k
    }
}

/// Solves `P = A'PA - A'PB (R + B'PB)^-1 B'PA + Q` (eq 18).
///
/// `Q` must be symmetric positive semidefinite, `R` symmetric positive
/// definite, `(A, B)` stabilisable and `(Q^1/2, A)` detectable; each
/// violation is a typed [`CoreError`].
///
/// ```
/// use amb_core::riccati::solve_dare;
/// use nalgebra::{dmatrix, DMatrix};
/// // scalar unstable plant x+ = 2x + u, Q = R = 1: P = 2 + sqrt(5)
/// let s = solve_dare(&dmatrix![2.0], &dmatrix![1.0], &dmatrix![1.0], &dmatrix![1.0]).unwrap();
/// assert!((s.p[(0, 0)] - (2.0 + 5f64.sqrt())).abs() < 1e-12);
/// assert!(s.closed_loop_radius < 1.0);
/// ```
pub fn solve_dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DareSolution> {
    let n = DMatrix::zeros(a.nrows(), b.ncols());
    solve_dare_with_cross(a, b, q, r, &n)
}

/// Solves the DARE with a cross weight `N` on `2 x' N u` in the stage cost:
/// `P = A'PA - (A'PB + N)(R + B'PB)^-1 (B'PA + N') + Q`.
///
/// `Q - N R^-1 N'` must be positive semidefinite.
pub fn solve_dare_with_cross(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n_cross: &DMatrix<f64>,
) -> Result<DareSolution> {
    let nx = a.nrows();
    validate::matrix("A", a, nx, nx)?;
    let nu = b.ncols();
    validate::matrix("B", b, nx, nu)?;
    validate::psd("Q", q, nx)?;
    validate::pd("R", r, nu)?;
    validate::matrix("N", n_cross, nx, nu)?;

    let r_chol = r.clone().cholesky().ok_or(CoreError::NotPositiveDefinite {
        what: "R",
        min_eigenvalue: validate::min_eigenvalue(r),
    })?;
    // Remove the cross term: A~ = A - B R^-1 N', Q~ = Q - N R^-1 N'.
    let r_inv_nt = r_chol.solve(&n_cross.transpose());
    let a_t = a - b * &r_inv_nt;
    let q_t = symmetrise(&(q - n_cross * &r_inv_nt));
    if n_cross.iter().any(|v| *v != 0.0) {
        validate::psd("Q - N R^-1 N'", &q_t, nx)?;
    }
    check_stabilisable(a, b)?;
    // PBH on Q^1/2 (not Q): its entries scale like the square roots, so a
    // weight spanning many decades is not mistaken for a zero.
    check_detectable("Q^1/2, A", &validate::psd_sqrt(&q_t), &a_t)?;

    let g = symmetrise(&(b * r_chol.solve(&b.transpose())));
    let (mut p, iterations) = sda::doubling(&a_t, &g, &q_t)?;
    let (mut k, mut residual) = gain_and_residual(a, b, q, r, n_cross, &p)?;
    if residual > 1e-13 && nx <= refine::MAX_REFINE_DIM {
        for _ in 0..3 {
            let Some(p_next) = refine::newton_step(a, b, q, r, n_cross, &p) else {
                break;
            };
            let Ok((k_next, res_next)) = gain_and_residual(a, b, q, r, n_cross, &p_next) else {
                break;
            };
            if res_next >= residual {
                break;
            }
            (p, k, residual) = (p_next, k_next, res_next);
        }
    }
    let closed_loop_radius = spectral_radius(&(a - b * &k))?;
    if residual.is_nan() || residual > RESIDUAL_LIMIT {
        return Err(CoreError::Verification {
            what: "Riccati solution",
            detail: format!("relative residual {residual:e} exceeds {RESIDUAL_LIMIT:e}"),
        });
    }
    if closed_loop_radius.is_nan() || closed_loop_radius >= 1.0 {
        return Err(CoreError::Verification {
            what: "Riccati solution",
            detail: format!("closed-loop spectral radius {closed_loop_radius} is not < 1"),
        });
    }
    Ok(DareSolution {
        p,
        k,
        residual,
        closed_loop_radius,
        iterations,
    })
}

/// The gain `K = (R + B'PB)^-1 (B'PA + N')` of `P` and the relative residual
/// `||P - (A'PA - (A'PB + N) K + Q)||_F / ||P||_F`.
fn gain_and_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n_cross: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, f64)> {
    let btp = b.transpose() * p;
    let s_chol = (r + &btp * b)
        .cholesky()
        .ok_or(CoreError::Singular { what: "R + B'PB" })?;
    let k = s_chol.solve(&(&btp * a + n_cross.transpose()));
    let atp = a.transpose() * p;
    let ric = &atp * a - (&atp * b + n_cross) * &k + q;
    let scale = p.norm().max(f64::MIN_POSITIVE);
    Ok((k, (p - ric).norm() / scale))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn scalar_closed_form() {
        // x+ = a x + b u, P solves b^2 P^2 + (r - a^2 r - q b^2) P - q r = 0
        let (a, b, q, r): (f64, f64, f64, f64) = (1.5, 0.5, 2.0, 3.0);
        let qa = b * b;
        let qb = r - a * a * r - q * b * b;
        let qc = -q * r;
        let expect: f64 = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        let s = solve_dare(&dmatrix![a], &dmatrix![b], &dmatrix![q], &dmatrix![r]).unwrap();
        assert!((s.p[(0, 0)] - expect).abs() <= 1e-12 * expect);
    }

    #[test]
    fn cross_term_matches_the_transformed_problem() {
        let a = dmatrix![1.1, 0.2; 0.0, 0.9];
        let b = dmatrix![0.0; 1.0];
        let q = dmatrix![2.0, 0.0; 0.0, 1.0];
        let r = dmatrix![1.0];
        let n = dmatrix![0.3; 0.1];
        let s = solve_dare_with_cross(&a, &b, &q, &r, &n).unwrap();
        assert!(s.residual < 1e-12);
        // Same P from the equivalent problem without cross term.
        let a_t = &a - &b * n.transpose();
        let q_t = &q - &n * n.transpose();
        let s2 = solve_dare(&a_t, &b, &q_t, &r).unwrap();
        assert!((&s.p - &s2.p).norm() < 1e-10 * s.p.norm());
    }

    #[test]
    fn typed_errors() {
        let a = dmatrix![1.2, 0.0; 0.0, 0.5];
        let q = DMatrix::identity(2, 2);
        let r = dmatrix![1.0];
        assert!(matches!(
            solve_dare(&a, &dmatrix![0.0; 1.0], &q, &r),
            Err(CoreError::NotStabilisable { .. })
        ));
        let q0 = dmatrix![0.0, 0.0; 0.0, 1.0];
        assert!(matches!(
            solve_dare(&a, &dmatrix![1.0; 0.0], &q0, &r),
            Err(CoreError::NotDetectable {
                pair: "Q^1/2, A",
                ..
            })
        ));
        assert!(matches!(
            solve_dare(&a, &dmatrix![1.0; 0.0], &q, &dmatrix![0.0]),
            Err(CoreError::NotPositiveDefinite { what: "R", .. })
        ));
        assert!(matches!(
            solve_dare(&a, &dmatrix![1.0; 0.0], &dmatrix![1.0], &r),
            Err(CoreError::DimensionMismatch { what: "Q", .. })
        ));
    }
}
