//! Configuration and command-line behaviour of `amb-rig`.

use std::process::Command;

use amb_rig::config::{ConfigError, RigConfig};

fn amb_rig(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args(args)
        .output()
        .expect("run amb-rig")
}

#[test]
fn default_config_round_trips_through_toml() {
    let out = amb_rig(&["config"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let cfg = RigConfig::from_toml(&text).unwrap();
    assert_eq!(cfg, RigConfig::default());
    assert!(text.contains("[controller]") && text.contains("horizon = 12"));
}

#[test]
fn partial_config_overrides_only_what_it_names() {
    let cfg = RigConfig::from_toml("[controller]\nhorizon = 8\n").unwrap();
    assert_eq!(cfg.controller.horizon, 8);
    assert_eq!(cfg.controller.u_max, 5.0);
}

#[test]
fn unknown_keys_and_bad_values_name_the_key() {
    match RigConfig::from_toml("[controller]\nhorizn = 8\n") {
        Err(ConfigError::Parse(m)) => assert!(m.contains("horizn"), "{m}"),
        other => panic!("{other:?}"),
    }
    match RigConfig::from_toml("[controller]\nts = 0.00013\n") {
        Err(ConfigError::Value { key, .. }) => assert_eq!(key, "controller.ts"),
        other => panic!("{other:?}"),
    }
    match RigConfig::from_toml("[controller]\nform = \"smoother\"\n") {
        Err(ConfigError::Parse(m)) => assert!(m.contains("form") && m.contains("predictor"), "{m}"),
        other => panic!("{other:?}"),
    }
    match RigConfig::from_toml("[plant.params]\nmass = -1.0\n") {
        Err(ConfigError::Value { key, value, .. }) => {
            assert_eq!(key, "plant.params.mass");
            assert_eq!(value, "-1");
        }
        other => panic!("{other:?}"),
    }
    match RigConfig::from_toml("[controller]\nhorizon = \"twelve\"\n") {
        Err(ConfigError::Parse(m)) => assert!(m.contains("horizon"), "{m}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn run_json_has_the_documented_keys() {
    let out = amb_rig(&["run", "fig3", "--json", "--timing"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in [
        "scenario",
        "controller",
        "backend",
        "ts_s",
        "levels",
        "solve_time_us",
        "real_time_factor",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    let l = &v["levels"][1];
    for k in [
        "label",
        "settling_time_s",
        "steady_offset_m",
        "peak_displacement_m",
        "d_hat_n",
        "d_applied_n",
        "estimation_ratio",
        "rms_measured_m",
        "rms_estimated_m",
        "max_abs_u_a",
        "steady_control_current_a",
    ] {
        assert!(l.get(k).is_some(), "level missing {k}");
    }
    assert!(v["solve_time_us"]["median"].as_f64().unwrap() > 0.0);
}

#[test]
fn run_writes_trace_metrics_and_plots() {
    let dir = std::env::temp_dir().join(format!("amb-rig-test-{}", std::process::id()));
    let out = amb_rig(&["run", "fig4", "--out", dir.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in ["result.json", "fig4_0.3_A.csv", "fig4_0.3_A.png"] {
        assert!(dir.join(f).is_file(), "missing {f}");
    }
    let csv = std::fs::read_to_string(dir.join("fig4_0.3_A.csv")).unwrap();
    assert!(csv.starts_with("t_s,q_m,y_m,q_hat_m"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_arguments_are_one_line_errors() {
    let out = amb_rig(&["run", "fig9"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("invalid value 'fig9'")
            && err.contains("possible values: fig3")
            && !err.contains("panicked"),
        "{err}"
    );
    let out = amb_rig(&["run", "fig3", "--config", "/nonexistent.toml"]);
    assert!(!out.status.success());
    let out = amb_rig(&["run", "fig3", "--backend", "gurobi"]);
    assert!(!out.status.success());
}

#[test]
fn tables_scenario_prints_the_paper_next_to_amb() {
    let out = amb_rig(&["run", "tables"]);
    assert!(out.status.success());
    let s = String::from_utf8(out.stdout).unwrap();
    assert!(s.contains("98255756") && s.contains("28325"), "{s}");
}

/// A partial table keeps the defaults of the configuration it belongs to:
/// the rotor's electromagnet stays at its 2 A bias (and the k_i, k_q of
/// that bias) when one key of `[rotor.plant.actuator]` is set, and the
/// default configuration round-trips through `amb-rig config`.
#[test]
fn partial_tables_keep_their_section_defaults() {
    let cfg = RigConfig::from_toml("[rotor.plant.actuator]\ncoil_resistance = 0.4\n").unwrap();
    let default = RigConfig::default();
    let a = &cfg.rotor.plant.actuator;
    assert_eq!(a.coil_resistance, 0.4);
    assert_eq!(a.bias_current, 2.0);
    assert_eq!(
        a.force_current_factor,
        default.rotor.plant.actuator.force_current_factor
    );
    assert_eq!(cfg.plant, default.plant);
    let text = RigConfig::default().to_toml();
    assert_eq!(RigConfig::from_toml(&text).unwrap(), default);
}

/// A reader that closes the pipe early (`amb-rig analyse --json | head -c 1`)
/// ends the command quietly with success; a full disk is an error naming
/// standard output, with exit code 1, never a panic.
#[test]
fn closed_pipes_and_full_disks_are_handled() {
    use std::process::{Command, Stdio};
    // analyse --json is about 100 kB, more than a pipe buffers
    let mut child = Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args(["analyse", "--json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    if let Ok(full) = std::fs::File::options().write(true).open("/dev/full") {
        let out = Command::new(env!("CARGO_BIN_EXE_amb-rig"))
            .args(["run", "fig3", "--json"])
            .stdout(full)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(
            err.contains("writing <stdout>") && !err.contains("panicked"),
            "{err}"
        );
    }
}

/// Without `--timing` a result is the same byte for byte on every run (the
/// wall-clock figures are left out); with it they are there.
#[test]
fn results_are_deterministic_without_timing() {
    for name in ["fig3", "rotor-levitate"] {
        let a = amb_rig(&["run", name, "--json"]);
        let b = amb_rig(&["run", name, "--json"]);
        assert!(a.status.success() && b.status.success());
        assert_eq!(a.stdout, b.stdout, "{name}");
        let text = String::from_utf8_lossy(&a.stdout);
        assert!(!text.contains("real_time_factor"), "{name}: {text}");
        let timed = amb_rig(&["run", name, "--json", "--timing"]);
        assert!(String::from_utf8_lossy(&timed.stdout).contains("real_time_factor"));
    }
}

/// Exit codes scripts can trust: 0 success, 1 error, 2 usage, 3 finished
/// but tripped (a touchdown or a divergence).
#[test]
fn exit_codes_say_how_a_command_ended() {
    let code = |args: &[&str]| amb_rig(args).status.code();
    assert_eq!(code(&["run", "fig3"]), Some(0));
    assert_eq!(code(&["frobnicate"]), Some(2));
    assert_eq!(
        code(&["run", "fig3", "--config", "/does/not/exist.toml"]),
        Some(1)
    );
    let path = std::env::temp_dir().join(format!("amb-exit-{}.toml", std::process::id()));
    // 1 kN: far beyond the rig's ~70 N, so the 1-DOF runs touch down
    std::fs::write(&path, "[scenarios]\nfig5_external_force = 1000.0\n").unwrap();
    assert_eq!(
        code(&["run", "fig5", "--config", path.to_str().unwrap()]),
        Some(3)
    );
    let _ = std::fs::remove_file(&path);
}

/// `--out` never mixes results: an earlier amb-rig output is emptied first,
/// anyone else's non-empty folder is refused unless `--force`, and a forced
/// folder is not marked (so that no later run empties it).
#[test]
fn out_folders_are_never_mixed() {
    let base = std::env::temp_dir().join(format!("amb-out-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let ours = base.join("ours");
    let d = ours.to_str().unwrap();
    assert!(amb_rig(&["run", "fig4", "--out", d]).status.success());
    assert!(ours.join("fig4_0.3_A.csv").is_file());
    assert!(amb_rig(&["run", "fig3", "--out", d]).status.success());
    assert!(
        !ours.join("fig4_0.3_A.csv").exists(),
        "fig4's files mixed in"
    );
    assert!(ours.join("fig3_noisy.csv").is_file());

    let theirs = base.join("theirs");
    std::fs::create_dir_all(&theirs).unwrap();
    std::fs::write(theirs.join("notes.txt"), "keep me").unwrap();
    let t = theirs.to_str().unwrap();
    let refused = amb_rig(&["run", "fig3", "--out", t]);
    assert_eq!(refused.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--force"));
    for _ in 0..2 {
        assert!(amb_rig(&["run", "fig3", "--out", t, "--force"])
            .status
            .success());
    }
    assert!(theirs.join("notes.txt").is_file() && theirs.join("fig3_noisy.csv").is_file());

    // a folder of nothing but amb-rig outputs (the README's `run fig5
    // --out out/fig5` before `reproduce` into `out`) is an earlier output;
    // one foreign file among them makes it someone else's
    let parent = base.join("parent");
    let p = parent.to_str().unwrap();
    let sub = parent.join("fig3");
    assert!(
        amb_rig(&["run", "fig3", "-q", "--out", sub.to_str().unwrap()])
            .status
            .success()
    );
    std::fs::write(parent.join("mine.txt"), "keep me").unwrap();
    assert_eq!(amb_rig(&["run", "fig4", "--out", p]).status.code(), Some(1));
    std::fs::remove_file(parent.join("mine.txt")).unwrap();
    assert!(amb_rig(&["run", "fig4", "-q", "--out", p]).status.success());
    assert!(parent.join("fig4_0.3_A.csv").is_file() && !sub.exists());

    // a scenario's folder inside a reproduction is amb-rig's too (the
    // README's `run fig5 --out out/fig5` after `reproduce`)
    let repro = base.join("repro");
    let r = repro.to_str().unwrap();
    assert!(amb_rig(&["reproduce", "-q", "--out", r]).status.success());
    let fig5 = repro.join("fig5");
    assert!(fig5.join("fig5.png").is_file());
    let again = amb_rig(&["run", "fig5", "-q", "--out", fig5.to_str().unwrap()]);
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    assert!(fig5.join("result.json").is_file() && repro.join("report.md").is_file());
    // any other folder in it stays someone else's
    let notes = repro.join("notes");
    std::fs::create_dir_all(&notes).unwrap();
    std::fs::write(notes.join("mine.txt"), "keep me").unwrap();
    let refused = amb_rig(&["run", "fig3", "--out", notes.to_str().unwrap()]);
    assert_eq!(refused.status.code(), Some(1));
    assert!(notes.join("mine.txt").is_file());
    let _ = std::fs::remove_dir_all(&base);
}

/// The documented ranges: `docs/config.md` is the table of `limits.rs`,
/// every limit names a key of the configuration, and `amb-rig config`
/// (defaults with a comment per key) reads back as the defaults.
#[test]
fn every_key_has_a_documented_range() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/config.md");
    if std::env::var_os("AMB_WRITE_DOCS").is_some() {
        std::fs::write(path, amb_rig::limits::markdown()).unwrap();
    }
    let doc = std::fs::read_to_string(path).unwrap();
    assert_eq!(
        doc,
        amb_rig::limits::markdown(),
        "docs/config.md is out of date: rerun this test with AMB_WRITE_DOCS=1"
    );
    // the defaults, with the optional harmonic section present
    let mut with_optional = RigConfig::default();
    with_optional.controller.harmonic = Some(amb_mpc::HarmonicSpec::single(
        120.0,
        1,
        amb_core::harmonic::HarmonicSide::Input,
        1.0,
    ));
    with_optional.rotor.plant.runout = vec![amb_plants::rotor::RunoutHarmonic::track(
        1,
        [1e-6, 1e-6],
        [0.0, 0.0],
    )];
    let table = toml::Table::try_from(with_optional).unwrap();
    for (section, limits) in amb_rig::limits::SECTIONS {
        let arrays = [
            (
                "controller.harmonic.harmonics",
                &table["controller"]["harmonic"]["harmonics"],
            ),
            ("rotor.plant.runout", &table["rotor"]["plant"]["runout"]),
        ];
        if let Some((_, array)) = arrays.iter().find(|(s, _)| s == section) {
            // an array of tables: its entries carry the keys
            let h = array.as_array().unwrap();
            for l in *limits {
                assert!(
                    h[0].as_table().unwrap().contains_key(l.name),
                    "{section}.{}",
                    l.name
                );
            }
            continue;
        }
        let mut t = &table;
        for part in section.split('.') {
            t = t[part].as_table().unwrap();
        }
        for l in *limits {
            // the optional keys are absent from the defaults
            let optional = matches!(l.name, "tau_i" | "bandwidth_hz");
            assert!(optional || t.contains_key(l.name), "{section}.{}", l.name);
            assert!(l.min <= l.max && !l.why.is_empty(), "{section}.{}", l.name);
        }
    }
    let text = RigConfig::default().to_commented_toml();
    assert_eq!(RigConfig::from_toml(&text).unwrap(), RigConfig::default());
    let keys = text
        .lines()
        .filter(|l| !l.starts_with('#') && l.contains(" = "))
        .count();
    let comments = text.lines().filter(|l| l.starts_with("# ")).count();
    assert!(comments >= keys, "{comments} comments for {keys} keys");
}

/// A reproduction that fails half-way (the rotor design, after the 1-DOF
/// scenarios) leaves the earlier complete output as it was, and no
/// partial folder beside it.
#[test]
fn a_failed_reproduction_keeps_the_earlier_output() {
    let base = std::env::temp_dir().join(format!("amb-repro-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).unwrap();
    let out = base.join("out");
    let d = out.to_str().unwrap();
    assert!(amb_rig(&["reproduce", "--out", d]).status.success());
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    // bearings 1 mm from the centre of mass: the tilt is unobservable
    let cfg = base.join("bad.toml");
    std::fs::write(&cfg, "[rotor.plant.rotor]\na = 0.001\nb = 0.001\n").unwrap();
    let failed = amb_rig(&["reproduce", "--out", d, "--config", cfg.to_str().unwrap()]);
    assert_eq!(failed.status.code(), Some(1));
    // the 1-DOF scenarios ran before the rotor failed
    assert!(String::from_utf8_lossy(&failed.stdout).contains("fig3"));
    assert_eq!(
        std::fs::read_to_string(out.join("report.md")).unwrap(),
        report
    );
    assert!(out.join("fig3").join("result.json").is_file());
    let names: Vec<_> = std::fs::read_dir(&base)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains("partial")), "{names:?}");
    let _ = std::fs::remove_dir_all(&base);
}

/// `-v` prints what happened in the runs with its simulated time, `-q`
/// nothing but warnings, `--seed` chooses the sensor noise, and
/// `reproduce --json` prints one object with every scenario's result.
#[test]
fn verbosity_seed_and_reproduce_json() {
    let out = amb_rig(&["-v", "run", "faults"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("faults/sensor dropout (20 ms): t = 0.2002 s: measurement rejected begins"),
        "{err}"
    );
    assert!(err.contains("(from t = 0.2002 s, 100 periods)"), "{err}");
    assert!(err.contains("fallback law"), "{err}");
    assert!(err.contains("touchdown on the backup bearing"), "{err}");
    let quiet = amb_rig(&["-q", "run", "fig3"]);
    assert!(
        quiet.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&quiet.stderr)
    );

    let json = |args: &[&str]| String::from_utf8(amb_rig(args).stdout).unwrap();
    let default = json(&["run", "fig3", "--json"]);
    assert_eq!(
        json(&["run", "fig3", "--json", "--seed", "1"]),
        default,
        "the default seed is 1"
    );
    assert_ne!(json(&["run", "fig3", "--json", "--seed", "2"]), default);

    let base = std::env::temp_dir().join(format!("amb-rj-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let d = base.join("out");
    let out = amb_rig(&["-q", "reproduce", "--json", "--out", d.to_str().unwrap()]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let names: Vec<&str> = v["scenarios"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["scenario"].as_str().unwrap())
        .collect();
    assert_eq!(names, amb_rig::registry::names());
    // both run-ups trip one design by design (decentralised; rigid-model)
    assert_eq!(
        v["tripped"],
        serde_json::json!(["rotor-runup", "rotor-flex-runup"])
    );
    assert!(v["analysis"]["peak_sensitivity"].as_f64().unwrap() > 1.0);
    assert!(d.join("report.md").is_file());
    let _ = std::fs::remove_dir_all(&base);
}

/// Issue 36: the 1 MiB configuration cap is on what is read; a /proc
/// file reports 0 bytes and (pagemap) reads without end, and a FIFO or a
/// device is not a configuration.
#[test]
fn a_configuration_is_bounded_by_what_is_read() {
    let started = std::time::Instant::now();
    for path in ["/proc/self/pagemap", "/dev/zero", "/proc/self/mem"] {
        let r = amb_rig(&["design", "--config", path]);
        assert_eq!(r.status.code(), Some(1), "{path}");
        assert!(
            String::from_utf8_lossy(&r.stderr).contains(path),
            "{}",
            String::from_utf8_lossy(&r.stderr)
        );
    }
    assert!(started.elapsed().as_secs() < 30);
}

/// Issue 36: a table given as an array (`[plant] params = [5.0]`) was
/// read positionally (the array's number taken as the first field); a
/// value that is not a table where the configuration has one is refused,
/// naming the key.
#[test]
fn a_table_given_as_another_type_is_refused() {
    for (text, key, kind) in [
        ("[plant]\nparams = [5.0]\n", "plant.params", "not an array"),
        ("[plant]\nparams = 5.0\n", "plant.params", "not a float"),
        ("plant = [1, 2]\n", "plant", "not an array"),
        (
            "[plant]\ncurrent_loop = true\n",
            "plant.current_loop",
            "not a boolean",
        ),
    ] {
        let e = RigConfig::from_toml(text).unwrap_err().to_string();
        assert!(e.contains(key) && e.contains(kind), "{text}: {e}");
    }
    // inline tables are tables
    let cfg = RigConfig::from_toml("[plant]\nparams = { mass = 3.5 }\n").unwrap();
    assert_eq!(cfg.plant.params.mass, 3.5);
}

/// Issue 36: a subnormal input weight or measurement variance gave
/// "Riccati doubling iteration did not converge"; the range names the key.
#[test]
fn subnormal_weights_are_refused_naming_the_key() {
    for (text, key) in [
        ("[controller]\nv = 1e-310\n", "controller.v"),
        ("[controller]\nr = 1e-310\n", "controller.r"),
    ] {
        let e = RigConfig::from_toml(text).unwrap_err().to_string();
        assert!(e.contains(key) && e.contains("1e-30"), "{text}: {e}");
    }
}
