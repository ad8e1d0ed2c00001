//! The paper's plant (eq 7, Table 1) and MPC design (Table 3) for tests.
#![allow(dead_code)]

use amb_core::prelude::*;
use amb_mpc::MpcSettings;
use nalgebra::{dmatrix, DMatrix};

pub const M: f64 = 3.41;
pub const KI: f64 = 13.65;
pub const KQ: f64 = 11.4e3;

/// Eq (7) with given k_i [N/A], k_q [N/m], input-disturbance model, at `ts`.
pub fn plant_with(ki: f64, kq: f64, ts: f64) -> DiscreteLti {
    let ss = StateSpace::new(
        dmatrix![0.0, 1.0; kq / M, 0.0],
        dmatrix![0.0; ki / M],
        dmatrix![0.0; 1.0 / M],
        dmatrix![1.0, 0.0],
        dmatrix![0.0],
    )
    .unwrap();
    zoh(&ContinuousLti::new(ss), ts).unwrap()
}

pub fn model(ts: f64) -> AugmentedModel {
    AugmentedModel::new(plant_with(KI, KQ, ts)).unwrap()
}

/// Table 3 with bounds |u| <= u_max [A].
pub fn table3(u_max: f64) -> MpcSettings {
    MpcSettings::new(
        12,
        DMatrix::from_diagonal(&nalgebra::dvector![5e6, 0.1]),
        dmatrix![1.0],
        u_max,
    )
}
