//! Closed-loop behaviour on the discrete linear plant: disturbance
//! convergence (input model), output offset absorption (output model),
//! Monte Carlo covariance, and the filter/predictor relation.

mod common;

use amb_core::prelude::*;
use amb_estimators::{EstimatorForm, KalmanSettings, SteadyStateKalman, TimeVaryingKalman};
use nalgebra::{dvector, DMatrix, DVector};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// Simulates the true plant with state feedback on the *true* state (so the
/// loop is stable whatever the estimator does) and feeds the estimator.
/// Returns (true states, true disturbance, estimates) per step.
fn simulate<E: Estimator>(
    est: &mut E,
    plant: &DiscreteLti,
    d_true: f64,
    y_offset: f64,
    noise_rms: f64,
    steps: usize,
    seed: u64,
) -> Vec<(DVector<f64>, DVector<f64>, DVector<f64>)> {
    let k = common::lq_gain(&common::plant(plant.ts()));
    let mut rng = StdRng::seed_from_u64(seed);
    let noise = Normal::new(0.0, noise_rms).unwrap();
    let mut x = dvector![20e-6, 0.0];
    let mut u_prev = DVector::zeros(1);
    let mut out = Vec::with_capacity(steps);
    for _ in 0..steps {
        let y = DVector::from_element(1, x[0] + y_offset + noise.sample(&mut rng));
        let _ = est.update(&u_prev, &y);
        out.push((x.clone(), est.x_hat().clone(), est.d_hat().clone()));
        let u = -(&k * &x);
        x = plant.a() * &x + plant.b() * &u + plant.bd() * DVector::from_element(1, d_true);
        u_prev = u;
    }
    out
}

#[test]
fn input_model_estimates_the_disturbance_within_1_percent_after_100ms() {
    let ts = 200e-6;
    let model = AugmentedModel::new(common::plant(ts)).unwrap();
    let d_true = 3.5; // N, about the paper's 0.25 A disturbance current
    for form in [EstimatorForm::Predictor, EstimatorForm::Filter] {
        // Low sensor noise (0.2 um RMS): every sample after 100 ms (500
        // steps) within 1 %.
        let mut kf = SteadyStateKalman::new(&model, common::table2().with_form(form)).unwrap();
        let run = simulate(&mut kf, model.plant(), d_true, 0.0, 0.2e-6, 1000, 7);
        for (k, (_, _, d)) in run.iter().enumerate().skip(500) {
            assert!(
                ((d[0] - d_true) / d_true).abs() < 0.01,
                "{form:?} step {k}: d_hat = {}",
                d[0]
            );
        }
        // The paper's sensor noise (1.12 um RMS) makes d_hat fluctuate by a
        // few percent; its mean over 100-300 ms is still within 1 %.
        let mut kf = SteadyStateKalman::new(&model, common::table2().with_form(form)).unwrap();
        let run = simulate(&mut kf, model.plant(), d_true, 0.0, 1.12e-6, 1500, 8);
        let window = &run[500..1500];
        let mean = window.iter().map(|(_, _, d)| d[0]).sum::<f64>() / window.len() as f64;
        assert!(
            ((mean - d_true) / d_true).abs() < 0.01,
            "{form:?}: mean d_hat = {mean}"
        );
    }
}

#[test]
fn output_model_absorbs_an_output_offset_and_x_hat_is_unbiased() {
    let ts = 200e-6;
    let model = AugmentedModel::new(common::plant_output_model(ts)).unwrap();
    let offset = 30e-6; // a sensor offset [m]
                        // d is now a length: a random walk of 1 um per step instead of Table 2's 1 N
    let settings = KalmanSettings::new(
        DMatrix::from_diagonal(&dvector![4e-10, 4e-10, 1e-12]),
        nalgebra::dmatrix![4e-10],
    );
    let mut kf = SteadyStateKalman::new(&model, settings).unwrap();
    // slowest estimator pole |z| = 0.998 (tau = 21 ms): average over 4 s
    let run = simulate(
        &mut kf,
        &common::plant(ts),
        0.0,
        offset,
        1.12e-6,
        22_000,
        11,
    );
    let tail = &run[2000..];
    let n = tail.len() as f64;
    let d_mean: f64 = tail.iter().map(|(_, _, d)| d[0]).sum::<f64>() / n;
    let bias: f64 = tail.iter().map(|(x, xh, _)| xh[0] - x[0]).sum::<f64>() / n;
    assert!(
        ((d_mean - offset) / offset).abs() < 0.01,
        "d_hat = {d_mean}"
    );
    assert!(bias.abs() < 0.01 * offset, "position bias {bias:e}");
}

#[test]
fn monte_carlo_error_covariance_matches_the_riccati_prediction() {
    // The true system is exactly the augmented model with W and V noise.
    let ts = 1e-3;
    let model = AugmentedModel::new(common::plant(ts)).unwrap();
    let settings = common::table2();
    let mut kf = SteadyStateKalman::new(&model, settings.clone()).unwrap();
    let s = kf.design().gains().s.clone();
    let k = common::lq_gain(model.plant());
    let mut rng = StdRng::seed_from_u64(2024);
    let std_w: Vec<f64> = (0..3).map(|i| settings.w[(i, i)].sqrt()).collect();
    let std_v = settings.v[(0, 0)].sqrt();
    let unit = Normal::new(0.0, 1.0).unwrap();
    let mut z = DVector::zeros(3);
    let mut u_prev = DVector::zeros(1);
    let (steps, burn_in) = (60_000, 1_000);
    let mut cov = DMatrix::<f64>::zeros(3, 3);
    for step in 0..steps {
        let y = model.c() * &z + DVector::from_element(1, std_v * unit.sample(&mut rng));
        let _ = kf.update(&u_prev, &y);
        // predictor form: the estimate is z(k|k-1), compare with z(k)
        if step >= burn_in {
            let e = &z - kf.augmented_state();
            cov += &e * e.transpose();
        }
        let u = -(&k * z.rows(0, 2));
        let w = DVector::from_iterator(3, std_w.iter().map(|s| s * unit.sample(&mut rng)));
        z = model.a() * &z + model.b() * &u + w;
        u_prev = u;
    }
    cov /= (steps - burn_in) as f64;
    for i in 0..3 {
        let r = cov[(i, i)] / s[(i, i)];
        assert!(
            (r - 1.0).abs() < 0.10,
            "var[{i}]: empirical / Riccati = {r}"
        );
    }
}

#[test]
fn filter_and_predictor_forms_agree_as_theory_says() {
    // x_hat(k+1|k) = A x_hat(k|k) + B u(k) (augmented; includes B_d d_hat)
    let ts = 200e-6;
    let model = AugmentedModel::new(common::plant(ts)).unwrap();
    let mut filt =
        SteadyStateKalman::new(&model, common::table2().with_form(EstimatorForm::Filter)).unwrap();
    let mut pred = SteadyStateKalman::new(&model, common::table2()).unwrap();
    let mut tv_filt =
        TimeVaryingKalman::new(&model, common::table2().with_form(EstimatorForm::Filter)).unwrap();
    let mut rng = StdRng::seed_from_u64(5);
    let noise = Normal::new(0.0, 1e-6).unwrap();
    let mut u_prev = DVector::zeros(1);
    let mut expected_next: Option<DVector<f64>> = None;
    for k in 0..500 {
        let y = DVector::from_element(1, 1e-5 * (k as f64 * 0.05).sin() + noise.sample(&mut rng));
        let u = DVector::from_element(1, 0.1 * (k as f64 * 0.03).cos());
        let _ = filt.update(&u_prev, &y);
        let _ = tv_filt.update(&u_prev, &y);
        let _ = pred.update(&u_prev, &y); // pred now holds z(k|k-1)
        if let Some(e) = &expected_next {
            let err = (pred.augmented_state() - e).norm() / e.norm().max(1e-12);
            assert!(err < 1e-10, "step {k}: relative difference {err:e}");
        }
        expected_next = Some(model.a() * filt.augmented_state() + model.b() * &u);
        // the time-varying filter started at the steady-state covariance stays on it
        let dz = (tv_filt.augmented_state() - filt.augmented_state()).norm();
        assert!(
            dz <= 1e-9 * filt.augmented_state().norm().max(1e-12),
            "tv vs ss {dz:e}"
        );
        u_prev = u;
    }
}

#[test]
fn bad_measurements_only_predict_and_never_reach_the_state() {
    let model = AugmentedModel::new(common::plant(200e-6)).unwrap();
    let mut settings: KalmanSettings = common::table2();
    settings.max_abs_measurement = 0.6e-3;
    for form in [EstimatorForm::Predictor, EstimatorForm::Filter] {
        let settings = settings.clone().with_form(form);
        let mut ss = SteadyStateKalman::new(&model, settings.clone()).unwrap();
        let mut tv = TimeVaryingKalman::new(&model, settings).unwrap();
        let ests: [&mut dyn Estimator; 2] = [&mut ss, &mut tv];
        for est in ests {
            let u = DVector::from_element(1, 0.1);
            for _ in 0..10 {
                let _ = est.update(&u, &DVector::from_element(1, 1e-5));
            }
            let before = est.x_hat().clone();
            let cases = [
                (
                    f64::NAN,
                    EstimatorStatus::PredictedOnly(MeasurementFault::NonFinite),
                ),
                (
                    f64::INFINITY,
                    EstimatorStatus::PredictedOnly(MeasurementFault::NonFinite),
                ),
                (
                    1e-3,
                    EstimatorStatus::PredictedOnly(MeasurementFault::OutOfRange),
                ),
            ];
            for (y, want) in cases {
                assert_eq!(est.update(&u, &DVector::from_element(1, y)), want);
                assert!(est
                    .x_hat()
                    .iter()
                    .chain(est.d_hat().iter())
                    .all(|v| v.is_finite()));
            }
            assert_ne!(est.x_hat(), &before, "prediction still advances");
            assert_eq!(
                est.update(
                    &DVector::from_element(1, f64::NAN),
                    &DVector::from_element(1, 1e-5)
                ),
                EstimatorStatus::InputRejected
            );
            assert!(est.x_hat().iter().all(|v| v.is_finite()));
            assert_eq!(
                est.update(&u, &DVector::from_element(1, 1e-5)),
                EstimatorStatus::Corrected
            );
        }
    }
}

#[test]
fn a_rejected_measurement_is_pure_model_prediction() {
    let model = AugmentedModel::new(common::plant(200e-6)).unwrap();
    let mut kf =
        SteadyStateKalman::new(&model, common::table2().with_form(EstimatorForm::Filter)).unwrap();
    let u = DVector::from_element(1, 0.2);
    let _ = kf.update(&u, &DVector::from_element(1, 1e-5));
    let z0 = kf.augmented_state().clone_owned();
    let _ = kf.update(&u, &DVector::from_element(1, f64::NAN));
    let expect = model.a() * &z0 + model.b() * &u;
    assert!((kf.augmented_state() - expect).norm() <= 1e-15 * z0.norm().max(1.0));
}

#[test]
fn reset_sets_the_estimate_and_rejects_bad_values() {
    let model = AugmentedModel::new(common::plant(200e-6)).unwrap();
    let mut kf = SteadyStateKalman::new(&model, common::table2()).unwrap();
    kf.reset(&dvector![1e-5, 0.0], &dvector![2.0]).unwrap();
    assert_eq!(kf.x_hat(), &dvector![1e-5, 0.0]);
    assert_eq!(kf.d_hat(), &dvector![2.0]);
    assert!(kf.reset(&dvector![1e-5], &dvector![2.0]).is_err());
    assert!(kf.reset(&dvector![f64::NAN, 0.0], &dvector![2.0]).is_err());
    assert_eq!(kf.x_hat(), &dvector![1e-5, 0.0]);
}
