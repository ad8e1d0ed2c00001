//! The plug-in points of one control period (see the crate docs for the
//! data flow): [`Plant`], [`Estimator`], [`TargetSolver`], [`MpcBackend`],
//! and [`Control`], a whole controller as the closed loop sees it;
//! [`Redesign`] for plug-ins whose design data can be exchanged.
//!
//! Conventions shared by all four:
//!
//! * Vectors are `nalgebra::DVector<f64>` in SI units. Inputs are borrowed,
//!   outputs are written into caller-owned buffers, so a run-time method
//!   never needs to allocate.
//! * Bad *data* (NaN, out-of-range samples, an infeasible target) is reported
//!   in a status value, never by a panic. Wrong buffer *lengths* are a
//!   programming error and may panic.
//! * The traits are object-safe, and `Box<dyn Trait>` implements the trait,
//!   so a scenario can pick implementations at run time.

mod backend;
mod control;
mod estimator;
mod plant;
mod redesign;
mod target;

pub use backend::{MpcBackend, SolveOutcome, SolveStatus};
pub use control::Control;
pub use estimator::{Estimator, EstimatorStatus, MeasurementFault};
pub use plant::{Plant, PlantStatus};
pub use redesign::{incompatible_design, Redesign};
pub use target::{Target, TargetSolver, TargetStatus};
