//! MPC backends implementing [`MpcBackend`](amb_core::traits::MpcBackend).
//!
//! | backend | method | allocation-free | role |
//! |---|---|---|---|
//! | [`ActiveSetBackend`] | unconstrained check, then exact primal active set | yes | the fast production solver |
//! | [`ClarabelBackend`] | interior point (clarabel), solver kept across periods | no | accuracy reference |
//! | [`LqBackend`] | `u = u_T - K (x - x_T)` clipped to the bounds | yes | reference, analysis |

mod active_set;
mod clarabel;
mod lq;

pub use self::clarabel::ClarabelBackend;
pub use active_set::{ActiveSetBackend, ActiveSetDesign};
pub use lq::LqBackend;
