use nalgebra::DVector;

use crate::controller::PeriodStatus;
use crate::dims::Dims;
use crate::error::Result;

/// A whole controller as the closed loop sees it: references and
/// measurements in, inputs out, once per control period. Implemented by
/// the one-period composition [`Controller`](crate::controller::Controller)
/// and by the compositions built from it (a bank of per-axis controllers,
/// a controller scheduled over a parameter grid, both in `amb-mpc`), so one
/// closed-loop runner ([`crate::closed_loop`]) drives any of them on any
/// [`Plant`](super::Plant).
///
/// Same conventions as the other plug-ins: SI units, caller-owned output
/// buffers, no allocation and no panic on bad data in
/// [`step`](Control::step); wrong lengths may panic.
pub trait Control {
    /// Dimensions: `ny` references and measurements, `nu` inputs, and the
    /// lengths `nx`, `nd` of [`x_hat`](Control::x_hat) and
    /// [`d_hat`](Control::d_hat).
    fn dims(&self) -> Dims;
    /// The sample time the controller was designed for \[s\], if it knows
    /// one (the default: `None`); see
    /// [`closed_loop::try_run`](crate::closed_loop::try_run).
    fn sample_time(&self) -> Option<f64> {
        None
    }
    /// One control period: reference `r` (`ny`, e.g. \[m\]) and measurement
    /// `y` (`ny`, \[m\]) in, the input `u(k)` (`nu`, e.g. \[A\]) written into `u`.
    fn step(&mut self, r: &DVector<f64>, y: &DVector<f64>, u: &mut DVector<f64>) -> PeriodStatus;
    /// State estimate after the last period (`nx`, SI units of the state).
    fn x_hat(&self) -> &DVector<f64>;
    /// Disturbance estimate after the last period (`nd`, e.g. \[N\]).
    fn d_hat(&self) -> &DVector<f64>;
    /// Sets the estimate (bumpless start or transfer). Errors on wrong
    /// lengths or non-finite values.
    fn reset(&mut self, x_hat: &DVector<f64>, d_hat: &DVector<f64>) -> Result<()>;
    /// The input applied during the last period (`nu`), `u(k-1)` of the
    /// next [`step`](Control::step).
    fn last_input(&self) -> &DVector<f64>;
    /// Sets `u(k-1)` (bumpless transfer). Errors on a wrong length or a
    /// non-finite value.
    fn set_last_input(&mut self, u: &DVector<f64>) -> Result<()>;
    /// Tells the controller the scheduling parameter (e.g. the measured
    /// spin speed \[rad/s\]) before the next [`step`](Control::step). A fixed
    /// design ignores it (the default). Must not allocate.
    fn schedule(&mut self, parameter: f64) {
        let _ = parameter;
    }
    /// Index of the active design of a scheduled controller (0 for a fixed
    /// design, the default).
    fn schedule_index(&self) -> usize {
        0
    }
    /// Tells a controller with harmonic disturbance states the fundamental
    /// frequency `f_hz` \[Hz\] (a rotor's measured spin frequency) that
    /// their oscillators follow from the next [`step`](Control::step)
    /// ([`Estimator::follow`](crate::traits::Estimator::follow)). `false`
    /// (the default): no harmonic states, or `f_hz` refused and the last
    /// frequency kept. Must not allocate.
    fn follow(&mut self, f_hz: f64) -> bool {
        let _ = f_hz;
        false
    }
}

impl<C: Control + ?Sized> Control for Box<C> {
    fn dims(&self) -> Dims {
        (**self).dims()
    }
    fn sample_time(&self) -> Option<f64> {
        (**self).sample_time()
    }
    fn step(&mut self, r: &DVector<f64>, y: &DVector<f64>, u: &mut DVector<f64>) -> PeriodStatus {
        (**self).step(r, y, u)
    }
    fn x_hat(&self) -> &DVector<f64> {
        (**self).x_hat()
    }
    fn d_hat(&self) -> &DVector<f64> {
        (**self).d_hat()
    }
    fn reset(&mut self, x_hat: &DVector<f64>, d_hat: &DVector<f64>) -> Result<()> {
        (**self).reset(x_hat, d_hat)
    }
    fn last_input(&self) -> &DVector<f64> {
        (**self).last_input()
    }
    fn set_last_input(&mut self, u: &DVector<f64>) -> Result<()> {
        (**self).set_last_input(u)
    }
    fn schedule(&mut self, parameter: f64) {
        (**self).schedule(parameter)
    }
    fn schedule_index(&self) -> usize {
        (**self).schedule_index()
    }
    fn follow(&mut self, f_hz: f64) -> bool {
        (**self).follow(f_hz)
    }
}
