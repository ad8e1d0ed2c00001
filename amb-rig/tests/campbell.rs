//! `amb-rig campbell`: the finite-element rotor's whirl frequencies on
//! spring bearings against speed, from the command line.

use std::process::Command;

use serde_json::Value;

fn amb_rig(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args(args)
        .output()
        .expect("run amb-rig")
}

fn json(args: &[&str]) -> Value {
    let out = amb_rig(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

/// The acceptance command: 8 ascending frequencies at each of the two
/// speeds. At rest the modes come in degenerate pairs (x and y planes
/// alike); at speed the gyroscopic terms split the pairs into backward
/// (lower) and forward (higher) whirl. The first bending pair lies near
/// 650 Hz, 1.3 times the top speed's 500 Hz; and the translational pair
/// is below the rigid rotor's `sqrt(2 k / m)` (the shaft's flexibility in
/// series with the bearings).
#[test]
fn acceptance_command_prints_the_frequencies() {
    let v = json(&[
        "campbell",
        "--bearing-stiffness",
        "2e6",
        "--speeds-rpm",
        "0,30000",
        "--modes",
        "8",
        "--json",
    ]);
    assert_eq!(v["speeds_rpm"], serde_json::json!([0.0, 30000.0]));
    let f: Vec<Vec<f64>> = serde_json::from_value(v["frequencies_hz"].clone()).unwrap();
    assert_eq!(f.len(), 2);
    for row in &f {
        assert_eq!(row.len(), 8);
        assert!(row.windows(2).all(|w| w[0] <= w[1]), "{row:?}");
        assert!(row[0] > 0.0);
    }
    for pair in f[0].chunks(2) {
        assert!((pair[0] - pair[1]).abs() < 1e-6 * pair[0], "{:?}", f[0]);
    }
    let m = 7850.0 * std::f64::consts::PI * (0.015f64.powi(2) * 0.4 + 0.075f64.powi(2) * 0.03);
    let rigid = (2.0 * 2e6 / m).sqrt() / std::f64::consts::TAU;
    assert!(
        f[0][0] < rigid && f[0][0] > 0.85 * rigid,
        "{} vs {rigid}",
        f[0][0]
    );
    assert!(f[0][4] > 600.0 && f[0][4] < 700.0, "{:?}", f[0]);
    let modes = v["modes"][1].as_array().unwrap();
    let whirl: Vec<&str> = modes.iter().map(|m| m["whirl"].as_str().unwrap()).collect();
    // the conical pair at speed: backward then forward
    assert_eq!(&whirl[2..4], &["backward", "forward"], "{whirl:?}");
    assert!(f[1][3] > f[0][3] && f[1][2] < f[0][2]);
    let nodes = v["nodes_m"].as_array().unwrap().len();
    assert!(modes
        .iter()
        .all(|m| m["shape"].as_array().unwrap().len() == nodes));
}

/// A forward mode crossing the 1x line is a critical speed: at the
/// reported speed the mode's frequency (interpolated) equals rpm / 60.
#[test]
fn critical_speeds_lie_on_the_once_per_revolution_line() {
    let v = json(&["campbell", "--json"]);
    let speeds: Vec<f64> = serde_json::from_value(v["speeds_rpm"].clone()).unwrap();
    assert_eq!(speeds.first(), Some(&0.0));
    assert_eq!(speeds.last(), Some(&30000.0));
    let f: Vec<Vec<f64>> = serde_json::from_value(v["frequencies_hz"].clone()).unwrap();
    let crit = v["critical_speeds"].as_array().unwrap();
    assert!(!crit.is_empty());
    for c in crit {
        let (rpm, k) = (
            c["rpm"].as_f64().unwrap(),
            c["mode"].as_u64().unwrap() as usize,
        );
        let i = speeds.iter().position(|&s| s > rpm).unwrap();
        let t = (rpm - speeds[i - 1]) / (speeds[i] - speeds[i - 1]);
        let fi = f[i - 1][k] + t * (f[i][k] - f[i - 1][k]);
        assert!((fi - rpm / 60.0).abs() < 1e-6 * fi, "{c}: {fi} Hz");
    }
}

#[test]
fn bad_options_are_refused_naming_the_flag() {
    for (args, flag) in [
        (vec!["campbell", "--modes", "0"], "--modes"),
        (vec!["campbell", "--speeds-rpm", "100,50"], "--speeds-rpm"),
        (
            vec!["campbell", "--bearing-stiffness=-1"],
            "--bearing-stiffness",
        ),
        (
            vec!["campbell", "--bearing-stiffness", "nan"],
            "--bearing-stiffness",
        ),
        (
            vec!["campbell", "--bearing-stiffness", "1e300"],
            "--bearing-stiffness 1e300",
        ),
        (vec!["campbell", "--modes", "1000"], "--modes"),
    ] {
        let out = amb_rig(&args);
        // a value out of its range is a usage error, as clap's are (issue 36)
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(flag), "{args:?}: {err}");
    }
}

#[test]
fn out_writes_the_diagram_and_the_shapes() {
    let dir = std::env::temp_dir().join(format!("amb-campbell-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = amb_rig(&["campbell", "--out", dir.to_str().unwrap(), "--modes", "6"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "campbell.json",
        "campbell.png",
        "campbell.svg",
        "mode_shapes.png",
        "mode_shapes.svg",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let svg = std::fs::read_to_string(dir.join("campbell.svg")).unwrap();
    assert!(svg.contains("critical") && svg.contains("frequency [Hz]"));
    std::fs::remove_dir_all(&dir).unwrap();
}
