//! With the `serde` feature, the design settings survive a round trip
//! through JSON unchanged (the rig reads its TOML the same way).
#![cfg(feature = "serde")]

use amb_estimators::{EstimatorForm, KalmanSettings};
use amb_mpc::{MpcSettings, OfMpcSpec};
use nalgebra::{dmatrix, dvector, DMatrix};

#[test]
fn settings_round_trip_through_json() {
    let mpc = MpcSettings::new(
        12,
        DMatrix::from_diagonal(&dvector![5e6, 0.1]),
        dmatrix![1.0],
        5.0,
    )
    .plain();
    let text = serde_json::to_string(&mpc).unwrap();
    assert_eq!(serde_json::from_str::<MpcSettings>(&text).unwrap(), mpc);

    let kalman = KalmanSettings::new(
        DMatrix::from_diagonal(&dvector![4e-10, 4e-10, 1.0]),
        dmatrix![4e-10],
    )
    .with_form(EstimatorForm::Filter);
    let text = serde_json::to_string(&kalman).unwrap();
    assert!(text.contains("\"filter\""), "{text}");
    assert_eq!(
        serde_json::from_str::<KalmanSettings>(&text).unwrap(),
        kalman
    );

    let spec: OfMpcSpec = serde_json::from_str(r#"{"q": [1e6, 0.1]}"#).unwrap();
    assert_eq!(spec.q, vec![1e6, 0.1]);
    assert_eq!(spec.horizon, OfMpcSpec::default().horizon);
    assert!(serde_json::from_str::<OfMpcSpec>(r#"{"horizn": 3}"#).is_err());
}
