use core::ops::Deref;

use nalgebra::DMatrix;

use super::StateSpace;
use crate::error::Result;
use crate::validate;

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

    /// The model driven through a first-order lag on every input: the
    /// actual inputs `i` (e.g. coil currents behind closed current loops)
    /// follow the commands `u` as `tau di/dt = u - i`, so
    ///
    /// ```text
    /// d/dt [x; i] = [A  B; 0  -I/tau] [x; i] + [0; I/tau] u + [B_d; 0] d
    /// y = [C  0] [x; i] + C_d d
    /// ```
    ///
    /// with `nu` more states, in the input's units, after `x`. The
    /// disturbances still enter where they did. `tau` \[s\] must be finite
    /// and positive.
    pub fn with_input_lag(&self, tau: f64) -> Result<Self> {
        validate::positive("input lag time constant tau [s]", tau)?;
        let ss = &self.0;
        let d = ss.dims();
        let n = d.nx + d.nu;
        let mut a = DMatrix::zeros(n, n);
        a.view_mut((0, 0), (d.nx, d.nx)).copy_from(ss.a());
        a.view_mut((0, d.nx), (d.nx, d.nu)).copy_from(ss.b());
        let mut b = DMatrix::zeros(n, d.nu);
        for k in 0..d.nu {
            a[(d.nx + k, d.nx + k)] = -1.0 / tau;
            b[(d.nx + k, k)] = 1.0 / tau;
        }
        let mut bd = DMatrix::zeros(n, d.nd);
        bd.view_mut((0, 0), (d.nx, d.nd)).copy_from(ss.bd());
        let mut c = DMatrix::zeros(d.ny, n);
        c.view_mut((0, 0), (d.ny, d.nx)).copy_from(ss.c());
        Ok(Self(StateSpace::new(a, b, bd, c, ss.cd().clone())?))
    }
}

impl Deref for ContinuousLti {
    type Target = StateSpace;
    fn deref(&self) -> &StateSpace {
        &self.0
    }
}
