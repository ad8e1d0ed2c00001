//! # amb-mpc
//!
//! Target calculation (eq 14 / 17) and MPC backends (eq 15-16) for
//! offset-free MPC, implementing [`amb_core::traits::TargetSolver`] and
//! [`amb_core::traits::MpcBackend`].
//!
//! * [`settings::MpcSettings`]: horizon, weights, bounds, offset-free or plain mode.
//! * [`problem::CondensedMpc`]: the condensed QP, built once at design time.
//! * [`target::TargetCalculator`]: exact, minimum-norm or least-squares
//!   targets, bounded when the exact target is infeasible.
//! * [`backend`]: the exact active-set backend (fast, allocation-free), the
//!   clarabel reference and the clipped LQ law.
//! * [`design::MpcDesign`] and [`design::OffsetFreeMpc`]: the composition.
//!
//! Not here: estimators (`amb-estimators`) and plant models (`amb-plants`);
//! the MPC sees only the model and the traits.

#![warn(missing_docs)]

pub mod backend;
pub mod design;
pub mod error;
pub mod problem;
pub mod qp;
pub mod settings;
pub mod target;

pub use backend::{ActiveSetBackend, ClarabelBackend, LqBackend};
pub use design::{MpcDesign, OffsetFreeMpc};
pub use error::{MpcError, Result};
pub use problem::CondensedMpc;
pub use settings::{MpcSettings, TargetMode};
pub use target::TargetCalculator;
