//! The `[rotor]` section of the rig configuration: the 4-DOF plant
//! ([`RotorAmbConfig`] as `[rotor.plant]`, with its own electromagnets,
//! current loops and sensors), the controllers' input bound and speed grid,
//! the centralised design's prediction model and weights
//! (`[rotor.centralised]`), and the rotor scenarios' loads and speeds. The
//! decentralised controllers' weights come from `[controller]`, per axis.

use amb::rotor::CoupledModel;
use amb_mpc::OfMpcSpec;
use amb_plants::flexible::{FeRotor, FlexibleShaft};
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
    /// The centralised controller's prediction model and weights.
    pub centralised: CentralisedSection,
    /// How the spin speed the centralised schedule follows is measured.
    pub speed_measurement: SpeedMeasurement,
    /// The shaft as a finite-element model (`[rotor.flexible]`: material,
    /// mesh, sensor and backup-bearing planes) on `plant.rotor`'s geometry;
    /// `amb-rig campbell` analyses it.
    pub flexible: FlexibleShaft,
    /// Bending modes of the flexible plant and design, and the design's
    /// weights on them (`[rotor.flexible_control]`).
    pub flexible_control: super::flexible::FlexibleControl,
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
            centralised: CentralisedSection::default(),
            speed_measurement: SpeedMeasurement::default(),
            flexible: FlexibleShaft::default(),
            flexible_control: Default::default(),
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

/// `[rotor.centralised]`: the coupled design's prediction model and its
/// per-axis weights (the rest of the design, `r`, `v`, `N`, `Ts` and the
/// estimator form, from `[controller]`; the bound from `rotor.u_max`).
///
/// The defaults put the current loops in the model and weight velocity
/// more than the paper's 1-DOF rig does, in both the cost and the
/// estimator: at 30,000 rpm the forward conical whirl then has a
/// closed-loop damping ratio of about 12 % (2 % with the rigid model and the
/// `[controller]` weights) and the loop stays stable with a design up to
/// about 3,000 rpm away from the actual speed (500 rpm before); see
/// [`stability`](super::stability).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CentralisedSection {
    /// Whether the four current loops (lag `L0 / K_p`) are in the
    /// prediction model (default true).
    pub current_loops: bool,
    /// Diagonal of the state weight per axis: `[s, v]` with the rigid
    /// model, `[s, v, i]` with the current loops (default `[5e6, 10, 0]`;
    /// units `1/m^2`, `s^2/m^2`, `1/A^2` per `A^2` of cost).
    pub q: Vec<f64>,
    /// Diagonal of the estimator's process-noise covariance per axis:
    /// `[s, v, d]` or `[s, v, i, d]` (default `[4e-10, 4e-6, 1e-6, 1]` in
    /// `[m^2, (m/s)^2, A^2, N^2]`).
    pub w: Vec<f64>,
}

impl Default for CentralisedSection {
    fn default() -> Self {
        Self {
            current_loops: true,
            q: vec![5e6, 10.0, 0.0],
            w: vec![4e-10, 4e-6, 1e-6, 1.0],
        }
    }
}

impl CentralisedSection {
    /// The prediction model.
    pub fn model(&self) -> CoupledModel {
        if self.current_loops {
            CoupledModel::WithCurrentLoops
        } else {
            CoupledModel::Rigid
        }
    }

    /// `base` (the `[controller]` spec with the rotor's bound) with this
    /// section's per-axis weights.
    pub fn spec(&self, base: &OfMpcSpec) -> OfMpcSpec {
        OfMpcSpec {
            q: self.q.clone(),
            w: self.w.clone(),
            ..base.clone()
        }
    }

    fn validate(&self) -> Result<(), ConfigError> {
        let states = if self.current_loops { 3 } else { 2 };
        let names = if self.current_loops {
            ("[s, v, i]", "[s, v, i, d]")
        } else {
            ("[s, v]", "[s, v, d]")
        };
        for (key, v, n, name) in [
            ("rotor.centralised.q", &self.q, states, names.0),
            ("rotor.centralised.w", &self.w, states + 1, names.1),
        ] {
            if v.len() != n {
                return Err(bad(
                    key,
                    format!("{v:?}"),
                    &format!(
                        "needs {n} entries per axis, {name}, for current_loops = {}",
                        self.current_loops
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
        self.centralised.validate()?;
        self.speed_measurement.validate()?;
        self.flexible_control.validate()?;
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
