//! Table 2, and the time-varying filter's convergence to the steady state.

mod common;

use amb_core::prelude::*;
use amb_estimators::{EstimatorForm, SteadyStateKalman, TimeVaryingKalman};
use nalgebra::{dvector, DMatrix, DVector};

#[test]
fn predictor_gain_matches_table_2_at_1ms() {
    let model = AugmentedModel::new(common::plant(1e-3)).unwrap();
    let kf = SteadyStateKalman::new(&model, common::table2()).unwrap();
    // DESIGN.md (independent computation): [0.793, 119.16, 28325.2];
    // the paper's Table 2 prints L_x = [1; 119], L_d = 28325.
    let reference = [0.793, 119.16, 28325.2];
    for (i, want) in reference.iter().enumerate() {
        let got = kf.design().predictor_gain()[(i, 0)];
        assert!(((got - want) / want).abs() < 5e-3, "L[{i}] = {got}");
    }
}

fn run_tv(form: EstimatorForm) -> (TimeVaryingKalman, SteadyStateKalman) {
    let model = AugmentedModel::new(common::plant(200e-6)).unwrap();
    let mut settings = common::table2().with_form(form);
    // start far from the steady state
    settings.initial_covariance = Some(DMatrix::from_diagonal(&dvector![1e-8, 1e-6, 100.0]));
    let ss = SteadyStateKalman::new(&model, settings.clone()).unwrap();
    let mut tv = TimeVaryingKalman::new(&model, settings).unwrap();
    let u = DVector::zeros(1);
    for k in 0..4000 {
        let y = DVector::from_element(1, 1e-6 * ((k as f64) * 0.01).sin());
        let _ = tv.update(&u, &y);
    }
    (tv, ss)
}

#[test]
fn time_varying_gain_converges_to_the_steady_state_one() {
    for form in [EstimatorForm::Filter, EstimatorForm::Predictor] {
        let (tv, ss) = run_tv(form);
        let m_ss = ss.design().filter_gain();
        let dm = (tv.filter_gain() - m_ss).norm() / m_ss.norm();
        assert!(dm < 1e-8, "{form:?}: |M_k - M| / |M| = {dm:e}");
        let l_ss = ss.design().predictor_gain();
        let dl = (tv.predictor_gain() - l_ss).norm() / l_ss.norm();
        assert!(dl < 1e-8, "{form:?}: |L_k - L| / |L| = {dl:e}");
        // covariance symmetric and PSD
        let p = tv.covariance();
        assert!((p - p.transpose()).norm() == 0.0);
        assert!(p.clone().symmetric_eigenvalues().min() >= 0.0);
    }
}

#[test]
fn cross_covariance_gain_is_l_equals_a_m_plus_n_sinv() {
    let model = AugmentedModel::new(common::plant(1e-3)).unwrap();
    let mut settings = common::table2();
    settings.cross = Some(DMatrix::from_column_slice(3, 1, &[1e-10, 0.0, 1e-5]));
    let ss = SteadyStateKalman::new(&model, settings.clone()).unwrap();
    let g = ss.design().gains();
    let expect = model.a() * &g.m_filter
        + settings.cross.as_ref().unwrap() * g.innovation_covariance.clone().try_inverse().unwrap();
    assert!((&g.l_predictor - &expect).norm() < 1e-9 * expect.norm());
    // and the time-varying filter converges to it as well
    settings.form = EstimatorForm::Predictor;
    let mut tv = TimeVaryingKalman::new(&model, settings).unwrap();
    let u = DVector::zeros(1);
    for _ in 0..3000 {
        let _ = tv.update(&u, &DVector::from_element(1, 1e-6));
    }
    let dl = (tv.predictor_gain() - &g.l_predictor).norm() / g.l_predictor.norm();
    assert!(dl < 1e-8, "{dl:e}");
}
