//! `amb-rig identify` on data from the nonlinear plant (`run ident`, the
//! paper's sensor noise): k_i and k_q within 2 % of the linearisation of
//! eq (2) at the plant's actual bias, computed here from the geometry; the
//! 95 % intervals are informative; with the plant at 0.4 A the values are
//! those of 0.4 A, not the design's 0.5 A.

use std::path::{Path, PathBuf};
use std::process::Command;

use amb_rig::config::RigConfig;

fn amb_rig(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args(args)
        .output()
        .unwrap()
}

fn record(name: &str, config: Option<&str>) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("amb-ident-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("rig.toml");
    std::fs::write(&cfg, config.unwrap_or("")).unwrap();
    let out = dir.join("run");
    let r = amb_rig(&[
        "run",
        "ident",
        "-q",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    (cfg, out.join("ident_stepped_sine.csv"))
}

fn identify(cfg: &Path, trace: &Path) -> serde_json::Value {
    let r = amb_rig(&[
        "identify",
        "--json",
        "--config",
        cfg.to_str().unwrap(),
        "--data",
        trace.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    serde_json::from_slice(&r.stdout).unwrap()
}

fn check(v: &serde_json::Value, key: &str, truth: f64) {
    let (x, ci) = (
        v[key].as_f64().unwrap(),
        v[format!("{key}_ci95")].as_f64().unwrap(),
    );
    assert!((x / truth - 1.0).abs() < 0.02, "{key} = {x} vs {truth}");
    // an informative interval (its width is statistical only: the ~1 %
    // the nonlinearity of eq (2) leaves in k_q is not in it)
    assert!(ci > 0.0 && ci < 0.05 * truth, "{key} ci {ci}");
}

#[test]
fn identifies_the_actual_bias_from_noisy_closed_loop_data() {
    let cfg = RigConfig::default();
    let p = &cfg.plant.params;
    let (k_i, k_q) = p.linearised_factors(p.bias_current);
    let (cfg_path, trace) = record("nominal", None);
    let v = identify(&cfg_path, &trace);
    check(&v, "force_current_factor", k_i);
    check(&v, "negative_stiffness", k_q);
    assert_eq!(v["mass_source"], "identified");
    let m = v["mass"].as_f64().unwrap();
    assert!((m / p.mass - 1.0).abs() < 0.02, "mass {m}");

    // the plant at 0.4 A, the design still at Table 1's 0.5 A values
    let (cfg_path, trace) = record("bias", Some("[plant.params]\nbias_current = 0.4\n"));
    let v = identify(&cfg_path, &trace);
    let (k_i4, k_q4) = p.linearised_factors(0.4);
    check(&v, "force_current_factor", k_i4);
    check(&v, "negative_stiffness", k_q4);
    assert!((v["configured"]["force_current_factor"].as_f64().unwrap() - 13.65).abs() < 1e-12);
}

#[test]
fn data_without_a_current_is_refused() {
    let dir = std::env::temp_dir().join(format!("amb-ident-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("y_only.csv");
    std::fs::write(&p, "t_s,y_m\n0,0\n0.0002,0\n").unwrap();
    let r = amb_rig(&["identify", "--data", p.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("no control current"));
}
