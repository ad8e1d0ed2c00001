//! `large-stroke` (issue 30's acceptance): with the sensor noise on, the
//! nonlinear OF-MPC's 250 um steps settle into 2 % of the step within the
//! 0.3 s a step is held, overshoot at most 10 %, and nothing touches the
//! backup bearings; the landing to 50 um above the bearing and the lift-off
//! from it (5 mm/s ramps) settle too. The linear OF-MPC's figures are
//! printed beside (`--nocapture`).

use amb_rig::config::RigConfig;
use amb_rig::controller::{BackendKind, ControllerKind};
use amb_rig::entry::Kind;
use amb_rig::large_stroke::{label, step_levels, ENTRIES, HOLD_S, MAX_OVERSHOOT, PARTS};
use amb_rig::nonlinear::RUNS;
use amb_rig::simulate::simulate;

#[test]
fn large_strokes_settle_without_touching_the_bearings() {
    let cfg = RigConfig::default();
    let Kind::Paper(p) = &ENTRIES[0].kind else {
        panic!("large-stroke is a 1-DOF scenario")
    };
    let scenario = (p.build)(&cfg).unwrap();
    let (report, _) = simulate(&cfg, &scenario, ControllerKind::OfMpc, BackendKind::Fast).unwrap();
    assert!(report.touchdowns.is_empty(), "{:?}", report.touchdowns);
    for part in PARTS {
        let (lin, nl) = (
            step_levels(&report, &label(RUNS[0].0, part)),
            step_levels(&report, &label(RUNS[1].0, part)),
        );
        assert_eq!(lin.len(), nl.len());
        assert!(!nl.is_empty(), "{part}");
        for (n, l) in nl.iter().zip(&lin) {
            eprintln!(
                "{}: 2 % settling {:?} s, overshoot {:.2} %, offset {:.3} um | linear: {:?} s, {:.2} %, {:.3} um",
                n.label,
                n.step_settling_time_s.flatten(),
                100.0 * n.overshoot.unwrap(),
                1e6 * n.steady_offset_m.unwrap_or(f64::NAN),
                l.step_settling_time_s.flatten(),
                100.0 * l.overshoot.unwrap(),
                1e6 * l.steady_offset_m.unwrap_or(f64::NAN),
            );
            let settled = n
                .step_settling_time_s
                .flatten()
                .expect("settles within the level");
            // a step holds 0.3 s; a ramp's level also covers its 0.09-0.1 s
            // of travel before the 0.3 s hold
            assert!(settled < HOLD_S + 0.1, "{}: {settled}", n.label);
            // with the noise on (0.06 um RMS), the mean over the level's
            // last 0.2 s is within 0.2 um of the reference
            assert!(n.steady_offset_m.unwrap().abs() < 0.2e-6, "{}", n.label);
            if n.label.contains("250") {
                assert!(n.overshoot.unwrap() <= MAX_OVERSHOOT, "{}", n.label);
            }
        }
    }
}
