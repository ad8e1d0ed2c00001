//! # amb-mpc
//!
//! Target calculation (eq 14 / 17) and MPC backends (eq 15-16) for
//! offset-free MPC, implementing [`amb_core::traits::TargetSolver`] and
//! [`amb_core::traits::MpcBackend`].
//!
//! * [`settings::MpcSettings`]: horizon, weights, bounds, offset-free or plain mode.
//! * [`problem::CondensedMpc`]: the condensed QP, built once at design time.
//! * [`targets::TargetCalculator`]: exact, minimum-norm or least-squares
//!   targets, bounded when the exact target is infeasible.
//! * [`backend`]: the exact active-set backend (fast, allocation-free), the
//!   clarabel reference and the clipped LQ law.
//! * [`design::MpcDesign`] and [`design::OffsetFreeMpc`]: the composition.
//! * [`spec::OfMpcSpec`]: the one design pipeline from a continuous-time
//!   model to a controller (eq 9, 10, 12, 13, 15-18).
//! * [`compose`]: a bank of per-axis controllers ([`PerAxis`]) and a
//!   controller scheduled over a parameter grid ([`Scheduled`]).
//! * [`analysis::EquivalentCompensator`]: the unconstrained controller as an
//!   LTI compensator for frequency-domain analysis.
//!
//! Not here: plant models (`amb-plants`): the MPC sees only the model and
//! the traits. The design pipeline ([`spec`]) builds the Kalman estimator of
//! `amb-estimators` next to the MPC.
//!
//! ## The problem
//!
//! Targets (eq 17):
//! $$ \begin{bmatrix} A - I & B \\\\ C & 0 \end{bmatrix}
//!    \begin{bmatrix} \bar x_T \\\\ \bar u_T \end{bmatrix} =
//!    \begin{bmatrix} -B_d \hat d \\\\ r - C_d \hat d \end{bmatrix} $$
//!
//! MPC (eq 15-16), with \\(d\\) held at \\(\hat d\\) over the horizon:
//! $$ \min_{u_0, \dots, u_{N-1}} (x_N - \bar x_T)^\top P (x_N - \bar x_T) +
//!    \sum_{j=0}^{N-1} (x_j - \bar x_T)^\top Q (x_j - \bar x_T) + (u_j - \bar u_T)^\top R (u_j - \bar u_T) $$
//! subject to \\( x_{j+1} = A x_j + B u_j + B_d \hat d \\), \\( x_0 = \hat x \\),
//! \\( u_{\min} \le u_j \le u_{\max} \\); condensed into
//! \\( \min \tfrac12 z^\top H z + q^\top z \\) over a box.
//!
//! ```
//! use amb_core::prelude::*;
//! use amb_mpc::{MpcDesign, MpcSettings};
//! use nalgebra::{dmatrix, dvector, DMatrix, DVector};
//!
//! let ss = StateSpace::new(dmatrix![0.0, 1.0; 3343.1, 0.0], dmatrix![0.0; 4.003],
//!     dmatrix![0.0; 0.2933], dmatrix![1.0, 0.0], dmatrix![0.0])?;
//! let model = AugmentedModel::new(zoh(&ContinuousLti::new(ss), 200e-6)?)?;
//! let q = DMatrix::from_diagonal(&dvector![5e6, 0.1]);
//! let design = MpcDesign::new(&model, MpcSettings::new(12, q, dmatrix![1.0], 5.0))?;
//! let mut backend = design.active_set_backend()?;
//! let mut u = DVector::zeros(1);
//! // far from the centre the bound is active and the solver says so
//! let st = backend.solve(&dvector![1e-3, 0.2], &dvector![0.0], &Target::zeros(2, 1), &mut u);
//! assert_eq!(st.outcome, SolveOutcome::Optimal);
//! assert_eq!(u[0], -5.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

pub mod analysis;
pub mod artefact;
mod artefact_check;
pub mod backend;
pub mod builder;
pub mod compose;
pub mod design;
pub mod error;
pub mod nonlinear;
pub mod problem;
pub mod qp;
pub mod settings;
pub mod spec;
pub mod targets;

pub use artefact::DesignArtefact;
pub use backend::{ActiveSetBackend, ClarabelBackend, LqBackend};
pub use builder::MpcSettingsBuilder;
pub use compose::{PerAxis, Scheduled};
pub use design::{MpcDesign, OffsetFreeMpc};
pub use error::{MpcError, Result};
pub use problem::CondensedMpc;
pub use settings::{MpcSettings, SoftStateBounds, TargetMode};
pub use spec::{
    ActiveSetOfMpc, ControllerKind, Formulation, HarmonicSpec, OfMpcDesign, OfMpcSpec, PAPER_TS,
};
pub use targets::{HarmonicObjective, TargetCalculator};
