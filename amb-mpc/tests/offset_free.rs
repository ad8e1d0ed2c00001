//! Offset-free tracking despite plant-model mismatch (the paper's claim),
//! and the plain MPC's offset in the same test.

mod common;

use amb_core::prelude::*;
use amb_estimators::{KalmanSettings, SteadyStateKalman};
use amb_mpc::{MpcDesign, MpcSettings};
use nalgebra::{dmatrix, dvector, DMatrix, DVector};

fn kalman(model: &AugmentedModel) -> SteadyStateKalman {
    let w = DMatrix::from_diagonal(&dvector![4e-10, 4e-10, 1.0]);
    SteadyStateKalman::new(model, KalmanSettings::new(w, dmatrix![4e-10])).unwrap()
}

/// Runs the noise-free closed loop on the true plant for `steps` periods
/// and returns the final |y - r| and the final d_hat.
fn final_error(settings: MpcSettings, ki_scale: f64, kq_scale: f64, steps: usize) -> (f64, f64) {
    let ts = 200e-6;
    let model = common::model(ts);
    let truth = common::plant_with(common::KI * ki_scale, common::KQ * kq_scale, ts);
    let design = MpcDesign::new(&model, settings).unwrap();
    let mut ctl = design
        .controller(kalman(&model), design.active_set_backend().unwrap())
        .unwrap();
    let r = dvector![20e-6];
    let f_d = dvector![3.0]; // constant external force [N]
    let mut x = dvector![0.0, 0.0];
    let (mut y, mut u) = (DVector::zeros(1), DVector::zeros(1));
    for _ in 0..steps {
        y[0] = x[0];
        let _ = ctl.step(&r, &y, &mut u);
        x = truth.a() * &x + truth.b() * &u + truth.bd() * &f_d;
    }
    ((x[0] - r[0]).abs(), ctl.estimator().d_hat()[0])
}

#[test]
fn of_mpc_has_no_offset_under_20_percent_mismatch() {
    for (ki, kq) in [(1.0, 1.0), (1.2, 1.2), (0.8, 0.8), (1.2, 0.8), (0.8, 1.2)] {
        let (err, d_hat) = final_error(common::table3(5.0), ki, kq, 10_000);
        assert!(err <= 1e-9, "k_i x{ki}, k_q x{kq}: |y - r| = {err:e} m");
        // d_hat absorbs force and mismatch: f_d + (k_i' - k_i) u + (k_q' - k_q) q
        assert!(d_hat.is_finite());
    }
}

#[test]
fn plain_mpc_shows_an_offset_in_the_same_test() {
    for (ki, kq) in [(1.0, 1.0), (1.2, 0.8)] {
        let (err, _) = final_error(common::table3(5.0).plain(), ki, kq, 10_000);
        // 3 N against the closed-loop stiffness of the LQ law: micrometres
        assert!(
            err > 1e-6,
            "k_i x{ki}, k_q x{kq}: plain MPC offset only {err:e} m"
        );
    }
}

#[test]
fn d_hat_equals_the_lumped_disturbance_without_mismatch() {
    let (_, d_hat) = final_error(common::table3(5.0), 1.0, 1.0, 10_000);
    assert!((d_hat - 3.0).abs() < 1e-6, "d_hat = {d_hat}");
}
