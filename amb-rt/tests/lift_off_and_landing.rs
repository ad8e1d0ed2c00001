//! The safety layer in closed loop with the nonlinear rig, on the virtual
//! clock (the simulator's side of the same loop): the rotor starts at rest
//! on its backup bearing, lifts off on the reference ramp, levitates,
//! and lands at a bounded speed; a fault while landing cuts the currents.

mod common;

use amb_core::traits::Plant;
use amb_embedded::safety::{Fault, SafetyState};
use amb_plants::one_dof::{OneDofAmb, OneDofConfig};
use amb_rt::{control_loop, Clock, LoopOptions, SimulatedIo, Start};

use common::*;

fn landed_plant() -> OneDofAmb {
    let cfg = OneDofConfig::default();
    OneDofAmb::new(OneDofConfig {
        initial_displacement: -cfg.clearance * (1.0 - 1e-9),
        ..cfg
    })
    .unwrap()
}

fn options(periods: u64, land_at_end: bool) -> LoopOptions {
    LoopOptions {
        ts: TS,
        periods,
        clock: Clock::Virtual,
        phase_s: 0.0,
        sample_wait_s: 0.0,
        start: Start::LiftOff,
        start_timeout_s: 1.0,
        land_at_end,
        schedule_on_speed: false,
        allocation_counter: None,
    }
}

#[test]
fn lifts_off_levitates_and_lands_at_a_bounded_speed() {
    let clearance = plant_config().clearance;
    let mut ctl = controller();
    let mut io = SimulatedIo::new(landed_plant(), TS, |_, r: &mut [f64]| r.fill(0.0));
    let mut sup = Box::new(supervisor());
    // 2 s: up and settled, then the landing over the last 0.745 s (the
    // 0.5 mm ramp at 1 mm/s, the timeout, the arrival) at the end
    let periods = 10_000;
    let report = control_loop::run(&mut ctl, &mut io, &mut *sup, &options(periods, true)).unwrap();
    // simulated time keeps every record (the loop waits for the logger)
    assert_eq!(
        (report.records.len(), report.log_dropped),
        (periods as usize, 0)
    );
    let states: Vec<SafetyState> = report.records.iter().map(|r| r.state).collect();
    let first = |s: SafetyState| states.iter().position(|&x| x == s);
    let levitated = first(SafetyState::Levitated).expect("levitated");
    let landing = first(SafetyState::Landing).expect("landing");
    let landed = first(SafetyState::Landed).expect("landed");
    assert!(levitated < landing && landing < landed);
    // the lift: 0.5 mm at 2 mm/s is 0.25 s = 1250 periods, then 10 ms of
    // arrival (50 periods) and what the loop needs to follow the ramp
    assert!(
        (1300..1600).contains(&levitated),
        "levitated at period {levitated}"
    );
    let worst = report.records[1..levitated]
        .iter()
        .map(|r| (r.y[0] - r.r[0]).abs())
        .fold(0.0, f64::max);
    let worst_at = report.records[1..levitated]
        .iter()
        .position(|r| (r.y[0] - r.r[0]).abs() == worst);
    eprintln!("worst lag {worst} at {worst_at:?}; levitated at {levitated}, landing {landing}, landed {landed}");
    // the measurement followed the ramp within 10 % of the clearance (39
    // um at worst, near the bearing, where eq (2) is far from the
    // linearisation the design and its disturbance estimate start from)
    for r in &report.records[1..levitated] {
        assert!(
            (r.y[0] - r.r[0]).abs() < 0.1 * clearance,
            "period {}: y {} r {}",
            r.k,
            r.y[0],
            r.r[0]
        );
    }
    // levitated: at the commanded centre
    let k = landing - 1;
    assert!(
        report.records[k].y[0].abs() < 2e-6,
        "{}",
        report.records[k].y[0]
    );
    // landing: the reference comes down at 1 mm/s, and the rotor with it
    let mean_speed = (report.records[landed - 1].y[0] - report.records[landing].y[0])
        / ((landed - 1 - landing) as f64 * TS);
    assert!(
        (mean_speed + 1e-3).abs() < 0.2e-3,
        "landing at {mean_speed} m/s"
    );
    // single-period speeds are noisy (sensor noise / Ts); over 5 ms the
    // descent stays under twice the landing speed
    let window = 25;
    for w in report.records[landing..landed].windows(window) {
        let v = (w[window - 1].y[0] - w[0].y[0]) / ((window - 1) as f64 * TS);
        assert!(v.abs() < 2e-3 + 1e-3, "descent at {v} m/s");
    }
    // arrived at rest (not the timeout): the 0.5 s ramp, then 10 ms
    assert!(
        landed - landing < 2500 + 100,
        "landed {} periods after the start",
        landed - landing
    );
    // landed: currents zero, at rest on the bearing
    assert!(report.records[landed..].iter().all(|r| r.u[0] == 0.0));
    assert!(io.plant().state().q < -0.9 * clearance);
    assert_eq!(report.fault, None);
    assert_eq!(report.drops, 0);
    assert!(io.plant().time() > 1.99);
}

#[test]
fn a_fault_while_landing_cuts_the_currents_in_its_period() {
    let mut ctl = controller();
    // a sensor that dies at 1.4 s (NaN from then on), while landing
    let cfg = OneDofConfig::default();
    let mut plant_cfg = OneDofConfig {
        initial_displacement: -cfg.clearance * (1.0 - 1e-9),
        ..cfg
    };
    plant_cfg.sensor_faults = vec![amb_plants::one_dof::SensorFault {
        start: 1.4,
        end: 10.0,
        kind: amb_plants::one_dof::SensorFaultKind::NonFinite,
    }];
    let mut io = SimulatedIo::new(
        OneDofAmb::new(plant_cfg).unwrap(),
        TS,
        |_, r: &mut [f64]| r.fill(0.0),
    );
    let mut sup = Box::new(supervisor());
    // the landing starts at 1.255 s
    let report = control_loop::run(&mut ctl, &mut io, &mut *sup, &options(10_000, true)).unwrap();
    let at = report
        .records
        .iter()
        .position(|r| r.state == SafetyState::Fault)
        .unwrap();
    assert_eq!(report.records[at - 1].state, SafetyState::Landing);
    assert_eq!(report.fault, Some(Fault::MeasurementOutOfRange));
    // three NaN samples in a row: the third trips, its current is zero
    assert!((report.records[at].deadline_ns as f64 * 1e-9 - 1.4 - 2.0 * TS).abs() < 1e-9);
    assert!(report.records[at..].iter().all(|r| r.u[0] == 0.0));
    assert_eq!(report.drops, 1);
}
