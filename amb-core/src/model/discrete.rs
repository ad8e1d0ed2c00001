use core::ops::Deref;

use super::StateSpace;
use crate::error::Result;
use crate::validate;

/// Discrete-time model `x(k+1) = A x(k) + B u(k) + B_d d(k)`,
/// `y(k) = C x(k) + C_d d(k)` at sample time `ts` \[s\] (eq 9).
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteLti {
    ss: StateSpace,
    ts: f64,
}

impl DiscreteLti {
    /// Wraps validated matrices as a discrete-time model with sample time
    /// `ts` \[s\], which must be finite and positive.
    pub fn new(ss: StateSpace, ts: f64) -> Result<Self> {
        validate::positive("sample time Ts [s]", ts)?;
        Ok(Self { ss, ts })
    }
    /// Sample time \[s\].
    pub fn ts(&self) -> f64 {
        self.ts
    }
    /// The underlying matrices.
    pub fn state_space(&self) -> &StateSpace {
        &self.ss
    }
}

impl Deref for DiscreteLti {
    type Target = StateSpace;
    fn deref(&self) -> &StateSpace {
        &self.ss
    }
}
