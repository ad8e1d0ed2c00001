//! `rotor-runout` and `rotor-runout-runup` on the simulated 4-DOF rotor
//! with a 5 um 1x and a 2 um 2x runout on every sensor (issue 29's
//! acceptance): the runout rejection leaves at most 10 % of the centralised
//! design's 1x and 2x control current, at 15,000 rpm and in every run-up
//! bin from 2000 rpm, and a true orbit no more than 10 % above the
//! baseline's, with no touchdown.

use amb_rig::config::RigConfig;
use amb_rig::rotor::runout::REJECT;
use amb_rig::rotor::scenario::{run_scenario, RotorReport};

fn check_runs(report: &RotorReport) {
    let names: Vec<&str> = report.runs.iter().map(|r| r.architecture).collect();
    assert_eq!(names, ["centralised", REJECT]);
    for run in &report.runs {
        assert!(
            run.touchdown_s.is_none() && run.diverged_s.is_none(),
            "{}: touchdown {:?}, diverged {:?}",
            run.architecture,
            run.touchdown_s,
            run.diverged_s
        );
    }
    assert_eq!(report.runout.len(), 1);
    let f = &report.runout[0];
    for h in 0..2 {
        assert!(
            f.current_ratio[h] <= 0.10,
            "{}x current {:.1} % of the baseline's over {}",
            h + 1,
            100.0 * f.current_ratio[h],
            f.over
        );
        assert!(
            f.orbit_ratio[h] <= 1.10,
            "{}x true orbit {:.2} x the baseline's over {}",
            h + 1,
            f.orbit_ratio[h],
            f.over
        );
    }
}

/// At 15,000 rpm: besides the ratios, the sensors of the rejecting run
/// read the 2 um 2x runout (the rotor does not move at 2x), and with no
/// 1x current the rotor spins about its inertia axis: its 1x orbit is the
/// eccentricity 0.8 um, less the negative stiffness's share `k_q / (m
/// Omega^2)` (a few per cent at this speed).
#[test]
fn runout_rejection_at_15000_rpm() {
    let cfg = RigConfig::default();
    let (report, _) = run_scenario(&cfg, "rotor-runout").unwrap();
    check_runs(&report);
    assert_eq!(report.runout[0].over, "window");
    let rej = report.runs[1].window_orders.unwrap();
    let e = cfg.rotor.plant.unbalance_eccentricity;
    for j in 0..2 {
        let twice = rej.measured_m[1][j];
        assert!(
            (twice - 2e-6).abs() < 0.05 * 2e-6,
            "bearing {j}: 2x {twice:e} m"
        );
        let orbit = rej.orbit_m[0][j];
        assert!(
            orbit <= e && orbit > 0.95 * e,
            "bearing {j}: 1x orbit {orbit:e} m"
        );
    }
    // the baseline follows the runout: its true orbit carries a 1x part
    // well above the eccentricity
    let base = report.runs[0].window_orders.unwrap();
    assert!(base.orbit_m[0][0] > 1.5 * e, "{:?}", base.orbit_m);
}

/// On the run-up to 30,000 rpm; the rejecting design's closed loop at
/// matched speed is damped >= 5 % from 0 to 30,000 rpm, and its
/// speed-error margin is at least the required max(5 %, 1000 rpm).
#[test]
fn runout_rejection_over_the_run_up() {
    let cfg = RigConfig::default();
    let (report, _) = run_scenario(&cfg, "rotor-runout-runup").unwrap();
    check_runs(&report);
    assert_eq!(report.runout[0].over, "run-up");
    // a speed measurement off by max(5 %, 1000 rpm) keeps the loop stable
    assert_eq!(report.mode_margins.len(), 1);
    let m = &report.mode_margins[0];
    assert!(
        m.worst_ratio >= 1.0,
        "margin {:.2} x at {} rpm",
        m.worst_ratio,
        m.worst_rpm
    );
    assert_eq!(report.mode_stability.len(), 31);
    for p in &report.mode_stability {
        assert!(
            p.figures.worst_damping >= 0.05,
            "{} rpm: damping {} at {} Hz",
            p.rpm,
            p.figures.worst_damping,
            p.figures.worst_damping_hz
        );
    }
}

/// An order with both a force state and a runout state is refused by name.
#[test]
fn a_force_and_a_runout_at_one_order_are_refused() {
    let mut cfg = RigConfig::default();
    cfg.rotor.synchronous.mode = amb_rotor::SynchronousMode::CurrentFree;
    let err = run_scenario(&cfg, "rotor-runout")
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("1x") && err.contains("runout_orders"), "{err}");
}
