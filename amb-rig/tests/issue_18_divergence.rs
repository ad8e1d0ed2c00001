//! Regression (issue 18): a configuration that drives the plant model
//! beyond its range made the state NaN while the run reported nothing
//! wrong (no touchdown; the fault table "recovered, finite yes"). The
//! plants now report a divergence, hold their last finite state, and the
//! runs, the JSON and the fault table say so; and the configuration file
//! refuses the values that caused it (every key has a range, and the
//! discrete current loop must be stable).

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
fn runs_report_the_divergence() {
    // a configuration file refuses this force (limits.rs); one built in
    // code still reaches the plant, which reports the divergence
    let mut cfg = RigConfig::default();
    cfg.scenarios.fig5_external_force = 1e100;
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
    assert!(out.tripped());
    // issue 35: no figure of a diverged run (it printed "peak 0.00 um"
    // and zero offsets); each level says why, the JSON figures are null
    for level in json["levels"].as_array().unwrap() {
        let why = level["ended"].as_str().unwrap_or_else(|| panic!("{level}"));
        assert!(why.starts_with("diverged at t = "), "{why}");
        for key in [
            "peak_displacement_m",
            "steady_offset_m",
            "settling_time_s",
            "d_hat_n",
        ] {
            assert!(level[key].is_null(), "{key}: {level}");
        }
    }
    let text = out.summary();
    assert!(
        text.contains("diverged at t = ") && text.contains("no figures"),
        "{text}"
    );
    assert!(!text.contains("| 0.00 |"), "{text}");
}

#[test]
fn the_configurations_that_made_nan_are_refused_with_their_key() {
    for (text, key) in [
        (
            "[scenarios]\nfig5_external_force = 1e100\n",
            "scenarios.fig5_external_force",
        ),
        // a coil faster than any current loop: the PI loop was unstable
        (
            "[plant.params]\ncoil_inductance = 1e-20\n",
            "plant.params.coil_inductance",
        ),
        // inside the range, but the discrete loop at 20 kHz is unstable
        (
            "[plant.params]\ncoil_inductance = 1e-4\n",
            "plant.current_loop",
        ),
    ] {
        match RigConfig::from_toml(text) {
            Err(amb_rig::config::ConfigError::Value { key: k, .. }) => assert_eq!(k, key, "{text}"),
            other => panic!("{text}: {other:?}"),
        }
    }
}
