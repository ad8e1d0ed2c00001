//! The speed-error margin of the centralised design with harmonic
//! disturbance states (unbalance compensation, runout rejection:
//! [`SynchronousSpec`]): how far the measured speed may be off the actual
//! one before the loop goes unstable.
//!
//! At run time ([`amb_rotor::SpeedFollowing`]) a measured speed `Omega_m`
//! picks the grid design nearest to it and turns that design's
//! oscillators at [`SynchronousSpec::oscillator_hz`]`(Omega_m)`, its gains
//! kept (`SteadyStateKalman::follow` of amb-estimators). The linear loop
//! of that controller is its equivalent compensator
//! ([`EquivalentCompensator`]) on the design's augmented model with the
//! oscillator blocks at the followed frequency (which is what `follow`
//! does to the estimator exactly), closed with the rotor model at the
//! actual speed `Omega` (gyroscopics and current loops,
//! [`crate::rotor_stability`]). With a speed error the separation of the
//! regulator and the estimator no longer holds: the loop's poles depend on
//! the mode's objective and on the error.
//!
//! The margin at `Omega` is the largest error `e` (in steps of a quarter
//! of the required error,
//! [`REQUIRED_SPEED_ERROR`](crate::rotor_stability::REQUIRED_SPEED_ERROR)) such that every
//! measured speed `Omega +- k e / 4`, up to `e`, gives a stable loop; the
//! search stops at [`SEARCH`] times the required error (`None`: stable
//! throughout). A measured speed below zero is taken as zero.

use amb_core::augment::AugmentedModel;
use amb_core::harmonic::HarmonicSet;
use amb_mpc::analysis::EquivalentCompensator;
use amb_mpc::OfMpcDesign;
use amb_rotor::{rpm_to_rad_s, RotorControlSpec, SynchronousSpec};

use crate::error::AnalysisError;
use crate::rotor_stability::{
    closed_loop_poles, nearest_grid_index, plant_models, required_speed_error, Compensator,
};

/// Errors tried per required error, on each side.
pub const STEPS: usize = 4;

/// The search ends at this many required errors.
pub const SEARCH: f64 = 2.0;

/// The speed-error margin at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SynchronousMargin {
    /// Actual speed \[rpm\].
    pub rpm: f64,
    /// The margin \[rpm\] (`None`: every error up to [`SEARCH`] times the
    /// required one keeps the loop stable).
    pub margin_rpm: Option<f64>,
    /// The error the speed measurement may have there,
    /// `max(5 %, 1000 rpm)` \[rpm\].
    pub required_rpm: f64,
}

impl SynchronousMargin {
    /// `margin / required` \[-\] (at least [`SEARCH`] when `None`).
    pub fn ratio(&self) -> f64 {
        self.margin_rpm.map_or(SEARCH, |m| m / self.required_rpm)
    }
}

/// The equivalent compensator of `design` with its oscillators turning at
/// `f_hz` \[Hz\] instead of the design's frequency, its gains and targets
/// kept (the run time's `follow`).
pub fn following_compensator(
    design: &OfMpcDesign,
    f_hz: f64,
) -> Result<Compensator, AnalysisError> {
    let model = match design.model.harmonics() {
        Some(set) => AugmentedModel::with_harmonics(
            design.model.plant().clone(),
            &HarmonicSet {
                fundamental_hz: f_hz,
                harmonics: set.harmonics.clone(),
            },
        )?,
        None => design.model.clone(),
    };
    Ok(EquivalentCompensator::new(
        &model,
        design.kalman.design().predictor_gain(),
        design.mpc.target_calculator(),
        design.mpc.problem(),
    )?
    .into())
}

/// The speed-error margins of `cfg`'s centralised design with the harmonic
/// states of `sync` at each of `rpms` (module docs).
pub fn synchronous_margins(
    cfg: &RotorControlSpec,
    sync: &SynchronousSpec,
    rpms: &[f64],
) -> Result<Vec<SynchronousMargin>, AnalysisError> {
    let grid = cfg.grid_rpm().to_vec();
    let mut designs: Vec<Option<OfMpcDesign>> = (0..grid.len()).map(|_| None).collect();
    let mut out = Vec::with_capacity(rpms.len());
    for &rpm in rpms {
        let (_, plant) = plant_models(cfg, rpm_to_rad_s(rpm))?;
        let required = required_speed_error(rpm);
        let step = required / STEPS as f64;
        let mut stable_at = |error: f64| -> Result<bool, AnalysisError> {
            let measured = (rpm + error).max(0.0);
            let g = nearest_grid_index(&grid, measured);
            if designs[g].is_none() {
                designs[g] = Some(cfg.synchronous_design(sync, rpm_to_rad_s(grid[g]))?);
            }
            let design = designs[g].as_ref().expect("just made");
            let f_hz =
                sync.oscillator_hz(sync.bypassed(rpm_to_rad_s(grid[g])), rpm_to_rad_s(measured));
            let k = following_compensator(design, f_hz)?;
            let radius = closed_loop_poles(&plant, &k)?
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            Ok(radius < 1.0)
        };
        let mut margin = None;
        if !stable_at(0.0)? {
            margin = Some(0.0);
        } else {
            let last = (SEARCH * STEPS as f64).round() as usize;
            for k in 1..=last {
                let e = k as f64 * step;
                if !(stable_at(e)? && stable_at(-e)?) {
                    margin = Some((k - 1) as f64 * step);
                    break;
                }
            }
        }
        out.push(SynchronousMargin {
            rpm,
            margin_rpm: margin,
            required_rpm: required,
        });
    }
    Ok(out)
}

/// The smallest [`SynchronousMargin::ratio`] over `margins` from
/// `from_rpm` up, and its speed \[rpm\] (`None` for no such point).
pub fn worst_margin(margins: &[SynchronousMargin], from_rpm: f64) -> Option<(f64, f64)> {
    margins
        .iter()
        .filter(|m| m.rpm >= from_rpm)
        .map(|m| (m.ratio(), m.rpm))
        .min_by(|a, b| a.0.total_cmp(&b.0))
}
