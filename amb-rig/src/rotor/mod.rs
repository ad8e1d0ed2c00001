//! The 4-DOF rigid rotor on two radial AMBs (issue 7): the `[rotor]`
//! configuration, the decentralised and centralised OF-MPC built from the
//! same crates as the 1-DOF rig, the rotor's closed loop, its scenarios
//! (`rotor-levitate`, `rotor-load`, `rotor-runup`), metrics and plots.

pub mod config;
pub mod control;
pub mod output;
pub mod run;
pub mod scenario;
pub mod stability;

pub use config::{rpm_to_rad_s, RotorSection};
pub use control::{
    build, centralised_design, Architecture, Centralised, Decentralised, RotorControl, RotorMpc,
    RotorStatus,
};
pub use run::{run_rotor, ReferenceRamp, RotorRunResult, RotorSample};
