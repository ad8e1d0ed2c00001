//! # amb
//!
//! Offset-free model predictive control of active magnetic bearings. This
//! facade re-exports the workspace crates:
//!
//! * [`core`] (`amb-core`): models, discretisation, Riccati, disturbance
//!   augmentation, plug-in traits;
//! * [`estimators`] (`amb-estimators`): Kalman filters with disturbance models;
//! * [`mpc`] (`amb-mpc`): target calculation and MPC backends;
//! * [`plants`] (`amb-plants`): 1-DOF AMB and 4-DOF rigid-rotor plants;
//! * [`rig`] (`amb-rig`): the paper's rig, scenarios and reports, and the
//!   4-DOF rotor's controllers and scenarios (`amb_rig::rotor`).

#![warn(missing_docs)]

pub use amb_core as core;
pub use amb_estimators as estimators;
pub use amb_mpc as mpc;
pub use amb_plants as plants;
pub use amb_rig as rig;

/// The names most users need.
pub mod prelude {
    pub use amb_core::prelude::*;
    pub use amb_plants::one_dof::OneDofParams;
}

/// The README's "Compose a controller" snippet, compiled and run as a doctest.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
