//! Exact zero-order-hold discretisation (eq 7 -> eq 9).
//!
//! With the input held constant over each sample interval, the exact discrete
//! model follows from one matrix exponential of the block matrix
//!
//! ```text
//!        | A  B  B_d |                 | A_d  B_d,u  B_d,d |
//! exp( ( | 0  0   0  | ) * Ts )   =    |  0     I      0   |
//!        | 0  0   0  |                 |  0     0      I   |
//! ```
//!
//! (Van Loan's construction). `C` and `C_d` are unchanged. The disturbance
//! `d` is treated as held over the interval too, which is exact for the
//! constant disturbances of the offset-free design.

use nalgebra::DMatrix;

use crate::error::Result;
use crate::model::{ContinuousLti, DiscreteLti, StateSpace};
use crate::validate;

/// Discretises `model` with a zero-order hold at sample time `ts` \[s\].
///
/// Returns [`CoreError::InvalidParameter`](crate::CoreError::InvalidParameter)
/// if `ts` is not finite and positive.
///
/// ```
/// use amb_core::{discretise::zoh, model::{ContinuousLti, StateSpace}};
/// use nalgebra::dmatrix;
/// // a double integrator
/// let ss = StateSpace::without_disturbance(
///     dmatrix![0.0, 1.0; 0.0, 0.0], dmatrix![0.0; 1.0], dmatrix![1.0, 0.0]).unwrap();
/// let d = zoh(&ContinuousLti::new(ss), 0.1).unwrap();
/// assert!((d.b()[(0, 0)] - 0.005).abs() < 1e-15);
/// ```
pub fn zoh(model: &ContinuousLti, ts: f64) -> Result<DiscreteLti> {
    validate::positive("sample time Ts [s]", ts)?;
    let dims = model.dims();
    let (nx, nu, nd) = (dims.nx, dims.nu, dims.nd);
    let n = nx + nu + nd;
    let mut m = DMatrix::<f64>::zeros(n, n);
    m.view_mut((0, 0), (nx, nx)).copy_from(model.a());
    m.view_mut((0, nx), (nx, nu)).copy_from(model.b());
    m.view_mut((0, nx + nu), (nx, nd)).copy_from(model.bd());
    let e = (m * ts).exp();
    let a = e.view((0, 0), (nx, nx)).into_owned();
    let b = e.view((0, nx), (nx, nu)).into_owned();
    let bd = e.view((0, nx + nu), (nx, nd)).into_owned();
    let ss = StateSpace::new(a, b, bd, model.c().clone(), model.cd().clone())?;
    DiscreteLti::new(ss, ts)
}
