//! `fig7-nl`: Fig 7's load staircase run by the paper's OF-MPC and by the
//! nonlinear OF-MPC (issue 30's acceptance):
//! * with the sensor noise on, the nonlinear controller's load estimate is
//!   the load to within 1 % at every level, the one-coil-off levels
//!   included, where the linear one's falls to 82.5 % at 20 N (Fig 7's
//!   shortfall, measured by the project's reproduction: 90.7 % at 14 N);
//! * noise-free, its offset at every level is below 0.1 um;
//! * `--controller nonlinear` refuses the other run time and backend.

use amb_rig::config::RigConfig;
use amb_rig::controller::{build_control, BackendKind, ControllerKind, Runtime};
use amb_rig::entry::Kind;
use amb_rig::nonlinear::{levels, ENTRIES, RUNS};
use amb_rig::simulate::simulate;

fn scenario(cfg: &RigConfig, noise: bool) -> amb_rig::scenario::Scenario {
    let Kind::Paper(p) = &ENTRIES[0].kind else {
        panic!("fig7-nl is a 1-DOF scenario")
    };
    let mut s = (p.build)(cfg).unwrap();
    for run in &mut s.runs {
        run.noise = noise;
    }
    s
}

#[test]
fn the_nonlinear_controller_estimates_every_load_of_fig7() {
    let cfg = RigConfig::default();
    let (report, _) = simulate(
        &cfg,
        &scenario(&cfg, true),
        ControllerKind::OfMpc,
        BackendKind::Fast,
    )
    .unwrap();
    assert!(report.touchdowns.is_empty(), "{:?}", report.touchdowns);
    let (lin, nl) = (levels(&report, RUNS[0].0), levels(&report, RUNS[1].0));
    assert_eq!((lin.len(), nl.len()), (10, 10));
    for ((f, rl, _), (_, rn, _)) in lin.iter().zip(&nl) {
        let (rl, rn) = (rl.unwrap(), rn.unwrap());
        eprintln!(
            "F = {f} N: nonlinear {:.2} %, linear {:.2} %",
            100.0 * rn,
            100.0 * rl
        );
        assert!((0.99..=1.01).contains(&rn), "F = {f}: {rn}");
    }
    // the linear design's shortfall with a coil off (Fig 7)
    let at = |f: f64| lin.iter().find(|l| l.0 == f).unwrap().1.unwrap();
    assert!(
        at(14.0) < 0.95 && at(20.0) < 0.90,
        "{} {}",
        at(14.0),
        at(20.0)
    );
}

#[test]
fn noise_free_the_nonlinear_controller_has_no_offset() {
    let cfg = RigConfig::default();
    let (report, _) = simulate(
        &cfg,
        &scenario(&cfg, false),
        ControllerKind::OfMpc,
        BackendKind::Fast,
    )
    .unwrap();
    for (f, _, offset) in levels(&report, RUNS[1].0) {
        let o = offset.unwrap();
        assert!(o.abs() < 0.1e-6, "F = {f}: {o}");
    }
}

#[test]
fn nonlinear_refuses_the_embedded_runtime_and_clarabel() {
    let cfg = RigConfig::default();
    for (backend, runtime) in [
        (BackendKind::Clarabel, Runtime::Std),
        (BackendKind::Fast, Runtime::Embedded),
    ] {
        let e = build_control(&cfg, ControllerKind::Nonlinear, backend, runtime)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("nonlinear"), "{e}");
    }
    assert!(build_control(
        &cfg,
        ControllerKind::Nonlinear,
        BackendKind::Fast,
        Runtime::Std
    )
    .is_ok());
}

/// `low-bias`: at 0.15 A and 0.10 A bias (each design at the plant's bias,
/// with the factors eq (2) gives there), the nonlinear OF-MPC holds every
/// Fig 7 load with its estimate within 1 % of the load and no touchdown;
/// the linear OF-MPC's outcome is printed beside (it holds the loads, its
/// estimate falls to a third of the load and below).
#[test]
fn low_bias_loads_are_held_and_estimated() {
    use amb_rig::nonlinear::{low_bias_label, LOW_BIASES};
    let cfg = RigConfig::default();
    let Kind::Paper(p) = &ENTRIES[1].kind else {
        panic!("low-bias is a 1-DOF scenario")
    };
    assert_eq!(ENTRIES[1].name, "low-bias");
    let s = (p.build)(&cfg).unwrap();
    let (report, _) = simulate(&cfg, &s, ControllerKind::OfMpc, BackendKind::Fast).unwrap();
    for bias in LOW_BIASES {
        let nl = levels(&report, &low_bias_label("nonlinear", bias));
        let lin = levels(&report, &low_bias_label("of-mpc", bias));
        assert_eq!(nl.len(), 10);
        for ((f, rn, _), (_, rl, ol)) in nl.iter().zip(&lin) {
            eprintln!(
                "{bias} A, F = {f} N: nonlinear {:.2} %, linear {:?} % (offset {:?} um)",
                100.0 * rn.unwrap(),
                rl.map(|v| (1000.0 * v).round() / 10.0),
                ol.map(|v| (v * 1e9).round() / 1e3)
            );
            assert!((0.99..=1.01).contains(&rn.unwrap()), "{bias} A, F = {f}");
        }
        let label = low_bias_label("nonlinear", bias);
        assert!(
            report.touchdowns.iter().all(|t| t.0 != label),
            "{:?}",
            report.touchdowns
        );
    }
}

/// `fig3-nl`: both controllers reach null offset after Fig 3's 0.25 A
/// disturbance-current step; the nonlinear controller's force estimate is
/// eq (2)'s force of that current at the centre, `Gamma cos(alpha) ((i0 +
/// i_d)^2 - (i0 - i_d)^2) / q0^2` (computed here from Table 1), within
/// 0.5 %. `fig5-nl`: at every plant bias 0.3-0.7 A the nonlinear
/// controller, designed at 0.5 A, holds the load without offset.
#[test]
fn fig3_and_fig5_with_the_nonlinear_controller() {
    let cfg = RigConfig::default();
    let run = |i: usize| {
        let Kind::Paper(p) = &ENTRIES[i].kind else {
            panic!("a 1-DOF scenario")
        };
        let s = (p.build)(&cfg).unwrap();
        simulate(&cfg, &s, ControllerKind::OfMpc, BackendKind::Fast)
            .unwrap()
            .0
    };
    let fig3 = run(2);
    assert_eq!(ENTRIES[2].name, "fig3-nl");
    assert!(fig3.touchdowns.is_empty());
    let (mu0, n, s, q0, alpha) = (4e-7 * std::f64::consts::PI, 142.0, 420e-6, 0.6e-3, 22.5f64);
    let gain = mu0 * n * n * s / 4.0 * alpha.to_radians().cos();
    let (i0, i_d) = (0.5_f64, 0.25_f64);
    let force = gain * ((i0 + i_d).powi(2) - (i0 - i_d).powi(2)) / (q0 * q0);
    for (name, _) in RUNS {
        let level = fig3
            .levels
            .iter()
            .find(|l| l.label == format!("i_d = 0.25 A ({name} noise-free)"))
            .unwrap();
        let settled = level.settling_time_s.unwrap();
        assert!(settled < 0.1, "{name}: {settled}");
        assert!(level.steady_offset_m.unwrap().abs() < 0.1e-6, "{name}");
        if name == "nonlinear" {
            let d = level.d_hat_n.unwrap();
            assert!((d / force - 1.0).abs() < 0.005, "{d} N vs eq (2) {force} N");
        }
    }
    let fig5 = run(3);
    assert_eq!(ENTRIES[3].name, "fig5-nl");
    assert!(fig5.touchdowns.is_empty());
    let offsets: Vec<f64> = fig5
        .levels
        .iter()
        .filter(|l| l.label.starts_with("nonlinear:"))
        .map(|l| l.steady_offset_m.unwrap())
        .collect();
    assert_eq!(offsets.len(), 5);
    // with the sensor noise on (1.1 um RMS), the mean over 0.2 s
    assert!(offsets.iter().all(|o| o.abs() < 0.1e-6), "{offsets:?}");
}
