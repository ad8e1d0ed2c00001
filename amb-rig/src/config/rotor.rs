//! The `[rotor]` section of the rig configuration: the 4-DOF plant
//! ([`RotorAmbConfig`] as `[rotor.plant]`, with its own electromagnets,
//! current loops and sensors), the controllers' input bound and speed grid,
//! the centralised design's prediction model and weights
//! (`[rotor.centralised]`), and the rotor scenarios' loads and speeds. The
//! decentralised controllers' weights come from `[controller]`, per axis.

use amb_plants::flexible::{FeRotor, FlexibleShaft};
use amb_plants::rotor::{RotorAmbConfig, SpinProfile};
use amb_rotor::{rpm_to_rad_s, CentralisedSpec, FlexibleSpec};
use serde::{Deserialize, Serialize};

use super::error::{bad, core_to_config, ConfigError};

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
    /// The centralised controller's prediction model and weights
    /// (`[rotor.centralised]`).
    pub centralised: CentralisedSpec,
    /// How the spin speed the centralised schedule follows is measured.
    pub speed_measurement: SpeedMeasurement,
    /// The shaft as a finite-element model (`[rotor.flexible]`: material,
    /// mesh, sensor and backup-bearing planes) on `plant.rotor`'s geometry;
    /// `amb-rig campbell` analyses it.
    pub flexible: FlexibleShaft,
    /// Bending modes of the flexible plant and design, and the design's
    /// weights on them (`[rotor.flexible_control]`).
    pub flexible_control: FlexibleSpec,
    /// The unbalance compensation and runout rejection
    /// (`[rotor.synchronous]`): `rotor-unbalance` runs each active mode,
    /// `rotor-runout` and `rotor-runout-runup` run it with `runout =
    /// "reject"`; the other scenarios ignore it.
    pub synchronous: amb_rotor::SynchronousSpec,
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
            centralised: CentralisedSpec::default(),
            speed_measurement: SpeedMeasurement::default(),
            flexible: FlexibleShaft::default(),
            flexible_control: Default::default(),
            synchronous: Default::default(),
            load_force: 10.0,
            speed_rpm: 0.0,
            runup_speed_rpm: 30_000.0,
            runup_duration: 3.0,
        }
    }
}

/// `[rotor.speed_measurement]`: the spin speed the controllers are
/// scheduled on, `scale * Omega + offset` (exact by default). Set it off to
/// check a schedule against a speed sensor's error, e.g. `scale = 1.05` or
/// `offset_rpm = -1000`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpeedMeasurement {
    /// Scale factor on the true speed \[-\] (default 1).
    pub scale: f64,
    /// Offset added \[rpm\] (default 0).
    pub offset_rpm: f64,
}

impl Default for SpeedMeasurement {
    fn default() -> Self {
        Self {
            scale: 1.0,
            offset_rpm: 0.0,
        }
    }
}

impl SpeedMeasurement {
    /// The measured speed \[rad/s\] at the true speed `omega` \[rad/s\].
    pub fn measure(&self, omega: f64) -> f64 {
        self.scale * omega + rpm_to_rad_s(self.offset_rpm)
    }

    fn validate(&self) -> Result<(), ConfigError> {
        if !(self.scale.is_finite() && self.scale > 0.0 && self.scale <= 10.0) {
            return Err(bad(
                "rotor.speed_measurement.scale",
                self.scale.to_string(),
                "must be finite, > 0 and at most 10",
            ));
        }
        if !self.offset_rpm.is_finite() {
            return Err(bad(
                "rotor.speed_measurement.offset_rpm",
                self.offset_rpm.to_string(),
                "must be finite",
            ));
        }
        Ok(())
    }
}

/// Checks `[rotor.centralised]`: one weight per state of an axis of its
/// model, finite and non-negative.
fn validate_centralised(c: &CentralisedSpec) -> Result<(), ConfigError> {
    let states = c.states_per_axis();
    let names = if c.current_loops {
        ("[s, v, i]", "[s, v, i, d]")
    } else {
        ("[s, v]", "[s, v, d]")
    };
    for (key, v, n, name) in [
        ("rotor.centralised.q", &c.q, states, names.0),
        ("rotor.centralised.w", &c.w, states + 1, names.1),
    ] {
        if v.len() != n {
            return Err(bad(
                key,
                format!("{v:?}"),
                &format!(
                    "needs {n} entries per axis, {name}, for current_loops = {}",
                    c.current_loops
                ),
            ));
        }
        if v.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
            return Err(bad(
                key,
                format!("{v:?}"),
                "entries must be finite and >= 0",
            ));
        }
    }
    Ok(())
}

/// Checks `[rotor.flexible_control]`.
fn validate_flexible(f: &FlexibleSpec) -> Result<(), ConfigError> {
    if !(1..=20).contains(&f.plant_bending_modes) {
        return Err(bad(
            "rotor.flexible_control.plant_bending_modes",
            f.plant_bending_modes.to_string(),
            "must be in 1..=20",
        ));
    }
    if f.model_bending_modes > f.plant_bending_modes {
        return Err(bad(
            "rotor.flexible_control.model_bending_modes",
            f.model_bending_modes.to_string(),
            "must be at most plant_bending_modes (the model cannot have modes the plant lacks)",
        ));
    }
    for (key, v) in [
        ("rotor.flexible_control.q_bending", f.q_bending),
        ("rotor.flexible_control.w_bending", f.w_bending),
    ] {
        if v.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
            return Err(bad(
                key,
                format!("{v:?}"),
                "entries must be finite and >= 0",
            ));
        }
    }
    if !(f.w_disturbance.is_finite() && f.w_disturbance > 0.0) {
        return Err(bad(
            "rotor.flexible_control.w_disturbance",
            f.w_disturbance.to_string(),
            "must be finite and > 0 N^2",
        ));
    }
    let [low, high] = f.synchronous_bypass_rpm;
    if !(low.is_finite() && high.is_finite() && low >= 0.0 && low < high) {
        return Err(bad(
            "rotor.flexible_control.synchronous_bypass_rpm",
            format!("{:?}", f.synchronous_bypass_rpm),
            "must be [low, high] rpm, finite, with 0 <= low < high",
        ));
    }
    if !(f.synchronous_w_max.is_finite() && f.synchronous_w_max > 0.0) {
        return Err(bad(
            "rotor.flexible_control.synchronous_w_max",
            f.synchronous_w_max.to_string(),
            "must be finite and > 0 N^2",
        ));
    }
    Ok(())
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
        validate_centralised(&self.centralised)?;
        self.speed_measurement.validate()?;
        validate_flexible(&self.flexible_control)?;
        FeRotor::new(&self.plant.rotor, &self.flexible)
            .map_err(|e| core_to_config("rotor.flexible", e))?;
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
