//! The `harmonic` scenario on the simulated rig (issue 29's acceptance): a
//! 2 N, 120 Hz load; the harmonic disturbance state at 120 Hz leaves at most
//! 5 % of the constant-only OF-MPC's 120 Hz displacement, by cancelling the
//! load with the current `2 N / k_i`.

use amb_rig::config::RigConfig;
use amb_rig::controller::{BackendKind, ControllerKind, Runtime};
use amb_rig::entry::Kind;
use amb_rig::harmonic::{tone_amplitude, LOAD_HZ, LOAD_N};
use amb_rig::registry;
use amb_rig::simulate::simulate;

fn scenario(cfg: &RigConfig) -> amb_rig::scenario::Scenario {
    match registry::find("harmonic").unwrap().kind {
        Kind::Paper(p) => (p.build)(cfg).unwrap(),
        _ => panic!("harmonic is a 1-DOF scenario"),
    }
}

#[test]
fn the_harmonic_state_removes_the_periodic_orbit() {
    let cfg = RigConfig::default();
    let (r, _) = simulate(
        &cfg,
        &scenario(&cfg),
        ControllerKind::OfMpc,
        BackendKind::Fast,
    )
    .unwrap();
    assert!(r.touchdowns.is_empty() && r.divergences.is_empty());
    let (c, h) = (
        tone_amplitude(&r, "constant").unwrap(),
        tone_amplitude(&r, "harmonic").unwrap(),
    );
    assert!(
        c > 0.2e-6,
        "the constant-only loop moves with the load: {c:e} m"
    );
    assert!(h <= 0.05 * c, "{LOAD_HZ} Hz orbit {h:e} m vs {c:e} m");
    // the command cancels the load: 2 N / k_i with Table 1's k_i = 13.65 N/A
    let i = r
        .levels
        .iter()
        .find(|l| l.label.starts_with("harmonic:"))
        .and_then(|l| l.tone_current_a)
        .unwrap();
    let expected = LOAD_N / 13.65;
    assert!(
        (i - expected).abs() < 0.05 * expected,
        "{i} A vs {expected} A"
    );
}

/// The exported harmonic design on the `no_std` run time
/// (`amb::deploy::EmbeddedHarmonicControl`) gives the std controller's
/// input in every period of the scenario to 1e-12 A, both runs.
#[test]
fn the_embedded_run_time_runs_the_harmonic_design() {
    let cfg = RigConfig::default();
    let run = |runtime| {
        let entry = registry::find("harmonic").unwrap();
        match entry
            .run_on(&cfg, ControllerKind::OfMpc, BackendKind::Fast, runtime)
            .unwrap()
        {
            registry::Outcome::Paper { runs, .. } => runs
                .iter()
                .flat_map(|r| r.result.samples.iter().map(|s| s.u))
                .collect::<Vec<f64>>(),
            _ => unreachable!(),
        }
    };
    let (a, b) = (run(Runtime::Std), run(Runtime::Embedded));
    assert_eq!(a.len(), b.len());
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(worst <= 1e-12, "largest |u_std - u_embedded| {worst:e} A");
}

/// `[controller.harmonic]` in a configuration file designs with the
/// oscillator states; its numbers are range-checked by name.
#[test]
fn the_config_section_designs_a_harmonic_controller() {
    let text = "[controller.harmonic]\nfundamental_hz = 120.0\nharmonics = [{ order = 1, side = \"input\" }]\nw = [1.0]\nobjective = \"input-free\"\n";
    let cfg = RigConfig::from_toml(text).unwrap();
    let d = amb_rig::controller::design(&cfg, ControllerKind::OfMpc).unwrap();
    assert_eq!(d.model.dims().nd, 3);
    let e = RigConfig::from_toml(&text.replace("order = 1", "order = 17"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("controller.harmonic.harmonics.order"), "{e}");
    let e = RigConfig::from_toml(&text.replace("side = \"input\"", "side = \"sideways\""))
        .unwrap_err()
        .to_string();
    assert!(e.contains("sideways"), "{e}");
}
