//! The rig configuration: Tables 1-3 and Section 4.1 as defaults, loadable
//! and overridable from TOML (`--config FILE`). Unknown keys and bad values
//! are errors that name the key.

use amb_core::CoreError;
use amb_estimators::{EstimatorForm, KalmanSettings};
use amb_mpc::MpcSettings;
use amb_plants::one_dof::{CurrentLoopParams, OneDofConfig, OneDofParams, SensorParams};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Plant parameters (Table 1 in SI units, plus bias, pole angle, clearance).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantSection {
    /// Mass \[kg\].
    pub mass: f64,
    /// Pole area \[m^2\].
    pub pole_area: f64,
    /// Nominal air gap \[m\].
    pub nominal_gap: f64,
    /// Turns per electromagnet.
    pub turns: f64,
    /// Coil resistance \[Ohm\].
    pub coil_resistance: f64,
    /// Coil inductance \[H\].
    pub coil_inductance: f64,
    /// Current-force factor of the nominal model \[N/A\].
    pub force_current_factor: f64,
    /// Negative stiffness of the nominal model \[N/m\].
    pub negative_stiffness: f64,
    /// Back-EMF factor \[V s/m\].
    pub back_emf_factor: f64,
    /// Bias current, plant and design \[A\].
    pub bias_current: f64,
    /// Pole angle \[deg\].
    pub pole_angle_deg: f64,
    /// Vacuum permeability \[N/A^2\].
    pub mu0: f64,
    /// Backup-bearing clearance \[m\].
    pub clearance: f64,
    /// Gap-dependent coil inductance.
    pub gap_dependent_inductance: bool,
}

impl Default for PlantSection {
    fn default() -> Self {
        let p = OneDofParams::default();
        Self {
            mass: p.mass,
            pole_area: p.pole_area,
            nominal_gap: p.nominal_gap,
            turns: p.turns,
            coil_resistance: p.coil_resistance,
            coil_inductance: p.coil_inductance,
            force_current_factor: p.force_current_factor,
            negative_stiffness: p.negative_stiffness,
            back_emf_factor: p.back_emf_factor,
            bias_current: p.bias_current,
            pole_angle_deg: 22.5,
            mu0: p.mu0,
            clearance: OneDofConfig::default().clearance,
            gap_dependent_inductance: false,
        }
    }
}

/// PI current loops (Section 4.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CurrentLoopSection {
    /// Proportional gain \[V/A\].
    pub kp: f64,
    /// H-bridge voltage limit \[V\].
    pub v_max: f64,
    /// Loop and plant-integration rate \[Hz\].
    pub rate_hz: f64,
}

impl Default for CurrentLoopSection {
    fn default() -> Self {
        let c = CurrentLoopParams::default();
        Self {
            kp: c.kp,
            v_max: c.v_max,
            rate_hz: c.rate_hz,
        }
    }
}

/// Displacement sensor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSection {
    /// Noise RMS \[m\] (the paper's measured 1.12 um).
    pub noise_rms: f64,
    /// Quantisation step \[m\] (0: none).
    pub quantisation: f64,
    /// Noise seed.
    pub seed: u64,
}

impl Default for SensorSection {
    fn default() -> Self {
        let s = SensorParams::default();
        Self {
            noise_rms: s.noise_rms,
            quantisation: s.quantisation,
            seed: s.seed,
        }
    }
}

/// Controller design (Tables 2-3, Section 4.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSection {
    /// Controller sample time \[s\] (the paper: 5 kHz).
    pub ts: f64,
    /// Horizon N.
    pub horizon: usize,
    /// Diagonal of Q on \[q, v\].
    pub q: Vec<f64>,
    /// R.
    pub r: f64,
    /// Input bound |u| <= u_max \[A\].
    pub u_max: f64,
    /// Diagonal of W on \[q, v, d\] (\[m^2, (m/s)^2, N^2\]).
    pub w: Vec<f64>,
    /// V \[m^2\].
    pub v: f64,
    /// "predictor" (eq 13) or "filter".
    pub form: String,
}

impl Default for ControllerSection {
    fn default() -> Self {
        Self {
            ts: crate::reference::PAPER_TS,
            horizon: 12,
            q: vec![5e6, 0.1],
            r: 1.0,
            u_max: 5.0,
            w: vec![4e-10, 4e-10, 1.0],
            v: 4e-10,
            form: "predictor".into(),
        }
    }
}

/// Scenario options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScenarioSection {
    /// Constant external force in fig5 \[N\] (see the report).
    pub fig5_external_force: f64,
}

impl Default for ScenarioSection {
    fn default() -> Self {
        Self {
            fig5_external_force: 2.0,
        }
    }
}

/// The whole rig configuration.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RigConfig {
    /// Plant.
    pub plant: PlantSection,
    /// Current loops.
    pub current_loop: CurrentLoopSection,
    /// Sensor.
    pub sensor: SensorSection,
    /// Controller.
    pub controller: ControllerSection,
    /// Scenarios.
    pub scenarios: ScenarioSection,
    /// The 4-DOF rotor.
    pub rotor: crate::rotor::RotorSection,
}

/// A configuration error, naming the key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// The TOML text does not parse or has unknown keys / wrong types.
    #[error("config: {0}")]
    Parse(String),
    /// A value is outside its admissible range.
    #[error("config: {key} = {value}: {rule}")]
    Value {
        /// The key, e.g. `controller.ts`.
        key: &'static str,
        /// The value as written.
        value: String,
        /// The rule it broke.
        rule: String,
    },
}

impl RigConfig {
    /// Parses TOML text (missing keys take their defaults) and validates it.
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let cfg: RigConfig = toml::from_str(text).map_err(|e| ConfigError::Parse(e.to_string()))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// The configuration as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// Checks every value; errors name the key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let c = &self.controller;
        let bad = |key: &'static str, value: String, rule: &str| ConfigError::Value {
            key,
            value,
            rule: rule.to_string(),
        };
        if !(c.ts.is_finite() && c.ts > 0.0) {
            return Err(bad(
                "controller.ts",
                c.ts.to_string(),
                "must be finite and > 0 s",
            ));
        }
        let ratio = c.ts * self.current_loop.rate_hz;
        if !(ratio.is_finite() && ratio >= 1.0 && (ratio - ratio.round()).abs() < 1e-6) {
            return Err(bad(
                "controller.ts",
                c.ts.to_string(),
                "must be an integer multiple of the plant period 1/current_loop.rate_hz",
            ));
        }
        if c.horizon == 0 {
            return Err(bad("controller.horizon", "0".into(), "must be >= 1"));
        }
        if c.q.len() != 2 {
            return Err(bad(
                "controller.q",
                format!("{:?}", c.q),
                "needs 2 entries (diagonal on q, v)",
            ));
        }
        if c.w.len() != 3 {
            return Err(bad(
                "controller.w",
                format!("{:?}", c.w),
                "needs 3 entries (diagonal on q, v, d)",
            ));
        }
        if !matches!(c.form.as_str(), "predictor" | "filter") {
            return Err(bad(
                "controller.form",
                c.form.clone(),
                "must be \"predictor\" or \"filter\"",
            ));
        }
        if !(c.u_max.is_finite() && c.u_max > 0.0) {
            return Err(bad(
                "controller.u_max",
                c.u_max.to_string(),
                "must be finite and > 0 A",
            ));
        }
        if !self.scenarios.fig5_external_force.is_finite() {
            return Err(bad(
                "scenarios.fig5_external_force",
                self.scenarios.fig5_external_force.to_string(),
                "must be finite",
            ));
        }
        // the library checks name the physical quantity; prefix it with the section
        self.one_dof_config()
            .validate()
            .map_err(|e| core_to_config("plant", e))?;
        self.rotor.validate_own()?;
        self.rotor_config()
            .validate()
            .map_err(|e| core_to_config("rotor", e))?;
        self.kalman_settings()
            .validate(amb_core::Dims {
                nx: 2,
                nu: 1,
                ny: 1,
                nd: 1,
            })
            .map_err(|e| ConfigError::Value {
                key: "controller.w / controller.v",
                value: String::new(),
                rule: e.to_string(),
            })?;
        self.mpc_settings()
            .validate(amb_core::Dims {
                nx: 2,
                nu: 1,
                ny: 1,
                nd: 1,
            })
            .map_err(|e| ConfigError::Value {
                key: "controller.q / controller.r",
                value: String::new(),
                rule: e.to_string(),
            })?;
        Ok(())
    }

    /// Physical parameters.
    pub fn params(&self) -> OneDofParams {
        let p = &self.plant;
        OneDofParams {
            mass: p.mass,
            pole_area: p.pole_area,
            nominal_gap: p.nominal_gap,
            turns: p.turns,
            coil_resistance: p.coil_resistance,
            coil_inductance: p.coil_inductance,
            force_current_factor: p.force_current_factor,
            negative_stiffness: p.negative_stiffness,
            back_emf_factor: p.back_emf_factor,
            bias_current: p.bias_current,
            pole_angle: p.pole_angle_deg.to_radians(),
            mu0: p.mu0,
        }
    }

    /// The plant simulation settings (scenarios add their schedules).
    pub fn one_dof_config(&self) -> OneDofConfig {
        OneDofConfig {
            params: self.params(),
            clearance: self.plant.clearance,
            current_loop: CurrentLoopParams {
                kp: self.current_loop.kp,
                tau_i: None,
                v_max: self.current_loop.v_max,
                rate_hz: self.current_loop.rate_hz,
            },
            sensor: SensorParams {
                noise_rms: self.sensor.noise_rms,
                quantisation: self.sensor.quantisation,
                bandwidth_hz: None,
                seed: self.sensor.seed,
            },
            gap_dependent_inductance: self.plant.gap_dependent_inductance,
            ..OneDofConfig::default()
        }
    }

    /// Kalman settings (Table 2).
    pub fn kalman_settings(&self) -> KalmanSettings {
        let c = &self.controller;
        let form = if c.form == "filter" {
            EstimatorForm::Filter
        } else {
            EstimatorForm::Predictor
        };
        let w = if c.w.len() == 3 {
            DMatrix::from_diagonal(&DVector::from_column_slice(&c.w))
        } else {
            DMatrix::zeros(0, 0)
        };
        let mut s = KalmanSettings::new(w, DMatrix::from_element(1, 1, c.v)).with_form(form);
        // a reading beyond the air gap is physically impossible
        s.max_abs_measurement = self.plant.nominal_gap;
        s
    }

    /// MPC settings (Table 3, eq 16).
    pub fn mpc_settings(&self) -> MpcSettings {
        let c = &self.controller;
        let q = if c.q.len() == 2 {
            DMatrix::from_diagonal(&DVector::from_column_slice(&c.q))
        } else {
            DMatrix::zeros(0, 0)
        };
        MpcSettings::new(c.horizon, q, DMatrix::from_element(1, 1, c.r), c.u_max)
    }
}

fn core_to_config(section: &'static str, e: CoreError) -> ConfigError {
    match e {
        CoreError::InvalidParameter { what, value, rule } => ConfigError::Value {
            key: section,
            value: format!("{what} = {value}"),
            rule: rule.to_string(),
        },
        other => ConfigError::Value {
            key: section,
            value: String::new(),
            rule: other.to_string(),
        },
    }
}
