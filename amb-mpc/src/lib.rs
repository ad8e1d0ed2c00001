//! # amb-mpc
//!
//! Target calculation (eq 14 / 17) and MPC backends (eq 15-16),
//! implementing [`amb_core::traits::TargetSolver`] and
//! [`amb_core::traits::MpcBackend`].
//!
//! What it will hold: the exact and least-squares / bounded target solvers;
//! the condensed QP of eq (15)-(16) with the terminal cost of eq (18), built
//! once at design time; an exact, allocation-free, bounded-time backend for
//! box-constrained inputs; a `clarabel` interior-point backend as the
//! accuracy reference; the offset-free controller composed from them.
//!
//! What it does not hold: estimators (`amb-estimators`) and plant models
//! (`amb-plants`); the MPC sees only models and traits.

#![warn(missing_docs)]

pub use amb_core;
