//! The `[rotor]` section of the rig configuration: the 4-DOF rotor's
//! geometry, its bearings and spin drive, the controllers' speed grid and
//! the rotor scenarios. The electromagnets, current loops, sensors and the
//! controller weights come from the 1-DOF sections (`[plant]`,
//! `[current_loop]`, `[sensor]`, `[controller]`).

use amb_plants::rotor::{BackupBearing, RotorAmbConfig, RotorParams, SpinDrive, SpinProfile};
use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, RigConfig};

/// Converts \[rpm\] to \[rad/s\].
pub fn rpm_to_rad_s(rpm: f64) -> f64 {
    rpm * core::f64::consts::PI / 30.0
}

/// The 4-DOF rotor (issue 7): defaults documented in
/// [`RotorParams`] and [`amb_plants::rotor::rotor_actuator`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RotorSection {
    /// Density \[kg/m^3\].
    pub density: f64,
    /// Shaft radius \[m\].
    pub shaft_radius: f64,
    /// Shaft length \[m\].
    pub shaft_length: f64,
    /// Disk radius \[m\].
    pub disk_radius: f64,
    /// Disk thickness \[m\].
    pub disk_thickness: f64,
    /// Bearing A distance from the centre of mass \[m\].
    pub a: f64,
    /// Bearing B distance from the centre of mass \[m\].
    pub b: f64,
    /// Bias current of the rotor's electromagnets \[A\] (the `[plant]`
    /// electromagnet otherwise).
    pub bias_current: f64,
    /// Input bound `|u| <= u_max` of every axis \[A\].
    pub u_max: f64,
    /// Backup-bearing radial clearance \[m\].
    pub backup_clearance: f64,
    /// Backup-bearing contact stiffness \[N/m\].
    pub contact_stiffness: f64,
    /// Backup-bearing contact damping \[N s/m\].
    pub contact_damping: f64,
    /// Current-loop periods per rapier step.
    pub physics_step_periods: usize,
    /// Fewest rapier solver iterations (internal substeps) per physics step.
    pub solver_iterations: usize,
    /// Largest spin angle per rapier substep \[rad\].
    pub max_substep_spin_angle: f64,
    /// Gravity \[m/s^2\] along `-y`.
    pub gravity: f64,
    /// Static unbalance: centre-of-mass eccentricity \[m\].
    pub unbalance_eccentricity: f64,
    /// Spin-drive speed-loop bandwidth \[1/s\].
    pub drive_bandwidth: f64,
    /// Spin-drive torque limit \[N m\].
    pub drive_max_torque: f64,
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
        let p = RotorParams::default();
        let c = RotorAmbConfig::default();
        Self {
            density: p.density,
            shaft_radius: p.shaft_radius,
            shaft_length: p.shaft_length,
            disk_radius: p.disk_radius,
            disk_thickness: p.disk_thickness,
            a: p.a,
            b: p.b,
            bias_current: c.actuator.bias_current,
            u_max: 4.0,
            backup_clearance: c.backup.clearance,
            contact_stiffness: c.backup.stiffness,
            contact_damping: c.backup.damping,
            physics_step_periods: c.physics_step_periods,
            solver_iterations: c.solver_iterations,
            max_substep_spin_angle: c.max_substep_spin_angle,
            gravity: c.gravity,
            unbalance_eccentricity: c.unbalance_eccentricity,
            drive_bandwidth: c.spin.bandwidth,
            drive_max_torque: c.spin.max_torque,
            speed_grid_rpm: (0..=30).map(|k| 1000.0 * k as f64).collect(),
            load_force: 10.0,
            speed_rpm: 0.0,
            runup_speed_rpm: 30_000.0,
            runup_duration: 3.0,
        }
    }
}

impl RotorSection {
    /// The rotor's geometry.
    pub fn params(&self) -> RotorParams {
        RotorParams {
            density: self.density,
            shaft_radius: self.shaft_radius,
            shaft_length: self.shaft_length,
            disk_radius: self.disk_radius,
            disk_thickness: self.disk_thickness,
            a: self.a,
            b: self.b,
        }
    }

    pub(crate) fn validate_own(&self) -> Result<(), ConfigError> {
        let bad = |key: &'static str, value: String, rule: &str| ConfigError::Value {
            key,
            value,
            rule: rule.to_string(),
        };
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
        if !(self.runup_duration.is_finite() && self.runup_duration > 0.0) {
            return Err(bad(
                "rotor.runup_duration",
                self.runup_duration.to_string(),
                "must be finite and > 0 s",
            ));
        }
        Ok(())
    }
}

impl RigConfig {
    /// The 4-DOF plant settings: the `[rotor]` geometry and bearings, the
    /// `[plant]` electromagnet at `rotor.bias_current` (its `k_i`, `k_q`
    /// from linearising eq 2), the `[current_loop]` and `[sensor]` sections.
    pub fn rotor_config(&self) -> RotorAmbConfig {
        let r = &self.rotor;
        let rotor = r.params();
        let mut actuator = self.params();
        actuator.bias_current = r.bias_current;
        actuator.mass = rotor.mass() * rotor.b / (rotor.a + rotor.b);
        let (ki, kq) = actuator.linearised_factors(r.bias_current);
        actuator.force_current_factor = ki;
        actuator.negative_stiffness = kq;
        let one = self.one_dof_config();
        RotorAmbConfig {
            rotor,
            actuator,
            current_loop: one.current_loop,
            sensor: one.sensor,
            physics_step_periods: r.physics_step_periods,
            solver_iterations: r.solver_iterations,
            max_substep_spin_angle: r.max_substep_spin_angle,
            gravity: r.gravity,
            backup: BackupBearing {
                clearance: r.backup_clearance,
                stiffness: r.contact_stiffness,
                damping: r.contact_damping,
            },
            spin: SpinDrive {
                command: SpinProfile::constant(rpm_to_rad_s(r.speed_rpm)),
                bandwidth: r.drive_bandwidth,
                max_torque: r.drive_max_torque,
            },
            unbalance_eccentricity: r.unbalance_eccentricity,
            back_emf: true,
            external_force: Default::default(),
            initial_offset: [0.0, 0.0],
        }
    }
}
