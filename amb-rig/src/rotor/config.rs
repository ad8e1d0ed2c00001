//! The `[rotor]` section of the rig configuration: the 4-DOF plant
//! ([`RotorAmbConfig`] as `[rotor.plant]`, with its own electromagnets,
//! current loops and sensors), the controllers' input bound and speed grid,
//! and the rotor scenarios' loads and speeds. The controller weights come
//! from `[controller]`, per axis.

use amb_plants::rotor::{RotorAmbConfig, SpinProfile};
use serde::{Deserialize, Serialize};

use crate::config::{bad, core_to_config, ConfigError};

/// Converts \[rpm\] to \[rad/s\].
pub fn rpm_to_rad_s(rpm: f64) -> f64 {
    rpm * core::f64::consts::PI / 30.0
}

/// The 4-DOF rotor: the plant's defaults are documented on
/// [`RotorAmbConfig`] and [`amb_plants::rotor::rotor_actuator`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RotorSection {
    /// The plant (`[rotor.plant]`, `[rotor.plant.rotor]`,
    /// `[rotor.plant.actuator]`, `[rotor.plant.backup]`, ...). The
    /// scenarios set the spin command, the loads and the start position.
    pub plant: RotorAmbConfig,
    /// Input bound `|u| <= u_max` of every axis \[A\].
    pub u_max: f64,
    /// Speeds of the centralised controller's design grid \[rpm\].
    pub speed_grid_rpm: Vec<f64>,
    /// rotor-load: load step at bearing A, x direction \[N\].
    pub load_force: f64,
    /// rotor-load and rotor-levitate: spin speed \[rpm\].
    pub speed_rpm: f64,
    /// rotor-runup: final speed \[rpm\].
    pub runup_speed_rpm: f64,
    /// rotor-runup: ramp duration \[s\].
    pub runup_duration: f64,
}

impl Default for RotorSection {
    fn default() -> Self {
        Self {
            plant: RotorAmbConfig::default(),
            u_max: 4.0,
            speed_grid_rpm: (0..=30).map(|k| 1000.0 * k as f64).collect(),
            load_force: 10.0,
            speed_rpm: 0.0,
            runup_speed_rpm: 30_000.0,
            runup_duration: 3.0,
        }
    }
}

impl RotorSection {
    /// The plant at the constant speed `speed_rpm` (the scenarios change
    /// the command, the loads and the start).
    pub fn plant_config(&self) -> RotorAmbConfig {
        let mut p = self.plant.clone();
        p.spin.command = SpinProfile::constant(rpm_to_rad_s(self.speed_rpm));
        p
    }

    /// The speed grid \[rad/s\].
    pub fn speed_grid(&self) -> Vec<f64> {
        self.speed_grid_rpm
            .iter()
            .map(|&s| rpm_to_rad_s(s))
            .collect()
    }

    pub(crate) fn validate(&self) -> Result<(), ConfigError> {
        if !(self.u_max.is_finite() && self.u_max > 0.0) {
            return Err(bad(
                "rotor.u_max",
                self.u_max.to_string(),
                "must be finite and > 0 A",
            ));
        }
        if self.speed_grid_rpm.is_empty()
            || self.speed_grid_rpm.len() > 1000
            || self
                .speed_grid_rpm
                .iter()
                .any(|s| !s.is_finite() || *s < 0.0)
            || self.speed_grid_rpm.windows(2).any(|w| w[1] <= w[0])
        {
            return Err(bad(
                "rotor.speed_grid_rpm",
                format!("{:?}", self.speed_grid_rpm),
                "needs 1 to 1000 speeds, finite, >= 0 and strictly increasing",
            ));
        }
        for (key, v) in [
            ("rotor.load_force", self.load_force),
            ("rotor.speed_rpm", self.speed_rpm),
            ("rotor.runup_speed_rpm", self.runup_speed_rpm),
        ] {
            if !v.is_finite() {
                return Err(bad(key, v.to_string(), "must be finite"));
            }
        }
        if !(self.runup_duration.is_finite()
            && self.runup_duration > 0.0
            && self.runup_duration <= 60.0)
        {
            return Err(bad(
                "rotor.runup_duration",
                self.runup_duration.to_string(),
                "must be > 0 s and at most 60 s (the trace is kept in memory, 5 kHz)",
            ));
        }
        let p = &self.plant;
        let unused = RotorAmbConfig::default().actuator.mass;
        if p.actuator.mass != unused {
            return Err(bad(
                "rotor.plant.actuator.mass",
                p.actuator.mass.to_string(),
                "is not used: each axis carries its share of the rotor's mass (set the geometry in rotor.plant.rotor)",
            ));
        }
        p.rotor
            .validate()
            .map_err(|e| core_to_config("rotor.plant.rotor", e))?;
        p.actuator
            .validate()
            .map_err(|e| core_to_config("rotor.plant.actuator", e))?;
        p.current_loop
            .validate()
            .and_then(|()| p.current_loop.check_discrete(&p.actuator, p.tau_i(), 1))
            .map_err(|e| core_to_config("rotor.plant.current_loop", e))?;
        p.sensor
            .validate()
            .map_err(|e| core_to_config("rotor.plant.sensor", e))?;
        self.plant_config()
            .validate()
            .map_err(|e| core_to_config("rotor.plant", e))
    }
}
