//! # amb-plants
//!
//! Plant models implementing [`amb_core::traits::Plant`].
//!
//! * [`one_dof`]: the paper's rig. [`one_dof::OneDofAmb`] is the nonlinear
//!   plant (eq 1-2: the electromagnet pair in differential mode with
//!   switch-off, coils with back-EMF, PI current loops at 20 kHz with
//!   H-bridge saturation and anti-windup, touchdown stops, a noisy sensor);
//!   [`one_dof::LinearOneDof`] the linear model of eq (7) with the same
//!   stops, sensor and disturbances. Both offer the nominal model of eq (7)
//!   from Table 1.
//! * [`schedule::Schedule`]: piecewise-constant disturbance inputs.
//!
//! Planned: a 4-DOF rigid rotor on two radial bearings whose rigid-body
//! dynamics are integrated by `rapier3d-f64`.
//!
//! What it does not hold: controllers. Estimators and MPC never depend on
//! this crate; they see only the nominal model a plant offers.

#![warn(missing_docs)]

pub mod one_dof;
pub mod schedule;

pub use schedule::Schedule;
