//! The 4-DOF rigid rotor on two radial AMBs in the rig: the `[rotor]`
//! configuration, the controllers built from a config (the compositions
//! themselves are library code: [`amb_rotor`]), one rotor run, its
//! scenarios (`rotor-levitate`, `rotor-load`, `rotor-runup`,
//! `rotor-flex-runup`, `rotor-unbalance`, `rotor-flex-unbalance`,
//! `rotor-runout`, `rotor-runout-runup`), metrics and plots; the linear stability against
//! speed is [`amb_analysis::rotor_stability`].

pub mod control;
pub mod margins;
pub mod output;
pub mod run;
pub mod runout;
pub mod scenario;
pub mod scenarios;
pub mod setup;

pub use crate::config::rotor::{RotorSection, SpeedMeasurement};
pub use amb_rotor::{rpm_to_rad_s, Architecture};
pub use control::{build, control_spec};
pub use run::{run_rotor, ReferenceRamp, RotorRunResult, RotorSample};
