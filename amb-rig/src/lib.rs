//! # amb-rig
//!
//! The paper's single-axis AMB rig as the reference configuration of `amb`.
//!
//! Holds now: the reference design parameters (Tables 1-3, Section 4.1) in
//! [`reference`](mod@reference), and the design report of the `amb-rig design` command in
//! [`design`]: discrete model, Riccati terminal cost and LQ gain (eq 18), the
//! rank of eq (12) and the Kalman predictor gain (eq 13, Table 2).
//!
//! What it will hold: the scenarios of Figs 3, 4, 5 and 7, the multi-rate
//! closed-loop runner (plant and current loops at 20 kHz, controller at
//! 5 kHz), metrics, CSV, plots and the report of `amb-rig reproduce`.

#![warn(missing_docs)]

pub mod design;
pub mod reference;
