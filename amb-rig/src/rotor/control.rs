//! The rotor's controllers as the rig builds them from a config: the
//! library's [`RotorControlSpec`] with the `[controller]` weights per axis,
//! `rotor.u_max`, `rotor.speed_grid_rpm`, `[rotor.centralised]`, the shaft
//! of `[rotor.flexible]` and `[rotor.flexible_control]`.

use amb_core::traits::Control;
use amb_rotor::{Architecture, RotorControlSpec};

use crate::config::RigConfig;
use crate::controller::rotor_spec;
use crate::error::RigError;

/// The library spec of every rotor controller of `cfg`.
pub fn control_spec(cfg: &RigConfig) -> RotorControlSpec {
    let r = &cfg.rotor;
    RotorControlSpec {
        plant: r.plant.clone(),
        axis: rotor_spec(cfg),
        centralised: r.centralised.clone(),
        speed_grid_rpm: r.speed_grid_rpm.clone(),
        shaft: r.flexible,
        flexible: r.flexible_control.clone(),
    }
}

/// Builds the controller of `arch`, boxed.
pub fn build(cfg: &RigConfig, arch: Architecture) -> Result<Box<dyn Control>, RigError> {
    Ok(control_spec(cfg).controller(arch)?)
}
