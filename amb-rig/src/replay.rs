//! `amb-rig replay`: the designed estimator (the Kalman filter of eq 13)
//! run over a recorded trace, giving the state estimate, the disturbance
//! estimate `d_hat` and so the load (the use of the paper's Fig. 7) from
//! the measurements and currents of a real rig.
//!
//! The trace is a CSV file with a header row and at least these columns
//! (the names of the rig's own trace CSV, units in the names):
//!
//! | column | what |
//! |---|---|
//! | `t_s` | time \[s\], one row per controller period `controller.ts` |
//! | `y_m` | measured displacement \[m\] |
//! | `u_a` | control current applied in that period \[A\] |
//!
//! Row `k` is the period in which `y(k)` was measured and `u(k)` computed:
//! the estimator takes `(u(k-1), y(k))`, as the controller does, with
//! `u(-1) = 0`. Other columns are ignored. A non-finite or out-of-range `y`
//! (or a non-finite `u`) is not an error: as at run time the estimator
//! predicts without it, and the summary counts those rows.

use std::path::Path;

use amb_core::traits::{Estimator, EstimatorStatus};
use nalgebra::DVector;
use serde::Serialize;

use crate::config::RigConfig;
use crate::controller::{self, ControllerKind};
use crate::error::RigError;

/// The columns a trace must have.
pub const COLUMNS: [&str; 3] = ["t_s", "y_m", "u_a"];

/// A recorded trace: time \[s\], measurement \[m\], applied current \[A\].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    /// Time \[s\].
    pub t: Vec<f64>,
    /// Measured displacement \[m\].
    pub y: Vec<f64>,
    /// Applied control current \[A\].
    pub u: Vec<f64>,
}

/// Reads the columns of [`COLUMNS`] from the CSV at `path`
/// ([`crate::data::read_columns`]).
pub fn read_trace(path: &Path) -> Result<Trace, RigError> {
    let mut c = crate::data::read_columns(path, &COLUMNS, &[])?;
    let mut take = |name: &str| c.remove(name).unwrap_or_default();
    Ok(Trace {
        t: take("t_s"),
        y: take("y_m"),
        u: take("u_a"),
    })
}

pub use crate::data::check_time;

/// The estimates after each row.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Replayed {
    /// Estimated displacement \[m\].
    pub q_hat: Vec<f64>,
    /// Estimated velocity \[m/s\].
    pub v_hat: Vec<f64>,
    /// Estimated disturbance (load) force \[N\].
    pub d_hat: Vec<f64>,
    /// Whether each row's measurement was used.
    pub used: Vec<bool>,
    /// The summary.
    pub summary: ReplaySummary,
}

/// The JSON of `amb-rig replay --json` (and `DIR/result.json`).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct ReplaySummary {
    /// Rows of the trace.
    pub rows: usize,
    /// The design's sample time \[s\].
    pub ts_s: f64,
    /// Rows whose measurement was non-finite (predicted without it).
    pub measurements_non_finite: usize,
    /// Rows whose measurement was beyond the air gap (predicted without it).
    pub measurements_out_of_range: usize,
    /// Rows whose previous current was non-finite (predicted without the
    /// correction, as at run time).
    pub inputs_rejected: usize,
    /// `d_hat` after the last row \[N\].
    pub d_hat_final_n: f64,
    /// The load estimate: the mean `d_hat` over the last 0.2 s \[N\]
    /// (`round(0.2 / Ts)` rows, the length of the level metrics' steady
    /// window).
    pub load_estimate_n: f64,
    /// `[q_hat [m], v_hat [m/s]]` after the last row.
    pub x_hat_final: [f64; 2],
}

/// Runs the OF-MPC design's estimator of `cfg` over `trace` (its time
/// already checked, see [`check_time`]).
pub fn replay(cfg: &RigConfig, trace: &Trace) -> Result<Replayed, RigError> {
    let mut kalman = controller::design(cfg, ControllerKind::OfMpc)?.kalman;
    let (mut u_prev, mut y) = (DVector::zeros(1), DVector::zeros(1));
    let mut out = Replayed::default();
    let mut s = ReplaySummary {
        rows: trace.t.len(),
        ts_s: cfg.controller.ts,
        ..ReplaySummary::default()
    };
    for k in 0..trace.t.len() {
        y[0] = trace.y[k];
        let status = kalman.update(&u_prev, &y);
        match status {
            EstimatorStatus::Corrected => {}
            EstimatorStatus::PredictedOnly(amb_core::traits::MeasurementFault::NonFinite) => {
                s.measurements_non_finite += 1
            }
            EstimatorStatus::PredictedOnly(_) => s.measurements_out_of_range += 1,
            EstimatorStatus::InputRejected => s.inputs_rejected += 1,
        }
        out.used.push(status == EstimatorStatus::Corrected);
        let (x, d) = (kalman.x_hat(), kalman.d_hat());
        out.q_hat.push(x[0]);
        out.v_hat.push(x[1]);
        out.d_hat.push(d[0]);
        u_prev[0] = trace.u[k];
    }
    // the last 0.2 s: round(0.2 / Ts) rows (1000 at 5 kHz)
    let n = ((crate::metrics::STEADY_WINDOW / cfg.controller.ts).round() as usize)
        .clamp(1, out.d_hat.len());
    let steady = &out.d_hat[out.d_hat.len() - n..];
    s.d_hat_final_n = out.d_hat[out.d_hat.len() - 1];
    s.load_estimate_n = steady.iter().sum::<f64>() / n as f64;
    s.x_hat_final = [
        out.q_hat[out.q_hat.len() - 1],
        out.v_hat[out.v_hat.len() - 1],
    ];
    out.summary = s;
    Ok(out)
}
