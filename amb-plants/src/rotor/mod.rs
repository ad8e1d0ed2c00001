//! The rigid rotor on two radial AMBs (4 degrees of freedom): parameters
//! derived from its geometry and the analytic linear model in bearing
//! coordinates with the speed-dependent gyroscopic matrix. (The rapier3d-f64
//! plant that uses them is issue 7's next step.)

mod linear;
mod params;

pub use linear::{rotor_model, RotorModel};
pub use params::RotorParams;
