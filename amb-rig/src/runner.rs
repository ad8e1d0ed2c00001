//! The multi-rate closed loop: plant and current loops at the current-loop
//! rate (20 kHz), controller at its own rate (5 kHz), as in Section 4.1.
//!
//! At each controller instant `t_k` the sensor is sampled and the
//! controller runs one period. With the predictor form of eq (13) the
//! estimate `x_hat(k|k-1)` uses measurements up to `y(k-1)`, so the command
//! is in effect computed during the previous period and applied during
//! `[t_k, t_k+1)`: the paper's "applied to the system during the next
//! sampling period".

use std::time::Instant;

use amb_core::controller::Controller;
use amb_core::traits::{Estimator, MpcBackend, Plant, TargetSolver};
use amb_plants::one_dof::{OneDofAmb, OneDofConfig};
use nalgebra::DVector;
use serde::Serialize;

use crate::error::RigError;

/// One controller period of a trace (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    /// Time \[s\].
    pub t: f64,
    /// True displacement \[m\].
    pub q: f64,
    /// Measured displacement \[m\].
    pub y: f64,
    /// Estimated displacement \[m\].
    pub q_hat: f64,
    /// Estimated velocity \[m/s\].
    pub v_hat: f64,
    /// Estimated disturbance force \[N\].
    pub d_hat: f64,
    /// Control current command \[A\].
    pub u: f64,
    /// Current of the `+q` coil \[A\].
    pub i1: f64,
    /// Current of the `-q` coil \[A\].
    pub i2: f64,
    /// External force applied \[N\].
    pub f_ext: f64,
    /// Disturbance current applied \[A\].
    pub i_d: f64,
    /// Plant bias current \[A\].
    pub i0: f64,
}

/// What one run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// One sample per controller period.
    pub samples: Vec<Sample>,
    /// Wall time of each `Controller::step` \[ns\].
    pub solve_times_ns: Vec<f64>,
    /// Time of the first touchdown \[s\], which ends the run.
    pub touchdown_at: Option<f64>,
    /// Simulated time / wall time.
    pub real_time_factor: f64,
}

/// Runs `controller` on the nonlinear plant `plant_cfg` for `duration` \[s\]
/// at sample time `ts` \[s\] with reference `r` \[m\]. Any estimator, target
/// solver and backend compose (see `examples/custom_estimator.rs`).
pub fn run<E: Estimator, T: TargetSolver, B: MpcBackend>(
    controller: &mut Controller<E, T, B>,
    plant_cfg: OneDofConfig,
    ts: f64,
    duration: f64,
    r: f64,
) -> Result<RunResult, RigError> {
    let mut plant = OneDofAmb::new(plant_cfg)?;
    let steps = (duration / ts).round() as usize;
    let mut samples = Vec::with_capacity(steps);
    let mut solve_times_ns = Vec::with_capacity(steps);
    let (mut y, mut u) = (DVector::zeros(1), DVector::zeros(1));
    let reference = DVector::from_element(1, r);
    let mut touchdown_at = None;
    let wall = Instant::now();
    for _ in 0..steps {
        plant.measure(&mut y);
        let start = Instant::now();
        controller.step(&reference, &y, &mut u);
        solve_times_ns.push(start.elapsed().as_nanos() as f64);
        let s = plant.state();
        let est = controller.estimator();
        samples.push(Sample {
            t: s.t,
            q: s.q,
            y: y[0],
            q_hat: est.x_hat()[0],
            v_hat: est.x_hat()[1],
            d_hat: est.d_hat()[0],
            u: u[0],
            i1: s.i1,
            i2: s.i2,
            f_ext: s.external_force,
            i_d: s.disturbance_current,
            i0: s.bias_current,
        });
        if plant.step(&u, ts).touchdown {
            touchdown_at = Some(plant.time());
            break;
        }
    }
    let elapsed = wall.elapsed().as_secs_f64().max(1e-9);
    Ok(RunResult {
        real_time_factor: plant.time() / elapsed,
        samples,
        solve_times_ns,
        touchdown_at,
    })
}
