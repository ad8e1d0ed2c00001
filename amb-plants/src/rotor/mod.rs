//! The rigid rotor on two radial AMBs (4 degrees of freedom): parameters
//! derived from its geometry, the analytic linear model in bearing
//! coordinates with the speed-dependent gyroscopic matrix, the rotor as a
//! rapier3d-f64 rigid body driven by bearing forces (validated against the
//! linear model), and [`RotorAmb`], the AMB plant around it: four
//! electromagnet pairs with coils and PI current loops (the 1-DOF actuator
//! model), sensors, backup bearings, a spin drive, gravity, unbalance and sensor
//! runout.

pub(crate) mod axes;
mod config;
mod linear;
mod params;
mod plant;
mod rapier_body;
pub mod runout;

pub use config::{rotor_actuator, BackupBearing, RotorAmbConfig, SpinDrive, SpinProfile, AXES};
pub use linear::{rotor_model, RotorModel};
pub use params::RotorParams;
pub use plant::{bearing_radii, RotorAmb, RotorAmbState};
pub(crate) use plant::{four_inputs, whole_periods};
pub use rapier_body::RapierRotor;
pub use runout::RunoutHarmonic;
