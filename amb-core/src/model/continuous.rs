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

#[cfg(test)]
mod tests {
    use super::*;

    /// A first-order plant `x' = -2 x + 3 u + d`, `y = x` behind a lag of
    /// 0.1 s: the new state is the lagged input, the poles are the plant's
    /// and `-1 / tau`, the steady-state gain from `u` is unchanged and the
    /// disturbance still enters the plant state.
    #[test]
    fn input_lag_adds_one_state_per_input() {
        let ss = StateSpace::new(
            DMatrix::from_element(1, 1, -2.0),
            DMatrix::from_element(1, 1, 3.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::zeros(1, 1),
        )
        .unwrap();
        let lagged = ContinuousLti::new(ss).with_input_lag(0.1).unwrap();
        let d = lagged.dims();
        assert_eq!((d.nx, d.nu, d.ny, d.nd), (2, 1, 1, 1));
        let a = lagged.a();
        assert_eq!(
            a.as_slice(),
            DMatrix::from_row_slice(2, 2, &[-2.0, 3.0, 0.0, -10.0]).as_slice()
        );
        assert_eq!(lagged.b().as_slice(), &[0.0, 10.0]);
        assert_eq!(lagged.bd().as_slice(), &[1.0, 0.0]);
        assert_eq!(lagged.c().as_slice(), &[1.0, 0.0]);
        // DC gain -C A^-1 B: 3 / 2 with or without the lag
        let dc = -(lagged.c() * a.clone().try_inverse().unwrap() * lagged.b())[0];
        assert!((dc - 1.5).abs() < 1e-12);
        assert!(ContinuousLti::new(lagged.state_space().clone())
            .with_input_lag(0.0)
            .is_err());
    }
}
