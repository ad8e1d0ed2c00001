//! Shared test fixtures: the paper's plant (eq 7, Table 1 in SI units) and
//! Table 2's noise model.
#![allow(dead_code)]

use amb_core::prelude::*;
use amb_estimators::KalmanSettings;
use nalgebra::{dmatrix, dvector, DMatrix};

pub const M: f64 = 3.41;
pub const KI: f64 = 13.65;
pub const KQ: f64 = 11.4e3;

/// Eq (7), input-disturbance model, discretised at `ts`.
pub fn plant(ts: f64) -> DiscreteLti {
    let ss = StateSpace::new(
        dmatrix![0.0, 1.0; KQ / M, 0.0],
        dmatrix![0.0; KI / M],
        dmatrix![0.0; 1.0 / M],
        dmatrix![1.0, 0.0],
        dmatrix![0.0],
    )
    .unwrap();
    zoh(&ContinuousLti::new(ss), ts).unwrap()
}

/// Eq (7) with the output-disturbance model (`B_d = 0`, `C_d = 1`).
pub fn plant_output_model(ts: f64) -> DiscreteLti {
    let p = plant(ts);
    DiscreteLti::new(
        p.with_disturbance(DMatrix::zeros(2, 1), dmatrix![1.0])
            .unwrap(),
        ts,
    )
    .unwrap()
}

/// Table 2: W = diag(4e-10, 4e-10, 1), V = 4e-10.
pub fn table2() -> KalmanSettings {
    KalmanSettings::new(
        DMatrix::from_diagonal(&dvector![4e-10, 4e-10, 1.0]),
        dmatrix![4e-10],
    )
}

/// A stabilising state-feedback gain for the plant at `ts` (LQ, Table 3 weights).
pub fn lq_gain(p: &DiscreteLti) -> DMatrix<f64> {
    solve_dare(p.a(), p.b(), &dmatrix![5e6, 0.0; 0.0, 0.1], &dmatrix![1.0])
        .unwrap()
        .k
}
