//! Controllers composed of controllers, for plants with several axes or a
//! varying operating point, behind the same [`Control`](amb_core::traits::Control)
//! trait as one [`Controller`](amb_core::controller::Controller):
//!
//! * [`PerAxis`]: a bank of identical-shape controllers, one per axis, each
//!   blind to the others (the decentralised design of a rotor);
//! * [`Scheduled`]: one design per point of a parameter grid (e.g. the
//!   rotor's spin speed), the nearest to the measured parameter active, the
//!   estimate and the last input carried over at a switch.

mod bank;
mod scheduled;

pub use bank::PerAxis;
pub use scheduled::{nearest_index, Scheduled};
