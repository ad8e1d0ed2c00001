//! The equivalent LTI compensator reproduces the time-domain controller.

mod common;

use amb_core::prelude::*;
use amb_estimators::{KalmanSettings, SteadyStateKalman};
use amb_mpc::analysis::EquivalentCompensator;
use amb_mpc::MpcDesign;
use nalgebra::{dmatrix, dvector, DMatrix, DVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn check(settings: amb_mpc::MpcSettings) {
    let model = common::model(200e-6);
    let w = DMatrix::from_diagonal(&dvector![4e-10, 4e-10, 1.0]);
    let kf = SteadyStateKalman::new(&model, KalmanSettings::new(w, dmatrix![4e-10])).unwrap();
    let l = kf.design().predictor_gain().clone();
    let design = MpcDesign::new(&model, settings).unwrap();
    let comp = EquivalentCompensator::new(&model, &l, design.target_calculator(), design.problem())
        .unwrap();
    let mut ctl = design
        .controller(kf, design.active_set_backend().unwrap())
        .unwrap();
    let mut rng = StdRng::seed_from_u64(3);
    let r = dvector![5e-6];
    let mut s = DVector::zeros(3);
    let mut u = DVector::zeros(1);
    for k in 0..3000 {
        let y = dvector![rng.random_range(-20e-6..20e-6)];
        let st = ctl.step(&r, &y, &mut u);
        assert_eq!(st.solve.outcome, SolveOutcome::Unconstrained, "step {k}");
        let u_lin = &comp.c * &s + &comp.d_r * &r;
        assert!(
            (u[0] - u_lin[0]).abs() <= 1e-12 * (1.0 + u[0].abs()),
            "step {k}: {} vs {}",
            u[0],
            u_lin[0]
        );
        s = &comp.a * &s + &comp.b_y * &y + &comp.b_r * &r;
    }
}

#[test]
fn compensator_matches_the_offset_free_controller() {
    check(common::table3(5.0));
}

#[test]
fn compensator_matches_the_plain_mpc() {
    check(common::table3(5.0).plain());
}
