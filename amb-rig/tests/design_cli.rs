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
    // one message for every bad value, naming the range; -inf is a value,
    // not a flag
    for bad in ["-1", "0", "abc", "inf", "-inf", "NaN", "10", "0.5", "1e308"] {
        let out = amb_rig(&["design", "--ts", bad]);
        assert!(!out.status.success(), "--ts {bad} accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--ts"), "--ts {bad}: {err}");
        assert!(
            err.contains("at most 0.01 s") || err.contains("is not a number"),
            "--ts {bad}: {err}"
        );
        assert!(!err.contains("panicked"), "--ts {bad}: {err}");
    }
}

#[test]
fn a_sample_time_off_the_plant_period_is_refused_alike_on_the_line_and_in_a_file() {
    // 125 us is not a multiple of the 50 us plant period (20 kHz)
    let out = amb_rig(&["design", "--ts", "0.000125"]);
    assert!(!out.status.success(), "--ts 0.000125 accepted");
    let line = String::from_utf8_lossy(&out.stderr).to_string();
    let dir = std::env::temp_dir().join(format!("amb-ts-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("ts.toml");
    std::fs::write(&cfg, "[controller]\nts = 0.000125\n").unwrap();
    let out = amb_rig(&["design", "--config", cfg.to_str().unwrap()]);
    assert!(!out.status.success(), "controller.ts = 0.000125 accepted");
    let file = String::from_utf8_lossy(&out.stderr).to_string();
    for err in [&line, &file] {
        assert!(err.contains("controller.ts"), "{err}");
        assert!(
            err.contains("plant period") && err.contains("50 us"),
            "{err}"
        );
    }
    // and a multiple of it is accepted either way (the paper's 1 ms)
    assert!(amb_rig(&["design", "--ts", "0.001"]).status.success());
}

/// `P` of the discrete Riccati equation (eq 18) for `A`, `B` (2 states, 1
/// input) and `Q = diag(q)`, `R = r`, by iterating the Riccati difference
/// equation from `P = Q` to its fixed point: independent of the library's
/// solver (structure-preserving doubling and refinement).
fn riccati_by_iteration(a: [[f64; 2]; 2], b: [f64; 2], q: [f64; 2], r: f64) -> [[f64; 2]; 2] {
    let mut p = [[q[0], 0.0], [0.0, q[1]]];
    for _ in 0..200_000 {
        // A'PA - A'PB (R + B'PB)^-1 B'PA + Q
        let pb = [
            p[0][0] * b[0] + p[0][1] * b[1],
            p[1][0] * b[0] + p[1][1] * b[1],
        ];
        let s = r + b[0] * pb[0] + b[1] * pb[1];
        let bpa = [
            pb[0] * a[0][0] + pb[1] * a[1][0],
            pb[0] * a[0][1] + pb[1] * a[1][1],
        ];
        let mut next = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                let mut apa = 0.0;
                for k in 0..2 {
                    for l in 0..2 {
                        apa += a[k][i] * p[k][l] * a[l][j];
                    }
                }
                next[i][j] = apa - bpa[i] * bpa[j] / s + if i == j { q[i] } else { 0.0 };
            }
        }
        let change = (0..4)
            .map(|n| (next[n / 2][n % 2] - p[n / 2][n % 2]).abs())
            .fold(0.0, f64::max);
        p = next;
        if change <= 1e-13 * p[0][0].abs() {
            break;
        }
    }
    p
}

/// The design pipeline reads the configuration: `[controller] q` changes
/// the printed design, `P` and `K` are those of the configured weights
/// (checked by an independent Riccati iteration), and `run tables` prints
/// the same design.
#[test]
fn design_follows_the_config_and_tables_agree() {
    let path = std::env::temp_dir().join(format!("amb-design-{}.toml", std::process::id()));
    std::fs::write(&path, "[controller]\nq = [1e6, 0.1]\n").unwrap();
    let file = path.to_str().unwrap();
    let json = |args: &[&str]| -> serde_json::Value {
        let out = amb_rig(args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let d = json(&["design", "--config", file, "--json"]);
    let default = json(&["design", "--json"]);
    let t = json(&["run", "tables", "--config", file, "--json"]);
    let _ = std::fs::remove_file(&path);

    let m = |v: &serde_json::Value, i: usize, j: usize| v[i][j].as_f64().unwrap();
    assert_eq!(m(&d["q"], 0, 0), 1e6);
    assert_eq!(m(&d["q"], 1, 1), 0.1);
    assert_eq!(d["horizon"], 12);
    assert_eq!(d["u_max"], 5.0);
    assert_eq!(d["form"], "predictor");
    assert_eq!(d["disturbance_model"], "input");
    assert_eq!(m(&d["w"], 2, 2), 1.0);
    assert_eq!(m(&d["v"], 0, 0), 4e-10);

    let a = [
        [m(&d["a"], 0, 0), m(&d["a"], 0, 1)],
        [m(&d["a"], 1, 0), m(&d["a"], 1, 1)],
    ];
    let b = [m(&d["b"], 0, 0), m(&d["b"], 1, 0)];
    let p = riccati_by_iteration(a, b, [1e6, 0.1], 1.0);
    for (i, j) in [(0, 0), (0, 1), (1, 1)] {
        assert!(
            rel(m(&d["p"], i, j), p[i][j]) < 1e-6,
            "P[{i}][{j}] = {} vs {}",
            m(&d["p"], i, j),
            p[i][j]
        );
    }
    // K = (R + B'PB)^-1 B'PA
    let pb = [
        p[0][0] * b[0] + p[0][1] * b[1],
        p[1][0] * b[0] + p[1][1] * b[1],
    ];
    let s = 1.0 + b[0] * pb[0] + b[1] * pb[1];
    for (j, (a0, a1)) in a[0].iter().zip(&a[1]).enumerate() {
        let k = (pb[0] * a0 + pb[1] * a1) / s;
        assert!(rel(m(&d["k"], 0, j), k) < 1e-6, "K[{j}]");
    }
    // a smaller position weight gives a smaller gain than the paper's
    assert!(m(&d["k"], 0, 0) < m(&default["k"], 0, 0));
    // run tables shows the same design at the controller rate
    assert_eq!(t["at_controller_rate"]["p"], d["p"]);
    assert_eq!(t["at_controller_rate"]["k"], d["k"]);
}

/// `design` on the paper's configuration at the paper's 1 ms prints
/// Tables 2-3 beside its own values with the L_x1 note (JSON: the
/// `paper_tables` key); another configuration gets no such block.
#[test]
fn design_shows_the_papers_tables_beside_its_own() {
    let run = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_amb-rig"))
            .args(args)
            .output()
            .unwrap();
        assert!(out.status.success());
        String::from_utf8(out.stdout).unwrap()
    };
    let text = run(&["design", "--ts", "0.001"]);
    assert!(text.contains("Tables 2-3 beside this design"), "{text}");
    assert!(
        text.contains("| P11 (Table 3) | 98255756 | 98338729 |"),
        "{text}"
    );
    assert!(text.contains("| L_x1 (Table 2) | 1 | 0.793 |"), "{text}");
    assert!(text.contains("L_x1: the paper prints 1"), "{text}");
    let json: serde_json::Value =
        serde_json::from_str(&run(&["design", "--ts", "0.001", "--json"])).unwrap();
    assert_eq!(json["paper_tables"]["paper_l"][2], 28325.0);
    assert!(run(&["design"]).contains("design --ts 0.001` prints them"));
    let path = std::env::temp_dir().join(format!("amb-design-{}.toml", std::process::id()));
    std::fs::write(&path, "[controller]\nq = [1e6, 0.1]\n").unwrap();
    let other = run(&[
        "design",
        "--ts",
        "0.001",
        "--config",
        path.to_str().unwrap(),
    ]);
    assert!(!other.contains("Table 3"), "{other}");
    let _ = std::fs::remove_file(&path);
}
