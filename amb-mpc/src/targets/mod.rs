//! Steady-state target calculation (eq 14 / 17).

mod steady_state;

pub use steady_state::{TargetCalculator, TargetDesign, TargetKind};
