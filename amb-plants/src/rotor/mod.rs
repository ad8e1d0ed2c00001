//! The rigid rotor on two radial AMBs (4 degrees of freedom): parameters
//! derived from its geometry, the analytic linear model in bearing
//! coordinates with the speed-dependent gyroscopic matrix, and the rotor as a
//! rapier3d-f64 rigid body driven by bearing forces (validated against the
//! linear model). The AMB plant around it (actuators, coils, sensors) and its
//! controllers are issue 7's next steps.

mod linear;
mod params;
mod rapier_body;

pub use linear::{rotor_model, RotorModel};
pub use params::RotorParams;
pub use rapier_body::RapierRotor;
