//! The fused run-time kernel of the steady-state estimator.
//!
//! Every form of the steady-state update is linear in
//! `w = [z; u; y; e_prev]` (`z = [x_hat; d_hat]`, `e_prev` the previous
//! innovation), so one period is a single product `o = Psi w` with
//! `o = [z_next; e_next]`. Two matrices are built at design time: one for a
//! period that uses the measurement, one for a period that does not; for the
//! 1-DOF rig each is at most a 4 x 6 product.

use nalgebra::DMatrix;

/// A dense column-major matrix for the run-time product, with its all-zero
/// trailing columns dropped.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Fused {
    rows: usize,
    /// Columns actually used (trailing zero columns are skipped).
    cols: usize,
    data: Vec<f64>,
}

impl Fused {
    pub fn from_matrix(m: &DMatrix<f64>) -> Self {
        let rows = m.nrows();
        let mut cols = m.ncols();
        while cols > 0 && m.column(cols - 1).iter().all(|v| *v == 0.0) {
            cols -= 1;
        }
        let data = m.columns(0, cols).iter().copied().collect();
        Self { rows, cols, data }
    }

    /// `out = self * w` as a sum of scaled columns (independent rows give
    /// the processor parallel work); returns `true` when every output is
    /// finite.
    #[inline]
    pub fn apply(&self, w: &[f64], out: &mut [f64]) -> bool {
        debug_assert!(w.len() >= self.cols && out.len() == self.rows);
        // Small heights get a fixed-size accumulator the compiler keeps in
        // registers (the 1-DOF rig has 4 rows).
        match self.rows {
            1 => return self.apply_fixed::<1>(w, out),
            2 => return self.apply_fixed::<2>(w, out),
            3 => return self.apply_fixed::<3>(w, out),
            4 => return self.apply_fixed::<4>(w, out),
            5 => return self.apply_fixed::<5>(w, out),
            6 => return self.apply_fixed::<6>(w, out),
            7 => return self.apply_fixed::<7>(w, out),
            8 => return self.apply_fixed::<8>(w, out),
            _ => {}
        }
        out.fill(0.0);
        for (col, &wj) in self.data.chunks_exact(self.rows).zip(&w[..self.cols]) {
            for (o, &m) in out.iter_mut().zip(col) {
                *o += m * wj;
            }
        }
        out.iter().all(|v| v.is_finite())
    }

    #[inline]
    fn apply_fixed<const R: usize>(&self, w: &[f64], out: &mut [f64]) -> bool {
        let mut acc = [0.0f64; R];
        for (col, &wj) in self.data.chunks_exact(R).zip(&w[..self.cols]) {
            for (a, &m) in acc.iter_mut().zip(col) {
                *a += m * wj;
            }
        }
        out.copy_from_slice(&acc);
        acc.iter().all(|v| v.is_finite())
    }
}

/// Block layout of `w` and `o`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Layout {
    pub n: usize,
    pub nu: usize,
    pub ny: usize,
}

impl Layout {
    pub fn width(&self) -> usize {
        self.n + self.nu + 2 * self.ny
    }
    pub fn height(&self) -> usize {
        self.n + self.ny
    }
    pub fn u(&self) -> core::ops::Range<usize> {
        self.n..self.n + self.nu
    }
    pub fn y(&self) -> core::ops::Range<usize> {
        self.n + self.nu..self.n + self.nu + self.ny
    }
    pub fn e(&self) -> core::ops::Range<usize> {
        self.n + self.nu + self.ny..self.width()
    }
}

/// Places blocks `[Z | U | Y | E]` side by side into an `rows x width` matrix.
pub(crate) fn blocks(
    l: Layout,
    rows: usize,
    z: &DMatrix<f64>,
    u: &DMatrix<f64>,
    y: &DMatrix<f64>,
    e: &DMatrix<f64>,
) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(rows, l.width());
    m.view_mut((0, 0), (rows, l.n)).copy_from(z);
    m.view_mut((0, l.n), (rows, l.nu)).copy_from(u);
    m.view_mut((0, l.n + l.nu), (rows, l.ny)).copy_from(y);
    m.view_mut((0, l.n + l.nu + l.ny), (rows, l.ny))
        .copy_from(e);
    m
}

/// Stacks `top` over `bottom`.
pub(crate) fn stack(top: &DMatrix<f64>, bottom: &DMatrix<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(top.nrows() + bottom.nrows(), top.ncols());
    m.view_mut((0, 0), top.shape()).copy_from(top);
    m.view_mut((top.nrows(), 0), bottom.shape())
        .copy_from(bottom);
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn fused_product_matches_nalgebra() {
        let m = dmatrix![1.0, 2.0, 3.0, 0.0; 4.0, 5.0, 6.0, 0.0];
        let r = Fused::from_matrix(&m);
        assert_eq!(r.cols, 3);
        let mut out = [0.0; 2];
        assert!(r.apply(&[1.0, -1.0, 0.5, 7.0], &mut out));
        let want = &m * nalgebra::dvector![1.0, -1.0, 0.5, 7.0];
        assert_eq!(out, [want[0], want[1]]);
        assert!(!r.apply(&[f64::NAN, 0.0, 0.0, 0.0], &mut out));
    }
}
