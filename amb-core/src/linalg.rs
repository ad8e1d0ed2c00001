//! Small allocation-free dense kernels for run-time code.
//!
//! nalgebra's factorisations take their matrix by value, which costs an
//! allocation per call when the input must be kept; these work in caller
//! buffers instead. Sizes are the small ones of a control period
//! (`ny`, `N nu`), where a straightforward loop is the fast choice.

use nalgebra::{DMatrix, DVector};

/// Overwrites the lower triangle of the symmetric matrix `m` with its
/// Cholesky factor `L` (`m = L L'`); the strict upper triangle is not read
/// and is left as it was.
///
/// Returns `Err(index)` with the first pivot that is not positive (or not
/// finite); `m` is then partly overwritten.
pub fn cholesky_in_place(m: &mut DMatrix<f64>) -> Result<(), usize> {
    let n = m.nrows();
    debug_assert_eq!(n, m.ncols());
    for j in 0..n {
        let mut d = m[(j, j)];
        for k in 0..j {
            d -= m[(j, k)] * m[(j, k)];
        }
        if !(d.is_finite() && d > 0.0) {
            return Err(j);
        }
        let d = d.sqrt();
        m[(j, j)] = d;
        for i in (j + 1)..n {
            let mut s = m[(i, j)];
            for k in 0..j {
                s -= m[(i, k)] * m[(j, k)];
            }
            m[(i, j)] = s / d;
        }
    }
    Ok(())
}

/// Solves `L L' x = b` in place (`b` becomes `x`) with the factor from
/// [`cholesky_in_place`].
pub fn cholesky_solve_in_place(l: &DMatrix<f64>, b: &mut DVector<f64>) {
    let n = l.nrows();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n {
            s -= l[(k, i)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}

/// Solves `L L' X = B` in place for every column of `b`.
pub fn cholesky_solve_columns_in_place(l: &DMatrix<f64>, b: &mut DMatrix<f64>) {
    let n = l.nrows();
    for c in 0..b.ncols() {
        for i in 0..n {
            let mut s = b[(i, c)];
            for k in 0..i {
                s -= l[(i, k)] * b[(k, c)];
            }
            b[(i, c)] = s / l[(i, i)];
        }
        for i in (0..n).rev() {
            let mut s = b[(i, c)];
            for k in (i + 1)..n {
                s -= l[(k, i)] * b[(k, c)];
            }
            b[(i, c)] = s / l[(i, i)];
        }
    }
}

/// `out += alpha * m * x` over raw column-major slices: for the small
/// matrices of a control period this is several times faster than a general
/// `gemv`, and allocation-free.
///
/// # Panics
/// On inconsistent shapes (a programming error).
#[inline]
#[track_caller]
pub fn mat_vec_acc(out: &mut DVector<f64>, alpha: f64, m: &DMatrix<f64>, x: &DVector<f64>) {
    let (rows, cols) = m.shape();
    assert!(
        out.len() == rows && x.len() == cols,
        "mat_vec_acc: shape mismatch"
    );
    let o = out.as_mut_slice();
    let data = m.as_slice();
    for (j, &xj) in x.iter().enumerate() {
        let f = alpha * xj;
        let col = &data[j * rows..(j + 1) * rows];
        for (oi, &mij) in o.iter_mut().zip(col) {
            *oi += mij * f;
        }
    }
}

/// `out = m * x` (see [`mat_vec_acc`]).
#[inline]
#[track_caller]
pub fn mat_vec(out: &mut DVector<f64>, m: &DMatrix<f64>, x: &DVector<f64>) {
    out.fill(0.0);
    mat_vec_acc(out, 1.0, m, x);
}

/// `out = a b` over column-major slices: `a` is `rows x inner`
/// (`rows = a.len() / inner`), `b` is `inner x cols` (`cols = b.len() /
/// inner`), `out` is `rows x cols`. The products of a control period at
/// sizes 1 to 24 in plain loops (no allocation, several times faster
/// than a general `gemm` there).
///
/// # Panics
/// On inconsistent lengths (a programming error).
#[inline]
#[track_caller]
pub fn mul_nn(out: &mut [f64], a: &[f64], b: &[f64], inner: usize) {
    let rows = a.len() / inner.max(1);
    let cols = b.len() / inner.max(1);
    assert!(
        a.len() == rows * inner && b.len() == inner * cols && out.len() == rows * cols,
        "mul_nn: shape mismatch"
    );
    out.fill(0.0);
    for c in 0..cols {
        let o = &mut out[c * rows..(c + 1) * rows];
        for k in 0..inner {
            let bkc = b[c * inner + k];
            let col = &a[k * rows..(k + 1) * rows];
            for (oi, &aik) in o.iter_mut().zip(col) {
                *oi += aik * bkc;
            }
        }
    }
}

/// `out += alpha a' b` over column-major slices: `a` is `inner x rows`,
/// `b` is `inner x cols`, `out` is `rows x cols` (see [`mul_nn`]).
///
/// # Panics
/// On inconsistent lengths (a programming error).
#[inline]
#[track_caller]
pub fn mul_tn_acc(out: &mut [f64], alpha: f64, a: &[f64], b: &[f64], inner: usize) {
    let rows = a.len() / inner.max(1);
    let cols = b.len() / inner.max(1);
    assert!(
        a.len() == rows * inner && b.len() == inner * cols && out.len() == rows * cols,
        "mul_tn_acc: shape mismatch"
    );
    for c in 0..cols {
        let bc = &b[c * inner..(c + 1) * inner];
        for r in 0..rows {
            let ar = &a[r * inner..(r + 1) * inner];
            let dot: f64 = ar.iter().zip(bc).map(|(x, y)| x * y).sum();
            out[c * rows + r] += alpha * dot;
        }
    }
}

/// Solves the square system `m x = b` in place by Gaussian elimination
/// with partial pivoting: `m` is overwritten by its factors, `b` becomes
/// `x`. Returns `false` (both partly overwritten) when a pivot is zero or
/// not finite, relative to the largest entry of `m`, below `1e-14`.
pub fn lu_solve_in_place(m: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
    let n = m.nrows();
    debug_assert!(m.ncols() == n && b.len() == n);
    let scale = m.amax();
    if !(scale.is_finite() && scale > 0.0) {
        return false;
    }
    for k in 0..n {
        let (mut p, mut best) = (k, m[(k, k)].abs());
        for i in (k + 1)..n {
            if m[(i, k)].abs() > best {
                (p, best) = (i, m[(i, k)].abs());
            }
        }
        if !(best.is_finite() && best > 1e-14 * scale) {
            return false;
        }
        if p != k {
            m.swap_rows(p, k);
            b.swap_rows(p, k);
        }
        for i in (k + 1)..n {
            let f = m[(i, k)] / m[(k, k)];
            for j in (k + 1)..n {
                m[(i, j)] -= f * m[(k, j)];
            }
            b[i] -= f * b[k];
        }
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for j in (i + 1)..n {
            s -= m[(i, j)] * b[j];
        }
        b[i] = s / m[(i, i)];
    }
    b.iter().all(|v| v.is_finite())
}

/// `true` when every entry is finite.
pub fn all_finite(v: &DVector<f64>) -> bool {
    v.iter().all(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn lu_solve_matches_nalgebra() {
        let a = dmatrix![0.0, 2.0, 1.0; 3.0, -1.0, 0.5; 1.0, 1.0, 4.0];
        let b = nalgebra::dvector![1.0, -2.0, 0.5];
        let x = a.clone().lu().solve(&b).unwrap();
        let (mut m, mut y) = (a.clone(), b.clone());
        assert!(lu_solve_in_place(&mut m, &mut y));
        assert!((y - x).norm() < 1e-14);
        let mut singular = dmatrix![1.0, 2.0; 2.0, 4.0];
        let mut r = nalgebra::dvector![1.0, 1.0];
        assert!(!lu_solve_in_place(&mut singular, &mut r));
    }

    #[test]
    fn factor_and_solve_match_nalgebra() {
        let a = dmatrix![4.0, 2.0, 0.4; 2.0, 5.0, 1.0; 0.4, 1.0, 3.0];
        let mut l = a.clone();
        cholesky_in_place(&mut l).unwrap();
        let reference = a.clone().cholesky().unwrap();
        let lr = reference.l();
        for i in 0..3 {
            for j in 0..=i {
                assert!((l[(i, j)] - lr[(i, j)]).abs() < 1e-14);
            }
        }
        let mut b = nalgebra::dvector![1.0, -2.0, 0.5];
        let x = reference.solve(&b);
        cholesky_solve_in_place(&l, &mut b);
        assert!((b - &x).norm() < 1e-14);
        let mut bm = dmatrix![1.0, 0.0; -2.0, 1.0; 0.5, 0.0];
        let xm = reference.solve(&bm);
        cholesky_solve_columns_in_place(&l, &mut bm);
        assert!((bm - xm).norm() < 1e-14);
    }

    #[test]
    fn mat_vec_matches_nalgebra() {
        let m = dmatrix![1.0, 2.0, 3.0; 4.0, 5.0, 6.0];
        let x = nalgebra::dvector![1.0, -1.0, 0.5];
        let mut out = nalgebra::dvector![1.0, 1.0];
        mat_vec_acc(&mut out, 2.0, &m, &x);
        assert_eq!(out, nalgebra::dvector![1.0, 1.0] + (&m * &x) * 2.0);
        mat_vec(&mut out, &m, &x);
        assert_eq!(out, &m * &x);
    }

    #[test]
    fn reports_the_failing_pivot() {
        let mut m = dmatrix![1.0, 2.0; 2.0, 1.0];
        assert_eq!(cholesky_in_place(&mut m), Err(1));
        let mut m = dmatrix![f64::NAN];
        assert_eq!(cholesky_in_place(&mut m), Err(0));
    }
}
