//! The flexible rotor's parameters beyond the rigid geometry: the shaft's
//! elasticity, the mesh, and where sensors and backup bearings sit.

use amb_core::{validate, CoreError, Result};

use super::element::solid_shear_coefficient;

/// The shaft material and the finite-element mesh of the flexible rotor
/// (the geometry, density and bearing positions are the rigid rotor's
/// [`RotorParams`](crate::rotor::RotorParams)). Positions `z` are measured
/// from the shaft's centre (the centre of mass), bearing A at `z = +a`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct FlexibleShaft {
    /// Young's modulus \[Pa\] (steel: 211e9).
    pub youngs_modulus: f64,
    /// Shear modulus \[Pa\] (steel: E / 2.6 = 81.15e9, Poisson's ratio 0.3).
    pub shear_modulus: f64,
    /// Shear coefficient of the section \[-\]; 0 (the default) takes
    /// Hutchinson's value for a solid circle at the Poisson's ratio
    /// `E / (2 G) - 1` (0.925 for steel).
    pub shear_coefficient: f64,
    /// Longest element \[m\] (default 0.02: 22 elements on the default
    /// shaft; the mesh also has a node at every bearing, sensor, backup
    /// bearing and the disk).
    pub max_element_length: f64,
    /// Sensor planes `[A, B]` \[m\] (default `[0.17, -0.17]`: 20 mm outboard
    /// of the bearings, not collocated).
    pub sensor_z: [f64; 2],
    /// Backup-bearing planes `[A, B]` \[m\] (default `[0.19, -0.19]`).
    pub backup_z: [f64; 2],
    /// Mass-proportional damping `alpha` of `C = alpha M + beta K` \[1/s\]
    /// (default 0).
    pub mass_damping: f64,
    /// Stiffness-proportional damping `beta` \[s\] (default 5e-7: a
    /// damping ratio `beta omega / 2` of 0.1 % at 650 Hz, about the first
    /// bending mode, the material damping of a steel shaft).
    pub stiffness_damping: f64,
}

impl Default for FlexibleShaft {
    fn default() -> Self {
        Self {
            youngs_modulus: 211e9,
            shear_modulus: 211e9 / 2.6,
            shear_coefficient: 0.0,
            max_element_length: 0.02,
            sensor_z: [0.17, -0.17],
            backup_z: [0.19, -0.19],
            mass_damping: 0.0,
            stiffness_damping: 5e-7,
        }
    }
}

impl FlexibleShaft {
    /// Checks every value; the error names the parameter and the rule.
    pub fn validate(&self) -> Result<()> {
        validate::positive("Young's modulus [Pa]", self.youngs_modulus)?;
        validate::positive("shear modulus [Pa]", self.shear_modulus)?;
        validate::non_negative("shear coefficient [-]", self.shear_coefficient)?;
        validate::positive("longest element [m]", self.max_element_length)?;
        validate::non_negative("mass-proportional damping [1/s]", self.mass_damping)?;
        validate::non_negative("stiffness-proportional damping [s]", self.stiffness_damping)?;
        for z in self.sensor_z.iter().chain(&self.backup_z) {
            validate::finite_value("sensor or backup-bearing position [m]", *z)?;
        }
        let nu = self.poisson_ratio();
        if !(nu > -1.0 && nu < 0.5) {
            return Err(CoreError::InvalidParameter {
                what: "Poisson's ratio E / (2 G) - 1 [-]",
                value: nu,
                rule: "must be in (-1, 0.5): E and G of one isotropic material",
            });
        }
        Ok(())
    }

    /// Poisson's ratio `E / (2 G) - 1` \[-\].
    pub fn poisson_ratio(&self) -> f64 {
        self.youngs_modulus / (2.0 * self.shear_modulus) - 1.0
    }

    /// The shear coefficient used: the set one, or Hutchinson's.
    pub fn kappa(&self) -> f64 {
        if self.shear_coefficient > 0.0 {
            self.shear_coefficient
        } else {
            solid_shear_coefficient(self.poisson_ratio())
        }
    }
}
