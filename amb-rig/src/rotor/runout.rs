//! The sensor-runout scenarios (`rotor-runout` at a constant speed,
//! `rotor-runout-runup` on the run-up): the centralised design beside its
//! runout rejection, and their 1x and 2x parts of the control currents, the
//! true orbit at the bearings and the orbit at the sensors.

use amb_analysis::synchronous::{order_amplitudes, per_bearing};
use amb_plants::rotor::RunoutHarmonic;
use amb_rotor::{RunoutMode, SynchronousSpec};
use serde::Serialize;

use super::run::{RotorSample, SignalView};
use crate::config::RigConfig;

/// The orders the runout figures fit (1x and 2x).
pub const ORDERS: [u32; 2] = [1, 2];

/// Name of the runout-rejecting run.
pub const REJECT: &str = "runout-reject";

/// Speed from which the run-up's bins are compared \[rpm\]: below it a bin
/// spans fewer than three revolutions (and the runout states hold their
/// 1000 rpm frequency).
pub const RUNUP_FROM_RPM: f64 = 2000.0;

/// The runout of `rotor-runout` when the configuration gives none: a 5 um
/// 1x (an eccentric track) and a 2 um 2x (an elliptic one) on every
/// sensor, seen as one track by the x and y sensors of a plane
/// ([`RunoutHarmonic::track`]), the planes' phases apart.
pub fn default_runout() -> Vec<RunoutHarmonic> {
    vec![
        RunoutHarmonic::track(1, [5e-6, 5e-6], [0.0, 2.0]),
        RunoutHarmonic::track(2, [2e-6, 2e-6], [0.5, -1.0]),
    ]
}

/// The runout the scenarios put on the sensors: `[[rotor.plant.runout]]`,
/// or [`default_runout`] when that is empty.
pub fn scenario_runout(cfg: &RigConfig) -> Vec<RunoutHarmonic> {
    if cfg.rotor.plant.runout.is_empty() {
        default_runout()
    } else {
        cfg.rotor.plant.runout.clone()
    }
}

/// The rejecting design's compensation: `[rotor.synchronous]` with
/// `runout = "reject"` (its unbalance mode too, if one is set on other
/// orders than the runout's).
pub fn reject_spec(cfg: &RigConfig) -> SynchronousSpec {
    SynchronousSpec {
        runout: RunoutMode::Reject,
        ..cfg.rotor.synchronous.clone()
    }
}

/// The 1x and 2x amplitudes of one stretch of a run, per bearing `[A, B]`
/// (the RMS of the x and y axes), indexed `[order][bearing]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OrderAmplitudes {
    /// Of the control currents \[A\].
    pub current_a: [[f64; 2]; 2],
    /// Of the true displacement at the bearings \[m\].
    pub orbit_m: [[f64; 2]; 2],
    /// Of the measurements (runout and noise included) \[m\].
    pub measured_m: [[f64; 2]; 2],
}

/// The 1x and 2x amplitudes over `stretch`, fitted jointly with a
/// constant ([`order_amplitudes`]); `None` over fewer than three
/// revolutions.
pub fn amplitudes(stretch: &[RotorSample]) -> Option<OrderAmplitudes> {
    let of = |pick: fn(&RotorSample) -> [f64; 4]| -> Option<[[f64; 2]; 2]> {
        let view: Vec<SignalView> = stretch.iter().map(|x| SignalView(x, pick)).collect();
        let a = order_amplitudes(&view, &ORDERS)?;
        Some([per_bearing(a[0]), per_bearing(a[1])])
    };
    Some(OrderAmplitudes {
        current_a: of(|x| x.u)?,
        orbit_m: of(|x| x.s)?,
        measured_m: of(|x| x.y)?,
    })
}

/// The rejecting run against the centralised design: the largest ratio of
/// its 1x and 2x control currents and true orbit to the centralised run's
/// (mean of bearings A and B), over the constant-speed window or the
/// run-up's bins from [`RUNUP_FROM_RPM`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunoutFigure {
    /// The stretch compared: `window` (constant speed) or `run-up`.
    pub over: &'static str,
    /// Largest ratio of the 1x and 2x control currents `[1x, 2x]` \[-\].
    pub current_ratio: [f64; 2],
    /// Largest ratio of the true 1x and 2x orbit at the bearings \[-\].
    pub orbit_ratio: [f64; 2],
    /// The centralised run's 1x and 2x current at the bin or window of the
    /// largest current ratio \[A\] (mean of A and B).
    pub baseline_current_a: [f64; 2],
}

/// What the runout figures read of one run: its constant-speed window's
/// amplitudes and its run-up bins' (centre \[rpm\], amplitudes).
#[derive(Debug, Clone, Default)]
pub struct RunStretches {
    /// Over the last [`RUNOUT_WINDOW`](super::scenario::RUNOUT_WINDOW) s
    /// of a constant-speed run.
    pub window: Option<OrderAmplitudes>,
    /// Per run-up bin.
    pub bins: Vec<(f64, Option<OrderAmplitudes>)>,
}

/// The runout figures of the rejecting run `rejecting` against the
/// centralised run `base`: one over the constant-speed window, one over
/// the run-up's bins from [`RUNUP_FROM_RPM`], whichever the runs have. A
/// stretch the rejecting run never reached (a trip) counts as a failure
/// (infinite ratio).
pub fn runout_figures(base: &RunStretches, rejecting: &RunStretches) -> Vec<RunoutFigure> {
    let mut pairs: Vec<(
        &'static str,
        Option<OrderAmplitudes>,
        Option<OrderAmplitudes>,
    )> = Vec::new();
    if base.window.is_some() {
        pairs.push(("window", rejecting.window, base.window));
    }
    for (&(rpm, got), &(_, b0)) in rejecting.bins.iter().zip(&base.bins) {
        if rpm >= RUNUP_FROM_RPM && b0.is_some() {
            pairs.push(("run-up", got, b0));
        }
    }
    let mean = |v: [f64; 2]| 0.5 * (v[0] + v[1]);
    let mut out: Vec<RunoutFigure> = Vec::new();
    for (over, got, base) in pairs {
        let fig = match out.iter().position(|f| f.over == over) {
            Some(i) => &mut out[i],
            None => {
                out.push(RunoutFigure {
                    over,
                    current_ratio: [0.0; 2],
                    orbit_ratio: [0.0; 2],
                    baseline_current_a: [f64::NAN; 2],
                });
                out.last_mut().expect("just pushed")
            }
        };
        let Some(base) = base else { continue };
        for h in 0..2 {
            let (current, orbit) = match got {
                Some(g) => (
                    mean(g.current_a[h]) / mean(base.current_a[h]),
                    mean(g.orbit_m[h]) / mean(base.orbit_m[h]),
                ),
                None => (f64::INFINITY, f64::INFINITY),
            };
            if current.is_nan() || current > fig.current_ratio[h] {
                fig.current_ratio[h] = current;
                fig.baseline_current_a[h] = mean(base.current_a[h]);
            }
            if orbit.is_nan() || orbit > fig.orbit_ratio[h] {
                fig.orbit_ratio[h] = orbit;
            }
        }
    }
    out
}

/// The summary lines of the runout figures.
pub fn summary(figures: &[RunoutFigure]) -> String {
    let mut out = String::new();
    for f in figures {
        let over = match f.over {
            "window" => "constant speed".to_string(),
            _ => format!("run-up bins from {RUNUP_FROM_RPM:.0} rpm"),
        };
        out.push_str(&format!(
            "  {REJECT} ({over}): control current 1x at most {:.1} %, 2x {:.1} % of the centralised design's (its {:.1} / {:.1} mA); true orbit 1x at most {:.2} x, 2x {:.2} x\n",
            100.0 * f.current_ratio[0],
            100.0 * f.current_ratio[1],
            1e3 * f.baseline_current_a[0],
            1e3 * f.baseline_current_a[1],
            f.orbit_ratio[0],
            f.orbit_ratio[1],
        ));
    }
    out
}
