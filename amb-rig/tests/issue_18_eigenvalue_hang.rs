//! Regression (issue 18): with `[rotor] speed_grid_rpm = [0.0, 23325.0]`
//! the run-up's stability sweep never finished: nalgebra 0.35's real Schur
//! decomposition has no iteration cap and cycles on one of the sweep's
//! closed-loop matrices. The eigenvalues now come from faer, which caps its
//! iterations; the sweep finishes and gives finite radii.

use amb_rig::config::RigConfig;
use amb_rig::rotor::stability::sweep;

#[test]
fn the_stability_sweep_of_a_two_point_grid_finishes() {
    let cfg = RigConfig::from_toml("[rotor]\nspeed_grid_rpm = [0.0, 23325.0]\n").unwrap();
    let rpms: Vec<f64> = (0..=60).map(|k| 500.0 * k as f64).collect();
    let points = sweep(&cfg, &rpms).unwrap();
    assert_eq!(points.len(), rpms.len());
    assert!(points
        .iter()
        .all(|p| p.centralised.is_finite() && p.decentralised.is_finite()));
    // the decentralised controllers do not depend on the grid: the same
    // radii as with the default grid
    let default = sweep(&RigConfig::default(), &rpms).unwrap();
    for (p, q) in points.iter().zip(&default) {
        assert_eq!(p.decentralised, q.decentralised, "{} rpm", p.rpm);
    }
}
