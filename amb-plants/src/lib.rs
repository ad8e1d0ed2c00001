//! # amb-plants
//!
//! Plant models implementing [`amb_core::traits::Plant`].
//!
//! Holds now: the physical parameters of the paper's 1-DOF rig (Table 1)
//! and the linear model of eq (7) they define ([`one_dof`]).
//!
//! What it will hold: the linear and nonlinear (eq 2) 1-DOF plants with
//! coils, PI current loops, sensors, touchdown bearings and disturbance
//! schedules; a 4-DOF rigid rotor on two radial bearings whose rigid-body
//! dynamics are integrated by `rapier3d-f64`.
//!
//! What it does not hold: controllers. Estimators and MPC never depend on
//! this crate; they see only the nominal model a plant offers.

#![warn(missing_docs)]

pub mod one_dof;
