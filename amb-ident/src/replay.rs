//! A designed estimator (the Kalman filter of eq 13, or any
//! [`Estimator`] of one measurement and one input) run over a recorded
//! trace, giving the state estimate, the disturbance estimate `d_hat` and
//! so the load (the use of the paper's Fig. 7) from the measurements and
//! currents of a real rig.
//!
//! The trace ([`Trace`]) needs time \[s\] (one sample per controller
//! period), the measured displacement \[m\] and the control current
//! applied in that period \[A\]. Sample `k` is the period in which `y(k)` was measured and `u(k)` computed:
//! the estimator takes `(u(k-1), y(k))`, as the controller does, with
//! `u(-1) = 0`. Other columns are ignored. A non-finite or out-of-range `y`
//! (or a non-finite `u`) is not an error: as at run time the estimator
//! predicts without it, and the summary counts those rows.

use amb_core::traits::{Estimator, EstimatorStatus, MeasurementFault};
use nalgebra::DVector;

use crate::error::IdentError;
use crate::trace::Trace;

/// The window of the load estimate: the last 0.2 s of the trace \[s\] (the
/// length of the rig's steady-state level window).
pub const LOAD_WINDOW_S: f64 = 0.2;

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

/// What a replay found (`amb-rig replay --json` prints it).
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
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
    /// The load estimate: the mean `d_hat` over the last
    /// [`LOAD_WINDOW_S`] \[N\] (`round(0.2 / Ts)` rows).
    pub load_estimate_n: f64,
    /// `[q_hat [m], v_hat [m/s]]` after the last row.
    pub x_hat_final: [f64; 2],
}

/// Runs `estimator` (designed at the sample time `ts` \[s\], one input and
/// one measurement, state `[q, v]` and one disturbance) over `trace`,
/// after checking the trace's columns and time ([`Trace::check`]).
pub fn replay<E: Estimator>(
    estimator: &mut E,
    ts: f64,
    trace: &Trace,
) -> Result<Replayed, IdentError> {
    trace.check(ts)?;
    let u = trace.u.as_ref().ok_or_else(|| {
        IdentError::Data("missing column u_a: replay needs the applied control current".into())
    })?;
    let dims = estimator.dims();
    if dims.nu != 1 || dims.ny != 1 || dims.nx < 2 || dims.nd < 1 {
        return Err(IdentError::Data(format!(
            "replay runs an estimator of one input and one measurement with a state [q, v] and a disturbance; this one has nu = {}, ny = {}, nx = {}, nd = {}",
            dims.nu, dims.ny, dims.nx, dims.nd
        )));
    }
    let kalman = estimator;
    let (mut u_prev, mut y) = (DVector::zeros(1), DVector::zeros(1));
    let mut out = Replayed::default();
    let mut s = ReplaySummary {
        rows: trace.t.len(),
        ts_s: ts,
        ..ReplaySummary::default()
    };
    for (&yk, &uk) in trace.y.iter().zip(u) {
        y[0] = yk;
        let status = kalman.update(&u_prev, &y);
        match status {
            EstimatorStatus::Corrected => {}
            EstimatorStatus::PredictedOnly(MeasurementFault::NonFinite) => {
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
        u_prev[0] = uk;
    }
    if let Some(k) = out
        .q_hat
        .iter()
        .zip(&out.v_hat)
        .zip(&out.d_hat)
        .position(|((q, v), d)| !(q.is_finite() && v.is_finite() && d.is_finite()))
    {
        return Err(IdentError::Unidentifiable(format!(
            "the estimate is not finite from row {} on (|u_a| that large overflows the model)",
            k + 2
        )));
    }
    // the last 0.2 s: round(0.2 / Ts) rows (1000 at 5 kHz)
    let n = ((LOAD_WINDOW_S / ts).round() as usize).clamp(1, out.d_hat.len());
    let used = out.used[out.used.len() - n..]
        .iter()
        .filter(|&&u| u)
        .count();
    if used == 0 {
        // a dead sensor: the estimate is the model's open-loop prediction
        return Err(IdentError::Unidentifiable(format!(
            "no measurement of the last {n} rows (the load estimate's {LOAD_WINDOW_S} s) was used: {} of the trace's {} were non-finite and {} beyond the air gap, so the estimate is a prediction without data",
            s.measurements_non_finite, s.rows, s.measurements_out_of_range
        )));
    }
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

#[cfg(test)]
mod tests {
    use amb_core::Dims;

    use super::*;

    /// An estimator whose disturbance estimate is the last input times
    /// 1e10: an input of 1e300 overflows it.
    struct Amplifier {
        x: DVector<f64>,
        d: DVector<f64>,
    }

    impl Estimator for Amplifier {
        fn dims(&self) -> Dims {
            Dims {
                nx: 2,
                nu: 1,
                ny: 1,
                nd: 1,
            }
        }
        fn update(&mut self, u_prev: &DVector<f64>, y: &DVector<f64>) -> EstimatorStatus {
            self.x[0] = y[0];
            self.d[0] = 1e10 * u_prev[0];
            EstimatorStatus::Corrected
        }
        fn x_hat(&self) -> &DVector<f64> {
            &self.x
        }
        fn d_hat(&self) -> &DVector<f64> {
            &self.d
        }
        fn reset(&mut self, x: &DVector<f64>, d: &DVector<f64>) -> amb_core::Result<()> {
            self.x.copy_from(x);
            self.d.copy_from(d);
            Ok(())
        }
    }

    #[test]
    fn a_non_finite_estimate_is_an_error_naming_the_row() {
        let ts = 2e-4;
        let t: Vec<f64> = (0..10).map(|k| k as f64 * ts).collect();
        let mut u = vec![1.0; 10];
        let mut est = Amplifier {
            x: DVector::zeros(2),
            d: DVector::zeros(1),
        };
        let ok = replay(
            &mut est,
            ts,
            &Trace::new(t.clone(), vec![0.0; 10], u.clone()),
        )
        .unwrap();
        assert_eq!(ok.summary.rows, 10);
        assert_eq!(ok.summary.d_hat_final_n, 1e10);
        u[4] = 1e300;
        let e = replay(&mut est, ts, &Trace::new(t, vec![0.0; 10], u)).unwrap_err();
        // u(4) reaches the estimate in row 5, CSV row 7
        assert!(e.to_string().contains("row 7"), "{e}");
    }
}
