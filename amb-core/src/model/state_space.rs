use nalgebra::DMatrix;

use crate::dims::Dims;
use crate::error::Result;
use crate::validate;

/// The matrices `(A, B, B_d, C, C_d)` of
///
/// ```text
/// x' = A x + B u + B_d d,      y = C x + C_d d
/// ```
///
/// (`x'` is `dx/dt` or `x(k+1)`, see [`ContinuousLti`](super::ContinuousLti)
/// and [`DiscreteLti`](super::DiscreteLti)). Shapes and finiteness are checked
/// at construction, so every `StateSpace` in existence is consistent.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    bd: DMatrix<f64>,
    c: DMatrix<f64>,
    cd: DMatrix<f64>,
}

impl StateSpace {
    /// Validates and stores the matrices. Dimensions are read from `A`
    /// (`nx`), `B` (`nu` columns), `C` (`ny` rows) and `B_d` (`nd` columns);
    /// `C_d` must then be `ny x nd`. `nd = 0` (no disturbance model) is allowed.
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        bd: DMatrix<f64>,
        c: DMatrix<f64>,
        cd: DMatrix<f64>,
    ) -> Result<Self> {
        let nx = a.nrows();
        validate::matrix("A", &a, nx, nx)?;
        let nu = b.ncols();
        validate::matrix("B", &b, nx, nu)?;
        let nd = bd.ncols();
        validate::matrix("B_d", &bd, nx, nd)?;
        let ny = c.nrows();
        validate::matrix("C", &c, ny, nx)?;
        validate::matrix("C_d", &cd, ny, nd)?;
        Ok(Self { a, b, bd, c, cd })
    }

    /// A model without disturbance inputs (`nd = 0`).
    pub fn without_disturbance(a: DMatrix<f64>, b: DMatrix<f64>, c: DMatrix<f64>) -> Result<Self> {
        let (nx, ny) = (a.nrows(), c.nrows());
        Self::new(a, b, DMatrix::zeros(nx, 0), c, DMatrix::zeros(ny, 0))
    }

    /// State matrix `A` (`nx x nx`).
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// Input matrix `B` (`nx x nu`).
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }
    /// Disturbance input matrix `B_d` (`nx x nd`).
    pub fn bd(&self) -> &DMatrix<f64> {
        &self.bd
    }
    /// Output matrix `C` (`ny x nx`).
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }
    /// Disturbance output matrix `C_d` (`ny x nd`).
    pub fn cd(&self) -> &DMatrix<f64> {
        &self.cd
    }
    /// The model's dimensions.
    pub fn dims(&self) -> Dims {
        Dims {
            nx: self.a.nrows(),
            nu: self.b.ncols(),
            ny: self.c.nrows(),
            nd: self.bd.ncols(),
        }
    }

    /// The same plant with another disturbance model `(B_d, C_d)`, for
    /// example `B_d = 0, C_d = I` for the output-disturbance model.
    pub fn with_disturbance(&self, bd: DMatrix<f64>, cd: DMatrix<f64>) -> Result<Self> {
        Self::new(self.a.clone(), self.b.clone(), bd, self.c.clone(), cd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::CoreError;

    #[test]
    fn rejects_wrong_shapes_naming_the_matrix() {
        let a = DMatrix::zeros(2, 2);
        let b = DMatrix::zeros(2, 1);
        let err = StateSpace::new(
            a.clone(),
            b.clone(),
            DMatrix::zeros(3, 1),
            DMatrix::zeros(1, 2),
            DMatrix::zeros(1, 1),
        )
        .unwrap_err();
        assert_eq!(
            err,
            CoreError::DimensionMismatch {
                what: "B_d",
                expected_rows: 2,
                expected_cols: 1,
                rows: 3,
                cols: 1
            }
        );
        let err = StateSpace::new(
            a,
            b,
            DMatrix::zeros(2, 1),
            DMatrix::zeros(1, 2),
            DMatrix::zeros(2, 1),
        )
        .unwrap_err();
        assert!(matches!(
            err,
            CoreError::DimensionMismatch { what: "C_d", .. }
        ));
        let err = StateSpace::without_disturbance(
            DMatrix::zeros(2, 3),
            DMatrix::zeros(2, 1),
            DMatrix::zeros(1, 2),
        )
        .unwrap_err();
        assert!(matches!(
            err,
            CoreError::DimensionMismatch { what: "A", .. }
        ));
    }

    #[test]
    fn rejects_non_finite_entries() {
        let mut b = DMatrix::zeros(2, 1);
        b[(1, 0)] = f64::INFINITY;
        let err = StateSpace::without_disturbance(DMatrix::zeros(2, 2), b, DMatrix::zeros(1, 2))
            .unwrap_err();
        assert!(matches!(
            err,
            CoreError::NonFinite {
                what: "B",
                row: 1,
                col: 0,
                ..
            }
        ));
    }
}
