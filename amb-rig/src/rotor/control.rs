//! The rotor's two controller architectures as the rig builds them from a
//! config: the library compositions [`amb::rotor::decentralised`] and
//! [`amb::rotor::centralised`] with the `[controller]` weights per axis,
//! `rotor.u_max` and `rotor.speed_grid_rpm`.

use amb_core::traits::Control;
use amb_mpc::{ActiveSetOfMpc, PerAxis, Scheduled};

use crate::config::RigConfig;
use crate::controller::rotor_spec;
use crate::error::RigError;

/// Which architecture.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Architecture {
    /// Four per-axis controllers.
    Decentralised,
    /// One coupled controller with a speed grid.
    Centralised,
}

impl Architecture {
    /// Both, in report order.
    pub const ALL: [Architecture; 2] = [Architecture::Decentralised, Architecture::Centralised];

    /// The name used in JSON, CSV file names and plots.
    pub fn name(self) -> &'static str {
        match self {
            Self::Decentralised => "decentralised",
            Self::Centralised => "centralised",
        }
    }
}

/// The decentralised controller of `cfg`: four per-axis OF-MPCs.
pub fn decentralised(cfg: &RigConfig) -> Result<PerAxis<ActiveSetOfMpc>, RigError> {
    Ok(amb::rotor::decentralised(
        &cfg.rotor.plant,
        &rotor_spec(cfg),
    )?)
}

/// The centralised controller of `cfg`: one coupled OF-MPC per speed of
/// `rotor.speed_grid_rpm`, scheduled on the measured speed \[rad/s\].
pub fn centralised(cfg: &RigConfig) -> Result<Scheduled<ActiveSetOfMpc>, RigError> {
    let c = &cfg.rotor.centralised;
    Ok(amb::rotor::centralised(
        &cfg.rotor.plant,
        &c.spec(&rotor_spec(cfg)),
        &cfg.rotor.speed_grid(),
        c.model(),
    )?)
}

/// Builds the controller of `arch`, boxed.
pub fn build(cfg: &RigConfig, arch: Architecture) -> Result<Box<dyn Control>, RigError> {
    Ok(match arch {
        Architecture::Decentralised => Box::new(decentralised(cfg)?),
        Architecture::Centralised => Box::new(centralised(cfg)?),
    })
}
