//! Eq (10) and the rank condition of eq (12).

mod paper_model;

use amb_core::augment::{AugmentedModel, DisturbanceModel};
use amb_core::discretise::zoh;
use amb_core::model::{ContinuousLti, StateSpace};
use amb_core::CoreError;
use nalgebra::{dmatrix, DMatrix};
use paper_model::{eq7, eq7_output_disturbance};

#[test]
fn input_disturbance_model_of_the_paper_has_rank_3() {
    let aug = AugmentedModel::new(zoh(&eq7(), 200e-6).unwrap()).unwrap();
    assert_eq!(aug.kind(), DisturbanceModel::Input);
    assert_eq!(aug.rank_eq12(), 3);
    let d = aug.plant();
    // [A B_d; 0 1], [B; 0], [C 0]
    assert_eq!(aug.a().view((0, 0), (2, 2)), d.a().view((0, 0), (2, 2)));
    assert_eq!(aug.a().view((0, 2), (2, 1)), d.bd().view((0, 0), (2, 1)));
    assert_eq!(
        aug.a().row(2).iter().copied().collect::<Vec<_>>(),
        [0.0, 0.0, 1.0]
    );
    assert_eq!(aug.b()[(2, 0)], 0.0);
    assert_eq!(aug.c(), &dmatrix![1.0, 0.0, 0.0]);
}

#[test]
fn output_disturbance_model_of_the_paper_has_rank_3() {
    let aug = AugmentedModel::new(zoh(&eq7_output_disturbance(), 200e-6).unwrap()).unwrap();
    assert_eq!(aug.kind(), DisturbanceModel::Output);
    assert_eq!(aug.rank_eq12(), 3);
    assert_eq!(aug.c(), &dmatrix![1.0, 0.0, 1.0]);
}

#[test]
fn more_disturbances_than_outputs_fails() {
    let two = eq7()
        .with_disturbance(dmatrix![0.0, 1.0; 1.0, 0.0], DMatrix::zeros(1, 2))
        .unwrap();
    let err = AugmentedModel::new(zoh(&ContinuousLti::new(two), 1e-3).unwrap()).unwrap_err();
    assert!(
        matches!(
            err,
            CoreError::RankCondition {
                rank: 3,
                required: 4,
                nd: 2,
                ny: 1
            }
        ),
        "{err:?}"
    );
}

#[test]
fn output_disturbance_on_an_integrating_plant_fails() {
    // A double integrator has A - I singular, so an output disturbance is
    // indistinguishable from a position offset: rank 2 < 3.
    let ss = StateSpace::new(
        dmatrix![0.0, 1.0; 0.0, 0.0],
        dmatrix![0.0; 1.0],
        DMatrix::zeros(2, 1),
        dmatrix![1.0, 0.0],
        dmatrix![1.0],
    )
    .unwrap();
    let err = AugmentedModel::new(zoh(&ContinuousLti::new(ss), 1e-3).unwrap()).unwrap_err();
    assert!(
        matches!(
            err,
            CoreError::RankCondition {
                rank: 2,
                required: 3,
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn undetectable_plant_fails() {
    // Unstable mode not seen by C.
    let ss = StateSpace::new(
        dmatrix![50.0, 0.0; 0.0, -1.0],
        dmatrix![1.0; 1.0],
        dmatrix![0.0; 1.0],
        dmatrix![0.0, 1.0],
        dmatrix![0.0],
    )
    .unwrap();
    let err = AugmentedModel::new(zoh(&ContinuousLti::new(ss), 1e-3).unwrap()).unwrap_err();
    assert!(
        matches!(err, CoreError::NotDetectable { pair: "C, A", .. }),
        "{err:?}"
    );
}

#[test]
fn no_disturbance_is_rejected() {
    let ss = StateSpace::without_disturbance(
        dmatrix![0.0, 1.0; 1.0, 0.0],
        dmatrix![0.0; 1.0],
        dmatrix![1.0, 0.0],
    )
    .unwrap();
    let err = AugmentedModel::new(zoh(&ContinuousLti::new(ss), 1e-3).unwrap()).unwrap_err();
    assert!(matches!(err, CoreError::InvalidParameter { .. }), "{err:?}");
}
