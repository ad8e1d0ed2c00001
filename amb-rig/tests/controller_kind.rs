//! `[controller] kind` selects the controller where `--controller` is not
//! given: a 1-DOF scenario run with `kind = "nonlinear"` is the run of
//! `--controller nonlinear`, the flag overrides the key, a scenario whose
//! runs name their controllers keeps them, `export` refuses
//! the nonlinear kind, a bad value is refused naming the key, and the
//! nonlinear kind with harmonic states is refused naming them.

use std::path::PathBuf;
use std::process::{Command, Output};

fn amb_rig(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args(args)
        .output()
        .expect("run amb-rig")
}

fn config(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("amb-kind-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

#[test]
fn the_key_selects_the_controller_and_the_flag_overrides_it() {
    let nl = config("nl.toml", "[controller]\nkind = \"nonlinear\"\n");
    let nl = nl.to_str().unwrap();
    let by_key = json(&amb_rig(&["run", "fig3", "--config", nl, "--json"]));
    let by_flag = json(&amb_rig(&[
        "run",
        "fig3",
        "--controller",
        "nonlinear",
        "--json",
    ]));
    let default = json(&amb_rig(&["run", "fig3", "--json"]));
    assert_eq!(by_key, by_flag);
    assert_ne!(by_key, default, "the nonlinear run is another run");
    let overridden = json(&amb_rig(&[
        "run",
        "fig3",
        "--config",
        nl,
        "--controller",
        "of-mpc",
        "--json",
    ]));
    assert_eq!(overridden, default);
    // a scenario whose runs name their controllers keeps them: the same
    // figures (the top-level "controller" is the kind the command ran with)
    let own = json(&amb_rig(&["run", "harmonic", "--config", nl, "--json"]));
    let lin = json(&amb_rig(&["run", "harmonic", "--json"]));
    assert_eq!(own["levels"], lin["levels"]);
}

#[test]
fn export_bad_values_and_harmonics_are_refused() {
    let nl = config("nl-export.toml", "[controller]\nkind = \"nonlinear\"\n");
    let out = amb_rig(&[
        "export",
        "--config",
        nl.to_str().unwrap(),
        "--format",
        "json",
        "--out",
        std::env::temp_dir()
            .join("amb-kind-never.json")
            .to_str()
            .unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(err.contains("nonlinear") && err.contains("export"), "{err}");

    let bad = config("bad.toml", "[controller]\nkind = \"linear\"\n");
    let out = amb_rig(&["run", "fig3", "--config", bad.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains("controller.kind") && err.contains("linear"),
        "{err}"
    );

    let harmonic = config(
        "harmonic.toml",
        "[controller]\nkind = \"nonlinear\"\nw = [4e-10, 4e-10, 1.0]\n\
         [controller.harmonic]\nfundamental_hz = 120.0\nw = [1.0]\n\
         harmonics = [{ order = 1, side = \"input\" }]\n",
    );
    let out = amb_rig(&["run", "fig3", "--config", harmonic.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_ne!(out.status.code(), Some(0), "{err}");
    assert!(err.contains("harmonic"), "{err}");
}

#[test]
fn amb_rig_config_shows_the_key_and_reads_back() {
    let out = amb_rig(&["config"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("kind = \"of-mpc\""), "{text}");
    let cfg = amb_rig::config::RigConfig::from_toml(&text).unwrap();
    assert_eq!(cfg, amb_rig::config::RigConfig::default());
    let nl = amb_rig::config::RigConfig::from_toml("[controller]\nkind = \"nonlinear\"\n").unwrap();
    assert_eq!(nl.controller.kind, amb_mpc::ControllerKind::Nonlinear);
    let back = amb_rig::config::RigConfig::from_toml(&nl.to_commented_toml()).unwrap();
    assert_eq!(back, nl);
}
