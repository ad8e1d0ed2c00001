//! Steady-state target calculation (eq 14 / 17), and its periodic analogue
//! for harmonic disturbance states.

mod harmonic;
mod steady_state;

pub use harmonic::{harmonic_targets, HarmonicObjective};
pub use steady_state::{TargetCalculator, TargetDesign, TargetKind};
