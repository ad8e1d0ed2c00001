//! The flexible rotor in the rig: the finite-element plant
//! ([`FlexibleRotorAmb`](amb_plants::flexible::FlexibleRotorAmb)), the two centralised designs it is run with, and
//! their linear closed loops against speed.
//!
//! Both designs are OF-MPCs on the current-loop-lagged model in bearing
//! coordinates with the sensors where they are (20 mm outboard of the
//! actuators by default), scheduled on a speed grid like the rigid
//! rotor's centralised controller; they differ in the prediction model:
//!
//! * `rigid-model`: the rigid-body modes only (the 4-DOF model, its
//!   outputs at the sensor planes), blind to the bending modes;
//! * `flexible-model`: the rigid-body modes and the first two bending
//!   modes of each plane ([`ModalRotor::bearing_lti`](amb_plants::flexible::reduction::ModalRotor::bearing_lti): those below the
//!   Nyquist frequency), so that the predictions, the Kalman filter and
//!   the cost see them, with a weight on the bending rates that damps
//!   them.
//!
//! The analysis also closes the decentralised per-axis controllers
//! (designed for the rigid rotor with collocated sensors, reading the
//! sensor planes as if they were the bearings).
//!
//! The linear analysis closes each design's equivalent compensator with
//! the plant's own reduced model (`[rotor.flexible_control]
//! plant_bending_modes`, default 4) and its current loops, discretised at
//! the controller period: the worst damping ratio of all oscillatory
//! poles, that of the bending modes (spillover), and the ISO 14839-3 peak
//! of each axis's sensitivity.

mod analysis;
mod control;

pub use analysis::{analysis, worst, FlexLoop, FlexPoint, FlexWorst, Pick, CONTROLLERS};
pub use control::{controller, plant_config, FlexDesign, FlexibleControl};
