//! Linear time-invariant models (eq 7 and eq 9 of the paper).
//!
//! [`StateSpace`] holds the five validated matrices; [`ContinuousLti`] and
//! [`DiscreteLti`] say in their type which time domain the matrices belong to.

mod continuous;
mod discrete;
mod state_space;

pub use continuous::ContinuousLti;
pub use discrete::DiscreteLti;
pub use state_space::StateSpace;
