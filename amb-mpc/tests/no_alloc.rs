//! No allocation per control period after warm-up, for the backends that
//! claim it, and for the whole composed controller.

mod common;

use amb_core::alloc_count::{allocations, CountingAllocator};

use amb_core::prelude::*;
use amb_estimators::{KalmanSettings, SteadyStateKalman};
use amb_mpc::MpcDesign;
use nalgebra::{dmatrix, dvector, DMatrix, DVector};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn measurement(k: usize) -> f64 {
    match k % 17 {
        4 => f64::NAN,
        // large excursions drive the bounds active
        0..=3 => 4e-4,
        _ => 1e-5 * (k as f64 * 0.1).sin(),
    }
}

#[test]
fn control_period_does_not_allocate() {
    let model = common::model(200e-6);
    let design = MpcDesign::new(&model, common::table3(1.0)).unwrap();
    let w = DMatrix::from_diagonal(&dvector![4e-10, 4e-10, 1.0]);
    let kf = SteadyStateKalman::new(&model, KalmanSettings::new(w, dmatrix![4e-10])).unwrap();
    let mut ctl = design
        .controller(kf, design.active_set_backend().unwrap())
        .unwrap();
    let r = dvector![0.0];
    let (mut y, mut u) = (DVector::zeros(1), DVector::zeros(1));
    let _ = ctl.step(&r, &y, &mut u);
    let before = allocations();
    let mut constrained = 0;
    for k in 0..5000 {
        y[0] = measurement(k);
        let st = ctl.step(&r, &y, &mut u);
        if st.solve.outcome == SolveOutcome::Optimal {
            constrained += 1;
        }
    }
    assert_eq!(allocations() - before, 0);
    assert!(
        constrained > 0,
        "the test must exercise the active-set path"
    );
}

#[test]
fn lq_backend_and_targets_do_not_allocate() {
    let model = common::model(200e-6);
    let design = MpcDesign::new(&model, common::table3(1.0)).unwrap();
    let mut lq = design.lq_backend();
    let mut tc = design.target_calculator().clone();
    let mut t = Target::zeros(2, 1);
    let mut u = DVector::zeros(1);
    let (mut d, r, mut x) = (dvector![0.0], dvector![0.0], dvector![0.0, 0.0]);
    let before = allocations();
    for k in 0..1000 {
        d[0] = if k % 3 == 0 { 50.0 } else { 1.0 }; // 50 N saturates the target
        x[0] = measurement(k);
        let _ = tc.solve(&r, &d, &mut t);
        let _ = lq.solve(&x, &d, &t, &mut u);
    }
    assert_eq!(allocations() - before, 0);
}
