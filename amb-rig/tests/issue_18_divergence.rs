//! Regression (issue 18): a configuration that drives the plant model
//! beyond its range made the state NaN while the run reported nothing
//! wrong (no touchdown; the fault table "recovered, finite yes"). The
//! plants now report a divergence, hold their last finite state, and the
//! runs, the JSON and the fault table say so.

use amb_core::traits::Plant;
use amb_plants::one_dof::{OneDofAmb, OneDofConfig};
use amb_plants::Schedule;
use amb_rig::config::RigConfig;
use amb_rig::registry;
use nalgebra::DVector;

#[test]
fn an_absurd_force_is_a_divergence_not_a_nan() {
    let cfg = OneDofConfig {
        external_force: Schedule::constant(1e100),
        ..OneDofConfig::default()
    };
    let mut plant = OneDofAmb::new(cfg).unwrap();
    let u = DVector::zeros(1);
    let st = plant.step(&u, 200e-6);
    assert!(st.diverged);
    let s = plant.state();
    assert!(s.q.is_finite() && s.v.is_finite() && s.i1.is_finite() && s.i2.is_finite());
    // sticky
    assert!(plant.step(&u, 200e-6).diverged);
    let mut y = DVector::zeros(1);
    plant.measure(&mut y);
    assert!(y[0].is_finite());
}

#[test]
fn runs_and_the_fault_table_report_the_divergence() {
    let cfg = RigConfig::from_toml("[scenarios]\nfig5_external_force = 1e100\n").unwrap();
    let entry = registry::find("fig5").unwrap();
    let out = entry
        .run(
            &cfg,
            amb_rig::controller::ControllerKind::OfMpc,
            amb_rig::controller::BackendKind::Fast,
        )
        .unwrap();
    let json = out.json(entry).unwrap();
    assert_eq!(json["divergences"].as_array().unwrap().len(), 2, "{json}");

    let cfg = RigConfig::from_toml("[plant.params]\ncoil_inductance = 1e-20\n").unwrap();
    let cases = amb_rig::faults::run_all(&cfg).unwrap();
    assert!(cases
        .iter()
        .all(|c| c.outcome == "diverged" && !c.finite_throughout));
}
