//! The `amb-rig design` command: JSON keys, the paper's Tables 2 and 3 at
//! Ts = 1 ms (reference values from DESIGN.md, computed independently), and
//! clear errors for bad arguments.

use std::process::Command;

fn amb_rig(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args(args)
        .output()
        .expect("run amb-rig")
}

fn rel(got: f64, want: f64) -> f64 {
    ((got - want) / want).abs()
}

#[test]
fn design_json_at_1ms_reproduces_tables_2_and_3() {
    let out = amb_rig(&["design", "--ts", "0.001", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    for key in [
        "ts_s",
        "a",
        "b",
        "bd",
        "p",
        "k",
        "closed_loop_pole_abs",
        "rank_eq12",
        "l",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(v["ts_s"].as_f64(), Some(0.001));
    let p = |i: usize, j: usize| v["p"][i][j].as_f64().unwrap();
    let p_ref = [[98338729.0, 805161.0], [805161.0, 10031.0]];
    for (i, row) in p_ref.iter().enumerate() {
        for (j, want) in row.iter().enumerate() {
            assert!(rel(p(i, j), *want) < 2e-3, "P[{i}][{j}] = {}", p(i, j));
        }
    }
    let l_ref = [0.793, 119.16, 28325.2];
    for (i, want) in l_ref.iter().enumerate() {
        let got = v["l"][i][0].as_f64().unwrap();
        assert!(rel(got, *want) < 5e-3, "L[{i}] = {got}");
    }
    assert_eq!(v["rank_eq12"].as_u64(), Some(3));
    for m in v["closed_loop_pole_abs"].as_array().unwrap() {
        assert!(m.as_f64().unwrap() < 1.0);
    }
    // ZOH A[0][0] = cosh(sqrt(k_q/m) Ts)
    let w = (11400.0f64 / 3.41).sqrt();
    assert!(rel(v["a"][0][0].as_f64().unwrap(), (w * 1e-3).cosh()) < 1e-12);
}

#[test]
fn design_table_is_the_default_output() {
    let out = amb_rig(&["design"]);
    assert!(out.status.success());
    let s = String::from_utf8(out.stdout).unwrap();
    assert!(s.contains("Ts = 0.0002 s"), "{s}");
    assert!(s.contains("rank eq (12) = 3"), "{s}");
}

#[test]
fn bad_sample_times_are_clear_errors() {
    for bad in ["-1", "0", "abc", "inf", "NaN"] {
        let out = amb_rig(&["design", "--ts", bad]);
        assert!(!out.status.success(), "--ts {bad} accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--ts"), "--ts {bad}: {err}");
        assert!(!err.contains("panicked"), "--ts {bad}: {err}");
    }
}
