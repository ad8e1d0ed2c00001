//! One 1-DOF run: the library's multi-rate closed loop
//! ([`amb_core::closed_loop`]: plant and current loops at 20 kHz,
//! controller at its own rate, 5 kHz, as in Section 4.1) on the nonlinear
//! plant, recorded per period, stopped at a touchdown or a divergence.

use amb_core::closed_loop::{self, Observer, Period};
use amb_core::traits::{Control, Plant, PlantStatus};
use amb_plants::one_dof::{OneDofAmb, OneDofConfig};
use amb_plants::Schedule;
use nalgebra::DVector;

use crate::error::RigError;

pub use amb_analysis::levels::Sample;

/// What one run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// One sample per controller period.
    pub samples: Vec<Sample>,
    /// Wall time of each `Controller::step` \[ns\].
    pub solve_times_ns: Vec<f64>,
    /// Time of the first touchdown \[s\], which ends the run.
    pub touchdown_at: Option<f64>,
    /// Time the plant state became non-finite \[s\] (the model left its
    /// range of validity), which ends the run.
    pub diverged_at: Option<f64>,
    /// Simulated time / wall time.
    pub real_time_factor: f64,
}

/// What drives a run besides the plant's own schedules.
#[derive(Debug, Clone, Copy)]
pub struct Drive<'a> {
    /// The reference \[m\] over time, read at the start of each period.
    pub reference: &'a Schedule,
    /// Tell the controller the plant's bias current \[A\] before each
    /// period (a bias-scheduled bank, [`crate::controller::bias_scheduled`]).
    pub schedule_on_bias: bool,
    /// The run starts landed on a backup bearing: the controller's
    /// estimate is set to that state at rest (no load), and contacts until
    /// the rotor first leaves the bearing are not a touchdown.
    pub starts_landed: bool,
}

/// Records the run; a touchdown ends it.
struct Recorder {
    reference: Schedule,
    schedule_on_bias: bool,
    /// Still resting on the backup bearing it started on.
    landed: bool,
    samples: Vec<Sample>,
    solve_times_ns: Vec<f64>,
    touchdown_at: Option<f64>,
    diverged_at: Option<f64>,
    watch: crate::deadline::Watch,
    events: crate::events::EventLog,
}

impl Observer<OneDofAmb> for Recorder {
    fn reference(&mut self, plant: &OneDofAmb, r: &mut DVector<f64>) -> Option<f64> {
        r[0] = self.reference.at(plant.time());
        self.schedule_on_bias.then(|| plant.state().bias_current)
    }

    fn period(&mut self, p: &Period<'_, OneDofAmb>) {
        let s = p.plant.state();
        self.solve_times_ns.push(p.controller_ns);
        self.watch.note(p.controller_ns);
        self.events.period(s.t, &p.status, p.schedule_index);
        self.samples.push(Sample {
            t: s.t,
            q: s.q,
            y: p.y[0],
            q_hat: p.x_hat[0],
            v_hat: p.x_hat[1],
            d_hat: p.d_hat[0],
            u: p.u[0],
            i1: s.i1,
            i2: s.i2,
            f_ext: s.external_force,
            i_d: s.disturbance_current,
            i0: s.bias_current,
        });
    }

    fn stepped(&mut self, plant: &OneDofAmb, status: PlantStatus) -> bool {
        if self.landed {
            if status.touchdown {
                // resting where it started: not a touchdown
                return !(status.diverged || self.watch.expired(plant.time()));
            }
            self.landed = false;
        }
        if status.touchdown {
            self.touchdown_at = Some(plant.time());
            self.events.touchdown(plant.time());
        }
        if status.diverged {
            self.diverged_at = Some(plant.time());
            self.events.diverged(plant.time());
        }
        !(status.touchdown || status.diverged || self.watch.expired(plant.time()))
    }
}

/// Runs `controller` on the nonlinear plant `plant_cfg` for `duration` \[s\]
/// at sample time `ts` \[s\] with reference `r` \[m\], through the
/// library's closed loop ([`amb_core::closed_loop::run`]). Any controller
/// composes (see `examples/custom_estimator.rs`); it must estimate
/// `x = [q, v]` and one disturbance force.
pub fn run<C: Control + ?Sized>(
    controller: &mut C,
    plant_cfg: OneDofConfig,
    ts: f64,
    duration: f64,
    r: f64,
) -> Result<RunResult, RigError> {
    run_named("run", controller, plant_cfg, ts, duration, r)
}

/// [`run`], its events (`amb-rig -v`) labelled `label`.
pub fn run_named<C: Control + ?Sized>(
    label: &str,
    controller: &mut C,
    plant_cfg: OneDofConfig,
    ts: f64,
    duration: f64,
    r: f64,
) -> Result<RunResult, RigError> {
    run_scheduled(
        label,
        controller,
        plant_cfg,
        ts,
        duration,
        &Drive {
            reference: &Schedule::constant(r),
            schedule_on_bias: false,
            starts_landed: false,
        },
    )
}

/// [`run_named`] driven by `drive`: the reference over time, the bias
/// told to a scheduled controller, a start on the backup bearing.
pub fn run_scheduled<C: Control + ?Sized>(
    label: &str,
    controller: &mut C,
    plant_cfg: OneDofConfig,
    ts: f64,
    duration: f64,
    drive: &Drive<'_>,
) -> Result<RunResult, RigError> {
    let q0 = plant_cfg.initial_displacement;
    let mut plant = OneDofAmb::new(plant_cfg)?;
    if drive.starts_landed {
        // a landed start is a known state: at rest on the bearing
        let dims = controller.dims();
        let mut x_hat = DVector::zeros(dims.nx);
        x_hat[0] = q0;
        controller.reset(&x_hat, &DVector::zeros(dims.nd))?;
    }
    let steps = (duration / ts).round() as usize;
    let mut rec = Recorder {
        reference: drive.reference.clone(),
        schedule_on_bias: drive.schedule_on_bias,
        landed: drive.starts_landed,
        samples: Vec::with_capacity(steps),
        solve_times_ns: Vec::with_capacity(steps),
        touchdown_at: None,
        diverged_at: None,
        watch: crate::deadline::Watch::default(),
        events: crate::events::EventLog::new(label),
    };
    let stats = closed_loop::try_run(&mut plant, controller, ts, steps, &mut rec)?;
    rec.events.finish(plant.time());
    rec.watch.result(duration)?;
    Ok(RunResult {
        real_time_factor: plant.time() / stats.wall_s.max(1e-9),
        samples: rec.samples,
        solve_times_ns: rec.solve_times_ns,
        touchdown_at: rec.touchdown_at,
        diverged_at: rec.diverged_at,
    })
}
