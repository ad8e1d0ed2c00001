//! # amb-ident
//!
//! Commissioning from recorded data, typed and free of any file format:
//! a [`Trace`] holds the columns (time, measurement, current reference,
//! excitation, coil currents, known force) as slices of numbers in SI
//! units; reading them from a CSV file is the caller's business (the
//! `amb-rig` shell does it, `examples/identify.rs` shows it by hand).
//!
//! * [`identify()`]: the force-current factor `k_i`, the negative stiffness
//!   `k_q` and (with a known force) the moving mass of eq (2) linearised,
//!   from closed-loop data: state-variable filters, instrumental variables
//!   from the recorded excitation, QR solves, 95 % intervals from
//!   interleaved blocks;
//! * [`replay()`]: a designed estimator (the Kalman filter of eq 13) over a
//!   trace: `x_hat`, `d_hat` and the load estimate.
//!
//! ```
//! use amb_ident::Trace;
//!
//! let ts = 2e-4;
//! let t: Vec<f64> = (0..100).map(|k| k as f64 * ts).collect();
//! let trace = Trace::new(t, vec![0.0; 100], vec![0.0; 100]);
//! assert!(trace.check(ts).is_ok());
//! assert!(trace.check(1e-3).is_err()); // not the design's sample time
//! ```

#![warn(missing_docs)]

pub mod error;
pub mod identify;
pub mod replay;
pub mod trace;

pub use error::IdentError;
pub use identify::{identify, Configured, Identified, FILTER_HZ};
pub use replay::{replay, ReplaySummary, Replayed, LOAD_WINDOW_S};
pub use trace::{check_time, Trace};
