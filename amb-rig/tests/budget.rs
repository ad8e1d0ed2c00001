//! The cost budget (issue 18): a command estimated to exceed its time or
//! memory budget is refused before it starts, naming the keys; one that
//! runs past the time budget is stopped; every accepted configuration
//! finishes (completes or stops at the deadline) within its budget.

use std::time::Instant;

use amb_rig::budget::{estimate, Budget, Deadline};
use amb_rig::config::RigConfig;
use amb_rig::controller::{BackendKind, ControllerKind};
use amb_rig::error::RigError;
use amb_rig::registry;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn refusal(toml: &str, scenario: &str, backend: BackendKind, budget: Budget) -> String {
    let cfg = RigConfig::from_toml(toml).unwrap();
    let e = registry::find(scenario).unwrap();
    match estimate(&cfg, e, ControllerKind::OfMpc, backend)
        .unwrap()
        .check(&budget)
    {
        Err(RigError::Budget(m)) => m,
        other => panic!("{toml} {scenario}: {other:?}"),
    }
}

#[test]
fn expensive_configurations_are_refused_before_they_start_naming_the_keys() {
    let budget = Budget::default();
    // the dense interior point at N = 1000: about 10 s per period, 6000 periods
    let m = refusal(
        "[controller]\nhorizon = 1000\n",
        "fig3",
        BackendKind::Clarabel,
        budget,
    );
    assert!(
        m.contains("controller.horizon") && m.contains("clarabel"),
        "{m}"
    );
    // a 1 us controller period at a 1 MHz loop with N = 1000: 7e6 periods
    let m = refusal(
        "[plant.current_loop]\nrate_hz = 1000000.0\n[controller]\nts = 0.000001\nhorizon = 1000\n",
        "fig7",
        BackendKind::Fast,
        budget,
    );
    assert!(m.contains("controller.ts"), "{m}");
    // 31 centralised rotor designs of 4000 variables: time and memory
    let m = refusal(
        "[controller]\nhorizon = 1000\n",
        "rotor-load",
        BackendKind::Fast,
        budget,
    );
    assert!(m.contains("rotor.speed_grid_rpm"), "{m}");
    // a tight budget names the plant keys of a fine integration
    let m = refusal(
        "[plant]\nsubsteps = 100\n[plant.current_loop]\nrate_hz = 1000000.0\n",
        "fig7",
        BackendKind::Fast,
        Budget {
            seconds: 10.0,
            ..Budget::default()
        },
    );
    assert!(m.contains("plant.substeps") && m.contains("rate_hz"), "{m}");
}

#[test]
fn the_default_reproduction_is_far_inside_the_budget() {
    let cfg = RigConfig::default();
    let total: f64 = registry::entries()
        .map(|e| {
            estimate(&cfg, e, ControllerKind::OfMpc, BackendKind::Fast)
                .unwrap()
                .seconds()
        })
        .sum();
    // the whole reproduction takes about three seconds here
    assert!(total < 30.0, "{total} s");
}

#[test]
fn a_run_past_the_deadline_is_stopped_with_a_budget_error() {
    // N = 500 with the bound binding every period: about two minutes
    let cfg = RigConfig::from_toml("[controller]\nhorizon = 500\nu_max = 0.3\n").unwrap();
    let e = registry::find("fig7").unwrap();
    let start = Instant::now();
    let _deadline = Deadline::start(1.0);
    match e.run(&cfg, ControllerKind::OfMpc, BackendKind::Fast) {
        Err(RigError::Budget(m)) => assert!(m.contains("controller.horizon"), "{m}"),
        other => panic!("{:?}", other.map(|_| "finished")),
    }
    // one check every 1024 plant steps: a few controller periods late at most
    assert!(start.elapsed().as_secs_f64() < 10.0);
}

/// Prints the estimate beside the wall time of each scenario (how the
/// per-unit costs in `budget.rs` were set).
#[test]
#[ignore]
fn calibrate() {
    for (toml, name) in [
        ("", "fig3"),
        ("", "fig7"),
        ("", "faults"),
        ("", "rotor-load"),
        ("", "rotor-runup"),
        ("[plant.current_loop]\nrate_hz = 1000000.0\n", "fig7"),
        ("[plant]\nsubsteps = 50\n", "fig7"),
        ("[controller]\nhorizon = 200\n", "fig7"),
        ("[controller]\nhorizon = 1000\n", "fig3"),
        ("[controller]\nhorizon = 60\n", "rotor-load"),
        (
            "[rotor.plant]\nmax_substep_spin_angle = 0.001\n",
            "rotor-runup",
        ),
        ("[rotor.plant]\nsolver_iterations = 64\n", "rotor-load"),
        ("", "fig7-nl"),
        ("", "large-stroke"),
        ("[controller]\nhorizon = 60\n", "fig7-nl"),
        ("[controller]\nhorizon = 150\n", "fig3-nl"),
    ] {
        let cfg = RigConfig::from_toml(toml).unwrap();
        let e = registry::find(name).unwrap();
        let est = estimate(&cfg, e, ControllerKind::OfMpc, BackendKind::Fast)
            .unwrap()
            .seconds();
        let t = Instant::now();
        e.run(&cfg, ControllerKind::OfMpc, BackendKind::Fast)
            .unwrap();
        let wall = t.elapsed().as_secs_f64();
        eprintln!(
            "{name:12} {:50} estimate {est:8.3} s, wall {wall:8.3} s",
            toml.replace('\n', " ")
        );
    }
}

fn fuzz_config() -> Config {
    Config {
        cases: 40,
        rng_seed: RngSeed::Fixed(0x00b0_d9e7),
        failure_persistence: None,
        ..Config::default()
    }
}

/// The time budget of each fuzzed command \[s\].
const FUZZ_BUDGET: f64 = 1.0;

proptest! {
    #![proptest_config(fuzz_config())]

    /// Random loop rates, substeps, horizons, bounds, periods, bias
    /// currents and speed grids: each accepted configuration is either
    /// refused by its estimate or finishes inside its budget (completing,
    /// or stopped at the deadline), and none panics.
    #[test]
    fn accepted_configurations_finish_within_their_budget(
        rate in prop::sample::select(&[1e3, 5e3, 2e4, 1e5, 1e6][..]),
        substeps in 1usize..=100,
        horizon in 1usize..=400,
        u_max in 0.01f64..20.0,
        ratio in 1usize..=20,
        bias in 0.001f64..3.0,
        grid in prop::collection::vec(0.0f64..60_000.0, 1..6),
        scenario in prop::sample::select(&["fig3", "fig5", "faults", "rotor-levitate"][..]),
    ) {
        let mut grid = grid;
        grid.sort_by(f64::total_cmp);
        grid.dedup();
        let toml = format!(
            "[plant]\nsubsteps = {substeps}\n[plant.current_loop]\nrate_hz = {rate:e}\n\
             [plant.params]\nbias_current = {bias:e}\n\
             [controller]\nts = {ts:e}\nhorizon = {horizon}\nu_max = {u_max:e}\n\
             [rotor]\nspeed_grid_rpm = {grid:?}\n[rotor.plant.actuator]\nbias_current = {bias:e}\n",
            ts = ratio as f64 / rate,
        );
        let Ok(cfg) = RigConfig::from_toml(&toml) else { return Ok(()) };
        let e = registry::find(scenario).unwrap();
        let budget = Budget { seconds: FUZZ_BUDGET, ..Budget::default() };
        let Ok(est) = estimate(&cfg, e, ControllerKind::OfMpc, BackendKind::Fast) else { return Ok(()) };
        if est.check(&budget).is_err() {
            return Ok(());
        }
        let start = Instant::now();
        let _deadline = Deadline::start(FUZZ_BUDGET);
        match e.run(&cfg, ControllerKind::OfMpc, BackendKind::Fast) {
            Ok(_) | Err(RigError::Budget(_)) => {}
            // a design that does not exist for these values is an answer too
            Err(RigError::Core(_) | RigError::Mpc(_) | RigError::Estimator(_)) => {}
            Err(other) => prop_assert!(false, "{toml}: {other}"),
        }
        let wall = start.elapsed().as_secs_f64();
        prop_assert!(wall < FUZZ_BUDGET + 2.0, "{toml}: {wall} s");
    }
}

#[test]
fn a_small_budget_is_printed_with_its_digits() {
    // issue 35: "--time-budget 0.01" printed "estimated 0.0 s (budget 0.0 s)"
    let m = refusal(
        "",
        "fig7",
        BackendKind::Fast,
        Budget {
            seconds: 0.01,
            ..Budget::default()
        },
    );
    assert!(m.contains("budget 0.010 s"), "{m}");
    assert!(!m.contains("0.0 s"), "{m}");
}
