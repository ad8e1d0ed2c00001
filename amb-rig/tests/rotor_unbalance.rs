//! `rotor-unbalance` on the simulated 4-DOF rotor (issue 29's acceptance):
//! over the run-up to 30,000 rpm, each unbalance-compensation mode leaves
//! at most 10 % of the centralised design's 1x in its own signal, in every
//! 1000 rpm bin from 5000 rpm (current-free: the control currents;
//! force-free: the bearing forces) or from 3000 rpm (centring: the orbit
//! at the sensors), with no touchdown and the orbit inside the backup
//! clearance.

use amb_rig::config::RigConfig;
use amb_rig::rotor::scenario::run_scenario;

#[test]
fn each_mode_removes_its_1x_over_the_run_up() {
    let cfg = RigConfig::default();
    let (report, _) = run_scenario(&cfg, "rotor-unbalance").unwrap();
    let names: Vec<&str> = report.runs.iter().map(|r| r.architecture).collect();
    assert_eq!(
        names,
        ["centralised", "current-free", "force-free", "centring"]
    );
    for run in &report.runs {
        assert!(
            run.touchdown_s.is_none() && run.diverged_s.is_none(),
            "{}: touchdown {:?}, diverged {:?}",
            run.architecture,
            run.touchdown_s,
            run.diverged_s
        );
        let peak = run.peak_after_settling_m[0].max(run.peak_after_settling_m[1]);
        assert!(
            peak < report.backup_clearance_m,
            "{}: peak {peak:e} m",
            run.architecture
        );
    }
    assert_eq!(report.modes.len(), 3);
    for m in &report.modes {
        assert!(
            m.worst_ratio <= 0.10,
            "{}: 1x {} {:.1} % of the baseline's at {} rpm",
            m.mode,
            m.signal,
            100.0 * m.worst_ratio,
            m.worst_rpm
        );
    }
    // a speed measurement off by max(5 %, 1000 rpm) keeps every mode's
    // loop stable from 0 to 30,000 rpm (no fade-in band needed for it)
    assert_eq!(report.mode_margins.len(), 3);
    for m in &report.mode_margins {
        assert!(
            m.worst_ratio >= 1.0,
            "{}: margin {:.2} x the required at {} rpm",
            m.mode,
            m.worst_ratio,
            m.worst_rpm
        );
    }
    // the closed loop at matched speed, 0-30,000 rpm: damped >= 5 %
    assert_eq!(report.mode_stability.len(), 31);
    for p in &report.mode_stability {
        assert!(p.figures.spectral_radius < 1.0, "{} rpm", p.rpm);
        assert!(
            p.figures.worst_damping >= 0.05,
            "{} rpm: damping {} at {} Hz",
            p.rpm,
            p.figures.worst_damping,
            p.figures.worst_damping_hz
        );
    }
    // centring also removes the true orbit (to the sensor noise at 1x);
    // current-free and force-free leave the rotor to spin about its
    // inertia axis, the baseline's orbit above the rigid-body criticals
    let centring = report.modes.iter().find(|m| m.mode == "centring").unwrap();
    assert!(centring.orbit_ratio < 0.3, "{}", centring.orbit_ratio);
}
