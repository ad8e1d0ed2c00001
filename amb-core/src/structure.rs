//! Structural properties of discrete-time pairs: stabilisability of `(A, B)`
//! and detectability of `(C, A)` by the Popov-Belevitch-Hautus (PBH) test.
//!
//! A mode `lambda` of `A` with `|lambda| >= 1` is uncontrollable when
//! `rank [A - lambda I, B] < nx`, and unobservable when
//! `rank [A - lambda I; C] < nx`. Each block is scaled to unit norm before
//! the rank test, so the verdict does not depend on the units of `u` or `y`,
//! and then each state's row (scaling rows keeps the rank), so it does not
//! depend on the states' units either: a force disturbance of a model in
//! metres has entries `Ts^2 / m` beside a bending mode's `omega^2 Ts`, ten
//! orders of magnitude apart.

use nalgebra::{Complex, DMatrix};

use crate::error::{CoreError, Result};

/// Relative singular-value threshold of the PBH rank tests.
pub const PBH_RTOL: f64 = 1e-9;

/// Rows of a PBH matrix below this share of the largest row are round-off
/// and not equilibrated.
const ROW_FLOOR: f64 = 1e-14;

/// Modes with `|lambda| >= 1 - UNIT_CIRCLE_MARGIN` count as not asymptotically stable.
pub const UNIT_CIRCLE_MARGIN: f64 = 1e-9;

/// Spectral radius of a square matrix (largest eigenvalue magnitude).
pub fn spectral_radius(a: &DMatrix<f64>) -> Result<f64> {
    Ok(eigenvalues(a)?.iter().map(|l| l.norm()).fold(0.0, f64::max))
}

/// Eigenvalues of a real square matrix, by faer's real Schur
/// decomposition, which caps its QR iterations (nalgebra 0.35's has no cap
/// and does not return on some real matrices): a matrix it cannot reduce,
/// or one with a non-finite entry, is [`CoreError::NoConvergence`] /
/// [`CoreError::NonFinite`], never a hang.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>> {
    if a.is_empty() {
        return Ok(Vec::new());
    }
    if !a.is_square() {
        return Err(CoreError::DimensionMismatch {
            what: "matrix of an eigenvalue problem",
            expected_rows: a.ncols(),
            expected_cols: a.ncols(),
            rows: a.nrows(),
            cols: a.ncols(),
        });
    }
    crate::validate::finite("matrix of an eigenvalue problem", a)?;
    let m = faer::Mat::<f64>::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)]);
    let values = m.eigenvalues().map_err(|_| CoreError::NoConvergence {
        what: "eigenvalues (real Schur decomposition)",
        iterations: 0,
        change: f64::NAN,
    })?;
    Ok(values
        .into_iter()
        .map(|l| Complex::new(l.re, l.im))
        .collect())
}

fn to_complex(m: &DMatrix<f64>) -> DMatrix<Complex<f64>> {
    m.map(|v| Complex::new(v, 0.0))
}

fn normalised(m: DMatrix<Complex<f64>>) -> DMatrix<Complex<f64>> {
    let n = m.norm();
    if n > 0.0 {
        m.unscale(n)
    } else {
        m
    }
}

/// `true` when `[M1, M2]` (side by side) has rank `< rows`.
fn rank_deficient(m1: DMatrix<Complex<f64>>, m2: DMatrix<Complex<f64>>) -> bool {
    let rows = m1.nrows();
    let m1 = normalised(m1);
    let m2 = normalised(m2);
    let mut both = DMatrix::<Complex<f64>>::zeros(rows, m1.ncols() + m2.ncols());
    both.view_mut((0, 0), m1.shape()).copy_from(&m1);
    both.view_mut((0, m1.ncols()), m2.shape()).copy_from(&m2);
    // equilibrate the rows; a row at round-off level (below ROW_FLOOR of
    // the largest) is left as it is, so a structural zero stays one
    let norms: Vec<f64> = (0..rows).map(|i| both.row(i).norm()).collect();
    let largest = norms.iter().copied().fold(0.0, f64::max);
    for (i, &n) in norms.iter().enumerate() {
        if n > ROW_FLOOR * largest {
            let mut r = both.row_mut(i);
            r.unscale_mut(n);
        }
    }
    let sv = both.singular_values();
    let max = sv.max();
    if sv.len() < rows || max == 0.0 {
        return true;
    }
    let mut sorted: Vec<f64> = sv.iter().copied().collect();
    sorted.sort_by(|x, y| y.total_cmp(x));
    sorted[rows - 1] <= PBH_RTOL * max
}

fn a_minus_lambda(a: &DMatrix<f64>, lambda: Complex<f64>) -> DMatrix<Complex<f64>> {
    let mut m = to_complex(a);
    for i in 0..a.nrows() {
        m[(i, i)] -= lambda;
    }
    m
}

/// The first mode of `A` with `|lambda| >= 1` that `B` cannot move, if any.
pub fn uncontrollable_unstable_mode(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
) -> Result<Option<Complex<f64>>> {
    Ok(eigenvalues(a)?
        .into_iter()
        .filter(|l| l.norm() >= 1.0 - UNIT_CIRCLE_MARGIN)
        .find(|&l| rank_deficient(a_minus_lambda(a, l), to_complex(b))))
}

/// The first mode of `A` with `|lambda| >= 1` that `C` cannot see, if any.
pub fn unobservable_unstable_mode(
    c: &DMatrix<f64>,
    a: &DMatrix<f64>,
) -> Result<Option<Complex<f64>>> {
    let at = a.transpose();
    Ok(eigenvalues(a)?
        .into_iter()
        .filter(|l| l.norm() >= 1.0 - UNIT_CIRCLE_MARGIN)
        .find(|&l| rank_deficient(a_minus_lambda(&at, l.conj()), to_complex(&c.transpose()))))
}

/// `true` when `lambda` is an unobservable mode of `(C, A)`: `rank [A -
/// lambda I; C] < nx` (the PBH test at one point, with the scaling above).
pub fn unobservable_at(c: &DMatrix<f64>, a: &DMatrix<f64>, lambda: Complex<f64>) -> bool {
    rank_deficient(
        a_minus_lambda(&a.transpose(), lambda.conj()),
        to_complex(&c.transpose()),
    )
}

/// `Ok` when `(A, B)` is stabilisable, else [`CoreError::NotStabilisable`]
/// naming the mode.
pub fn check_stabilisable(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<()> {
    match uncontrollable_unstable_mode(a, b)? {
        Some(l) => Err(CoreError::NotStabilisable { re: l.re, im: l.im }),
        None => Ok(()),
    }
}

/// `Ok` when `(C, A)` is detectable, else [`CoreError::NotDetectable`]
/// naming the pair (`pair`) and the mode.
pub fn check_detectable(pair: &'static str, c: &DMatrix<f64>, a: &DMatrix<f64>) -> Result<()> {
    match unobservable_unstable_mode(c, a)? {
        Some(l) => Err(CoreError::NotDetectable {
            pair,
            re: l.re,
            im: l.im,
        }),
        None => Ok(()),
    }
}

/// Numerical rank of a real matrix: singular values above
/// `rtol * max(shape) * sigma_max`. A non-finite entry or a `rtol` that is
/// not finite and >= 0 is an [`CoreError::InvalidParameter`] (the SVD has
/// no iteration cap and would not end on NaN).
pub fn rank(m: &DMatrix<f64>, rtol: f64) -> Result<usize> {
    if !(rtol.is_finite() && rtol >= 0.0) {
        return Err(CoreError::InvalidParameter {
            what: "rank tolerance rtol [-]",
            value: rtol,
            rule: "must be finite and >= 0",
        });
    }
    if let Some(&bad) = m.iter().find(|v| !v.is_finite()) {
        return Err(CoreError::InvalidParameter {
            what: "matrix entry (rank)",
            value: bad,
            rule: "must be finite",
        });
    }
    if m.is_empty() {
        return Ok(0);
    }
    let sv = m.singular_values();
    let max = sv.max();
    let tol = rtol * (m.nrows().max(m.ncols()) as f64) * max;
    Ok(sv.iter().filter(|&&s| s > tol && s > 0.0).count())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn pbh_finds_the_uncontrollable_unstable_mode() {
        let a = dmatrix![1.2, 0.0; 0.0, 0.5];
        assert!(check_stabilisable(&a, &dmatrix![1.0; 0.0]).is_ok());
        // the stable mode uncontrollable: still stabilisable
        assert!(check_stabilisable(&a, &dmatrix![1.0; 0.0]).is_ok());
        let err = check_stabilisable(&a, &dmatrix![0.0; 1.0]).unwrap_err();
        assert!(matches!(err, CoreError::NotStabilisable { re, .. } if (re - 1.2).abs() < 1e-12));
        assert!(check_detectable("C, A", &dmatrix![1.0, 0.0], &a).is_ok());
        assert!(check_detectable("C, A", &dmatrix![0.0, 1.0], &a).is_err());
    }

    #[test]
    fn pbh_does_not_depend_on_input_units() {
        let a = dmatrix![1.0, 1e-3; 0.0, 1.0];
        assert!(check_stabilisable(&a, &dmatrix![0.0; 1e-9]).is_ok());
        assert!(check_stabilisable(&a, &dmatrix![1e-9; 0.0]).is_err());
    }

    /// A chain `x1 <- x2 <- d` (a position, a velocity, a force
    /// disturbance) in badly matched units: the force enters the velocity
    /// with 1e-10, the velocity the position with 1e2. Observable from
    /// `x1` in exact arithmetic, and the test says so, though the
    /// disturbance's row is 1e-12 of the others; cut the link and it is not.
    #[test]
    fn pbh_does_not_depend_on_state_units() {
        let a = dmatrix![1.0, 1e2, 0.0; 0.0, 1.0, 1e-10; 0.0, 0.0, 1.0];
        let c = dmatrix![1.0, 0.0, 0.0];
        assert!(check_detectable("C, A", &c, &a).is_ok());
        let cut = dmatrix![1.0, 1e2, 0.0; 0.0, 1.0, 0.0; 0.0, 0.0, 1.0];
        assert!(check_detectable("C, A", &c, &cut).is_err());
    }

    #[test]
    fn rank_of_simple_matrices() {
        assert_eq!(rank(&dmatrix![1.0, 2.0; 2.0, 4.0], 1e-12).unwrap(), 1);
        assert_eq!(rank(&DMatrix::identity(3, 3), 1e-12).unwrap(), 3);
        assert_eq!(rank(&DMatrix::zeros(2, 2), 1e-12).unwrap(), 0);
        // issue 36: NaN and infinite entries are typed errors, not a hang
        for bad in [f64::NAN, f64::INFINITY] {
            let e = rank(&dmatrix![1.0, bad; 0.0, 1.0], 1e-12).unwrap_err();
            assert!(matches!(e, CoreError::InvalidParameter { .. }), "{e}");
        }
        assert!(rank(&DMatrix::identity(2, 2), f64::NAN).is_err());
    }
}
