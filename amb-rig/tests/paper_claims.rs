//! The paper's claims, checked on the simulated rig (the figures of merit
//! are defined in `amb_rig::metrics`; the thresholds are the paper's or the
//! issue's).

use amb_rig::config::RigConfig;
use amb_rig::controller::{BackendKind, ControllerKind};
use amb_rig::metrics::LevelMetrics;
use amb_rig::paper;
use amb_rig::simulate::{simulate, ScenarioReport};

fn run(name: &str) -> ScenarioReport {
    let cfg = RigConfig::default();
    let sc = paper::build(name, &cfg).unwrap();
    simulate(&cfg, &sc, ControllerKind::OfMpc, BackendKind::Fast)
        .unwrap()
        .0
}

fn level<'a>(r: &'a ScenarioReport, label: &str) -> &'a LevelMetrics {
    r.levels
        .iter()
        .find(|l| l.label == label)
        .unwrap_or_else(|| panic!("no level {label}"))
}

#[test]
fn fig3_offset_nulled_within_0_1_s_and_force_estimated_within_1_percent() {
    let r = run("fig3");
    assert!(r.touchdowns.is_empty());
    let l = level(&r, "i_d = 0.25 A (noise-free)");
    let settle = l.settling_time_s.expect("settles");
    assert!(settle <= 0.1, "settling {settle} s");
    // d_hat vs k_i i_d with Table 1's k_i = 13.65 N/A
    let d = l.d_hat_n.unwrap();
    assert!(
        (d - 13.65 * 0.25).abs() <= 0.01 * 13.65 * 0.25,
        "d_hat = {d}"
    );
    assert!(l.steady_offset_m.unwrap().abs() < 1e-7);
}

#[test]
fn fig3_estimated_position_is_quieter_than_the_sensor() {
    let r = run("fig3");
    let l = level(&r, "i_d = 0.25 A (noisy)");
    let (meas, est) = (l.rms_measured_m.unwrap(), l.rms_estimated_m.unwrap());
    assert!(est < meas, "RMS estimated {est:e} vs measured {meas:e}");
    // the sensor's own noise is 1.12 um
    assert!((meas - 1.12e-6).abs() < 0.2e-6, "measured RMS {meas:e}");
}

#[test]
fn fig5_of_mpc_has_no_offset_at_any_bias_while_plain_mpc_has() {
    let r = run("fig5");
    assert!(r.touchdowns.is_empty(), "{:?}", r.touchdowns);
    for b in ["0.3", "0.4", "0.5", "0.6", "0.7"] {
        let of = level(&r, &format!("of-mpc: i0 = {b} A"))
            .steady_offset_m
            .unwrap();
        let plain = level(&r, &format!("mpc: i0 = {b} A"))
            .steady_offset_m
            .unwrap();
        assert!(of.abs() < 1e-6, "OF-MPC offset {of:e} m at i0 = {b}");
        assert!(
            plain.abs() > 10e-6,
            "plain MPC offset only {plain:e} m at i0 = {b}"
        );
    }
}

#[test]
fn fig7_load_estimate_is_at_least_95_percent_while_both_magnets_are_on() {
    let r = run("fig7");
    let i0 = RigConfig::default().plant.params.bias_current;
    let mut checked = 0;
    for l in &r.levels {
        if let (Some(ratio), Some(ic)) = (l.estimation_ratio, l.steady_control_current_a) {
            if ic.abs() < i0 {
                assert!(ratio >= 0.95, "{}: ratio {ratio}", l.label);
                checked += 1;
            }
        }
    }
    assert!(checked >= 2, "only {checked} levels with both magnets on");
    // beyond the switch-off the estimate degrades but stays meaningful
    let last = r.levels.last().unwrap();
    assert!(
        last.max_abs_u_a.unwrap() > i0,
        "the staircase must reach the one-magnet regime"
    );
    assert!(last.estimation_ratio.unwrap() > 0.5);
}

#[test]
fn same_config_and_seed_give_identical_results() {
    let cfg = RigConfig::default();
    let sc = paper::build("fig3", &cfg).unwrap();
    let (_, a) = simulate(&cfg, &sc, ControllerKind::OfMpc, BackendKind::Fast).unwrap();
    let (_, b) = simulate(&cfg, &sc, ControllerKind::OfMpc, BackendKind::Fast).unwrap();
    for (ra, rb) in a.iter().zip(&b) {
        assert_eq!(ra.result.samples, rb.result.samples);
    }
}

#[test]
fn clarabel_backend_gives_the_same_closed_loop() {
    let cfg = RigConfig::default();
    let sc = paper::build("fig3", &cfg).unwrap();
    let fast = simulate(&cfg, &sc, ControllerKind::OfMpc, BackendKind::Fast)
        .unwrap()
        .1;
    let cl = simulate(&cfg, &sc, ControllerKind::OfMpc, BackendKind::Clarabel)
        .unwrap()
        .1;
    let (a, b) = (&fast[0].result.samples, &cl[0].result.samples);
    let worst = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x.q - y.q).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "trajectories differ by {worst:e} m");
}
