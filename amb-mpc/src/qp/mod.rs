//! Box-constrained convex QPs, `min 1/2 z'Hz + q'z` s.t. `lb <= z <= ub`,
//! the form the condensed MPC of eq (15)-(16) takes with input bounds.

mod box_qp;
mod kkt;

pub use box_qp::{BoxQp, BoxQpFactors, BoxQpOutcome, BoxQpStatus};
pub use kkt::kkt_residual;
