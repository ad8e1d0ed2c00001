//! The extended Kalman filter on the rig's eq (2) model: at the centre its
//! gain tends to the steady-state gain of the linear design there (and
//! that design is the one of eq (3) with the exact zero-order hold); off
//! the centre it estimates the load without the bias the linear filter
//! takes from the linearisation (the bias equals eq (2)'s force less eq
//! (3)'s at the operating point); it allocates nothing a period and
//! rejects a non-finite measurement.

use amb_core::alloc_count::{allocations, CountingAllocator};
use amb_core::augment::AugmentedModel;
use amb_core::discretise::zoh;
use amb_core::model::{ContinuousLti, StateSpace};
use amb_core::nonlinear::{DiscreteModel, Rk4};
use amb_core::traits::{Estimator, EstimatorStatus};
use amb_estimators::{
    EstimatorForm, ExtendedKalman, KalmanDesign, KalmanSettings, OperatingPoint, SteadyStateKalman,
};
use amb_plants::one_dof::{OneDofParams, OneDofPrediction};
use nalgebra::{DMatrix, DVector};

#[global_allocator]
static ALLOC: CountingAllocator = CountingAllocator;

const TS: f64 = 200e-6;

/// Table 2: `W = diag(4e-10 m^2, 4e-10 (m/s)^2, 1 N^2)`, `V = 4e-10 m^2`.
fn table2(form: EstimatorForm) -> KalmanSettings {
    KalmanSettings::new(
        DMatrix::from_diagonal(&DVector::from_column_slice(&[4e-10, 4e-10, 1.0])),
        DMatrix::from_element(1, 1, 4e-10),
    )
    .with_form(form)
}

fn rk4(p: &OneDofParams, substeps: usize) -> Rk4<OneDofPrediction> {
    Rk4::new(
        OneDofPrediction::new(p, p.bias_current, None).unwrap(),
        TS,
        substeps,
    )
    .unwrap()
}

/// eq (3) at the linearised factors of eq (2), discretised exactly.
fn eq3_model(p: &OneDofParams) -> AugmentedModel {
    let (ki, kq) = p.linearised_factors(p.bias_current);
    let m = p.mass;
    let ss = StateSpace::new(
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, kq / m, 0.0]),
        DMatrix::from_row_slice(2, 1, &[0.0, ki / m]),
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0 / m]),
        DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
        DMatrix::zeros(1, 1),
    )
    .unwrap();
    let plant = zoh(&ContinuousLti::new(ss), TS).unwrap();
    AugmentedModel::new(plant).unwrap()
}

#[test]
fn gain_tends_to_the_linear_design_at_the_centre() {
    let p = OneDofParams::default();
    for form in [EstimatorForm::Predictor, EstimatorForm::Filter] {
        let at = OperatingPoint::origin(rk4(&p, 1).dims());
        // start far from the steady state: 100 times its covariance
        let linear = ExtendedKalman::new(rk4(&p, 1), table2(form), &at).unwrap();
        let s0 = linear.covariance() * 100.0;
        let mut settings = table2(form);
        settings.initial_covariance = Some(s0);
        let mut ekf = ExtendedKalman::new(rk4(&p, 1), settings, &at).unwrap();
        let m_ss = ekf.linear_design().filter_gain().clone();
        let (u, y) = (DVector::zeros(1), DVector::zeros(1));
        let _ = ekf.update(&u, &y);
        let _ = ekf.update(&u, &y);
        let early = (ekf.filter_gain() - &m_ss).amax() / m_ss.amax();
        for _ in 0..20_000 {
            assert_eq!(ekf.update(&u, &y), EstimatorStatus::Corrected);
        }
        let late = (ekf.filter_gain() - &m_ss).amax() / m_ss.amax();
        assert!(early > 1e-2, "{form:?}: starts away from it ({early})");
        assert!(late < 1e-9, "{form:?}: {late}");
        // and the linear design at the centre is eq (3)'s (RK4 against the
        // matrix exponential: 1e-10 of the entries)
        let eq3 = KalmanDesign::new(&eq3_model(&p), table2(form)).unwrap();
        let err = (eq3.filter_gain() - &m_ss).amax() / m_ss.amax();
        assert!(err < 1e-6, "{form:?}: {err}");
    }
}

/// A PD law holds the mass off the centre against a -20 N load (Fig 7's
/// largest), one coil switched off (the truth: eq (2) in 8 RK4 substeps a
/// period). After 1 s the extended filter's load estimate is the load; the
/// linear filter's (eq 3 at the centre) is off by eq (2)'s force less eq
/// (3)'s at the final current and position.
#[test]
fn off_centre_the_load_estimate_has_no_linearisation_bias() {
    let p = OneDofParams::default();
    let mut truth = rk4(&p, 8);
    let at = OperatingPoint::origin(truth.dims());
    let mut ekf = ExtendedKalman::new(rk4(&p, 1), table2(EstimatorForm::Predictor), &at).unwrap();
    let mut lin = SteadyStateKalman::new(&eq3_model(&p), table2(EstimatorForm::Predictor)).unwrap();
    let load = DVector::from_element(1, -20.0);
    let (q_ref, kp, kd) = (200e-6, 10_000.0, 30.0);
    let mut x = DVector::from_column_slice(&[q_ref, 0.0]);
    let mut next = DVector::zeros(2);
    let mut u = DVector::zeros(1);
    for _ in 0..5000 {
        let y = DVector::from_element(1, x[0]);
        let _ = ekf.update(&u, &y);
        let _ = lin.update(&u, &y);
        u[0] = -kp * (x[0] - q_ref) - kd * x[1];
        truth.step(&x, &u, &load, &mut next, None);
        x.copy_from(&next);
    }
    let (q, i) = (x[0], u[0]);
    assert!(q > 100e-6 && x[1].abs() < 1e-6, "settled off centre: {x}");
    assert!(i > p.bias_current, "one coil off: {i} A");
    let ekf_err = ekf.d_hat()[0] + 20.0;
    assert!(ekf_err.abs() < 0.01, "extended: {}", ekf.d_hat()[0]);
    let (ki, kq) = p.linearised_factors(p.bias_current);
    let (f2, _, _) = truth.model().force(i, q);
    let bias = f2 - (ki * i + kq * q);
    let lin_err = lin.d_hat()[0] + 20.0;
    eprintln!(
        "q = {:.1} um, i = {i:.3} A: extended d_hat = {:.4} N, linear {:.3} N (eq 2 - eq 3: {bias:.3} N)",
        q * 1e6,
        ekf.d_hat()[0],
        lin.d_hat()[0]
    );
    assert!(
        bias.abs() > 0.5,
        "the linearisation is off by {bias} N here"
    );
    assert!(
        (lin_err - bias).abs() < 0.01 * bias.abs(),
        "linear {lin_err} vs {bias}"
    );
}

#[test]
fn no_allocation_nan_rejected_and_reset() {
    let p = OneDofParams::default();
    let at = OperatingPoint::origin(rk4(&p, 1).dims());
    for form in [EstimatorForm::Predictor, EstimatorForm::Filter] {
        let mut ekf = ExtendedKalman::new(rk4(&p, 1), table2(form), &at).unwrap();
        let u = DVector::from_element(1, 0.1);
        let y = DVector::from_element(1, 20e-6);
        let _ = ekf.update(&u, &y);
        let before = allocations();
        for _ in 0..1000 {
            let _ = ekf.update(&u, &y);
        }
        assert_eq!(allocations() - before, 0, "{form:?}");
        let z = ekf.augmented_state().clone_owned();
        let st = ekf.update(&u, &DVector::from_element(1, f64::NAN));
        assert!(matches!(st, EstimatorStatus::PredictedOnly(_)), "{form:?}");
        assert!(ekf.augmented_state().iter().all(|v| v.is_finite()));
        assert_ne!(ekf.augmented_state().clone_owned(), z, "predicted on");
        let st = ekf.update(&DVector::from_element(1, f64::INFINITY), &y);
        assert_eq!(st, EstimatorStatus::InputRejected, "{form:?}");
        ekf.reset(&DVector::zeros(2), &DVector::from_element(1, 3.0))
            .unwrap();
        assert_eq!(ekf.d_hat()[0], 3.0);
        assert!(ekf.reset(&DVector::zeros(3), &DVector::zeros(1)).is_err());
    }
    let mut settings = table2(EstimatorForm::Predictor);
    settings.cross = Some(DMatrix::zeros(3, 1));
    let e = ExtendedKalman::new(rk4(&p, 1), settings, &at)
        .unwrap_err()
        .to_string();
    assert!(e.contains("cross-covariance"), "{e}");
}
