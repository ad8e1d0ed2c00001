//! The augmented estimate `z = [x_hat; d_hat]` and its published halves,
//! shared by the estimators.

use amb_core::{validate, CoreError, Dims};
use nalgebra::DVector;

/// Holds `z = [x_hat; d_hat]`, a backup of the last good `z`, and the two
/// halves the [`Estimator`](amb_core::traits::Estimator) trait hands out.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct AugmentedEstimate {
    pub z: DVector<f64>,
    backup: DVector<f64>,
    x: DVector<f64>,
    d: DVector<f64>,
}

impl AugmentedEstimate {
    pub fn zeros(dims: Dims) -> Self {
        Self {
            z: DVector::zeros(dims.n_aug()),
            backup: DVector::zeros(dims.n_aug()),
            x: DVector::zeros(dims.nx),
            d: DVector::zeros(dims.nd),
        }
    }

    /// Remembers the current `z` as the last good one.
    pub fn save(&mut self) {
        self.backup.copy_from(&self.z);
    }

    /// Publishes `z` into `x`, `d`. If `z` is not finite (an overflow), the
    /// last saved `z` is restored first and `false` is returned.
    pub fn publish(&mut self) -> bool {
        let ok = self.z.iter().all(|v| v.is_finite());
        if !ok {
            self.z.copy_from(&self.backup);
        }
        let nx = self.x.len();
        self.x.copy_from(&self.z.rows(0, nx));
        self.d.copy_from(&self.z.rows(nx, self.d.len()));
        ok
    }

    pub fn x(&self) -> &DVector<f64> {
        &self.x
    }

    pub fn d(&self) -> &DVector<f64> {
        &self.d
    }

    /// Sets `z = [x; d]` after checking lengths and finiteness.
    pub fn set(&mut self, x: &DVector<f64>, d: &DVector<f64>) -> Result<(), CoreError> {
        check_estimate(x, d, self.x.len(), self.d.len())?;
        let nx = self.x.len();
        self.z.rows_mut(0, nx).copy_from(x);
        self.z.rows_mut(nx, self.d.len()).copy_from(d);
        self.save();
        self.publish();
        Ok(())
    }
}

/// Checks a user-supplied estimate `(x, d)`: lengths `nx`, `nd`, finite entries.
pub(crate) fn check_estimate(
    x: &DVector<f64>,
    d: &DVector<f64>,
    nx: usize,
    nd: usize,
) -> Result<(), CoreError> {
    validate::length("x_hat", x, nx)?;
    validate::length("d_hat", d, nd)?;
    for (what, v) in [("x_hat", x), ("d_hat", d)] {
        if let Some(bad) = v.iter().find(|e| !e.is_finite()) {
            return Err(CoreError::InvalidParameter {
                what,
                value: *bad,
                rule: "every entry must be finite",
            });
        }
    }
    Ok(())
}
