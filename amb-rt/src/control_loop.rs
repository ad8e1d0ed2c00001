//! The real-time control loop: absolute deadlines on `CLOCK_MONOTONIC`
//! (or the virtual clock of a simulation), one [`PeriodIo`] exchange and
//! one controller period each, the safety [`Supervisor`] around the
//! controller, and a wait-free ring buffer (`rtrb`) to a logging thread.
//! Nothing inside the loop allocates or blocks in the kernel: the wait is
//! `clock_nanosleep` to an absolute time, the socket is non-blocking.
//!
//! One period `k`, deadline `t_k = t_0 + k Ts`:
//!
//! ```text
//! wait until t_k                         (woke - t_k: the start jitter)
//! io.read(k, t_k + sample_wait)          newest sample, or stale
//! supervisor.plan(sample)                faults, ramps, reference
//! controller.step(r, y or NaN)           when the plan runs it
//! supervisor.output(u, status)           overcurrent, fallbacks, buffer
//! io.write(u, estimate)                  (done - t_sample: the latency)
//! log.push(record)                       wait-free; a full ring counts a drop
//!                                        (on the virtual clock the loop waits)
//! ```
//!
//! `t_0` is the first sample's time plus [`LoopOptions::phase_s`]: the loop
//! locks to the plant's sampling instants (one clock on one host; across
//! hosts the link would need a clock servo, which this loop does not do).

use amb_core::traits::Control;
use amb_embedded::safety::{Command, Record, SafetyState, SensorSample, Supervisor};
use nalgebra::DVector;

use crate::clock::{now_ns, wait_until, WaitMode};
use crate::io::{LinkCounters, PeriodIo, Sample, MAX_IO};
use crate::packet::{FLAG_ENDED, FLAG_FAULT, MAX_WORDS};

/// The loop's clock.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clock {
    /// The wall clock (`CLOCK_MONOTONIC`), waiting as said.
    Monotonic(WaitMode),
    /// Simulated time: every deadline is met at once (an in-process
    /// simulation through [`crate::SimulatedIo`]).
    Virtual,
}

/// How the supervisor starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// The rotor is levitated already (a simulation's start, or a hand
    /// over): `Levitated` from the first period.
    Levitated,
    /// The rotor rests on its backup bearing: [`Command::Levitate`] at the
    /// first period (the reference ramps up from rest).
    LiftOff,
}

/// How the loop runs.
#[derive(Debug, Clone, Copy)]
pub struct LoopOptions {
    /// Controller period \[s\].
    pub ts: f64,
    /// Periods to run.
    pub periods: u64,
    /// The clock.
    pub clock: Clock,
    /// Time after the first sample's time of every deadline \[s\] (phase
    /// of the loop within the plant's period).
    pub phase_s: f64,
    /// How long after its deadline a period waits for its sample \[s\]
    /// (then it is stale and the controller predicts without it).
    pub sample_wait_s: f64,
    /// How the supervisor starts.
    pub start: Start,
    /// How long the link's handshake may take \[s\].
    pub start_timeout_s: f64,
    /// Land (ramp down to rest) over the last periods of the run, leaving
    /// time for the ramp and arrival; the run ends landed.
    pub land_at_end: bool,
    /// Tell the controller the measured speed each period
    /// (`Control::schedule`), when finite.
    pub schedule_on_speed: bool,
    /// Counts the loop thread's allocations (e.g.
    /// `amb_core::alloc_count::allocations`): the report then says how
    /// many the loop made between its first and last period.
    pub allocation_counter: Option<fn() -> usize>,
}

/// One period, as the logging thread receives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodRecord {
    /// Period index.
    pub k: u64,
    /// Its deadline \[ns\].
    pub deadline_ns: i64,
    /// When the loop woke \[ns\].
    pub woke_ns: i64,
    /// When its sample was read \[ns\].
    pub read_ns: i64,
    /// When its command was written \[ns\].
    pub done_ns: i64,
    /// When its sample was taken \[ns\] (plant side; the last one's when
    /// stale).
    pub sample_ns: i64,
    /// A fresh sample arrived.
    pub fresh: bool,
    /// The supervisor's state after the period.
    pub state: SafetyState,
    /// Positions used.
    pub ny: usize,
    /// Inputs used.
    pub nu: usize,
    /// Measurement \[m\] (NaN when stale).
    pub y: [f64; MAX_IO],
    /// Reference handed to the controller \[m\].
    pub r: [f64; MAX_IO],
    /// Current written \[A\].
    pub u: [f64; MAX_IO],
    /// The first disturbance estimate after the period (e.g. \[N\]).
    pub d_hat0: f64,
}

/// What the loop did.
#[derive(Debug, Clone)]
pub struct LoopReport {
    /// Every period's record, in order (as many as the ring delivered).
    pub records: Vec<PeriodRecord>,
    /// Records the ring had no room for (the logging thread fell behind;
    /// never on the virtual clock, which waits for room).
    pub log_dropped: u64,
    /// Periods run.
    pub periods: u64,
    /// Periods whose command was written after the next deadline.
    pub deadline_misses: u64,
    /// Periods with a fresh sample.
    pub fresh: u64,
    /// Periods without one.
    pub stale: u64,
    /// The link's counters at the end.
    pub link: LinkCounters,
    /// Allocations of the loop thread inside the loop, when counted.
    pub allocations: Option<usize>,
    /// The supervisor's state at the end.
    pub final_state: SafetyState,
    /// The fault, if one ended operation.
    pub fault: Option<amb_embedded::safety::Fault>,
    /// The supervisor's drop counter.
    pub drops: u32,
    /// The event log: (time \[s\] since the first period, event).
    pub events: Vec<(f64, String)>,
    /// The pre-fault buffer, oldest first (times in s since the first
    /// period); the last periods of the run when no fault froze it.
    pub pre_fault: Vec<Record<MAX_IO, MAX_IO>>,
    /// The time the buffer was frozen at \[s\], when a fault froze it.
    pub frozen_at: Option<f64>,
}

/// Why the loop could not start.
#[derive(Debug, thiserror::Error)]
pub enum LoopError {
    /// The controller does not fit the link or the supervisor.
    #[error("the controller has ny = {ny}, nu = {nu}: the supervisor takes {sny} and {snu}, a link at most {MAX_IO}")]
    Shape {
        /// The controller's outputs.
        ny: usize,
        /// The controller's inputs.
        nu: usize,
        /// The supervisor's.
        sny: usize,
        /// The supervisor's.
        snu: usize,
    },
    /// An option out of its range.
    #[error("loop option {what} = {value}: {rule}")]
    Option {
        /// The option.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The rule.
        rule: &'static str,
    },
    /// The link's handshake failed.
    #[error(transparent)]
    Link(#[from] crate::LinkError),
    /// The logging thread could not be started.
    #[error("logging thread: {0}")]
    Thread(std::io::Error),
}

fn event_text(kind: &amb_embedded::safety::EventKind) -> String {
    use amb_embedded::safety::EventKind as E;
    match kind {
        E::State { from, to } => format!("state {} -> {}", from.name(), to.name()),
        E::Fault(f) => format!("fault {} ({:?})", f.name(), f.action()),
        E::Command(c) => format!("command {c:?}"),
        E::Refused(c) => format!("command {c:?} refused"),
    }
}

/// Runs `controller` through `io` under `supervisor` for
/// `options.periods` periods (see the module docs). On the monotonic
/// clock, period 0 waits up to one second for a sample and the deadlines
/// lock to its time plus the phase (to now when none came).
#[allow(clippy::too_many_lines)]
pub fn run<C, IO, const NY: usize, const NU: usize, const CAP: usize, const EV: usize>(
    controller: &mut C,
    io: &mut IO,
    supervisor: &mut Supervisor<NY, NU, CAP, EV>,
    options: &LoopOptions,
) -> Result<LoopReport, LoopError>
where
    C: Control + ?Sized,
    IO: PeriodIo + ?Sized,
{
    let dims = controller.dims();
    if dims.ny != NY || dims.nu != NU || NY > MAX_IO || NU > MAX_IO {
        return Err(LoopError::Shape {
            ny: dims.ny,
            nu: dims.nu,
            sny: NY,
            snu: NU,
        });
    }
    if !(options.ts.is_finite() && options.ts > 0.0) {
        return Err(LoopError::Option {
            what: "ts [s]",
            value: options.ts,
            rule: "must be finite and > 0",
        });
    }
    for (what, v) in [
        ("phase_s [s]", options.phase_s),
        ("sample_wait_s [s]", options.sample_wait_s),
    ] {
        if !(v.is_finite() && v >= 0.0 && v < options.ts) {
            return Err(LoopError::Option {
                what,
                value: v,
                rule: "must be finite, >= 0 and below the period",
            });
        }
    }
    let ts_ns = (options.ts * 1e9).round() as i64;
    let periods = options.periods;
    let (mut producer, mut consumer) = rtrb::RingBuffer::<PeriodRecord>::new(8192);
    let capacity = usize::try_from(periods).unwrap_or(usize::MAX).min(1 << 26);
    let logger = std::thread::Builder::new()
        .name("amb-rt-log".into())
        .spawn(move || {
            let mut out = Vec::with_capacity(capacity);
            loop {
                match consumer.pop() {
                    Ok(r) => out.push(r),
                    Err(_) if consumer.is_abandoned() => {
                        while let Ok(r) = consumer.pop() {
                            out.push(r);
                        }
                        return out;
                    }
                    Err(_) => std::thread::sleep(std::time::Duration::from_micros(500)),
                }
            }
        })
        .map_err(LoopError::Thread)?;

    let (mut y, mut r, mut u) = (DVector::zeros(NY), DVector::zeros(NY), DVector::zeros(NU));
    let mut x_rest = DVector::zeros(dims.nx);
    for (x, &q) in x_rest.iter_mut().zip(&supervisor.config().rest) {
        *x = q;
    }
    let d_zero = DVector::zeros(dims.nd);
    let u_zero = DVector::zeros(NU);
    let mut diag = [0.0; MAX_WORDS];
    let mut sample = Sample::empty(NY);
    let virtual_clock = matches!(options.clock, Clock::Virtual);
    io.start(options.start_timeout_s)?;
    let t0 = if virtual_clock {
        0
    } else {
        io.read(0, now_ns() + 1_000_000_000, &mut sample);
        let base = if sample.fresh {
            sample.t_sample_ns
        } else {
            now_ns()
        };
        base + (options.phase_s * 1e9).round() as i64
    };
    let land_periods = if options.land_at_end {
        let c = supervisor.config();
        let travel = c
            .rest
            .iter()
            .map(|&q| (q.abs() + c.arrive_tolerance) / c.land_speed)
            .fold(0.0, f64::max);
        ((travel + c.land_timeout + 2.0 * options.ts * f64::from(c.arrive_periods)) / options.ts)
            .ceil() as u64
    } else {
        0
    };
    let mut report = LoopReport {
        records: Vec::new(),
        log_dropped: 0,
        periods: 0,
        deadline_misses: 0,
        fresh: 0,
        stale: 0,
        link: LinkCounters::default(),
        allocations: None,
        final_state: supervisor.state(),
        fault: None,
        drops: 0,
        events: Vec::new(),
        pre_fault: Vec::new(),
        frozen_at: None,
    };
    let allocations_before = options.allocation_counter.map(|f| f());
    for k in 0..periods {
        let deadline = t0 + k as i64 * ts_ns;
        let woke = match options.clock {
            Clock::Monotonic(mode) => wait_until(deadline, mode),
            Clock::Virtual => deadline,
        };
        let t = k as f64 * options.ts;
        if k > 0 || virtual_clock {
            io.read(
                k,
                deadline + (options.sample_wait_s * 1e9) as i64,
                &mut sample,
            );
        }
        if virtual_clock {
            sample.t_read_ns = deadline;
        }
        if k == 0 {
            match options.start {
                Start::Levitated => {
                    let _ = supervisor.assume_levitated(t);
                }
                Start::LiftOff => {
                    let _ = supervisor.command(t, Command::Levitate);
                }
            }
        }
        if options.land_at_end && k + land_periods == periods {
            let _ = supervisor.command(t, Command::Land);
        }
        let mut s = SensorSample {
            t,
            fresh: sample.fresh,
            y: [0.0; NY],
            speed: sample.speed,
            r_cmd: [0.0; NY],
            link_lost: sample.link_lost,
        };
        for ((dy, dr), (&sy, &sr)) in
            s.y.iter_mut()
                .zip(s.r_cmd.iter_mut())
                .zip(sample.y.iter().zip(&sample.r))
        {
            *dy = sy;
            *dr = sr;
        }
        if sample.fresh {
            report.fresh += 1;
        } else {
            report.stale += 1;
        }
        let plan = supervisor.plan(&s);
        let mut u_cmd = [0.0; NU];
        let mut no_mpc = false;
        if plan.step_controller {
            if plan.reset_to_rest {
                let _ = controller.reset(&x_rest, &d_zero);
                let _ = controller.set_last_input(&u_zero);
            }
            for ((yv, rv), (&sy, &pr)) in
                y.iter_mut().zip(r.iter_mut()).zip(s.y.iter().zip(&plan.r))
            {
                *yv = if sample.fresh { sy } else { f64::NAN };
                *rv = pr;
            }
            if options.schedule_on_speed && sample.speed.is_finite() {
                controller.schedule(sample.speed);
            }
            let status = controller.step(&r, &y, &mut u);
            no_mpc = status.backend_bypassed();
            for (o, &v) in u_cmd.iter_mut().zip(u.iter()) {
                *o = v;
            }
        }
        let out = supervisor.output(&s, &plan, &u_cmd, no_mpc);
        let x_hat = controller.x_hat();
        let d_hat = controller.d_hat();
        let n_diag = (x_hat.len() + d_hat.len()).min(MAX_WORDS - NU);
        for (o, &v) in diag.iter_mut().zip(x_hat.iter().chain(d_hat.iter())) {
            *o = v;
        }
        let ending = k + 1 == periods;
        let mut flags = if supervisor.state() == SafetyState::Fault {
            FLAG_FAULT
        } else {
            0
        };
        if ending {
            flags |= FLAG_ENDED;
        }
        io.write(&sample, &out, diag.get(..n_diag).unwrap_or(&[]), flags);
        let done = if virtual_clock { deadline } else { now_ns() };
        if done > deadline + ts_ns {
            report.deadline_misses += 1;
        }
        let mut rec = PeriodRecord {
            k,
            deadline_ns: deadline,
            woke_ns: woke,
            read_ns: sample.t_read_ns,
            done_ns: done,
            sample_ns: sample.t_sample_ns,
            fresh: sample.fresh,
            state: supervisor.state(),
            ny: NY,
            nu: NU,
            y: [f64::NAN; MAX_IO],
            r: [0.0; MAX_IO],
            u: [0.0; MAX_IO],
            d_hat0: d_hat.get(0).copied().unwrap_or(f64::NAN),
        };
        for (o, &v) in rec.y.iter_mut().zip(&s.y) {
            *o = if sample.fresh { v } else { f64::NAN };
        }
        for (o, &v) in rec.r.iter_mut().zip(&plan.r) {
            *o = v;
        }
        for (o, &v) in rec.u.iter_mut().zip(&out) {
            *o = v;
        }
        // wait-free against the clock: a full ring drops the record; in
        // simulated time there is no deadline, so the loop waits for room
        let mut pending = rec;
        loop {
            match producer.push(pending) {
                Ok(()) => break,
                Err(rtrb::PushError::Full(back)) if virtual_clock => {
                    pending = back;
                    std::thread::yield_now();
                }
                Err(_) => {
                    report.log_dropped += 1;
                    break;
                }
            }
        }
        report.periods += 1;
    }
    if let (Some(f), Some(before)) = (options.allocation_counter, allocations_before) {
        report.allocations = Some(f() - before);
    }
    drop(producer);
    report.records = logger.join().unwrap_or_default();
    report.link = io.counters();
    report.final_state = supervisor.state();
    report.fault = supervisor.fault();
    report.drops = supervisor.drops();
    report.events = supervisor
        .events()
        .iter()
        .map(|e| (e.t_ns as f64 * 1e-9, event_text(&e.kind)))
        .collect();
    report.frozen_at = supervisor.buffer().frozen_at();
    report.pre_fault = supervisor
        .buffer()
        .iter()
        .map(|rec| {
            let mut w = Record {
                t: rec.t,
                y: [f64::NAN; MAX_IO],
                r: [0.0; MAX_IO],
                u: [0.0; MAX_IO],
            };
            for (o, &v) in w.y.iter_mut().zip(&rec.y) {
                *o = v;
            }
            for (o, &v) in w.r.iter_mut().zip(&rec.r) {
                *o = v;
            }
            for (o, &v) in w.u.iter_mut().zip(&rec.u) {
                *o = v;
            }
            w
        })
        .collect();
    Ok(report)
}
