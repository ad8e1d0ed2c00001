//! `amb-rig certify` (issue 31): the JSON keys, the validation against the
//! embedded BoxQp in the output, the region flag's refusals.

use std::process::Command;

fn rig(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn certify_json_has_the_keys_and_the_run_time_agrees() {
    let out = rig(&["certify", "--json", "--validate", "5000"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "max_iterations",
        "pieces",
        "worst_parameter",
        "region",
        "seconds",
        "exact",
    ] {
        assert!(!v[key].is_null(), "{key}: {v}");
    }
    assert_eq!(v["region"]["names"][0], "q_hat [m]");
    // the default region: 90 % of the 0.5 mm clearance
    assert!((v["region"]["upper"][0].as_f64().unwrap() - 4.5e-4).abs() < 1e-12);
    let val = &v["validation"];
    assert_eq!(val["random"], 5000);
    assert_eq!(val["above_bound"], 0, "{val}");
    assert_eq!(val["single_piece_mismatch"], 0, "{val}");
    assert_eq!(val["at_worst_parameter"], v["max_iterations"]);
    assert_eq!(val["above_bound_f32"], 0, "{val}");
    assert!(v["seconds"].as_f64().unwrap() < 600.0);
}

#[test]
fn a_narrower_region_is_read_and_bad_ones_are_usage_errors() {
    let out = rig(&[
        "certify",
        "--json",
        "--validate",
        "0",
        "--region",
        "v_hat=-0.02:0.02,q_hat=-1e-4:1e-4",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["region"]["upper"][1], 0.02);
    assert!(v["validation"].is_null());
    for bad in ["w=0:1", "q_hat=1:0", "q_hat=0", "q_hat=a:1", "d_hat=-inf:1"] {
        let out = rig(&["certify", "--validate", "0", "--region", bad]);
        assert_eq!(out.status.code(), Some(2), "--region {bad}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--region"), "{bad}: {err}");
    }
}

#[test]
fn the_out_folder_holds_the_pieces_and_the_chosen_map() {
    let dir = std::env::temp_dir().join(format!("amb-certify-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = rig(&[
        "certify",
        "--validate",
        "0",
        "--plot-axes",
        "d_hat,r",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let pieces = std::fs::read_to_string(dir.join("pieces.csv")).unwrap();
    let header = pieces.lines().next().unwrap();
    assert!(header.contains("final_working_set"), "{header}");
    // one row per piece, each working set one letter per decision variable
    let rows: Vec<&str> = pieces.lines().skip(1).collect();
    assert!(!rows.is_empty());
    for r in &rows {
        let set = r.split(',').nth(4).unwrap();
        assert_eq!(set.len(), 12, "{r}");
    }
    assert!(dir.join("certify.png").exists() && dir.join("certificate.json").exists());
    for bad in ["d_hat", "d_hat,d_hat", "x,r"] {
        let out = rig(&[
            "certify",
            "--validate",
            "0",
            "--plot-axes",
            bad,
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(2), "--plot-axes {bad}");
    }
    // without --out the flag would do nothing: refused
    let out = rig(&["certify", "--validate", "0", "--plot-axes", "d_hat,r"]);
    assert_eq!(out.status.code(), Some(2));
}

/// The acceptance's validation: 10^6 seeded random parameters of the
/// default region (the paper's design at 5 A; 10^5 at 1 A to keep the
/// suite's time) and the region's vertices and edges, on the f64 and the
/// f32 run time.
#[test]
fn a_million_parameters_never_exceed_the_certificate() {
    for (u_max, samples) in [(5.0, 1_000_000), (1.0, 100_000)] {
        let mut cfg = amb_rig::config::RigConfig::default();
        cfg.controller.u_max = u_max;
        let region = amb_rig::certify::default_region(&cfg);
        let cert = amb_rig::certify::run(&cfg, &region, 600.0).unwrap();
        let v = amb_rig::certify::validate(&cert, samples, 50, 2026).unwrap();
        assert_eq!(v.random, samples);
        assert!(v.boundary > 900, "{v:?}");
        assert_eq!(v.above_bound, 0, "{u_max} A: {v:?}");
        assert_eq!(v.single_piece_mismatch, 0, "{u_max} A: {v:?}");
        assert_eq!(v.in_no_piece, 0, "{u_max} A: {v:?}");
        assert_eq!(v.above_bound_f32, 0, "{u_max} A: {v:?}");
        assert_eq!(v.at_worst_parameter, cert.max_iterations);
        assert_eq!(
            v.worst_sampled, cert.max_iterations,
            "{u_max} A: a gap {v:?}"
        );
    }
}
