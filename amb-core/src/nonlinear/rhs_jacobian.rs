//! Where a [`ContinuousModel`](super::ContinuousModel) writes the
//! Jacobians of its right-hand side.

use crate::Dims;

/// The Jacobians of `f(x, u, d)` at one point, side by side:
/// `[df/dx | df/du | df/dd]`, `nx x (nx + nu + nd)`, column-major, in the
/// units of `f` over those of `x`, `u`, `d`. A model's
/// [`rhs`](super::ContinuousModel::rhs) receives it zeroed and sets the
/// entries that are not zero; [`Rk4`](super::Rk4) chains them through its
/// stages. An index beyond the model's dimensions is a bug of the model and
/// panics.
#[derive(Debug)]
pub struct RhsJacobian<'a> {
    data: &'a mut [f64],
    nx: usize,
    nu: usize,
}

impl<'a> RhsJacobian<'a> {
    /// The Jacobian over `data` (`nx (nx + nu + nd)` entries, zeroed by
    /// the caller) for a model of `dims`.
    ///
    /// # Panics
    /// When `data` has another length (a caller's bug, never data).
    #[inline]
    pub fn new(data: &'a mut [f64], dims: Dims) -> Self {
        assert_eq!(
            data.len(),
            dims.nx * (dims.nx + dims.nu + dims.nd),
            "RhsJacobian storage of nx (nx + nu + nd) entries"
        );
        Self {
            data,
            nx: dims.nx,
            nu: dims.nu,
        }
    }

    /// Sets `df_row / dx_col`.
    #[inline]
    pub fn set_x(&mut self, row: usize, col: usize, value: f64) {
        debug_assert!(row < self.nx && col < self.nx);
        self.data[col * self.nx + row] = value;
    }

    /// Sets `df_row / du_col`.
    #[inline]
    pub fn set_u(&mut self, row: usize, col: usize, value: f64) {
        debug_assert!(row < self.nx && col < self.nu);
        self.data[(self.nx + col) * self.nx + row] = value;
    }

    /// Sets `df_row / dd_col`.
    #[inline]
    pub fn set_d(&mut self, row: usize, col: usize, value: f64) {
        debug_assert!(row < self.nx);
        self.data[(self.nx + self.nu + col) * self.nx + row] = value;
    }
}
