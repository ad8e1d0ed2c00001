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
//! * [`rotor`] (`amb-rotor`): the rotors' controller compositions, where the
//!   plant and the controller crates meet: the 4-DOF rotor's decentralised
//!   and centralised OF-MPCs, the flexible rotor's rigid- and
//!   flexible-model designs;
//! * [`analysis`] (`amb-analysis`): loop and stability analysis (sensitivity,
//!   margins, ISO 14839-3 zones, closed loops against speed, Campbell
//!   diagrams, the 1x response);
//! * [`ident`] (`amb-ident`): identification of `k_i`, `k_q` and the mass
//!   from a recorded trace, and the design's Kalman filter replayed over one;
//! * [`study`] (`amb-study`): Monte Carlo studies of any experiment over
//!   drawn parameters (percentiles, per-run records, parallel with rayon);
//!
//! and [`deploy`], the `no_std` run time behind the `Control` trait.
//!
//! The paper's experiments, the `amb-rig` command, its TOML configuration,
//! plots and report are in the `amb-rig` crate, built on this one.

#![warn(missing_docs)]

pub use amb_analysis as analysis;
pub use amb_core as core;
pub use amb_embedded as embedded;
pub use amb_estimators as estimators;
pub use amb_ident as ident;
pub use amb_mpc as mpc;
pub use amb_plants as plants;
pub use amb_rotor as rotor;
pub use amb_study as study;
/// The matrix crate of every public type (nalgebra 0.35): `amb::nalgebra`
/// spares a user the version match.
pub use nalgebra;

pub mod deploy;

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
