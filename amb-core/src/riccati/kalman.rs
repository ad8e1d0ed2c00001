use nalgebra::DMatrix;

use super::dare::solve_dare_with_cross;
use crate::error::{CoreError, Result};
use crate::validate;

/// Steady-state Kalman gains of `x(k+1) = A x + w`, `y = C x + v`,
/// `E[w w'] = W`, `E[v v'] = V`, `E[w v'] = N`.
#[derive(Debug, Clone, PartialEq)]
pub struct KalmanGains {
    /// Steady-state prior covariance `S = cov(x(k) - x_hat(k|k-1))`, the
    /// stabilising solution of `S = A S A' - (A S C' + N)(C S C' + V)^-1 (C S A' + N') + W`.
    pub s: DMatrix<f64>,
    /// Predictor gain `L = (A S C' + N)(C S C' + V)^-1` (`n x ny`), for
    /// `x_hat(k+1|k) = A x_hat(k|k-1) + B u(k) + L (y(k) - C x_hat(k|k-1))`
    /// (eq 13 with the stable innovation sign).
    pub l_predictor: DMatrix<f64>,
    /// Filter (measurement-update) gain `M = S C' (C S C' + V)^-1` (`n x ny`),
    /// for `x_hat(k|k) = x_hat(k|k-1) + M (y(k) - C x_hat(k|k-1))`.
    pub m_filter: DMatrix<f64>,
    /// Innovation covariance `C S C' + V` (`ny x ny`).
    pub innovation_covariance: DMatrix<f64>,
    /// Spectral radius of the predictor error dynamics `A - L C` (< 1).
    pub error_radius: f64,
}

/// Solves the filter Riccati equation by duality with the control one
/// (`A -> A'`, `B -> C'`, `Q -> W`, `R -> V`, `N -> N`).
///
/// `W` must be symmetric PSD, `V` symmetric positive definite, `N` is
/// `n x ny` (pass zeros for uncorrelated noise); `(C, A)` must be detectable
/// and `(A, W^1/2)` stabilisable.
pub fn kalman_gains(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    w: &DMatrix<f64>,
    v: &DMatrix<f64>,
    n_cross: &DMatrix<f64>,
) -> Result<KalmanGains> {
    let n = a.nrows();
    validate::matrix("A", a, n, n)?;
    let ny = c.nrows();
    validate::matrix("C", c, ny, n)?;
    validate::psd("W", w, n)?;
    validate::pd("V", v, ny)?;
    validate::matrix("N", n_cross, n, ny)?;
    let dual = solve_dare_with_cross(&a.transpose(), &c.transpose(), w, v, n_cross).map_err(
        |e| match e {
            // Translate the dual problem's vocabulary back to the filter's.
            CoreError::NotStabilisable { re, im } => CoreError::NotDetectable {
                pair: "C, A",
                re,
                im,
            },
            CoreError::NotDetectable { re, im, .. } => CoreError::NotStabilisable { re, im },
            other => other,
        },
    )?;
    let s = dual.p;
    let innovation_covariance = validate::symmetrise(&(c * &s * c.transpose() + v));
    let chol = innovation_covariance
        .clone()
        .cholesky()
        .ok_or(CoreError::Singular {
            what: "innovation covariance C S C' + V",
        })?;
    // L' = (CSC' + V)^-1 (C S A' + N'), M' = (CSC' + V)^-1 C S
    let l_predictor = chol
        .solve(&(c * &s * a.transpose() + n_cross.transpose()))
        .transpose();
    let m_filter = chol.solve(&(c * &s)).transpose();
    let error_radius = dual.closed_loop_radius;
    Ok(KalmanGains {
        s,
        l_predictor,
        m_filter,
        innovation_covariance,
        error_radius,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn scalar_random_walk_closed_form() {
        // x+ = x + w, y = x + v: S = (W + sqrt(W^2 + 4 W V)) / 2
        let (w, v): (f64, f64) = (0.5, 2.0);
        let g = kalman_gains(
            &dmatrix![1.0],
            &dmatrix![1.0],
            &dmatrix![w],
            &dmatrix![v],
            &dmatrix![0.0],
        )
        .unwrap();
        let s = (w + (w * w + 4.0 * w * v).sqrt()) / 2.0;
        assert!((g.s[(0, 0)] - s).abs() < 1e-12);
        assert!((g.m_filter[(0, 0)] - s / (s + v)).abs() < 1e-12);
        assert!((g.l_predictor[(0, 0)] - s / (s + v)).abs() < 1e-12);
    }

    #[test]
    fn undetectable_pair_is_named() {
        let a = dmatrix![1.2, 0.0; 0.0, 0.5];
        let err = kalman_gains(
            &a,
            &dmatrix![0.0, 1.0],
            &DMatrix::identity(2, 2),
            &dmatrix![1.0],
            &DMatrix::zeros(2, 1),
        )
        .unwrap_err();
        assert!(matches!(err, CoreError::NotDetectable { pair: "C, A", .. }));
    }
}
