//! The 4-DOF rigid rotor on two radial AMBs in the rig: the `[rotor]`
//! configuration, the two architectures built from a config (the
//! compositions themselves are library code: [`amb::rotor`]), one rotor run,
//! its scenarios (`rotor-levitate`, `rotor-load`, `rotor-runup`), metrics
//! and plots, and the linear stability of both against speed.

pub mod config;
pub mod control;
pub mod flexible;
pub mod output;
pub mod run;
pub mod scenario;
pub mod stability;
pub mod synchronous;

pub use config::{rpm_to_rad_s, CentralisedSection, RotorSection, SpeedMeasurement};
pub use control::{build, centralised, decentralised, Architecture};
pub use run::{run_rotor, ReferenceRamp, RotorRunResult, RotorSample};
