//! The speed-error margins of the harmonic designs of a run-up report
//! (`rotor-unbalance`'s modes, `rotor-runout-runup`'s rejection): each
//! design's margin every 1000 rpm
//! ([`amb_analysis::synchronous_margin`]), its worst against the required
//! `max(5 %, 1000 rpm)`.

use amb_analysis::synchronous_margin::{synchronous_margins, worst_margin, SEARCH};
use amb_rotor::{RotorControlSpec, SynchronousSpec};
use serde::Serialize;

use crate::error::RigError;

/// One harmonic design's speed-error margin over the run-up.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeMargin {
    /// The run's name (a mode, or `runout-reject`).
    pub mode: &'static str,
    /// Smallest margin over the required error, every 1000 rpm from 0 to
    /// the top speed \[-\] (the search ends at 2: a loop stable at twice the
    /// required error reports 2).
    pub worst_ratio: f64,
    /// Where \[rpm\].
    pub worst_rpm: f64,
}

/// The margins of each `(name, compensation)` of `designs` from 0 to
/// `top_rpm` every 1000 rpm.
pub fn mode_margins(
    spec: &RotorControlSpec,
    designs: &[(&'static str, SynchronousSpec)],
    top_rpm: f64,
) -> Result<Vec<ModeMargin>, RigError> {
    let n = (top_rpm / 1000.0).ceil().max(0.0) as usize;
    let rpms: Vec<f64> = (0..=n).map(|k| 1000.0 * k as f64).collect();
    designs
        .iter()
        .map(|(mode, sync)| {
            let m = synchronous_margins(spec, sync, &rpms)?;
            let (worst_ratio, worst_rpm) = worst_margin(&m, 0.0).unwrap_or((SEARCH, 0.0));
            Ok(ModeMargin {
                mode,
                worst_ratio,
                worst_rpm,
            })
        })
        .collect()
}
