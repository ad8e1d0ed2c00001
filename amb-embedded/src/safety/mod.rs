//! The commissioning safety layer: a supervisor around the controller that
//! levitates the rotor from its backup bearing, lands it at a bounded
//! speed, and answers faults within one period; a pre-fault buffer of the
//! last periods' inputs and outputs (fixed memory, frozen at a fault), a
//! drop counter and an event log with timestamps. `no_std`, no
//! allocation, no panic path, like the rest of the crate: the same
//! supervisor runs in the real-time loop (`amb-rt`) and in its simulated
//! counterpart.
//!
//! ```text
//!            Levitate            arrived (|y - r| <= tol for n periods)
//!   Idle ------------> Levitating --------------------> Levitated
//!    ^                    |  Land                           |  Land
//!    | Acknowledge        v                                 v
//!    |                 Landing <-----------------------------+
//!    |                    |  arrived at rest (or the landing time out)
//!    |                    v
//!    |                 Landed ---- Levitate ----> Levitating
//!    |
//!   Fault <--- any fault whose action is "currents to zero" (from any state
//!    ^         but Idle, Landed, Fault); a fault whose action is "land"
//!    |         goes to Landing and from there, at rest, to Fault
//!    +--- a "land" fault once landed
//! ```
//!
//! | fault | detected when | action |
//! |---|---|---|
//! | [`Fault::StaleMeasurement`] | no fresh sample for [`SafetyConfig::stale_periods`] periods | currents to zero (without a measurement a landing cannot be controlled) |
//! | [`Fault::MeasurementOutOfRange`] | a non-finite sample or `abs(y) > max_abs_measurement` for [`SafetyConfig::out_of_range_periods`] periods in a row | currents to zero |
//! | [`Fault::SolverFallbacks`] | the MPC solve gave no input for [`SafetyConfig::fallback_streak`] periods in a row (the LQ fallback or the held input was applied) | land |
//! | [`Fault::Overcurrent`] | a commanded current not finite or above [`SafetyConfig::max_abs_current`] | currents to zero, in that period |
//! | [`Fault::SpeedLost`] | no finite speed for [`SafetyConfig::speed_timeout_periods`] periods (0: no speed signal expected) | land |
//! | [`Fault::LinkLost`] | the link reports its peer gone ([`SensorSample::link_lost`]; over UDP on one host: the plant's socket refused a packet) | currents to zero, in that period |

mod buffer;
mod config;
mod events;
mod supervisor;

pub use buffer::{PreFaultBuffer, Record};
pub use config::{SafetyConfig, SafetyConfigError};
pub use events::{Event, EventKind, EventLog};
pub use supervisor::{Command, Fault, FaultAction, Plan, SafetyState, SensorSample, Supervisor};
