//! # amb-rig
//!
//! The experiment shell of `amb`: the paper's single-axis rig and the 4-DOF
//! rotor as configurations, scenarios, reports and the `amb-rig` command.
//! What a user composes in Rust (plants, estimators, the design pipeline,
//! per-axis and scheduled controllers, the closed-loop runner) is in the
//! library crates behind the facade `amb`; this crate builds on them.
//!
//! * [`config`]: the rig configuration (the library's parameter structs:
//!   Tables 1-3, Section 4.1) with TOML loading and the ranges of
//!   [`limits`]; [`design`]: the text of `amb-rig design` (the library's
//!   design report).
//! * [`controller`]: the OF-MPC (or the paper's plain MPC) built from a config.
//! * [`runner`]: one 1-DOF run through the library's closed loop
//!   (`amb_core::closed_loop`), recorded per period.
//! * [`registry`]: the one scenario registry (every name `amb-rig run`
//!   takes) over the [`entry`] of each scenario: [`paper`] (Figs 3, 4, 5 and
//!   7), [`ident`], [`faults`], the rotor's ([`rotor::scenarios`]), run by
//!   [`simulate`] with the figures of merit of [`metrics`].
//! * [`output`], [`cli`]: CSV traces, PNG/SVG plots (through
//!   [`amb_figure`]), JSON metrics and the `amb-rig reproduce` report;
//!   [`io`]: atomic writes.
//! * [`budget`], [`deadline`]: the cost estimate a command must fit and the
//!   time budget its runs check.
//! * [`rotor`]: the 4-DOF rigid rotor on two radial AMBs with the same
//!   OF-MPC per axis (decentralised) or coupled on a speed grid
//!   (centralised), and the finite-element rotor: scenarios
//!   `rotor-levitate`, `rotor-load`, `rotor-runup`, `rotor-flex-runup`,
//!   `rotor-unbalance`, `rotor-flex-unbalance`, `rotor-runout`,
//!   `rotor-runout-runup`.
//!
//! The analyses, identification and the Monte Carlo engine are library
//! code ([`amb_analysis`], [`amb_ident`], [`amb_study`]); the commands
//! `analyse`, `campbell`, `identify`, `replay` and `sweep` map the
//! configuration to their typed inputs and their results to JSON and plots.
//!
//! ```
//! use amb_rig::config::RigConfig;
//! use amb_rig::controller::{BackendKind, ControllerKind};
//! use amb_rig::{paper, simulate::simulate};
//!
//! let cfg = RigConfig::default();
//! let fig3 = paper::build("fig3", &cfg)?;
//! let (report, _runs) = simulate(&cfg, &fig3, ControllerKind::OfMpc, BackendKind::Fast)?;
//! let step = &report.levels[1]; // the 0.25 A step, noise-free
//! assert!(step.settling_time_s.unwrap() < 0.1);
//! # Ok::<(), amb_rig::error::RigError>(())
//! ```

#![warn(missing_docs)]

pub mod budget;
pub mod certify;
pub mod cli;
pub mod config;
pub mod controller;
pub mod data;
pub mod deadline;
pub mod design;
pub mod entry;
pub mod error;
mod events;
pub mod export;
pub mod faults;
pub mod harmonic;
pub mod ident;
pub mod io;
pub mod large_stroke;
pub mod limits;
pub mod metrics;
pub mod nonlinear;
pub mod output;
pub mod paper;
pub mod registry;
pub mod rotor;
pub mod runner;
pub mod scenario;
pub mod sil;
pub mod sil_commands;
pub mod simulate;
pub mod sweep;
