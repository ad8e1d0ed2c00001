//! `amb-rig replay`: the design's estimator over a recorded trace gives
//! back, row by row, the estimates the controller computed while it ran;
//! bad traces are refused naming the column or row; NaN rows are counted.

use std::path::{Path, PathBuf};
use std::process::Command;

fn amb_rig(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args(args)
        .output()
        .unwrap()
}

fn column(csv_path: &Path, name: &str) -> Vec<f64> {
    let mut r = csv::Reader::from_path(csv_path).unwrap();
    let i = r.headers().unwrap().iter().position(|h| h == name).unwrap();
    r.records()
        .map(|rec| rec.unwrap()[i].parse().unwrap())
        .collect()
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("amb-replay-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn replaying_a_run_gives_back_its_estimates() {
    let dir = temp("fig7");
    let run = dir.join("run");
    assert!(
        amb_rig(&["run", "fig7", "-q", "--out", run.to_str().unwrap()])
            .status
            .success()
    );
    let trace = run.join("fig7_load_staircase.csv");
    let out = dir.join("replay");
    let r = amb_rig(&[
        "replay",
        "-q",
        "--data",
        trace.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    // the same filter on the same (u, y): the same numbers, bit for bit
    for (a, b) in [
        ("d_hat_n", "d_hat_n"),
        ("q_hat_m", "q_hat_m"),
        ("v_hat_m_per_s", "v_hat_m_per_s"),
    ] {
        let (ran, replayed) = (column(&trace, a), column(&out.join("replay.csv"), b));
        assert_eq!(ran.len(), replayed.len());
        assert_eq!(ran, replayed, "{a}");
    }
    // the load estimate is the mean of the last 1000 rows (0.2 s), and the
    // last level's d_hat of the run (20 N applied; its window holds 999 of
    // them, as the accumulated time falls)
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let d = column(&trace, "d_hat_n");
    let tail = d[d.len() - 1000..].iter().sum::<f64>() / 1000.0;
    assert!((v["load_estimate_n"].as_f64().unwrap() - tail).abs() < 1e-12 * tail);
    let result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("result.json")).unwrap()).unwrap();
    let levels = result["levels"].as_array().unwrap();
    let last = &levels[levels.len() - 1];
    let (load, d_hat) = (
        v["load_estimate_n"].as_f64().unwrap(),
        last["d_hat_n"].as_f64().unwrap(),
    );
    assert!(
        (load - d_hat).abs() < 1e-4 * d_hat.abs(),
        "{load} vs {d_hat}"
    );
    assert_eq!(v["rows"], 26250);
    assert_eq!(v["measurements_non_finite"], 0);
    for f in ["replay.csv", "replay.png", "replay.svg", "result.json"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

fn refused(data: &str, out: &Path) -> String {
    let r = amb_rig(&["replay", "--data", data, "--out", out.to_str().unwrap()]);
    assert_eq!(
        r.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&r.stdout)
    );
    String::from_utf8_lossy(&r.stderr).into_owned()
}

#[test]
fn bad_traces_are_refused_naming_the_column_or_row() {
    let dir = temp("bad");
    let out = dir.join("out");
    let e = refused(&write(&dir, "a.csv", "t_s,y_m\n0,0\n0.0002,0\n"), &out);
    assert!(
        e.contains("missing column(s) u_a") && e.contains("t_s, y_m"),
        "{e}"
    );
    let e = refused(
        &write(
            &dir,
            "b.csv",
            "t_s,y_m,u_a\n0,0,0\n0.0002,0,0\n0.0002,0,0\n",
        ),
        &out,
    );
    assert!(
        e.contains("row 4") && e.contains("time must increase"),
        "{e}"
    );
    let e = refused(
        &write(&dir, "c.csv", "t_s,y_m,u_a\n0,0,0\n0.001,0,0\n"),
        &out,
    );
    assert!(
        e.contains("advances by 0.001 s") && e.contains("0.0002"),
        "{e}"
    );
    let e = refused(
        &write(&dir, "d.csv", "t_s,y_m,u_a\n0,0,0\n0.0002,twelve,0\n"),
        &out,
    );
    assert!(
        e.contains("row 3, column y_m") && e.contains("twelve"),
        "{e}"
    );
    let e = refused(&write(&dir, "e.csv", "t_s,y_m,u_a\n"), &out);
    assert!(e.contains("no data rows"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn nan_rows_are_predicted_through_and_counted() {
    let dir = temp("nan");
    let mut text = String::from("t_s,y_m,u_a\n");
    for k in 0..2000 {
        let y = if (500..510).contains(&k) {
            "NaN".to_string()
        } else if k == 700 {
            "0.5".to_string() // 0.5 m: far beyond the air gap
        } else {
            "1e-6".to_string()
        };
        text.push_str(&format!("{:e},{y},0\n", k as f64 * 2e-4));
    }
    let data = write(&dir, "nan.csv", &text);
    let out = dir.join("out");
    let r = amb_rig(&[
        "replay",
        "-q",
        "--data",
        &data,
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(v["measurements_non_finite"], 10);
    assert_eq!(v["measurements_out_of_range"], 1);
    assert!(v["load_estimate_n"].as_f64().unwrap().is_finite());
    let used = column(&out.join("replay.csv"), "measurement_used");
    assert_eq!(used.iter().filter(|u| **u == 0.0).count(), 11);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A file that cannot be read says reading, a malformed one names its
/// record (issue 36: both were reported as "writing FILE").
#[test]
fn unreadable_and_malformed_traces_say_so() {
    let dir = std::env::temp_dir().join(format!("amb-replay-read-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let missing = dir.join("missing.csv");
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "t_s,y_m,u_a\n0,0,0\n0.0002,0\n").unwrap();
    for (file, want) in [(&missing, "reading"), (&bad, "record")] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_amb-rig"))
            .args(["replay", "--data", file.to_str().unwrap(), "--out"])
            .arg(dir.join("out"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains(want) && !err.contains("writing"), "{err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Issue 36: a dead sensor (every measurement of the load estimate's
/// window rejected) and a current of 1e308 A were replayed to a result
/// with exit 0 (a load of 0.0 N, and of -1.4e301 N); both are refused,
/// naming why, and nothing is written.
#[test]
fn a_dead_sensor_or_an_impossible_current_is_refused() {
    let dir = temp("dead");
    let out = dir.join("out");
    let trace = |y_dead_from: usize, big_u_at: Option<usize>| {
        let mut text = String::from("t_s,y_m,u_a\n");
        for k in 0..3000 {
            let y = if k >= y_dead_from { "NaN" } else { "1e-6" };
            let u = if big_u_at == Some(k) { "1e308" } else { "0.01" };
            text.push_str(&format!("{:e},{y},{u}\n", k as f64 * 2e-4));
        }
        text
    };
    let e = refused(&write(&dir, "dead.csv", &trace(0, None)), &out);
    assert!(
        e.contains("no measurement of the last 1000 rows")
            && e.contains("3000 of the trace's 3000"),
        "{e}"
    );
    // dead for the last 0.3 s: the same
    let e = refused(&write(&dir, "late.csv", &trace(1500, None)), &out);
    assert!(e.contains("1500 of the trace's 3000"), "{e}");
    let e = refused(&write(&dir, "big.csv", &trace(3000, Some(99))), &out);
    assert!(
        e.contains("u_a = 1e308 A at row 101") && e.contains("100 times"),
        "{e}"
    );
    assert!(!out.exists());
    // one live measurement in the window is enough to replay
    let r = amb_rig(&[
        "replay",
        "-q",
        "--data",
        &write(&dir, "live.csv", &trace(2999, None)),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 36: input files are bounded by what is read, not by the size
/// the file system reports (a /proc file reports 0 bytes), and a binary
/// file's "header" is not echoed whole.
#[test]
fn data_files_are_bounded_by_what_is_read() {
    let dir = temp("bounded");
    let out = dir.join("out");
    let mut text = String::from("t_s,y_m,u_a\n");
    for _ in 0..=amb_rig::data::MAX_DATA_ROWS {
        text.push_str("0,0,0\n");
    }
    let e = refused(&write(&dir, "long.csv", &text), &out);
    assert!(e.contains("more than 2000000 rows"), "{e}");
    // a device that never ends: refused at the byte bound, its message short
    let r = amb_rig(&[
        "replay",
        "--data",
        "/dev/zero",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(1));
    assert!(r.stderr.len() < 400, "{}", r.stderr.len());
    let _ = std::fs::remove_dir_all(&dir);
}
