//! # amb
//!
//! Offset-free model predictive control of active magnetic bearings. This
//! facade re-exports the library crates (and nothing of the experiment
//! shell `amb-rig`: no command line, TOML or plotting crates):
//!
//! * [`core`] (`amb-core`): models, discretisation, Riccati, disturbance
//!   augmentation, plug-in traits;
//! * [`estimators`] (`amb-estimators`): Kalman filters with disturbance models;
//! * [`mpc`] (`amb-mpc`): target calculation, MPC backends, the design
//!   pipeline ([`mpc::OfMpcSpec`]), per-axis banks and scheduled controllers;
//! * [`plants`] (`amb-plants`): 1-DOF AMB and 4-DOF rigid-rotor plants;
//! * [`embedded`] (`amb-embedded`): the `no_std`, allocation-free run time
//!   of an exported design ([`mpc::DesignArtefact`]), for controller boards;
//!
//! and adds [`rotor`], the decentralised and centralised controllers of the
//! 4-DOF rotor, where the plant and the controller crates meet.
//!
//! The paper's experiments, the `amb-rig` command, its TOML configuration,
//! plots and report are in the `amb-rig` crate, built on this one.

#![warn(missing_docs)]

pub use amb_core as core;
pub use amb_embedded as embedded;
pub use amb_estimators as estimators;
pub use amb_mpc as mpc;
pub use amb_plants as plants;
/// The matrix crate of every public type (nalgebra 0.35): `amb::nalgebra`
/// spares a user the version match.
pub use nalgebra;

pub mod deploy;
pub mod rotor;

/// The names most users need.
pub mod prelude {
    pub use amb_core::closed_loop;
    pub use amb_core::prelude::*;
    pub use amb_mpc::{Formulation, OfMpcSpec};
    pub use amb_plants::one_dof::OneDofParams;
}

/// The README's "Compose a controller" snippet, compiled and run as a doctest.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
