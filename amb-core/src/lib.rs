//! # amb-core
//!
//! The vocabulary of `amb`: linear models, their discretisation, Riccati
//! equations, the disturbance augmentation of offset-free MPC, and the
//! plug-in traits every other crate implements.
//!
//! Reference: Bonfitto, Castellanos Molina, Tonoli, Amati, *Offset-Free Model
//! Predictive Control for Active Magnetic Bearing Systems*, Actuators 2018
//! ("the paper"; equation numbers below are the paper's).
//!
//! ## The model
//!
//! The plant (eq 7, 9) and its disturbance augmentation (eq 10):
//!
//! $$ \dot x = A x + B u + B_d d, \qquad y = C x + C_d d $$
//!
//! $$ \begin{bmatrix} x_{k+1} \\\\ d_{k+1} \end{bmatrix} =
//!    \begin{bmatrix} A & B_d \\\\ 0 & I \end{bmatrix}
//!    \begin{bmatrix} x_k \\\\ d_k \end{bmatrix} +
//!    \begin{bmatrix} B \\\\ 0 \end{bmatrix} u_k, \qquad
//!    y_k = \begin{bmatrix} C & C_d \end{bmatrix}
//!    \begin{bmatrix} x_k \\\\ d_k \end{bmatrix} $$
//!
//! estimable when \\((C, A)\\) is detectable and (eq 12)
//!
//! $$ \operatorname{rank} \begin{bmatrix} A - I & B_d \\\\ C & C_d \end{bmatrix} = n_x + n_d . $$
//!
//! The LQ terminal cost solves the discrete algebraic Riccati equation (eq 18)
//!
//! $$ P = A^\top P A - A^\top P B \left(B^\top P B + R\right)^{-1} B^\top P A + Q , $$
//!
//! and the Kalman gains solve its dual. Exact zero-order hold:
//! \\( \exp\left(\begin{bmatrix} A & B & B_d \\\\ 0 & 0 & 0 \end{bmatrix} T_s\right) \\).
//!
//! | module | holds | paper |
//! |---|---|---|
//! | [`model`] | continuous and discrete LTI models `(A, B, B_d, C, C_d)` | eq 7, 9 |
//! | [`discretise`] | exact zero-order hold through one matrix exponential | eq 7 -> 9 |
//! | [`riccati`] | control DARE and steady-state Kalman gains (doubling algorithm) | eq 18, 13 |
//! | [`structure`] | PBH stabilisability / detectability, rank, spectral radius | |
//! | [`augment`] | the augmented model and its rank condition | eq 10, 12 |
//! | [`harmonic`] | harmonic (rotating) disturbance states: unbalance, runout | |
//! | [`traits`] | `Plant`, `Estimator`, `TargetSolver`, `MpcBackend` | Fig. 2 |
//! | [`frequency`] | discrete frequency responses, loop margins | |
//! | [`linalg`] | allocation-free Cholesky kernels for run-time code | |
//! | [`alloc_count`] | a counting global allocator for no-allocation tests | |
//! | [`controller`] | one control period composed from the three controller plug-ins | Sec. 4.1 |
//! | [`nonlinear`] | nonlinear prediction models and their RK4 discretisation with exact sensitivities | eq 2, Sec. 6 |
//!
//! ## One control period
//!
//! ```text
//! sensor y(k) --> Estimator.update(u(k-1), y(k)) --> x_hat, d_hat
//! r(k), d_hat --> TargetSolver --> x_T, u_T                       (eq 17)
//! x_hat, d_hat, x_T, u_T --> MpcBackend --> u(k) = u_0*           (eq 15-16)
//! ```
//!
//! ## Design time and run time
//!
//! Everything in [`model`], [`discretise`], [`riccati`], [`structure`] and
//! [`augment`] is design-time code: it may allocate and returns
//! [`CoreError`] naming the bad value. The trait methods called every
//! control period (and [`controller::Controller::step`]) write into
//! preallocated buffers, never allocate, and report bad data in a status.
//!
//! Units are SI throughout (m, m/s, A, N, s).
//!
//! ## Not here
//!
//! Concrete estimators (`amb-estimators`), target solvers and MPC backends
//! (`amb-mpc`), plant models (`amb-plants`) and the paper's rig (`amb-rig`).

#![warn(missing_docs)]

pub mod alloc_count;
pub mod augment;
pub mod closed_loop;
pub mod controller;
pub mod dims;
pub mod discretise;
pub mod error;
pub mod frequency;
pub mod harmonic;
pub mod linalg;
pub mod model;
pub mod nonlinear;
pub mod riccati;
pub mod structure;
pub mod traits;
pub mod validate;

pub use dims::Dims;
pub use error::{CoreError, Result};

/// The names most users need, for `use amb_core::prelude::*`.
pub mod prelude {
    pub use crate::augment::{AugmentedModel, DisturbanceModel};
    pub use crate::controller::{Controller, PeriodStatus};
    pub use crate::dims::Dims;
    pub use crate::discretise::zoh;
    pub use crate::error::CoreError;
    pub use crate::model::{ContinuousLti, DiscreteLti, StateSpace};
    pub use crate::riccati::{kalman_gains, solve_dare, DareSolution, KalmanGains};
    pub use crate::traits::{
        Control, Estimator, EstimatorStatus, MeasurementFault, MpcBackend, Plant, PlantStatus,
        SolveOutcome, SolveStatus, Target, TargetSolver, TargetStatus,
    };
}
