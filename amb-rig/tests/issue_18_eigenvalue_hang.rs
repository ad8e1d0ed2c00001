//! Regression (issue 18): with `[rotor] speed_grid_rpm = [0.0, 23325.0]`
//! the run-up's stability sweep never finished: nalgebra 0.35's real Schur
//! decomposition has no iteration cap and cycles on one of the sweep's
//! closed-loop matrices. The eigenvalues now come from faer, which caps its
//! iterations; the sweep finishes and gives finite radii.

use amb_analysis::rotor_stability;
use amb_rig::config::RigConfig;
use amb_rig::rotor::control_spec;

fn sweep(
    cfg: &RigConfig,
    rpms: &[f64],
) -> Result<Vec<rotor_stability::StabilityPoint>, amb_analysis::AnalysisError> {
    rotor_stability::sweep(&control_spec(cfg), rpms)
}

#[test]
fn the_stability_sweep_of_a_two_point_grid_finishes() {
    let cfg = RigConfig::from_toml("[rotor]\nspeed_grid_rpm = [0.0, 23325.0]\n").unwrap();
    let rpms: Vec<f64> = (0..=60).map(|k| 500.0 * k as f64).collect();
    let points = sweep(&cfg, &rpms).unwrap();
    assert_eq!(points.len(), rpms.len());
    assert!(points
        .iter()
        .all(|p| p.centralised.spectral_radius.is_finite()
            && p.decentralised.spectral_radius.is_finite()));
    // the decentralised controllers do not depend on the grid: the same
    // radii as with the default grid
    let default = sweep(&RigConfig::default(), &rpms).unwrap();
    for (p, q) in points.iter().zip(&default) {
        assert_eq!(p.decentralised, q.decentralised, "{} rpm", p.rpm);
    }
}

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn sweep_config() -> Config {
    Config {
        cases: 16,
        rng_seed: RngSeed::Fixed(0x0e16_e4a1),
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(sweep_config())]

    /// Random speed grids and bias currents (the two inputs that hung the
    /// Schur iteration): every accepted configuration's stability sweep
    /// finishes, with finite radii or a typed design error.
    #[test]
    fn random_grids_and_bias_currents_finish(
        grid in prop::collection::vec(0.0f64..40_000.0, 1..5),
        bias in 0.001f64..4.0,
    ) {
        let mut grid = grid;
        grid.sort_by(f64::total_cmp);
        grid.dedup();
        let text = format!(
            "[rotor]\nspeed_grid_rpm = {grid:?}\n[rotor.plant.actuator]\nbias_current = {bias:e}\n"
        );
        let Ok(cfg) = RigConfig::from_toml(&text) else { return Ok(()) };
        let rpms: Vec<f64> = (0..=12).map(|k| 2500.0 * k as f64).collect();
        if let Ok(points) = sweep(&cfg, &rpms) {
            prop_assert_eq!(points.len(), rpms.len());
            prop_assert!(points
                .iter()
                .all(|p| p.centralised.spectral_radius.is_finite() && p.decentralised.spectral_radius.is_finite()));
        }
    }
}
