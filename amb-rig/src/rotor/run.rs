//! One rotor run: the library's closed loop ([`amb_core::closed_loop`])
//! with the rotor plant at the current-loop rate and any [`Control`] at
//! `controller.ts`, the measured spin speed as the scheduling parameter
//! ([`SpeedMeasurement`]),
//! recorded per period, stopped at the first touchdown after lift-off or a
//! divergence.

use amb_core::closed_loop::{self, Observer, Period};
use amb_core::traits::{Control, Plant, PlantStatus};
use amb_plants::flexible::FlexibleRotorAmb;
use amb_plants::rotor::{RotorAmb, RotorAmbConfig, RotorAmbState};
use nalgebra::DVector;
use serde::Serialize;

use crate::config::rotor::SpeedMeasurement;
use crate::error::RigError;

/// One controller period of a rotor trace (SI units; arrays in the order
/// `[x_A, x_B, y_A, y_B]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RotorSample {
    /// Time \[s\].
    pub t: f64,
    /// True bearing displacements \[m\].
    pub s: [f64; 4],
    /// Estimated bearing displacements \[m\].
    pub s_hat: [f64; 4],
    /// Estimated disturbance forces \[N\].
    pub d_hat: [f64; 4],
    /// Control currents \[A\].
    pub u: [f64; 4],
    /// External loads applied \[N\].
    pub f_ext: [f64; 4],
    /// Spin speed \[rad/s\].
    pub spin: f64,
    /// Magnetic force of each bearing axis \[N\] (eq 2 at the coil currents).
    pub force: [f64; 4],
    /// The measurement the controller got (sensor noise, runout) \[m\].
    pub y: [f64; 4],
    /// On the backup bearing at A, B.
    pub contact: [bool; 2],
    /// Index of the active design in the speed grid.
    pub grid_index: usize,
}

impl amb_analysis::synchronous::RotorSample for RotorSample {
    fn t(&self) -> f64 {
        self.t
    }
    fn spin(&self) -> f64 {
        self.spin
    }
    fn s(&self) -> [f64; 4] {
        self.s
    }
}

/// A sample seen through another of its signals (the currents, the
/// forces, the measurements) for the harmonic fits of
/// [`amb_analysis::synchronous`].
pub(crate) struct SignalView<'a>(pub &'a RotorSample, pub fn(&RotorSample) -> [f64; 4]);

impl amb_analysis::synchronous::RotorSample for SignalView<'_> {
    fn t(&self) -> f64 {
        self.0.t
    }
    fn spin(&self) -> f64 {
        self.0.spin
    }
    fn s(&self) -> [f64; 4] {
        (self.1)(self.0)
    }
}

/// A reference that moves from `from` to zero, linearly, by `ramp_end`
/// \[s\] (a lift-off trajectory), then stays at zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceRamp {
    /// Reference at `t = 0` \[m\].
    pub from: [f64; 4],
    /// End of the ramp \[s\] (0: the reference is zero throughout).
    pub ramp_end: f64,
}

impl ReferenceRamp {
    /// The centre throughout.
    pub const CENTRE: ReferenceRamp = ReferenceRamp {
        from: [0.0; 4],
        ramp_end: 0.0,
    };

    fn write(&self, t: f64, r: &mut DVector<f64>) {
        let s = if t >= self.ramp_end {
            0.0
        } else {
            1.0 - t / self.ramp_end
        };
        for k in 0..4 {
            r[k] = s * self.from[k];
        }
    }
}

/// What one rotor run produced.
#[derive(Debug, Clone)]
pub struct RotorRunResult {
    /// One sample per controller period.
    pub samples: Vec<RotorSample>,
    /// Wall time of each controller period \[ns\].
    pub solve_times_ns: Vec<f64>,
    /// Start of the first stretch of [`LIFTOFF_HOLD`] with both bearings off
    /// their backup bearings \[s\].
    pub liftoff_at: Option<f64>,
    /// First contact with a backup bearing after lift-off \[s\], which
    /// ends the run.
    pub touchdown_at: Option<f64>,
    /// Time the plant state became non-finite \[s\], which ends the run.
    pub diverged_at: Option<f64>,
    /// Periods in which a measurement was rejected.
    pub rejected_measurements: usize,
    /// Periods in which the fallback law acted.
    pub fallback_periods: usize,
    /// Simulated time / wall time.
    pub real_time_factor: f64,
}

fn first4(v: &DVector<f64>) -> [f64; 4] {
    core::array::from_fn(|k| v[k])
}

/// How long both bearings must stay clear of their backup bearings for a
/// lift-off \[s\]: the rotor leaves the backup bearings slowly and may
/// touch them again for a period or two while it does.
pub const LIFTOFF_HOLD: f64 = 20e-3;

/// Records the run and trips it at the first touchdown after lift-off.
struct Recorder {
    reference: ReferenceRamp,
    speed: SpeedMeasurement,
    samples: Vec<RotorSample>,
    solve_times_ns: Vec<f64>,
    in_contact: bool,
    /// Since when both bearings have been clear, before lift-off.
    clear_since: Option<f64>,
    liftoff_at: Option<f64>,
    touchdown_at: Option<f64>,
    diverged_at: Option<f64>,
    rejected: usize,
    fallback: usize,
    watch: crate::deadline::Watch,
    events: crate::events::EventLog,
}

/// A rotor plant the runner can record: its signals as the rigid rotor
/// reports them (bearing displacements, contact, spin).
pub trait RotorPlant: Plant {
    /// Signals now.
    fn rotor_state(&self) -> RotorAmbState;
}

impl RotorPlant for RotorAmb {
    fn rotor_state(&self) -> RotorAmbState {
        self.state()
    }
}

impl RotorPlant for FlexibleRotorAmb {
    fn rotor_state(&self) -> RotorAmbState {
        self.state()
    }
}

impl<P: RotorPlant> Observer<P> for Recorder {
    fn reference(&mut self, plant: &P, r: &mut DVector<f64>) -> Option<f64> {
        let st = plant.rotor_state();
        self.reference.write(st.t, r);
        Some(self.speed.measure(st.spin))
    }

    fn period(&mut self, p: &Period<'_, P>) {
        let st = p.plant.rotor_state();
        self.solve_times_ns.push(p.controller_ns);
        self.watch.note(p.controller_ns);
        self.events
            .period(p.plant.time(), &p.status, p.schedule_index);
        self.rejected += usize::from(p.status.measurement_rejected());
        self.fallback += usize::from(p.status.backend_bypassed());
        self.samples.push(RotorSample {
            t: st.t,
            s: st.displacement,
            s_hat: first4(p.x_hat),
            d_hat: first4(p.d_hat),
            u: first4(p.u),
            f_ext: st.external_force,
            spin: st.spin,
            force: st.magnetic_force,
            y: first4(p.y),
            contact: st.contact,
            grid_index: p.schedule_index,
        });
    }

    fn stepped(&mut self, plant: &P, status: PlantStatus) -> bool {
        if self.watch.expired(plant.time()) {
            return false;
        }
        if status.diverged {
            self.diverged_at = Some(plant.time());
            self.events.diverged(plant.time());
            return false;
        }
        let contact = plant.rotor_state().contact.iter().any(|&c| c);
        let t = plant.time();
        if self.liftoff_at.is_none() {
            // a bounce while lifting off is not a trip: lift-off is the start
            // of the first LIFTOFF_HOLD with both bearings clear
            if contact {
                self.clear_since = None;
            } else {
                let since = *self.clear_since.get_or_insert(t);
                if t - since >= LIFTOFF_HOLD {
                    self.liftoff_at = Some(since);
                }
            }
        } else if contact && !self.in_contact {
            // a touchdown trips the machine: the run ends, as on the 1-DOF rig
            self.touchdown_at = Some(plant.time());
            self.events.touchdown(plant.time());
            return false;
        }
        self.in_contact = contact;
        true
    }
}

/// Runs `controller` (bearing coordinates in and out; 8 estimated states
/// `[s; ds/dt]` and 4 bearing-force disturbances) on the rotor plant
/// `plant_cfg` for `duration` \[s\] at sample time `ts` \[s\] with reference
/// `reference`. The estimators start at the first measurement, at rest. A
/// run that starts on the backup bearings is "lifted off" once neither
/// bearing has touched for [`LIFTOFF_HOLD`] (from the start of that
/// stretch); the first touchdown after that ends the run (a trip).
pub fn run_rotor(
    controller: &mut dyn Control,
    plant_cfg: RotorAmbConfig,
    ts: f64,
    duration: f64,
    reference: ReferenceRamp,
) -> Result<RotorRunResult, RigError> {
    run_rotor_named(
        "rotor",
        controller,
        plant_cfg,
        ts,
        duration,
        reference,
        SpeedMeasurement::default(),
    )
}

/// [`run_rotor`], its events (`amb-rig -v`) labelled `label`, the
/// controller scheduled on the spin speed as `speed` measures it.
pub fn run_rotor_named(
    label: &str,
    controller: &mut dyn Control,
    plant_cfg: RotorAmbConfig,
    ts: f64,
    duration: f64,
    reference: ReferenceRamp,
    speed: SpeedMeasurement,
) -> Result<RotorRunResult, RigError> {
    run_rotor_on(
        label,
        controller,
        RotorAmb::new(plant_cfg)?,
        ts,
        duration,
        reference,
        speed,
    )
}

/// [`run_rotor_named`] on a built plant (the rigid or the flexible rotor).
pub fn run_rotor_on<P: RotorPlant>(
    label: &str,
    controller: &mut dyn Control,
    mut plant: P,
    ts: f64,
    duration: f64,
    reference: ReferenceRamp,
    speed: SpeedMeasurement,
) -> Result<RotorRunResult, RigError> {
    let steps = (duration / ts).round() as usize;
    let mut y = DVector::zeros(4);
    plant.measure(&mut y);
    let mut x0 = DVector::zeros(controller.dims().nx);
    x0.rows_mut(0, 4).copy_from(&y);
    controller.reset(&x0, &DVector::zeros(controller.dims().nd))?;
    let in_contact = plant.rotor_state().contact.iter().any(|&c| c);
    let mut rec = Recorder {
        reference,
        speed,
        samples: Vec::with_capacity(steps),
        solve_times_ns: Vec::with_capacity(steps),
        in_contact,
        clear_since: None,
        liftoff_at: (!in_contact).then_some(0.0),
        touchdown_at: None,
        diverged_at: None,
        rejected: 0,
        fallback: 0,
        watch: crate::deadline::Watch::default(),
        events: crate::events::EventLog::new(label),
    };
    let stats = closed_loop::try_run(&mut plant, controller, ts, steps, &mut rec)?;
    rec.events.finish(plant.time());
    // clear at the end but for less than the hold: lifted off all the same
    let liftoff_at = rec.liftoff_at.or(rec.clear_since);
    rec.watch.result(duration)?;
    Ok(RotorRunResult {
        real_time_factor: plant.time() / stats.wall_s.max(1e-9),
        samples: rec.samples,
        solve_times_ns: rec.solve_times_ns,
        liftoff_at,
        touchdown_at: rec.touchdown_at,
        diverged_at: rec.diverged_at,
        rejected_measurements: rec.rejected,
        fallback_periods: rec.fallback,
    })
}
