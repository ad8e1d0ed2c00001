//! Design-time checks shared by every constructor: shapes, finiteness,
//! symmetry and definiteness. Each returns the [`CoreError`] variant that
//! names the matrix and the rule it broke.

use nalgebra::{DMatrix, DVector};

use crate::error::{CoreError, Result};

/// Relative tolerance for symmetry: `|M_ij - M_ji| <= SYMMETRY_RTOL * max(1, max|M|)`.
pub const SYMMETRY_RTOL: f64 = 1e-9;

/// Checks that `m` is `rows x cols`.
pub fn shape(what: &'static str, m: &DMatrix<f64>, rows: usize, cols: usize) -> Result<()> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(CoreError::DimensionMismatch {
            what,
            expected_rows: rows,
            expected_cols: cols,
            rows: m.nrows(),
            cols: m.ncols(),
        });
    }
    Ok(())
}

/// Checks that `v` has length `len`.
pub fn length(what: &'static str, v: &DVector<f64>, len: usize) -> Result<()> {
    if v.len() != len {
        return Err(CoreError::DimensionMismatch {
            what,
            expected_rows: len,
            expected_cols: 1,
            rows: v.len(),
            cols: 1,
        });
    }
    Ok(())
}

/// Checks that every entry of `m` is finite.
pub fn finite(what: &'static str, m: &DMatrix<f64>) -> Result<()> {
    for c in 0..m.ncols() {
        for r in 0..m.nrows() {
            let value = m[(r, c)];
            if !value.is_finite() {
                return Err(CoreError::NonFinite {
                    what,
                    row: r,
                    col: c,
                    value,
                });
            }
        }
    }
    Ok(())
}

/// Checks shape and finiteness together.
pub fn matrix(what: &'static str, m: &DMatrix<f64>, rows: usize, cols: usize) -> Result<()> {
    shape(what, m, rows, cols)?;
    finite(what, m)
}

/// Checks that a scalar is finite and strictly positive.
pub fn positive(what: &'static str, value: f64) -> Result<()> {
    if !(value.is_finite() && value > 0.0) {
        return Err(CoreError::InvalidParameter {
            what,
            value,
            rule: "must be finite and > 0",
        });
    }
    Ok(())
}

/// Checks that a scalar parameter is finite.
pub fn finite_value(what: &'static str, value: f64) -> Result<()> {
    if !value.is_finite() {
        return Err(CoreError::InvalidParameter {
            what,
            value,
            rule: "must be finite",
        });
    }
    Ok(())
}

/// Checks that a scalar parameter is finite and `>= 0`.
pub fn non_negative(what: &'static str, value: f64) -> Result<()> {
    if !(value.is_finite() && value >= 0.0) {
        return Err(CoreError::InvalidParameter {
            what,
            value,
            rule: "must be finite and >= 0",
        });
    }
    Ok(())
}

/// Checks that a square finite matrix is symmetric to [`SYMMETRY_RTOL`].
pub fn symmetric(what: &'static str, m: &DMatrix<f64>) -> Result<()> {
    let scale = m.amax().max(1.0);
    let mut worst = (0, 0, 0.0_f64);
    for c in 0..m.ncols() {
        for r in (c + 1)..m.nrows() {
            let d = (m[(r, c)] - m[(c, r)]).abs();
            if d > worst.2 {
                worst = (r, c, d);
            }
        }
    }
    if worst.2 > SYMMETRY_RTOL * scale {
        return Err(CoreError::NotSymmetric {
            what,
            row: worst.0,
            col: worst.1,
            asymmetry: worst.2,
        });
    }
    Ok(())
}

/// Smallest eigenvalue of the symmetric part of `m`.
pub fn min_eigenvalue(m: &DMatrix<f64>) -> f64 {
    if m.is_empty() {
        return f64::INFINITY;
    }
    let sym = (m + m.transpose()) * 0.5;
    sym.symmetric_eigenvalues().min()
}

/// Checks that `m` is `n x n`, finite, symmetric and positive semidefinite
/// (smallest eigenvalue >= -1e-12 * max(1, max|m|)).
pub fn psd(what: &'static str, m: &DMatrix<f64>, n: usize) -> Result<()> {
    matrix(what, m, n, n)?;
    symmetric(what, m)?;
    let min = min_eigenvalue(m);
    if min < -1e-12 * m.amax().max(1.0) {
        return Err(CoreError::NotPositiveSemidefinite {
            what,
            min_eigenvalue: min,
        });
    }
    Ok(())
}

/// Checks that `m` is `n x n`, finite, symmetric and positive definite
/// (smallest eigenvalue > 1e-14 * max(1, max|m|)).
pub fn pd(what: &'static str, m: &DMatrix<f64>, n: usize) -> Result<()> {
    matrix(what, m, n, n)?;
    symmetric(what, m)?;
    let min = min_eigenvalue(m);
    if min <= 1e-14 * m.amax() || min <= 0.0 {
        return Err(CoreError::NotPositiveDefinite {
            what,
            min_eigenvalue: min,
        });
    }
    Ok(())
}

/// Symmetric square root `U sqrt(max(L, 0)) U'` of a symmetric PSD matrix
/// `m = U L U'` (negative rounding-level eigenvalues clamped to zero).
pub fn psd_sqrt(m: &DMatrix<f64>) -> DMatrix<f64> {
    let eig = symmetrise(m).symmetric_eigen();
    let sqrt_l = eig.eigenvalues.map(|l| l.max(0.0).sqrt());
    &eig.eigenvectors * DMatrix::from_diagonal(&sqrt_l) * eig.eigenvectors.transpose()
}

/// `(m + m') / 2`.
pub fn symmetrise(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_the_bad_entry() {
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, f64::NAN, 4.0]);
        match finite("A", &m) {
            Err(CoreError::NonFinite { what, row, col, .. }) => {
                assert_eq!((what, row, col), ("A", 1, 0));
            }
            other => panic!("unexpected {other:?}"),
        }
    }

    #[test]
    fn rejects_indefinite_and_asymmetric() {
        let indefinite = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        assert!(matches!(
            psd("Q", &indefinite, 2),
            Err(CoreError::NotPositiveSemidefinite { what: "Q", .. })
        ));
        let asym = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0]);
        assert!(matches!(
            psd("Q", &asym, 2),
            Err(CoreError::NotSymmetric {
                what: "Q",
                row: 1,
                col: 0,
                ..
            })
        ));
        let singular = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        assert!(psd("Q", &singular, 2).is_ok());
        assert!(matches!(
            pd("R", &singular, 2),
            Err(CoreError::NotPositiveDefinite { what: "R", .. })
        ));
        assert!(matches!(
            pd("R", &DMatrix::identity(2, 2), 3),
            Err(CoreError::DimensionMismatch { what: "R", .. })
        ));
    }
}
