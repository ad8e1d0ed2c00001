//! Simulation settings of the 1-DOF plants.

use amb_core::{validate, CoreError, Result};

use super::current_loop::CurrentLoopParams;
use super::params::OneDofParams;
use super::sensor::SensorParams;
use crate::schedule::Schedule;

/// Everything a 1-DOF plant simulation needs besides the controller.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct OneDofConfig {
    /// Physical parameters (Table 1).
    pub params: OneDofParams,
    /// Backup-bearing clearance: the stops are at `q = +-clearance` \[m\]
    /// (default: the 0.6 mm air gap minus a 0.1 mm margin).
    pub clearance: f64,
    /// The two PI current loops.
    pub current_loop: CurrentLoopParams,
    /// The displacement sensor.
    pub sensor: SensorParams,
    /// RK4 substeps per current-loop period.
    pub substeps: usize,
    /// Inductance varying with the gap, `L = L0 q0 / gap`, instead of `L0`.
    pub gap_dependent_inductance: bool,
    /// Back-EMF `+-k_m v / 2` in the two coils.
    pub back_emf: bool,
    /// Disturbance current `i_d` added to the control current \[A\] (Figs 3-4).
    #[cfg_attr(feature = "serde", serde(skip))]
    pub disturbance_current: Schedule,
    /// External force `f_d` \[N\] (the weights of Figs 6-7).
    #[cfg_attr(feature = "serde", serde(skip))]
    pub external_force: Schedule,
    /// Bias current `i0` of the plant \[A\] over time (Fig. 5); `None` holds
    /// `params.bias_current`.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub bias_schedule: Option<Schedule>,
    /// Initial displacement \[m\].
    pub initial_displacement: f64,
    /// Sensor faults (time windows).
    #[cfg_attr(feature = "serde", serde(skip))]
    pub sensor_faults: Vec<SensorFault>,
    /// An open-circuit coil: `(coil 0 = +q side or 1, from time [s])`.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub open_coil: Option<(usize, f64)>,
}

/// What a faulty displacement sensor does in its window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SensorFaultKind {
    /// Every sample is NaN (a dropout).
    NonFinite,
    /// The output freezes at the last good sample.
    Stuck,
    /// Every sample reads this value \[m\] (e.g. a spike beyond the air gap).
    Spike(f64),
}

/// A sensor fault over `[start, end)` \[s\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorFault {
    /// Start \[s\].
    pub start: f64,
    /// End \[s\].
    pub end: f64,
    /// Behaviour.
    pub kind: SensorFaultKind,
}

impl Default for OneDofConfig {
    fn default() -> Self {
        let params = OneDofParams::default();
        Self {
            clearance: 0.5e-3,
            params,
            current_loop: CurrentLoopParams::default(),
            sensor: SensorParams::default(),
            substeps: 1,
            gap_dependent_inductance: false,
            back_emf: true,
            disturbance_current: Schedule::default(),
            external_force: Schedule::default(),
            bias_schedule: None,
            initial_displacement: 0.0,
            sensor_faults: Vec::new(),
            open_coil: None,
        }
    }
}

impl OneDofConfig {
    /// Checks every value; the error names the parameter and the rule.
    pub fn validate(&self) -> Result<()> {
        self.params.validate()?;
        validate::positive("clearance [m]", self.clearance)?;
        if self.clearance >= self.params.nominal_gap {
            return Err(CoreError::InvalidParameter {
                what: "clearance [m]",
                value: self.clearance,
                rule: "must be smaller than the nominal air gap q0",
            });
        }
        self.current_loop.validate()?;
        self.sensor.validate()?;
        if self.substeps == 0 {
            return Err(CoreError::InvalidParameter {
                what: "RK4 substeps",
                value: 0.0,
                rule: "must be >= 1",
            });
        }
        self.current_loop
            .check_discrete(&self.params, self.tau_i(), self.substeps)?;
        if !(self.initial_displacement.is_finite()
            && self.initial_displacement.abs() < self.clearance)
        {
            return Err(CoreError::InvalidParameter {
                what: "initial displacement [m]",
                value: self.initial_displacement,
                rule: "must be finite and inside the clearance",
            });
        }
        for f in &self.sensor_faults {
            if !(f.start.is_finite() && f.end.is_finite() && f.start < f.end) {
                return Err(CoreError::InvalidParameter {
                    what: "sensor fault window start [s]",
                    value: f.start,
                    rule: "start and end must be finite with start < end",
                });
            }
        }
        if let Some((coil, t)) = self.open_coil {
            if coil > 1 || !t.is_finite() {
                return Err(CoreError::InvalidParameter {
                    what: "open coil (index 0 or 1, finite time)",
                    value: coil as f64,
                    rule: "coil must be 0 or 1 and the time finite",
                });
            }
        }
        Ok(())
    }

    /// Integral time of the current loops \[s\] (`L0 / R` unless set).
    pub fn tau_i(&self) -> f64 {
        self.current_loop
            .tau_i
            .unwrap_or(self.params.coil_inductance / self.params.coil_resistance)
    }

    /// Plant bias current at time `t` \[s\].
    pub fn bias_at(&self, t: f64) -> f64 {
        self.bias_schedule
            .as_ref()
            .map_or(self.params.bias_current, |s| s.at(t))
    }
}
