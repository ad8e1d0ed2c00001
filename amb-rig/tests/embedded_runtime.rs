//! The exported design on the `no_std` run time, in closed loop on the
//! nonlinear rig (`run NAME --runtime embedded`): Figs 3, 5 and 7 give the
//! std controller's input in every period to 1e-12 A, and the exported
//! files are what `amb-embedded`'s tests compile and load.

use amb_rig::config::RigConfig;
use amb_rig::controller::{BackendKind, ControllerKind, Runtime};
use amb_rig::entry::Kind;
use amb_rig::registry::{self, Outcome};

fn inputs(name: &str, runtime: Runtime) -> Vec<Vec<f64>> {
    let entry = registry::find(name).unwrap();
    match entry
        .run_on(
            &RigConfig::default(),
            ControllerKind::OfMpc,
            BackendKind::Fast,
            runtime,
        )
        .unwrap()
    {
        Outcome::Paper { runs, .. } => runs
            .iter()
            .map(|r| r.result.samples.iter().map(|s| s.u).collect())
            .collect(),
        _ => unreachable!(),
    }
}

#[test]
fn figs_3_5_7_match_the_std_controller_period_by_period() {
    for name in ["fig3", "fig5", "fig7"] {
        let (a, b) = (inputs(name, Runtime::Std), inputs(name, Runtime::Embedded));
        assert_eq!(a.len(), b.len());
        let mut worst = 0.0f64;
        let mut periods = 0;
        for (ra, rb) in a.iter().zip(&b) {
            assert_eq!(ra.len(), rb.len(), "{name}");
            for (x, y) in ra.iter().zip(rb) {
                worst = worst.max((x - y).abs());
                periods += 1;
            }
        }
        eprintln!("{name}: {periods} periods, largest |u_std - u_embedded| = {worst:e} A");
        assert!(worst <= 1e-12, "{name}: {worst}");
    }
}

/// `amb-embedded/tests/data/` holds the default configuration's export as
/// bytes and as Rust source; `amb-embedded`'s own test compiles the source
/// and checks it against the bytes. Here: both are today's export
/// (`AMB_WRITE_DOCS=1` rewrites them).
#[test]
fn the_committed_exports_are_todays() {
    let a = amb_rig::export::artefact(&RigConfig::default(), ControllerKind::OfMpc).unwrap();
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../amb-embedded/tests/data");
    let (bin, rs, rs32) = (
        format!("{dir}/paper_design.bin"),
        format!("{dir}/paper_design.rs"),
        format!("{dir}/paper_design_f32.rs"),
    );
    if std::env::var_os("AMB_WRITE_DOCS").is_some() {
        std::fs::create_dir_all(dir).unwrap();
        std::fs::write(&bin, a.to_bytes()).unwrap();
        std::fs::write(&rs, a.to_rust()).unwrap();
        std::fs::write(&rs32, a.to_rust_f32()).unwrap();
    }
    assert_eq!(
        std::fs::read_to_string(&rs32).unwrap(),
        a.to_rust_f32(),
        "rerun with AMB_WRITE_DOCS=1"
    );
    assert_eq!(
        std::fs::read(&bin).unwrap(),
        a.to_bytes(),
        "rerun with AMB_WRITE_DOCS=1"
    );
    assert_eq!(
        std::fs::read_to_string(&rs).unwrap(),
        a.to_rust(),
        "rerun with AMB_WRITE_DOCS=1"
    );
}

/// `amb-rig export` for the default configuration: the keys the issue
/// names, validated against `docs/design.schema.json`, with every matrix
/// of the shape its dims give; the JSON reads back as the same artefact.
#[test]
fn export_json_validates_and_reads_back() {
    let dir = std::env::temp_dir().join(format!("amb-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("d.json");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args(["export", "--out", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&path).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let schema: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../docs/design.schema.json"
        ))
        .unwrap(),
    )
    .unwrap();
    let validator = jsonschema::validator_for(&schema).unwrap();
    let errors: Vec<String> = validator.iter_errors(&v).map(|e| e.to_string()).collect();
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(v["schema_version"], 2);
    assert_eq!(v["ts_s"], 0.0002);
    assert_eq!(v["horizon"], 12);
    // Table 2-3's design at 5 kHz; independent figures in the issue
    let near = |key: &serde_json::Value, want: &[f64], rel: f64| {
        let got: Vec<f64> = key
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(want) {
            assert!(((g - w) / w).abs() < rel, "{got:?} vs {want:?}");
        }
    };
    near(&v["estimator"]["gain"], &[0.6525, 108.69, 30374.9], 1e-4);
    near(&v["lq_gain"], &[3184.08, 39.804], 1e-5);
    let (nx, nu, ny, nd) = (2, 1, 1, 1);
    let (na, nz) = (nx + nd, 12 * nu);
    for (key, len) in [
        (&v["estimator"]["corrected"], (na + ny) * (na + nu + 2 * ny)),
        (&v["target"]["t_r"], (nx + nu) * ny),
        (&v["qp"]["h_inv"], nz * nz),
        (&v["qp"]["hinv_f"], nz * nx),
        (&v["model"]["a"], nx * nx),
    ] {
        assert_eq!(key.as_array().unwrap().len(), len);
    }
    let back: amb_mpc::DesignArtefact = serde_json::from_str(&text).unwrap();
    let a = amb_rig::export::artefact(&RigConfig::default(), ControllerKind::OfMpc).unwrap();
    assert_eq!(back, a);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The f32 run time (a single-precision FPU) in closed loop: Figs 3, 5 and
/// 7's figures within 1 % of the f64 run time's (the acceptance),
/// and its input beside the f64 one's on the same measurements.
#[test]
fn figs_3_5_7_on_the_f32_run_time_are_within_1_percent_of_f64() {
    use amb_rig::simulate::simulate_on;
    let cfg = RigConfig::default();
    for name in ["fig3", "fig5", "fig7"] {
        let entry = registry::find(name).unwrap();
        let Kind::Paper(p) = entry.kind else {
            unreachable!()
        };
        let scenario = (p.build)(&cfg).unwrap();
        let run = |rt| {
            simulate_on(
                &cfg,
                &scenario,
                ControllerKind::OfMpc,
                BackendKind::Fast,
                rt,
            )
            .unwrap()
        };
        let ((r64, runs64), (r32, _)) = (run(Runtime::Embedded), run(Runtime::EmbeddedF32));
        assert!(r32.touchdowns.is_empty() && r32.divergences.is_empty());
        let mut checked = 0;
        for (a, b) in r64.levels.iter().zip(&r32.levels) {
            assert_eq!(a.label, b.label);
            // a figure within 1 %, or within an absolute floor where it is
            // near zero: 0.01 um of offset, 0.01 N of estimate, 1 ms of
            // settling
            let close = |x: Option<f64>, y: Option<f64>, floor: f64| match (x, y) {
                (Some(x), Some(y)) => (x - y).abs() <= (0.01 * x.abs()).max(floor),
                (None, None) => true,
                _ => false,
            };
            assert!(
                close(a.steady_offset_m, b.steady_offset_m, 1e-8),
                "{name} {}: offset {:?} vs {:?}",
                a.label,
                a.steady_offset_m,
                b.steady_offset_m
            );
            assert!(
                close(a.d_hat_n, b.d_hat_n, 1e-2),
                "{name} {}: d_hat {:?} vs {:?}",
                a.label,
                a.d_hat_n,
                b.d_hat_n
            );
            assert!(
                close(a.settling_time_s, b.settling_time_s, 1e-3),
                "{name} {}: settling {:?} vs {:?}",
                a.label,
                a.settling_time_s,
                b.settling_time_s
            );
            checked += 1;
        }
        assert!(checked > 0);
        // the f32 run time on the f64 loop's measurements, period by period
        let bytes = amb_rig::export::artefact(&cfg, ControllerKind::OfMpc)
            .unwrap()
            .to_bytes();
        let mut worst = 0.0f64;
        let mut periods = 0;
        // (fig5's plain-MPC runs are another design)
        for fr in runs64
            .iter()
            .filter(|r| r.controller == ControllerKind::OfMpc)
        {
            let mut c = amb::deploy::EmbeddedPaperControlF32::from_bytes(&bytes).unwrap();
            let (mut r, mut y, mut u) = (
                nalgebra::DVector::zeros(1),
                nalgebra::DVector::zeros(1),
                nalgebra::DVector::zeros(1),
            );
            for s in &fr.result.samples {
                r[0] = fr.spec.reference.at(s.t);
                y[0] = s.y;
                let _ = amb_core::traits::Control::step(&mut c, &r, &y, &mut u);
                worst = worst.max((u[0] - s.u).abs());
                periods += 1;
            }
        }
        eprintln!("{name}: {periods} periods, largest |u_f32 - u_f64| = {worst:e} A");
        assert!(worst <= 1e-4, "{name}: {worst}");
    }
}

/// Issue 36: a tampered design file (dimensions, a gain's length, the
/// horizon) deserialised and then panicked in `to_bytes()` / `to_rust()`;
/// it is refused as it is read, naming what disagrees.
#[test]
fn a_tampered_design_json_is_refused_as_it_is_read() {
    use amb_mpc::artefact::DesignArtefact;
    let a = amb_rig::export::artefact(&RigConfig::default(), ControllerKind::OfMpc).unwrap();
    let json = serde_json::to_value(&a).unwrap();
    let back: DesignArtefact = serde_json::from_value(json.clone()).unwrap();
    assert_eq!(back.to_bytes(), a.to_bytes());
    let tamper = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v = json.clone();
        f(&mut v);
        serde_json::from_value::<DesignArtefact>(v)
            .map(|_| ())
            .unwrap_err()
            .to_string()
    };
    let e = tamper(&|v| v["dims"]["nx"] = 3.into());
    assert!(e.contains("design artefact"), "{e}");
    let e = tamper(&|v| v["lq_gain"] = serde_json::json!([1.0]));
    assert!(e.contains("lq_gain has 1 entries"), "{e}");
    let e = tamper(&|v| v["horizon"] = 20.into());
    assert!(e.contains("qp.h_inv"), "{e}");
    let e = tamper(&|v| v["horizon"] = 0.into());
    assert!(e.contains("horizon 0"), "{e}");
    let e = tamper(&|v| v["estimator"]["corrected"] = serde_json::json!([]));
    assert!(e.contains("estimator.corrected"), "{e}");
    let e = tamper(&|v| v["dims"]["nu"] = 1_000_000.into());
    assert!(e.contains("dims"), "{e}");
    let e = tamper(&|v| v["ts_s"] = (-1.0).into());
    assert!(e.contains("ts_s"), "{e}");
}
