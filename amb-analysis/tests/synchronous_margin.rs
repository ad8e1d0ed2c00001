//! The speed-error margin of harmonic designs: following the design's own
//! frequency is the design's compensator; a large frequency error is
//! found unstable; the default current-free design keeps the required
//! margin max(5 %, 1000 rpm) at 20,000 rpm.

use amb_analysis::rotor_stability::{closed_loop_poles, equivalent};
use amb_analysis::synchronous_margin::{following_compensator, synchronous_margins};
use amb_core::discretise::zoh;
use amb_rotor::{rpm_to_rad_s, RotorControlSpec, SynchronousMode, SynchronousSpec};

fn radius(
    spec: &RotorControlSpec,
    rpm: f64,
    k: &amb_analysis::rotor_stability::Compensator,
) -> f64 {
    let lagged = spec
        .plant
        .model_with_current_loops_at(rpm_to_rad_s(rpm))
        .unwrap();
    let p = zoh(&lagged, spec.ts()).unwrap().state_space().clone();
    closed_loop_poles(&p, k)
        .unwrap()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

#[test]
fn following_detects_a_frequency_error() {
    let spec = RotorControlSpec::default();
    let sync = SynchronousSpec {
        mode: SynchronousMode::CurrentFree,
        ..Default::default()
    };
    let rpm = 20_000.0;
    let design = spec.synchronous_design(&sync, rpm_to_rad_s(rpm)).unwrap();
    // at the design's own frequency: the design's compensator
    let own = following_compensator(&design, sync.followed_hz(rpm_to_rad_s(rpm))).unwrap();
    let k = equivalent(&design).unwrap();
    assert!((&own.a - &k.a).amax() < 1e-12 * k.a.amax());
    assert!((&own.b_y - &k.b_y).amax() < 1e-12 * k.b_y.amax());
    assert!(radius(&spec, rpm, &own) < 1.0);
    // oscillators turning at half the spin: the loop is unstable
    let slow = following_compensator(&design, sync.followed_hz(rpm_to_rad_s(0.5 * rpm))).unwrap();
    assert!(radius(&spec, rpm, &slow) > 1.0);
    // the required error (5 % at 20,000 rpm) keeps it stable
    let m = synchronous_margins(&spec, &sync, &[rpm]).unwrap();
    assert_eq!(m[0].required_rpm, 1000.0);
    assert!(m[0].ratio() >= 1.0, "{:?}", m[0]);
}
