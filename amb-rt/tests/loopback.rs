//! Software in the loop on loopback: the plant server and the real-time
//! loop in two threads over UDP, against the same loop on the virtual
//! clock (the in-process simulation) and against the library's closed
//! loop.

mod common;

use std::net::SocketAddr;

use amb_core::closed_loop::{self, Observer, Period};
use amb_core::traits::{Plant, PlantStatus};
use amb_plants::one_dof::OneDofAmb;
use amb_rt::clock::WaitMode;
use amb_rt::plant_server::{self, ServerOptions};
use amb_rt::{control_loop, Clock, LoopOptions, SimulatedIo, Start, UdpLink};
use nalgebra::DVector;

use common::*;

const PERIODS: u64 = 2500;

fn options(clock: Clock) -> LoopOptions {
    LoopOptions {
        ts: TS,
        periods: PERIODS,
        clock,
        phase_s: 10e-6,
        sample_wait_s: 100e-6,
        start: Start::Levitated,
        start_timeout_s: 10.0,
        land_at_end: false,
        schedule_on_speed: false,
        allocation_counter: None,
    }
}

struct Inputs(Vec<f64>);
impl Observer<OneDofAmb> for Inputs {
    fn reference(&mut self, _: &OneDofAmb, r: &mut DVector<f64>) -> Option<f64> {
        r[0] = 0.0;
        None
    }
    fn period(&mut self, p: &Period<'_, OneDofAmb>) {
        self.0.push(p.u[0]);
    }
    fn stepped(&mut self, _: &OneDofAmb, _: PlantStatus) -> bool {
        true
    }
}

/// The loop on the virtual clock through `SimulatedIo` is the library's
/// closed loop: the same inputs, bit for bit.
#[test]
fn virtual_clock_loop_is_the_closed_loop() {
    let mut ctl = controller();
    let mut plant = plant();
    let mut inputs = Inputs(Vec::new());
    closed_loop::run(&mut plant, &mut ctl, TS, PERIODS as usize, &mut inputs);

    let mut ctl = controller();
    let mut io = SimulatedIo::new(plant_clone(), TS, |_, r: &mut [f64]| r.fill(0.0));
    let mut sup = Box::new(supervisor());
    let report = control_loop::run(&mut ctl, &mut io, &mut *sup, &options(Clock::Virtual)).unwrap();
    assert_eq!(report.records.len(), PERIODS as usize);
    for (rec, &u) in report.records.iter().zip(&inputs.0) {
        assert_eq!(rec.u[0], u, "period {}", rec.k);
    }
    assert_eq!(report.stale, 0);
    assert_eq!(report.fault, None);
    // the 10 N load is estimated (offset-free), as in closed loop
    let last = report.records.last().unwrap();
    assert!((last.d_hat0 - 10.0).abs() < 0.5, "d_hat {}", last.d_hat0);
}

fn plant_clone() -> OneDofAmb {
    plant()
}

/// Over UDP on loopback, with no period held, the plant sees the inputs of
/// the in-process run (the same arithmetic on the same samples).
#[test]
fn udp_loopback_equals_the_simulation_when_on_time() {
    let socket = plant_server::bind("127.0.0.1:0".parse().unwrap()).unwrap();
    let addr: SocketAddr = socket.local_addr().unwrap();
    let server = std::thread::spawn(move || {
        let _ = amb_rt::clock::realtime_setup(80);
        let mut plant = plant();
        let mut u = Vec::new();
        let report = plant_server::serve(
            &socket,
            &mut plant,
            |_, r| r.fill(0.0),
            |_| f64::NAN,
            &ServerOptions {
                ts: TS,
                periods: PERIODS,
                wait: WaitMode::Sleep,
                start_timeout_s: 10.0,
                controller_timeout_periods: 50,
                linger_s: 0.1,
                faults: Default::default(),
            },
            |p, _| u.push((p.u[0], p.on_time)),
        )
        .unwrap();
        (report, u)
    });
    let mut ctl = controller();
    let rt = amb_rt::clock::realtime_setup(80);
    eprintln!("{rt:?}");
    let mut link = UdpLink::connect(addr, 1, 1).unwrap();
    let mut sup = Box::new(supervisor());
    let report = control_loop::run(
        &mut ctl,
        &mut link,
        &mut *sup,
        &options(Clock::Monotonic(WaitMode::Sleep)),
    )
    .unwrap();
    let (server, applied) = server.join().unwrap();
    let held: Vec<usize> = applied
        .iter()
        .enumerate()
        .filter(|(_, a)| !a.1)
        .map(|(k, _)| k)
        .collect();
    let stale: Vec<u64> = report
        .records
        .iter()
        .filter(|r| !r.fresh)
        .map(|r| r.k)
        .collect();
    eprintln!("held {held:?} stale {stale:?}");
    eprintln!(
        "loop: {report:?}",
        report = (
            report.periods,
            report.fresh,
            report.stale,
            report.deadline_misses,
            report.link
        )
    );
    eprintln!("server: {server:?}");
    // every period accounted for on both sides
    assert_eq!(server.on_time + server.held, server.periods);
    assert_eq!(report.fresh + report.stale, report.periods);
    assert_eq!(report.link.corrupted, 0);
    assert!(server.controller_ended);
    // the simulation's inputs
    let mut ctl = controller();
    let mut plant = plant();
    let mut inputs = Inputs(Vec::new());
    closed_loop::run(&mut plant, &mut ctl, TS, PERIODS as usize, &mut inputs);
    if server.held == 0 && report.stale == 0 {
        for (k, (&(u, _), &v)) in applied.iter().zip(&inputs.0).enumerate() {
            assert_eq!(u, v, "period {k}");
        }
    } else {
        eprintln!(
            "{} periods held, {} stale: inputs not compared",
            server.held, report.stale
        );
    }
    assert!(plant.time() > 0.0);
}
