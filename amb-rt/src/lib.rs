//! Out of the simulator's clock: the I/O boundary of one control period
//! ([`PeriodIo`]), its in-process implementation on a simulated plant
//! ([`SimulatedIo`]) and its UDP implementation ([`UdpLink`], the packet
//! of [`packet`]), the real-time control loop on absolute deadlines with
//! the safety supervisor of `amb_embedded::safety` ([`control_loop`]), the
//! wall-clock plant process ([`plant_server`]) and the timing statistics
//! of a run ([`stats`]).
//!
//! Software-in-the-loop on one host: `amb-rig plant-server` runs a plant
//! behind a socket, `amb-rig rt` runs the exported design against it;
//! `amb-rig sil` runs both (two threads, the same code) and compares the
//! run with the in-process simulation.

#![warn(missing_docs)]

pub mod clock;
pub mod control_loop;
pub mod io;
pub mod packet;
pub mod plant_server;
mod simulated;
pub mod stats;
mod udp;

pub use control_loop::{Clock, LoopOptions, LoopReport, PeriodRecord, Start};
pub use io::{LinkCounters, PeriodIo, Sample, MAX_IO};
pub use simulated::SimulatedIo;
pub use udp::{LinkError, UdpLink};
