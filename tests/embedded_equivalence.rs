//! The `amb-embedded` run time against the std controller it was exported
//! from: the paper's design (N = 12) with |u| <= 5 A and <= 1 A, both
//! estimator forms, over 10,000 seeded states each (estimate, disturbance,
//! last input, measurement, reference; a share of them non-finite or out
//! of range). The input must agree to 1e-12 A, the statuses exactly; and
//! the same for designs with harmonic disturbance states (a 120 Hz force,
//! a 120 Hz runout), their oscillators told frequencies within +-10 % of
//! the design's.

use std::collections::BTreeMap;

use amb::embedded::{
    Controller, Design, EstimatorStatus as EmbEst, QpOutcome, TargetStatus as EmbTarget,
};
use amb::mpc::{DesignArtefact, Formulation, HarmonicSpec, OfMpcSpec};
use amb_core::harmonic::HarmonicSide;
use amb_core::traits::{Control, EstimatorStatus, MeasurementFault, SolveOutcome, TargetStatus};
use amb_estimators::EstimatorForm;
use amb_plants::one_dof::OneDofParams;
use nalgebra::DVector;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn design(
    u_max: f64,
    form: EstimatorForm,
    harmonic: Option<HarmonicSpec>,
) -> (amb::mpc::OfMpcDesign, DesignArtefact) {
    let spec = OfMpcSpec {
        u_max,
        form,
        harmonic,
        ..OfMpcSpec::default()
    };
    let params = OneDofParams::default();
    let model = params.linear_model().unwrap();
    let design = spec
        .design(&model, params.nominal_gap, Formulation::OffsetFree)
        .unwrap();
    let artefact = DesignArtefact::new(&design, spec.ts, Some(spec), BTreeMap::new()).unwrap();
    (design, artefact)
}

fn same_estimator(a: EstimatorStatus, b: EmbEst) -> bool {
    matches!(
        (a, b),
        (EstimatorStatus::Corrected, EmbEst::Corrected)
            | (EstimatorStatus::InputRejected, EmbEst::InputRejected)
            | (
                EstimatorStatus::PredictedOnly(MeasurementFault::NonFinite),
                EmbEst::NonFinite
            )
            | (
                EstimatorStatus::PredictedOnly(MeasurementFault::OutOfRange),
                EmbEst::OutOfRange
            )
    )
}

fn same_target(a: TargetStatus, b: EmbTarget) -> bool {
    matches!(
        (a, b),
        (TargetStatus::Exact, EmbTarget::Exact)
            | (TargetStatus::LeastSquares, EmbTarget::LeastSquares)
            | (TargetStatus::Saturated, EmbTarget::Saturated)
            | (TargetStatus::Rejected, EmbTarget::Rejected)
    )
}

fn same_outcome(a: SolveOutcome, b: QpOutcome) -> bool {
    matches!(
        (a, b),
        (SolveOutcome::Unconstrained, QpOutcome::Unconstrained)
            | (SolveOutcome::Optimal, QpOutcome::Optimal)
            | (SolveOutcome::IterationLimit, QpOutcome::IterationLimit)
            | (SolveOutcome::Failed, QpOutcome::Failed)
    )
}

/// Returns the largest |u_std - u_embedded| \[A\] and the count of periods
/// with an active bound.
fn compare(u_max: f64, form: EstimatorForm, seed: u64) -> (f64, usize) {
    compare_shape::<1, 3>(design(u_max, form, None), seed)
}

/// [`compare`] for a design of the paper's rig with `ND` disturbance
/// states (`NA = 2 + ND`); a design with harmonic states is told a
/// frequency within +-10 % of its own every 7th state, both controllers
/// alike.
fn compare_shape<const ND: usize, const NA: usize>(
    (design, artefact): (amb::mpc::OfMpcDesign, DesignArtefact),
    seed: u64,
) -> (f64, usize) {
    let u_max = artefact.u_max[0];
    let mut std_ctl = design.controller().unwrap();
    let bytes = artefact.to_bytes();
    let emb_design = Box::new(Design::<2, ND, NA, 1, 1, 12>::from_bytes(&bytes).unwrap());
    let mut emb = Controller::<_, 2, ND, NA, 1, 1, 12>::new(&*emb_design).unwrap();
    let f0 = artefact.harmonic.as_ref().map(|h| h.fundamental_hz);
    let mut rng = StdRng::seed_from_u64(seed);
    let (mut worst, mut constrained) = (0.0f64, 0usize);
    let mut u = DVector::zeros(1);
    for k in 0..10_000 {
        let x = [rng.random_range(-6e-4..6e-4), rng.random_range(-0.1..0.1)];
        let d: [f64; ND] = core::array::from_fn(|_| rng.random_range(-40.0..40.0));
        if let (Some(f0), 0) = (f0, k % 7) {
            let f = f0 * rng.random_range(0.9..1.1);
            assert!(std_ctl.follow(f) && emb.follow(f), "{k}: follow {f} Hz");
        }
        let u_prev = rng.random_range(-u_max..u_max);
        let mut y = x[0] + rng.random_range(-2e-6..2e-6);
        let mut r = if k % 3 == 0 {
            rng.random_range(-2e-4..2e-4)
        } else {
            0.0
        };
        match k % 97 {
            0 => y = f64::NAN,
            1 => y = 1e-3, // beyond the 0.6 mm gap
            2 => r = f64::INFINITY,
            _ => {}
        }
        std_ctl
            .reset(
                &DVector::from_column_slice(&x),
                &DVector::from_column_slice(&d),
            )
            .unwrap();
        std_ctl
            .set_last_input(&DVector::from_element(1, u_prev))
            .unwrap();
        assert!(emb.reset(&x, &d) && emb.set_last_input(&[u_prev]));
        // two periods: the second uses the first's pending measurement
        for _ in 0..2 {
            let st = std_ctl.step(
                &DVector::from_element(1, r),
                &DVector::from_element(1, y),
                &mut u,
            );
            let (ue, se) = emb.step(&[r], &[y]);
            let diff = (u[0] - ue[0]).abs();
            assert!(
                diff <= 1e-12,
                "state {k}: std {} vs embedded {} ({st:?} / {se:?})",
                u[0],
                ue[0]
            );
            worst = worst.max(diff);
            assert!(
                same_estimator(st.estimator, se.estimator),
                "{k}: {st:?} / {se:?}"
            );
            assert!(same_target(st.target, se.target), "{k}: {st:?} / {se:?}");
            assert!(
                same_outcome(st.solve.outcome, se.solve.outcome),
                "{k}: {st:?} / {se:?}"
            );
            assert_eq!(st.fallback_used, se.fallback_used, "{k}");
            assert_eq!(st.held_previous_input, se.held_previous_input, "{k}");
            for (a, b) in std_ctl.x_hat().iter().zip(emb.x_hat()) {
                assert!(
                    (a - b).abs() <= 1e-12 * (1.0 + a.abs()),
                    "{k}: x_hat {a} vs {b}"
                );
            }
            for (a, b) in std_ctl.d_hat().iter().zip(emb.d_hat()) {
                assert!(
                    (a - b).abs() <= 1e-12 * (1.0 + a.abs()),
                    "{k}: d_hat {a} vs {b}"
                );
            }
            constrained += usize::from(matches!(se.solve.outcome, QpOutcome::Optimal));
        }
    }
    (worst, constrained)
}

#[test]
fn the_embedded_runtime_gives_the_std_input_at_5_a() {
    let (worst, constrained) = compare(5.0, EstimatorForm::Predictor, 1);
    eprintln!(
        "|u| <= 5 A, predictor: largest difference {worst:e} A, {constrained} constrained periods"
    );
    assert!(constrained > 1000, "{constrained}");
}

#[test]
fn the_embedded_runtime_gives_the_std_input_at_1_a() {
    let (worst, constrained) = compare(1.0, EstimatorForm::Predictor, 2);
    eprintln!(
        "|u| <= 1 A, predictor: largest difference {worst:e} A, {constrained} constrained periods"
    );
    assert!(constrained > 5000, "{constrained}");
}

#[test]
fn the_embedded_runtime_gives_the_std_input_in_filter_form() {
    let (worst, _) = compare(5.0, EstimatorForm::Filter, 3);
    eprintln!("|u| <= 5 A, filter: largest difference {worst:e} A");
}

/// A 1x force state at 120 Hz (ND = 3): the periodic targets, the stage
/// bound shifts and the oscillators' follow agree with the std controller.
#[test]
fn the_embedded_runtime_follows_a_harmonic_design() {
    for (u_max, form, seed, min_constrained) in [
        (5.0, EstimatorForm::Predictor, 4, 1000),
        (1.0, EstimatorForm::Predictor, 5, 5000),
        (5.0, EstimatorForm::Filter, 6, 1000),
        (1.0, EstimatorForm::Filter, 7, 5000),
    ] {
        let h = HarmonicSpec::single(120.0, 1, HarmonicSide::Input, 1.0);
        let (worst, constrained) = compare_shape::<3, 5>(design(u_max, form, Some(h)), seed);
        eprintln!(
            "120 Hz force, |u| <= {u_max} A, {form:?}: largest difference {worst:e} A, {constrained} constrained periods"
        );
        assert!(constrained > min_constrained, "{constrained}");
    }
}

/// A 120 Hz runout state (output side): the filter form's follow moves its
/// innovation too.
#[test]
fn the_embedded_runtime_follows_a_runout_design() {
    for (form, seed) in [(EstimatorForm::Predictor, 8), (EstimatorForm::Filter, 9)] {
        let h = HarmonicSpec::single(120.0, 1, HarmonicSide::Output, 1e-12);
        let (worst, _) = compare_shape::<3, 5>(design(5.0, form, Some(h)), seed);
        eprintln!("120 Hz runout, {form:?}: largest difference {worst:e} A");
    }
}
