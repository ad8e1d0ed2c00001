//! Invalid constructions: each returns the expected error variant, naming
//! the bad input, and nothing panics.

mod common;

use amb_core::prelude::*;
use amb_estimators::{EstimatorError, KalmanSettings, SteadyStateKalman, TimeVaryingKalman};
use nalgebra::{dmatrix, dvector, DMatrix};

fn model() -> AugmentedModel {
    AugmentedModel::new(common::plant(200e-6)).unwrap()
}

fn w() -> DMatrix<f64> {
    DMatrix::from_diagonal(&dvector![4e-10, 4e-10, 1.0])
}

fn check(name: &str, settings: KalmanSettings, expect: fn(&CoreError) -> bool) {
    for tv in [false, true] {
        let r = if tv {
            TimeVaryingKalman::new(&model(), settings.clone()).map(|_| ())
        } else {
            SteadyStateKalman::new(&model(), settings.clone()).map(|_| ())
        };
        match r {
            Err(EstimatorError::Core(e)) => assert!(expect(&e), "{name}: unexpected {e:?}"),
            Err(other) => panic!("{name}: unexpected {other:?}"),
            Ok(()) => panic!("{name}: accepted"),
        }
    }
}

#[test]
fn invalid_settings_are_typed_errors() {
    check(
        "W wrong size",
        KalmanSettings::new(DMatrix::identity(2, 2), dmatrix![4e-10]),
        |e| matches!(e, CoreError::DimensionMismatch { what: "W", .. }),
    );
    check(
        "W asymmetric",
        KalmanSettings::new(
            dmatrix![1.0, 0.5, 0.0; 0.0, 1.0, 0.0; 0.0, 0.0, 1.0],
            dmatrix![1.0],
        ),
        |e| matches!(e, CoreError::NotSymmetric { what: "W", .. }),
    );
    check(
        "W indefinite",
        KalmanSettings::new(
            DMatrix::from_diagonal(&dvector![1.0, -1.0, 1.0]),
            dmatrix![1.0],
        ),
        |e| matches!(e, CoreError::NotPositiveSemidefinite { what: "W", .. }),
    );
    check(
        "W with NaN",
        KalmanSettings::new(w() * f64::NAN, dmatrix![4e-10]),
        |e| matches!(e, CoreError::NonFinite { what: "W", .. }),
    );
    check("V zero", KalmanSettings::new(w(), dmatrix![0.0]), |e| {
        matches!(e, CoreError::NotPositiveDefinite { what: "V", .. })
    });
    check(
        "V wrong size",
        KalmanSettings::new(w(), DMatrix::identity(2, 2)),
        |e| matches!(e, CoreError::DimensionMismatch { what: "V", .. }),
    );
    let mut s = KalmanSettings::new(w(), dmatrix![4e-10]);
    s.cross = Some(DMatrix::zeros(2, 1));
    check("cross wrong shape", s, |e| {
        matches!(
            e,
            CoreError::DimensionMismatch {
                what: "cross-covariance N",
                ..
            }
        )
    });
    let mut s = KalmanSettings::new(w(), dmatrix![4e-10]);
    s.cross = Some(DMatrix::from_column_slice(3, 1, &[0.0, 0.0, 1.0]));
    check("joint covariance indefinite", s, |e| {
        matches!(
            e,
            CoreError::NotPositiveSemidefinite {
                what: "joint noise covariance [W N; N' V]",
                ..
            }
        )
    });
    let mut s = KalmanSettings::new(w(), dmatrix![4e-10]);
    s.max_abs_measurement = 0.0;
    check("measurement bound zero", s, |e| {
        matches!(
            e,
            CoreError::InvalidParameter {
                what: "max_abs_measurement",
                ..
            }
        )
    });
    let mut s = KalmanSettings::new(w(), dmatrix![4e-10]);
    s.max_abs_measurement = f64::NAN;
    check("measurement bound NaN", s, |e| {
        matches!(
            e,
            CoreError::InvalidParameter {
                what: "max_abs_measurement",
                ..
            }
        )
    });
    let mut s = KalmanSettings::new(w(), dmatrix![4e-10]);
    s.initial_covariance = Some(-DMatrix::identity(3, 3));
    check("P0 negative", s, |e| {
        matches!(
            e,
            CoreError::NotPositiveSemidefinite {
                what: "initial covariance P0",
                ..
            }
        )
    });
    // No noise on the disturbance: the integrating mode cannot be estimated
    // (the dual control problem is not stabilisable).
    check(
        "W_d = 0",
        KalmanSettings::new(
            DMatrix::from_diagonal(&dvector![4e-10, 4e-10, 0.0]),
            dmatrix![4e-10],
        ),
        |e| matches!(e, CoreError::NotStabilisable { .. }),
    );
    check(
        "W from mismatched blocks",
        KalmanSettings::from_blocks(&DMatrix::identity(2, 3), &dmatrix![1.0], dmatrix![4e-10]),
        |e| matches!(e, CoreError::DimensionMismatch { what: "W", .. }),
    );
}
