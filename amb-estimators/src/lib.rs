//! # amb-estimators
//!
//! Estimators of the state `x` and the lumped disturbance `d` of the
//! augmented model (eq 10), implementing [`amb_core::traits::Estimator`].
//!
//! What it will hold: the steady-state Kalman estimator of eq (13) in its
//! predictor and filter forms, for the input-disturbance model of the paper
//! (`B_d != 0, C_d = 0`), the output-disturbance model and the general one;
//! a time-varying (Joseph-form) Kalman filter; other observers as plug-ins.
//! All of them allocation-free at run time.
//!
//! What it does not hold: plant models (`amb-plants`) and the Riccati solver
//! the gains come from (`amb_core::riccati`).

#![warn(missing_docs)]

pub use amb_core;
