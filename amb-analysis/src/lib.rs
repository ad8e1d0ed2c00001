//! # amb-analysis
//!
//! Loop and stability analysis of amb's designs, typed and free of any
//! command line, file format or plotting crate (the results derive
//! `serde::Serialize` behind the `serde` feature):
//!
//! * [`design_report`]: a design's model, weights, `P` (eq 18), gains and
//!   poles, as one report;
//! * [`levels`]: figures of merit of a 1-DOF run per level (settling
//!   time, steady offset, disturbance estimate, noise RMS);
//! * [`one_dof`]: the paper's 1-DOF loop, the unconstrained OF-MPC as its
//!   equivalent compensator (eq 13, 15-17) with the nominal plant and the
//!   current loop: sensitivity peak and its ISO 14839-3 zone, margins,
//!   closed-loop spectral radius, and `|S|` measured by a sine injection on
//!   the nonlinear rig;
//! * [`paper_tables`]: the paper's Tables 2-3, to stand beside a
//!   recomputation;
//! * [`rotor_stability`]: the rigid rotor's two architectures closed with
//!   the coupled rotor model against speed: spectral radius, worst damping
//!   ratio, the schedule's speed-error margin, the linear 1x unbalance
//!   response;
//! * [`flexible_stability`]: the flexible rotor's three controllers closed
//!   with the finite-element plant model against speed (spillover);
//! * [`campbell`]: whirl frequencies against speed, critical speeds, mode
//!   shapes and reduced models of the finite-element rotor;
//! * [`synchronous`]: the once-per-revolution (and `h x`) amplitudes of a
//!   recorded rotor trace; [`tone`]: one tone's amplitude;
//! * [`synchronous_margin`]: the speed-error margin of a design with
//!   harmonic disturbance states (unbalance compensation, runout
//!   rejection), its oscillators following the measured speed.
//!
//! ```no_run
//! use amb_mpc::{Formulation, OfMpcSpec};
//! use amb_plants::one_dof::OneDofConfig;
//!
//! let plant = OneDofConfig::default();
//! let design = OfMpcSpec::default().design(
//!     &plant.params.linear_model()?,
//!     plant.params.nominal_gap,
//!     Formulation::OffsetFree,
//! )?;
//! let report = amb_analysis::one_dof::analyse(&plant, &design)?;
//! println!("peak |S| = {:.2} ({} zone)", report.peak_sensitivity, report.zone);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

pub mod campbell;
pub mod certify;
pub mod design_report;
pub mod error;
pub mod flexible_stability;
pub mod levels;
pub mod one_dof;
pub mod paper_tables;
pub mod rotor_stability;
pub mod synchronous;
pub mod synchronous_margin;
pub mod tone;

pub use error::AnalysisError;
