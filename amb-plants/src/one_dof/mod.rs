//! The paper's single-axis AMB rig (Section 2, Table 1, Fig. 2).

mod actuator;
mod config;
mod current_loop;
mod linear;
mod mechanics;
mod nonlinear;
mod params;
mod prediction;
mod sensor;

pub use actuator::ElectromagnetPair;
pub use config::{OneDofConfig, SensorFault, SensorFaultKind};
pub use current_loop::{Coil, CurrentLoopParams, PiCurrentController};
pub use linear::LinearOneDof;
pub use mechanics::{apply_stops, rk4};
pub use nonlinear::{OneDofAmb, OneDofState};
pub use params::OneDofParams;
pub use prediction::{OneDofPrediction, MIN_GAP_FRACTION};
pub use sensor::{DisplacementSensor, SensorParams};
