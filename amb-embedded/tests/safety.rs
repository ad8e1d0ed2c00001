//! The safety supervisor: every transition of its state machine, every
//! fault with its action in the period it is detected, the pre-fault
//! buffer's 0.5 s and the event log. A perfectly tracking "plant" (the
//! measurement is the reference handed out, or what a test says) drives it.

#![allow(
    clippy::unwrap_used,
    clippy::indexing_slicing,
    // a test's panics are its failures
    clippy::panic
)]

use amb_embedded::safety::{
    Command, EventKind, Fault, SafetyConfig, SafetyState, SensorSample, Supervisor,
};

const TS: f64 = 200e-6;
const CLEARANCE: f64 = 250e-6;
type Sup = Supervisor<1, 1, 2500, 64>;

fn sup() -> Sup {
    Sup::new(SafetyConfig::for_rig(CLEARANCE, 5.0, TS)).unwrap()
}

fn sample(k: u64, y: f64) -> SensorSample<1> {
    SensorSample {
        t: k as f64 * TS,
        fresh: true,
        y: [y],
        speed: f64::NAN,
        r_cmd: [0.0],
        link_lost: false,
    }
}

/// Runs `n` periods from period `k0` where the measurement follows the
/// reference handed out one period before; returns the last reference.
fn track(s: &mut Sup, k0: u64, n: u64, y0: f64) -> (u64, f64) {
    let mut y = y0;
    for k in k0..k0 + n {
        let smp = sample(k, y);
        let plan = s.plan(&smp);
        let _ = s.output(&smp, &plan, &[0.5], false);
        y = plan.r[0];
    }
    (k0 + n, y)
}

#[test]
fn levitate_ramps_from_rest_at_the_lift_speed_and_arrives() {
    let mut s = sup();
    assert_eq!(s.state(), SafetyState::Idle);
    // idle: the controller does not run, the current is zero
    let smp = sample(0, -CLEARANCE);
    let plan = s.plan(&smp);
    assert!(!plan.step_controller);
    assert_eq!(s.output(&smp, &plan, &[1.0], false), [0.0]);
    assert!(s.command(0.0, Command::Levitate));
    assert_eq!(s.state(), SafetyState::Levitating);
    let smp = sample(1, -CLEARANCE);
    let plan = s.plan(&smp);
    assert!(plan.step_controller && plan.reset_to_rest);
    let step = 2e-3 * TS;
    assert!((plan.r[0] - (-CLEARANCE + step)).abs() < 1e-15);
    assert_eq!(s.output(&smp, &plan, &[1.0], false), [1.0]);
    // only the first period resets
    let smp = sample(2, plan.r[0]);
    let plan = s.plan(&smp);
    assert!(!plan.reset_to_rest);
    assert!((plan.r[0] - (-CLEARANCE + 2.0 * step)).abs() < 1e-15);
    // 250 um at 2 mm/s: 125 ms = 625 periods, then 10 ms of arrival
    let (k, _) = track(&mut s, 3, 622, plan.r[0]);
    assert_eq!(s.state(), SafetyState::Levitating);
    let (_, _) = track(&mut s, k, 60, 0.0);
    assert_eq!(s.state(), SafetyState::Levitated);
}

fn levitated() -> (Sup, u64) {
    let mut s = sup();
    assert!(s.assume_levitated(0.0));
    assert_eq!(s.state(), SafetyState::Levitated);
    let (k, _) = track(&mut s, 0, 10, 0.0);
    (s, k)
}

#[test]
fn land_ramps_down_at_the_land_speed_and_cuts_the_current_at_rest() {
    let (mut s, k) = levitated();
    assert!(s.command(k as f64 * TS, Command::Land));
    assert_eq!(s.state(), SafetyState::Landing);
    let smp = sample(k, 0.0);
    let plan = s.plan(&smp);
    assert!((plan.r[0] + 1e-3 * TS).abs() < 1e-15, "{}", plan.r[0]);
    // 250 um at 1 mm/s: 250 ms = 1250 periods, then the arrival
    let (k, y) = track(&mut s, k + 1, 1240, plan.r[0]);
    assert_eq!(s.state(), SafetyState::Landing);
    let (k, _) = track(&mut s, k, 80, y);
    assert_eq!(s.state(), SafetyState::Landed);
    assert_eq!(s.landings(), 1);
    assert_eq!(s.drops(), 0);
    let smp = sample(k, -CLEARANCE);
    let plan = s.plan(&smp);
    assert!(!plan.step_controller);
    assert_eq!(s.output(&smp, &plan, &[2.0], false), [0.0]);
    // and up again
    assert!(s.command(k as f64 * TS, Command::Levitate));
    assert_eq!(s.state(), SafetyState::Levitating);
    assert!(s.plan(&sample(k + 1, -CLEARANCE)).reset_to_rest);
}

#[test]
fn a_landing_held_off_its_bearing_cuts_the_current_after_the_timeout() {
    let (mut s, k) = levitated();
    assert!(s.command(0.0, Command::Land));
    // the rotor stays at 0 (a load holds it): the ramp ends after 1250
    // periods, the timeout (0.2 s = 1000 periods) after that
    for j in k..k + 1250 + 999 {
        let smp = sample(j, 0.0);
        let plan = s.plan(&smp);
        let _ = s.output(&smp, &plan, &[0.1], false);
    }
    assert_eq!(s.state(), SafetyState::Landing);
    for j in k + 2249..k + 2252 {
        let smp = sample(j, 0.0);
        let _ = s.plan(&smp);
    }
    assert_eq!(s.state(), SafetyState::Landed);
}

#[test]
fn a_stale_measurement_cuts_the_current_in_the_period_it_is_detected() {
    let (mut s, k) = levitated();
    let (k, _) = track(&mut s, k, 3000, 0.0);
    for j in 0..5 {
        let mut smp = sample(k + j, 0.0);
        smp.fresh = false;
        let plan = s.plan(&smp);
        let out = s.output(&smp, &plan, &[0.3], false);
        if j < 4 {
            assert_eq!(s.state(), SafetyState::Levitated);
            assert_eq!(out, [0.3]);
        } else {
            assert_eq!(s.state(), SafetyState::Fault);
            assert!(!plan.step_controller);
            assert_eq!(out, [0.0]);
        }
    }
    assert_eq!(s.fault(), Some(Fault::StaleMeasurement));
    assert_eq!(s.drops(), 1);
    // the buffer holds the 0.5 s before the fault, oldest first
    let b = s.buffer();
    let t_fault = (k + 4) as f64 * TS;
    assert_eq!(b.frozen_at(), Some(t_fault));
    assert_eq!(b.len(), 2500);
    let times: Vec<f64> = b.iter().map(|r| r.t).collect();
    assert!((times[0] - (t_fault - 2500.0 * TS)).abs() < 1e-12);
    assert!((times[2499] - (t_fault - TS)).abs() < 1e-12);
    assert!(times.windows(2).all(|w| (w[1] - w[0] - TS).abs() < 1e-12));
    // the stale periods are in it with a NaN measurement
    assert!(b.iter().skip(2496).all(|r| r.y[0].is_nan()));
    // faults latch: levitate is refused, acknowledge clears and rearms
    assert!(!s.command(1.0, Command::Levitate));
    assert!(s.command(1.0, Command::Acknowledge));
    assert_eq!(s.state(), SafetyState::Idle);
    assert!(s.buffer().is_empty() && s.buffer().frozen_at().is_none());
    let kinds: Vec<EventKind> = s.events().iter().map(|e| e.kind).collect();
    assert!(kinds.contains(&EventKind::Fault(Fault::StaleMeasurement)));
    assert!(kinds.contains(&EventKind::Refused(Command::Levitate)));
    assert!(kinds.contains(&EventKind::State {
        from: SafetyState::Fault,
        to: SafetyState::Idle
    }));
}

#[test]
fn a_lost_link_cuts_the_current_in_its_period() {
    let (mut s, k) = levitated();
    let mut smp = sample(k, 0.0);
    smp.link_lost = true;
    let plan = s.plan(&smp);
    assert!(!plan.step_controller);
    assert_eq!(s.output(&smp, &plan, &[1.0], false), [0.0]);
    assert_eq!(s.fault(), Some(Fault::LinkLost));
    assert_eq!(s.state(), SafetyState::Fault);
    assert_eq!(s.buffer().frozen_at(), Some(k as f64 * TS));
}

#[test]
fn measurements_out_of_range_or_nan_three_in_a_row_fault() {
    for bad in [f64::NAN, 1.6 * CLEARANCE, f64::INFINITY] {
        let (mut s, k) = levitated();
        // two bad ones and a good one: no fault
        for (j, y) in [bad, bad, 0.0, bad, bad].into_iter().enumerate() {
            let smp = sample(k + j as u64, y);
            let plan = s.plan(&smp);
            let _ = s.output(&smp, &plan, &[0.0], false);
        }
        assert_eq!(s.state(), SafetyState::Levitated);
        let smp = sample(k + 5, bad);
        let plan = s.plan(&smp);
        assert_eq!(s.output(&smp, &plan, &[1.0], false), [0.0]);
        assert_eq!(s.fault(), Some(Fault::MeasurementOutOfRange));
        assert_eq!(s.state(), SafetyState::Fault);
    }
}

#[test]
fn an_overcurrent_is_cut_in_its_own_period() {
    for bad in [6.01, -6.5, f64::NAN] {
        let (mut s, k) = levitated();
        let smp = sample(k, 0.0);
        let plan = s.plan(&smp);
        assert_eq!(s.output(&smp, &plan, &[5.99], false), [5.99]);
        let smp = sample(k + 1, 0.0);
        let plan = s.plan(&smp);
        assert_eq!(s.output(&smp, &plan, &[bad], false), [0.0]);
        assert_eq!(s.fault(), Some(Fault::Overcurrent));
        assert_eq!(s.state(), SafetyState::Fault);
        assert_eq!(s.drops(), 1);
    }
}

#[test]
fn a_streak_of_fallbacks_lands_then_latches_the_fault() {
    let (mut s, k) = levitated();
    // 24 fallbacks, one MPC input, 25 fallbacks
    for j in 0..50u64 {
        let smp = sample(k + j, 0.0);
        let plan = s.plan(&smp);
        let _ = s.output(&smp, &plan, &[0.2], j != 24);
    }
    assert_eq!(s.state(), SafetyState::Landing);
    assert_eq!(s.fault(), Some(Fault::SolverFallbacks));
    // the landing is controlled: the controller still runs
    let (_, _) = track(&mut s, k + 50, 1400, 0.0);
    assert_eq!(s.state(), SafetyState::Fault);
    assert_eq!(s.landings(), 1);
    assert_eq!(s.drops(), 0);
}

#[test]
fn a_lost_speed_signal_lands() {
    let mut cfg = SafetyConfig::for_rig(CLEARANCE, 5.0, TS);
    cfg.speed_timeout_periods = 10;
    let mut s = Sup::new(cfg).unwrap();
    assert!(s.assume_levitated(0.0));
    for j in 0..20u64 {
        let mut smp = sample(j, 0.0);
        smp.speed = if j < 10 { 100.0 } else { f64::NAN };
        let plan = s.plan(&smp);
        let _ = s.output(&smp, &plan, &[0.0], false);
        assert_eq!(
            s.state(),
            if j < 19 {
                SafetyState::Levitated
            } else {
                SafetyState::Landing
            },
            "period {j}"
        );
    }
    assert_eq!(s.fault(), Some(Fault::SpeedLost));
}

#[test]
fn commands_outside_their_states_are_refused_and_logged() {
    let mut s = sup();
    assert!(!s.command(0.0, Command::Land));
    assert!(!s.command(0.0, Command::Acknowledge));
    assert!(s.command(0.0, Command::Levitate));
    assert!(!s.command(0.0, Command::Levitate));
    assert!(!s.assume_levitated(0.0));
    assert!(s.command(0.0, Command::Land));
    // 3 refusals, 2 commands and their 2 state changes
    assert_eq!(s.events().total(), 7);
}

#[test]
fn faults_while_landed_do_not_trip() {
    let mut s = sup();
    for j in 0..10 {
        let mut smp = sample(j, f64::NAN);
        smp.fresh = false;
        let plan = s.plan(&smp);
        let _ = s.output(&smp, &plan, &[9.0], false);
    }
    assert_eq!(s.state(), SafetyState::Idle);
    assert_eq!(s.fault(), None);
    // but a levitation without a measurement trips at once
    assert!(s.command(0.0, Command::Levitate));
    let mut smp = sample(11, 0.0);
    smp.fresh = false;
    let _ = s.plan(&smp);
    assert_eq!(s.fault(), Some(Fault::StaleMeasurement));
}

#[test]
fn the_configuration_is_checked_naming_the_field() {
    let good = SafetyConfig::<1>::for_rig(CLEARANCE, 5.0, TS);
    type Breaker = fn(&mut SafetyConfig<1>);
    let cases: [(Breaker, &str); 6] = [
        (|c| c.ts = 0.0, "ts [s]"),
        (|c| c.land_speed = f64::NAN, "land_speed [m/s]"),
        (|c| c.max_abs_current = -1.0, "max_abs_current [A]"),
        (|c| c.rest = [1.0], "rest [m]"),
        (|c| c.stale_periods = 0, "stale_periods"),
        (|c| c.land_timeout = f64::INFINITY, "land_timeout [s]"),
    ];
    for (break_it, field) in cases {
        let mut c = good;
        break_it(&mut c);
        let e = Sup::new(c).unwrap_err();
        assert_eq!(e.field, field);
    }
}
