//! The paper's 1-DOF model (eq 7, Table 1 in SI units), shared by the tests.
#![allow(dead_code)]

use amb_core::model::{ContinuousLti, StateSpace};
use nalgebra::{dmatrix, DMatrix};

/// Table 1: m [kg], k_i [N/A], k_q [N/m].
pub const M: f64 = 3.41;
pub const KI: f64 = 13.65;
pub const KQ: f64 = 11.4e3;

/// Eq (7) with the input-disturbance model.
pub fn eq7() -> ContinuousLti {
    ContinuousLti::new(
        StateSpace::new(
            dmatrix![0.0, 1.0; KQ / M, 0.0],
            dmatrix![0.0; KI / M],
            dmatrix![0.0; 1.0 / M],
            dmatrix![1.0, 0.0],
            DMatrix::zeros(1, 1),
        )
        .unwrap(),
    )
}

/// Eq (7) with the output-disturbance model (`B_d = 0`, `C_d = 1`).
pub fn eq7_output_disturbance() -> ContinuousLti {
    ContinuousLti::new(
        eq7()
            .with_disturbance(DMatrix::zeros(2, 1), dmatrix![1.0])
            .unwrap(),
    )
}

/// Largest entrywise relative deviation of `got` from `want`.
pub fn max_rel_dev(got: &DMatrix<f64>, want: &DMatrix<f64>) -> f64 {
    got.iter()
        .zip(want.iter())
        .map(|(g, w)| ((g - w) / w).abs())
        .fold(0.0, f64::max)
}
