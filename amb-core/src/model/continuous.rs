use core::ops::Deref;

use super::StateSpace;

/// Continuous-time model `dx/dt = A x + B u + B_d d`, `y = C x + C_d d`
/// (eq 7 for the paper's rig: `x = [q, v]` in \[m, m/s\], `u = i_c` in \[A\],
/// `d` a force in \[N\], `y = q` in \[m\]).
///
/// Discretise it with [`zoh`](crate::discretise::zoh).
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuousLti(StateSpace);

impl ContinuousLti {
    /// Wraps validated matrices as a continuous-time model.
    pub fn new(ss: StateSpace) -> Self {
        Self(ss)
    }
    /// The underlying matrices.
    pub fn state_space(&self) -> &StateSpace {
        &self.0
    }
}

impl Deref for ContinuousLti {
    type Target = StateSpace;
    fn deref(&self) -> &StateSpace {
        &self.0
    }
}
