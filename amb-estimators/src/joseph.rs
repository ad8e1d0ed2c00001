//! The Kalman measurement update in Joseph form on caller-owned buffers,
//! and the end of a period with its roll-back, shared by the time-varying
//! and the extended filters.

use amb_core::linalg::{cholesky_in_place, cholesky_solve_columns_in_place};
use amb_core::traits::{EstimatorStatus, MeasurementFault};
use nalgebra::{DMatrix, DVector};

use crate::estimate::AugmentedEstimate;
use crate::measurement::status;

/// The buffers of one measurement update of an `n`-state filter with `ny`
/// outputs, and its last gain `M = P H' S^-1`.
#[derive(Debug, Clone)]
pub(crate) struct JosephUpdate {
    pub gain: DMatrix<f64>,
    gain_t: DMatrix<f64>,
    s: DMatrix<f64>,
    pct: DMatrix<f64>,
    ikc: DMatrix<f64>,
    tmp: DMatrix<f64>,
    tmp2: DMatrix<f64>,
    tmp_ny: DMatrix<f64>,
    innovation: DVector<f64>,
}

impl JosephUpdate {
    /// Buffers for `n` states and `ny` outputs, the gain starting at `gain`.
    pub fn new(gain: DMatrix<f64>) -> Self {
        let (n, ny) = gain.shape();
        Self {
            gain,
            gain_t: DMatrix::zeros(ny, n),
            s: DMatrix::zeros(ny, ny),
            pct: DMatrix::zeros(n, ny),
            ikc: DMatrix::zeros(n, n),
            tmp: DMatrix::zeros(n, n),
            tmp2: DMatrix::zeros(n, n),
            tmp_ny: DMatrix::zeros(n, ny),
            innovation: DVector::zeros(ny),
        }
    }

    /// `S = H P H' + V`, `M = P H' S^-1`, `z += M (y - H z)`,
    /// `P = (I - M H) P (I - M H)' + M V M'` (symmetrised). Returns `false`,
    /// `z` and `P` untouched, when `S` is not positive definite. No
    /// allocation.
    pub fn apply(
        &mut self,
        p: &mut DMatrix<f64>,
        z: &mut DVector<f64>,
        h: &DMatrix<f64>,
        h_t: &DMatrix<f64>,
        v: &DMatrix<f64>,
        y: &DVector<f64>,
    ) -> bool {
        self.pct.gemm(1.0, p, h_t, 0.0);
        self.s.gemm(1.0, h, &self.pct, 0.0);
        self.s += v;
        if cholesky_in_place(&mut self.s).is_err() {
            return false;
        }
        // M' = S^-1 (H P) = S^-1 (P H')'
        self.gain_t.tr_copy_from(&self.pct);
        cholesky_solve_columns_in_place(&self.s, &mut self.gain_t);
        self.gain.tr_copy_from(&self.gain_t);
        self.innovation.copy_from(y);
        self.innovation.gemv(-1.0, h, z, 1.0);
        z.gemv(1.0, &self.gain, &self.innovation, 1.0);
        self.ikc.fill_with_identity();
        self.ikc.gemm(-1.0, &self.gain, h, 1.0);
        self.tmp.gemm(1.0, &self.ikc, p, 0.0);
        self.tmp2.tr_copy_from(&self.ikc);
        p.gemm(1.0, &self.tmp, &self.tmp2, 0.0);
        self.tmp_ny.gemm(1.0, &self.gain, v, 0.0);
        p.gemm(1.0, &self.tmp_ny, &self.gain_t, 1.0);
        symmetrise_in_place(p);
        true
    }

    /// `P = F P F' + W` (symmetrised), `f_t` the transpose of `F`.
    pub fn propagate(
        &mut self,
        p: &mut DMatrix<f64>,
        f: &DMatrix<f64>,
        f_t: &DMatrix<f64>,
        w: &DMatrix<f64>,
    ) {
        self.tmp.gemm(1.0, f, p, 0.0);
        self.tmp2.gemm(1.0, &self.tmp, f_t, 0.0);
        p.copy_from(&self.tmp2);
        *p += w;
        symmetrise_in_place(p);
    }
}

/// Ends a period of a covariance filter: a non-finite covariance, or a
/// non-finite estimate (an overflow), restores both to the backups taken at
/// the period's start (`est.save()`, `p_backup`), forgets the pending
/// measurement and reports [`MeasurementFault::OutOfRange`]; else the
/// status of `fault` and `u_ok`.
pub(crate) fn finish_period(
    est: &mut AugmentedEstimate,
    p: &mut DMatrix<f64>,
    p_backup: &DMatrix<f64>,
    pending_valid: &mut bool,
    fault: Option<MeasurementFault>,
    u_ok: bool,
) -> EstimatorStatus {
    if !p.iter().all(|v| v.is_finite()) {
        p.copy_from(p_backup);
        est.z.fill(f64::NAN); // publish() restores z too
    }
    if !est.publish() {
        p.copy_from(p_backup);
        *pending_valid = false;
        return EstimatorStatus::PredictedOnly(MeasurementFault::OutOfRange);
    }
    status(fault, u_ok)
}

/// Makes `p` exactly symmetric (the mean of it and its transpose).
pub(crate) fn symmetrise_in_place(p: &mut DMatrix<f64>) {
    let n = p.nrows();
    for j in 0..n {
        for i in (j + 1)..n {
            let m = 0.5 * (p[(i, j)] + p[(j, i)]);
            p[(i, j)] = m;
            p[(j, i)] = m;
        }
    }
}
