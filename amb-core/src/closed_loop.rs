//! The multi-rate closed loop of any [`Plant`] with any [`Control`]: the
//! plant advances in its own (faster) internal steps, e.g. current loops at
//! 20 kHz, over one controller period `Ts` at a time, as in Section 4.1.
//!
//! One period `k`, at `t_k = k Ts`:
//!
//! ```text
//! y(k) = plant.measure()                      sensor sample
//! r(k), p(k) = observer.reference(plant)      reference, scheduling parameter
//! controller.schedule(p(k))                   (if the observer gave one)
//! u(k) = controller.step(r(k), y(k))          one control period
//! observer.period(...)                        record the period
//! plant.step(u(k), Ts)                        hold u(k) over [t_k, t_k+1)
//! observer.stepped(plant, status)             continue or stop (e.g. touchdown)
//! ```
//!
//! With the predictor form of eq (13) the estimate `x_hat(k|k-1)` uses
//! measurements up to `y(k-1)`, so the command is in effect computed during
//! the previous period and applied during `[t_k, t_k+1)`: the paper's
//! "applied to the system during the next sampling period".
//!
//! The runner allocates its three vectors once; what the observer records
//! is the observer's business.

use std::time::Instant;

use nalgebra::DVector;

use crate::controller::PeriodStatus;
use crate::traits::{Control, Plant, PlantStatus};

/// What the runner shows the observer after each control period.
#[derive(Debug)]
pub struct Period<'a, P: ?Sized> {
    /// The plant, before it advances over this period.
    pub plant: &'a P,
    /// The measurement `y(k)` \[m\].
    pub y: &'a DVector<f64>,
    /// The reference `r(k)` \[m\].
    pub r: &'a DVector<f64>,
    /// The input `u(k)` \[A\].
    pub u: &'a DVector<f64>,
    /// The controller's state estimate after the period.
    pub x_hat: &'a DVector<f64>,
    /// The controller's disturbance estimate after the period \[N\].
    pub d_hat: &'a DVector<f64>,
    /// The controller's status.
    pub status: PeriodStatus,
    /// Index of the controller's active design (0 unless scheduled).
    pub schedule_index: usize,
    /// Wall time of `schedule` + `step` \[ns\].
    pub controller_ns: f64,
}

/// The hooks of one run: the reference, recording, and when to stop.
pub trait Observer<P: ?Sized> {
    /// Writes the reference `r(k)` (`ny`) for the plant's current time and
    /// returns the scheduling parameter for the controller, if any (e.g.
    /// the measured spin speed \[rad/s\]).
    fn reference(&mut self, plant: &P, r: &mut DVector<f64>) -> Option<f64>;
    /// Called after the controller's period, before the plant advances.
    fn period(&mut self, period: &Period<'_, P>);
    /// Called after the plant advanced by one period; `false` ends the run.
    fn stepped(&mut self, plant: &P, status: PlantStatus) -> bool;
}

/// [`run`], after checking that the controller was designed for the
/// period `ts` \[s\] it is stepped at (when it says: [`Control::sample_time`])
/// and has the plant's numbers of inputs and outputs ([`check_dims`]):
/// a design discretised at another rate predicts the wrong plant, which is
/// an error, not a run. A relative difference up to 1e-9 is rounding.
#[track_caller]
pub fn try_run<P, C, O>(
    plant: &mut P,
    controller: &mut C,
    ts: f64,
    periods: usize,
    observer: &mut O,
) -> crate::Result<LoopStats>
where
    P: Plant + ?Sized,
    C: Control + ?Sized,
    O: Observer<P> + ?Sized,
{
    check_sample_time(controller, ts)?;
    check_dims(plant, controller)?;
    Ok(run(plant, controller, ts, periods, observer))
}

/// Checks that `controller` has the plant's numbers of inputs and
/// outputs ([`run`] panics where they differ; [`try_run`] returns this).
pub fn check_dims<P: Plant + ?Sized, C: Control + ?Sized>(
    plant: &P,
    controller: &C,
) -> crate::Result<()> {
    let dims = controller.dims();
    if dims.nu == plant.nu() && dims.ny == plant.ny() {
        return Ok(());
    }
    Err(crate::CoreError::InvalidParameter {
        what: "controller dims (nu, ny) against the plant's",
        value: if dims.nu == plant.nu() {
            dims.ny as f64
        } else {
            dims.nu as f64
        },
        rule: "the controller's nu and ny must be the plant's (Plant::nu, Plant::ny)",
    })
}

/// Checks that `controller` was designed for the period `ts` \[s\] (or does
/// not say what it was designed for).
pub fn check_sample_time<C: Control + ?Sized>(controller: &C, ts: f64) -> crate::Result<()> {
    match controller.sample_time() {
        Some(design) if !(ts.is_finite() && (ts - design).abs() <= 1e-9 * design.abs()) => {
            Err(crate::CoreError::InvalidParameter {
                what: "closed-loop period Ts [s]",
                value: ts,
                rule: "differs from the sample time the controller was designed for (Control::sample_time)",
            })
        }
        _ => Ok(()),
    }
}

/// How a run went.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopStats {
    /// Control periods run.
    pub periods: usize,
    /// `true` when the observer ended the run before `periods` were done.
    pub stopped_early: bool,
    /// Wall time of the whole run \[s\].
    pub wall_s: f64,
}

/// Runs `controller` on `plant` for at most `periods` control periods of
/// `ts` \[s\] each (see the module docs for the order within a period).
///
/// # Panics
/// If the controller's dimensions do not match the plant's `nu`, `ny`.
#[track_caller]
pub fn run<P, C, O>(
    plant: &mut P,
    controller: &mut C,
    ts: f64,
    periods: usize,
    observer: &mut O,
) -> LoopStats
where
    P: Plant + ?Sized,
    C: Control + ?Sized,
    O: Observer<P> + ?Sized,
{
    let dims = controller.dims();
    assert!(
        dims.nu == plant.nu() && dims.ny == plant.ny(),
        "closed_loop::run: controller nu = {}, ny = {} vs plant nu = {}, ny = {}",
        dims.nu,
        dims.ny,
        plant.nu(),
        plant.ny()
    );
    let (mut y, mut u, mut r) = (
        DVector::zeros(dims.ny),
        DVector::zeros(dims.nu),
        DVector::zeros(dims.ny),
    );
    let wall = Instant::now();
    let mut done = 0;
    let mut stopped_early = false;
    for _ in 0..periods {
        plant.measure(&mut y);
        let parameter = observer.reference(plant, &mut r);
        let start = Instant::now();
        if let Some(p) = parameter {
            controller.schedule(p);
        }
        let status = controller.step(&r, &y, &mut u);
        let controller_ns = start.elapsed().as_nanos() as f64;
        observer.period(&Period {
            plant,
            y: &y,
            r: &r,
            u: &u,
            x_hat: controller.x_hat(),
            d_hat: controller.d_hat(),
            status,
            schedule_index: controller.schedule_index(),
            controller_ns,
        });
        let st = plant.step(&u, ts);
        done += 1;
        if !observer.stepped(plant, st) {
            stopped_early = true;
            break;
        }
    }
    LoopStats {
        periods: done,
        stopped_early,
        wall_s: wall.elapsed().as_secs_f64(),
    }
}
