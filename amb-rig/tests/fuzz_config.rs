//! Arbitrary configuration text never panics: it parses into a validated
//! configuration or returns a `ConfigError` (bounded, seeded run).

use amb_rig::config::RigConfig;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn config() -> Config {
    Config {
        cases: 2000,
        rng_seed: RngSeed::Fixed(0x00f0_22ed),
        failure_persistence: None,
        ..Config::default()
    }
}

const KEYS: [&str; 24] = [
    "[plant]",
    "[plant.params]",
    "[plant.sensor]",
    "[plant.current_loop]",
    "[controller]",
    "[scenarios]",
    "mass",
    "ts",
    "horizon",
    "q",
    "w",
    "u_max",
    "clearance",
    "[rotor]",
    "[rotor.plant]",
    "[rotor.plant.backup]",
    "[rotor.plant.rotor]",
    "[rotor.plant.actuator]",
    "speed_grid_rpm",
    "stiffness",
    "solver_iterations",
    "physics_step_periods",
    "a",
    "rate_hz",
];

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| format!("{v:e}")),
        any::<i64>().prop_map(|v| v.to_string()),
        "[a-z\"\\[\\], .0-9eE+-]{0,12}",
        prop::collection::vec(any::<f64>(), 0..4).prop_map(|v| format!("{v:?}")),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-0.0".to_string()),
    ]
}

fn line() -> impl Strategy<Value = String> {
    prop_oneof![
        (prop::sample::select(&KEYS[..]), value()).prop_map(|(k, v)| if k.starts_with('[') {
            k.to_string()
        } else {
            format!("{k} = {v}")
        }),
        "[ -~]{0,30}",
    ]
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn arbitrary_toml_never_panics(lines in prop::collection::vec(line(), 0..8)) {
        let text = lines.join("\n");
        match RigConfig::from_toml(&text) {
            Ok(cfg) => prop_assert!(cfg.validate().is_ok()),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    #[test]
    fn arbitrary_bytes_never_panic(text in "\\PC{0,200}") {
        let _ = RigConfig::from_toml(&text);
    }
}

const WORDS: [&str; 16] = [
    "design",
    "config",
    "run",
    "tables",
    "fig9",
    "--ts",
    "--json",
    "--backend",
    "fast",
    "gurobi",
    "--controller",
    "mpc",
    "-1",
    "1e-3",
    "NaN",
    "--",
];

fn cli_config() -> Config {
    Config {
        cases: 48,
        rng_seed: RngSeed::Fixed(0x00c1_1f22),
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(cli_config())]

    /// Random argument vectors: the command exits 0 or with an error, never
    /// with a panic.
    #[test]
    fn arbitrary_arguments_never_panic(args in prop::collection::vec(prop::sample::select(&WORDS[..]), 0..5)) {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_amb-rig")).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        prop_assert!(!err.contains("panicked"), "{args:?}: {err}");
        prop_assert!(out.status.code().is_some(), "{args:?} was killed");
    }
}
