//! Every figure of the pre-redesign snapshot (`tests/snapshots/`, see its
//! README) is reproduced by today's commands: same keys, same strings,
//! numbers within 1e-9 relative (closed-loop spectral radii 1e-6, see
//! `EIGEN`). Keys added since are allowed (the common
//! envelope of `docs/result.schema.json`).

use std::path::Path;
use std::process::Command;

use serde_json::Value;

/// Wall-clock figures, not part of the snapshot.
const TIMING: [&str; 3] = [
    "solve_time_us",
    "real_time_factor",
    "controller_period_median_ns",
];

/// Spectral radii and pole magnitudes of closed loops. The loops of four
/// near-identical bearing axes have clustered eigenvalues, which a
/// double-precision eigensolver determines only to about 1e-7 relative;
/// the snapshot was taken with nalgebra's eigensolver, the code now uses
/// faer's (it caps its iterations), and the two agree to 1.4e-7. These keys
/// are compared to 1e-6 relative, every other number to 1e-9.
const EIGEN: [&str; 5] = [
    "closed_loop_radius",
    "centralised",
    "decentralised",
    "closed_loop_pole_abs",
    "estimator_pole_abs",
];

fn amb_rig(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args(args)
        .output()
        .expect("run amb-rig");
    // 3: the scenario finished but a run tripped (rotor-runup's
    // decentralised run touches down by design)
    assert!(
        matches!(out.status.code(), Some(0 | 3)),
        "amb-rig {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

fn compare(path: &str, want: &Value, got: &Value, errors: &mut Vec<String>) {
    compare_to(path, want, got, 1e-9, errors)
}

fn compare_to(path: &str, want: &Value, got: &Value, rel: f64, errors: &mut Vec<String>) {
    match (want, got) {
        (Value::Object(w), Value::Object(g)) => {
            for (k, wv) in w {
                // wall-clock figures, and scenario descriptions (prose, not
                // figures: rotor-runup's now names what its plot shows)
                if TIMING.contains(&k.as_str()) || k == "description" {
                    continue;
                }
                let rel = if EIGEN.contains(&k.as_str()) {
                    1e-6
                } else {
                    rel
                };
                match g.get(k) {
                    Some(gv) => compare_to(&format!("{path}.{k}"), wv, gv, rel, errors),
                    None => errors.push(format!("{path}.{k}: missing")),
                }
            }
        }
        (Value::Array(w), Value::Array(g)) => {
            if w.len() != g.len() {
                errors.push(format!("{path}: length {} vs {}", g.len(), w.len()));
                return;
            }
            for (i, (wv, gv)) in w.iter().zip(g).enumerate() {
                compare_to(&format!("{path}[{i}]"), wv, gv, rel, errors);
            }
        }
        (Value::Number(w), Value::Number(g)) => {
            let (w, g) = (
                w.as_f64().unwrap_or(f64::NAN),
                g.as_f64().unwrap_or(f64::NAN),
            );
            let tol = rel * w.abs().max(g.abs());
            if (w - g).abs() > tol || w.is_nan() != g.is_nan() {
                errors.push(format!("{path}: {g:e}, snapshot {w:e}"));
            }
        }
        (w, g) if w == g => {}
        (w, g) => errors.push(format!("{path}: {g}, snapshot {w}")),
    }
}

fn check(file: &str, args: &[&str]) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots");
    let text = std::fs::read_to_string(dir.join(file)).expect("snapshot file");
    let want: Value = serde_json::from_str(&text).expect("snapshot JSON");
    let mut got = amb_rig(args);
    // the fault table was a bare array before the JSON results got their
    // common envelope (schema_version, scenario, kind); it is now `cases`
    if want.is_array() {
        got = got["cases"].take();
    }
    // the stability points' radii now sit beside the damping ratios
    if let Some(points) = got.get_mut("stability").and_then(Value::as_array_mut) {
        for p in points {
            for arch in ["decentralised", "centralised"] {
                let radius = p[arch]["spectral_radius"].take();
                p[arch] = radius;
            }
        }
    }
    let mut errors = Vec::new();
    compare(file, &want, &got, &mut errors);
    assert!(
        errors.is_empty(),
        "{} differences:\n{}",
        errors.len(),
        errors.join("\n")
    );
}

#[test]
fn paper_scenarios_unchanged() {
    for name in ["fig3", "fig4", "fig5", "fig7", "tables", "faults"] {
        check(&format!("{name}.json"), &["run", name, "--json"]);
    }
}

/// The centralised design the snapshot was taken with: the rigid model and
/// the `[controller]` weights (the defaults since put the current loops in
/// the model and weight velocity more; `rotor.rs` checks what they give).
const RIGID_CENTRALISED: &str =
    "[rotor.centralised]\ncurrent_loops = false\nq = [5e6, 0.1]\nw = [4e-10, 4e-10, 1.0]\n";

#[test]
fn rotor_scenarios_unchanged() {
    let dir = std::env::temp_dir().join(format!("amb-snapshot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("rigid.toml");
    std::fs::write(&cfg, RIGID_CENTRALISED).unwrap();
    let cfg = cfg.to_str().unwrap();
    for name in ["rotor-levitate", "rotor-load", "rotor-runup"] {
        check(
            &format!("{name}.json"),
            &["run", name, "--config", cfg, "--json"],
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn design_and_analysis_unchanged() {
    check("design.json", &["design", "--json"]);
    check("analyse.json", &["analyse", "--json"]);
}

/// `examples/NAME` of the workspace.
fn example(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

#[test]
fn second_pass_outputs_unchanged() {
    let w = |f: &str| format!("wave3/{f}");
    check(
        &w("bias-schedule.json"),
        &["run", "bias-schedule", "--json"],
    );
    check(
        &w("rotor-flex-runup.json"),
        &["run", "rotor-flex-runup", "--json"],
    );
    check(
        &w("campbell.json"),
        &[
            "campbell",
            "--speeds-rpm",
            "0,10000,30000",
            "--modes",
            "8",
            "--json",
        ],
    );
    check(
        &w("sweep.json"),
        &[
            "sweep",
            "--scenario",
            "fig3",
            "--runs",
            "8",
            "--seed",
            "3",
            "--config",
            &example("sweep.toml"),
            "--json",
        ],
    );
    check(
        &w("sweep-rotor.json"),
        &[
            "sweep",
            "--scenario",
            "rotor-levitate",
            "--runs",
            "2",
            "--config",
            &example("sweep-rotor.toml"),
            "--json",
        ],
    );
    // the ident trace, identified with its coil currents, without them,
    // and replayed
    let dir = std::env::temp_dir().join(format!("amb-snapshot-ident-{}", std::process::id()));
    let out = dir.join("ident");
    check(
        &w("ident.json"),
        &["run", "ident", "--json", "--out", out.to_str().unwrap()],
    );
    let csv = out.join("ident_stepped_sine.csv");
    check(
        &w("identify.json"),
        &["identify", "--data", csv.to_str().unwrap(), "--json"],
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| header[i] != "i1_a" && header[i] != "i2_a")
        .collect();
    let without: String = text
        .lines()
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            keep.iter().map(|&i| cells[i]).collect::<Vec<_>>().join(",") + "\n"
        })
        .collect();
    let csv_u = dir.join("ident_u.csv");
    std::fs::write(&csv_u, without).unwrap();
    check(
        &w("identify_u.json"),
        &["identify", "--data", csv_u.to_str().unwrap(), "--json"],
    );
    let replay_out = dir.join("replay");
    check(
        &w("replay.json"),
        &[
            "replay",
            "--data",
            csv.to_str().unwrap(),
            "--json",
            "--out",
            replay_out.to_str().unwrap(),
        ],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
