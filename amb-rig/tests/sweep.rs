//! `amb-rig sweep`: the same result for a seed whatever the thread count,
//! invalid draws reported and not raised, zero spread reproducing the
//! single run, and the command line.

use std::process::Command;

use amb_rig::budget::Budget;
use amb_rig::config::RigConfig;
use amb_rig::sweep::{sweep, Shape, Spread};

fn spread_cfg() -> RigConfig {
    let mut cfg = RigConfig::default();
    cfg.sweep.insert(
        "plant.params.force_current_factor".into(),
        Spread {
            distribution: Shape::Normal,
            percent: Some(5.0),
            absolute: None,
        },
    );
    cfg.sweep.insert(
        "plant.params.bias_current".into(),
        Spread {
            distribution: Shape::Uniform,
            percent: Some(10.0),
            absolute: None,
        },
    );
    cfg
}

fn entry(name: &str) -> &'static amb_rig::registry::Entry {
    amb_rig::registry::find(name).unwrap()
}

#[test]
fn a_seed_gives_the_same_sweep_on_one_thread_and_on_two() {
    let cfg = spread_cfg();
    let one = sweep(&cfg, entry("fig3"), 12, 42, 1, &Budget::default()).unwrap();
    let two = sweep(&cfg, entry("fig3"), 12, 42, 2, &Budget::default()).unwrap();
    assert_eq!(
        serde_json::to_value(&one).unwrap(),
        serde_json::to_value(&two).unwrap()
    );
    let other = sweep(&cfg, entry("fig3"), 12, 43, 2, &Budget::default()).unwrap();
    assert_ne!(one.records[0].values, other.records[0].values);
    // the draws vary and every run ran
    assert_eq!(one.invalid, 0);
    assert!(one.records[0].values != one.records[1].values);
}

#[test]
fn zero_spread_reproduces_the_single_run() {
    // absolute = 0: every run has the configured k_i; the noise-free run
    // of fig3 then settles exactly as `run fig3` does
    let mut cfg = RigConfig::default();
    cfg.sweep.insert(
        "plant.params.force_current_factor".into(),
        Spread {
            distribution: Shape::Normal,
            percent: None,
            absolute: Some(0.0),
        },
    );
    let report = sweep(&cfg, entry("fig3"), 3, 1, 0, &Budget::default()).unwrap();
    let single = entry("fig3")
        .run(
            &RigConfig::default(),
            amb_rig::controller::ControllerKind::OfMpc,
            amb_rig::controller::BackendKind::Fast,
        )
        .unwrap()
        .json(entry("fig3"))
        .unwrap();
    let level = &single["levels"][1];
    assert_eq!(level["label"], "i_d = 0.25 A (noise-free)");
    let name = "i_d = 0.25 A (noise-free): settling_time_s";
    let m = report.metrics.iter().find(|m| m.name == name).unwrap();
    let expected = level["settling_time_s"].as_f64().unwrap();
    assert_eq!((m.min, m.p50, m.max), (expected, expected, expected));
}

#[test]
fn draws_out_of_range_are_counted_not_raised() {
    // a 200 % sigma on the mass: about 30 % of the draws are negative
    let mut cfg = RigConfig::default();
    cfg.sweep.insert(
        "plant.params.mass".into(),
        Spread {
            distribution: Shape::Normal,
            percent: Some(200.0),
            absolute: None,
        },
    );
    let report = sweep(&cfg, entry("fig3"), 40, 5, 0, &Budget::default()).unwrap();
    assert!(
        report.invalid >= 3 && report.invalid < 40,
        "{}",
        report.invalid
    );
    let bad = report
        .records
        .iter()
        .find(|r| r.outcome == "invalid")
        .unwrap();
    assert!(
        bad.error.as_deref().unwrap().contains("plant.params.mass"),
        "{:?}",
        bad.error
    );
    assert_eq!(
        report
            .records
            .iter()
            .filter(|r| r.outcome != "invalid")
            .count(),
        40 - report.invalid
    );
}

#[test]
fn a_sweep_over_the_time_budget_is_refused_before_it_starts() {
    let budget = Budget {
        seconds: 1.0,
        ..Budget::default()
    };
    let e = sweep(&spread_cfg(), entry("rotor-runup"), 1000, 0, 0, &budget)
        .unwrap_err()
        .to_string();
    assert!(e.contains("budget"), "{e}");
}

fn amb_rig(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn the_command_prints_writes_and_refuses() {
    let dir = std::env::temp_dir().join(format!("amb-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("sweep.toml");
    std::fs::write(
        &cfg,
        "[sweep]\n\"plant.params.mass\" = { distribution = \"uniform\", percent = 10.0 }\n",
    )
    .unwrap();
    let c = cfg.to_str().unwrap();
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let r = amb_rig(&[
        "sweep",
        "--scenario",
        "fig3",
        "--runs",
        "6",
        "--config",
        c,
        "--json",
        "--out",
        o,
        "-q",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(v["runs"], 6);
    assert_eq!(v["records"].as_array().unwrap().len(), 6);
    assert_eq!(v["parameters"][0]["key"], "plant.params.mass");
    for f in ["sweep.json", "runs.csv", "histograms.png", "histograms.svg"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert_eq!(csv.lines().count(), 7);
    // no [sweep] section, and a key that is not numeric
    let r = amb_rig(&["sweep", "--scenario", "fig3", "--runs", "2"]);
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("[sweep]"));
    std::fs::write(
        &cfg,
        "[sweep]\n\"controller.form\" = { distribution = \"uniform\", percent = 10.0 }\n",
    )
    .unwrap();
    let r = amb_rig(&["sweep", "--scenario", "fig3", "--runs", "2", "--config", c]);
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("controller.form"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn chunks_of_runs_give_the_sweep_in_any_order() {
    // what a distributed sweep does: tasks run index ranges, the client
    // assembles the report
    let cfg = spread_cfg();
    let whole = sweep(&cfg, entry("fig3"), 7, 9, 0, &Budget::default()).unwrap();
    let mut records = amb_rig::sweep::run_indices(&cfg, entry("fig3"), 9, &[4, 5, 6]).unwrap();
    records.extend(amb_rig::sweep::run_indices(&cfg, entry("fig3"), 9, &[0, 1, 2, 3]).unwrap());
    let assembled = amb_rig::sweep::report(&cfg, entry("fig3"), 7, 9, records.clone()).unwrap();
    assert_eq!(
        serde_json::to_value(&whole).unwrap(),
        serde_json::to_value(&assembled).unwrap()
    );
    // a missing or repeated run is refused
    records.pop();
    assert!(amb_rig::sweep::report(&cfg, entry("fig3"), 7, 9, records).is_err());
}

#[test]
fn a_thread_count_beyond_the_bound_is_refused_with_the_bound() {
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let too_many = amb_study::THREADS_PER_CORE * cores + 1;
    let e = sweep(
        &spread_cfg(),
        entry("fig3"),
        2,
        1,
        too_many,
        &Budget::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains(&format!("--threads {too_many}"))
            && e.contains(&format!("at most {}", too_many - 1)),
        "{e}"
    );
}

/// Issue 36: a thread count beyond 4 per core is a usage error (exit 2),
/// refused before any run, naming the bound.
#[test]
fn too_many_threads_is_a_usage_error() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args([
            "sweep",
            "--scenario",
            "fig3",
            "--runs",
            "3000",
            "--threads",
            "3000",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--threads 3000") && err.contains("cores available"),
        "{err}"
    );
}

/// Issue 36: a sweep none of whose runs was valid exited 0; it finishes
/// (the report is written) and exits 3, as a run that tripped does. With
/// a 400 % sigma on the mass, seed 8 draws two negative masses.
#[test]
fn a_sweep_without_a_valid_run_exits_3() {
    let dir = std::env::temp_dir().join(format!("amb-sweep-invalid-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("sweep.toml");
    std::fs::write(
        &cfg,
        "[sweep]\n\"plant.params.mass\" = { distribution = \"normal\", percent = 400.0 }\n",
    )
    .unwrap();
    let run = |seed: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_amb-rig"))
            .args([
                "sweep",
                "--scenario",
                "fig3",
                "--runs",
                "2",
                "--seed",
                seed,
                "--json",
            ])
            .arg("--config")
            .arg(&cfg)
            .output()
            .unwrap()
    };
    let all_invalid = run("8");
    let v: serde_json::Value = serde_json::from_slice(&all_invalid.stdout).unwrap();
    assert_eq!(v["invalid"], 2, "{v}");
    assert_eq!(all_invalid.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&all_invalid.stderr).contains("no run of the sweep was valid"));
    // one valid run is a result
    let some_valid = run("2");
    let v: serde_json::Value = serde_json::from_slice(&some_valid.stdout).unwrap();
    assert_eq!(v["invalid"], 1, "{v}");
    assert!(some_valid.status.success());
    let _ = std::fs::remove_dir_all(&dir);
}
