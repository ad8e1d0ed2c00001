//! Nonlinear prediction models: the paper's eq (2) in place of eq (3)
//! (Section 6's outlook), for an extended Kalman filter and a nonlinear
//! MPC.
//!
//! A plant supplies its dynamics as a [`ContinuousModel`]
//! (`dx/dt = f(x, u, d)` with the Jacobians of `f`, and a linear output
//! `y = C x + C_d d`); [`Rk4`] discretises it over the control period with
//! the input and the disturbance held (zero-order hold, as the plant sees
//! them) and returns the exact Jacobians of that discrete map (the forward
//! sensitivities of the RK4 scheme), a [`DiscreteModel`]. The disturbance
//! `d` is the input disturbance of eq (10): an unknown force the estimator
//! models as constant.
//!
//! Run-time contract (every period): [`ContinuousModel::rhs`] and
//! [`DiscreteModel::step`] write into buffers the caller owns, allocate
//! nothing and do not panic on finite inputs of the right lengths. The
//! linearisation at an operating point ([`DiscreteModel::linearise`]) is
//! design-time code.

mod rhs_jacobian;
mod rk4;

pub use rhs_jacobian::RhsJacobian;
pub use rk4::Rk4;

use nalgebra::{DMatrix, DVector};

use crate::model::{DiscreteLti, StateSpace};
use crate::{CoreError, Dims, Result};

/// The Jacobians of a model at one point: `df/dx` (`nx x nx`), `df/du`
/// (`nx x nu`) and `df/dd` (`nx x nd`), in the units of `f` over those of
/// `x`, `u`, `d`.
#[derive(Debug, Clone, PartialEq)]
pub struct Jacobians {
    /// `df/dx`.
    pub a: DMatrix<f64>,
    /// `df/du`.
    pub b: DMatrix<f64>,
    /// `df/dd`.
    pub bd: DMatrix<f64>,
}

impl Jacobians {
    /// Zero Jacobians of the sizes of `dims`.
    pub fn zeros(dims: Dims) -> Self {
        Self {
            a: DMatrix::zeros(dims.nx, dims.nx),
            b: DMatrix::zeros(dims.nx, dims.nu),
            bd: DMatrix::zeros(dims.nx, dims.nd),
        }
    }

    /// The Jacobians stored side by side, `[df/dx | df/du | df/dd]`
    /// column-major (`nx x (nx + nu + nd)`, [`RhsJacobian`]'s layout).
    /// Allocates.
    fn from_columns(data: &[f64], dims: Dims) -> Self {
        let mut j = Self::zeros(dims);
        j.copy_from_columns(data);
        j
    }

    /// Overwrites the three blocks from `[df/dx | df/du | df/dd]`
    /// column-major (no allocation).
    pub(crate) fn copy_from_columns(&mut self, data: &[f64]) {
        let (na, nb) = (self.a.len(), self.b.len());
        self.a.as_mut_slice().copy_from_slice(&data[..na]);
        self.b.as_mut_slice().copy_from_slice(&data[na..na + nb]);
        self.bd.as_mut_slice().copy_from_slice(&data[na + nb..]);
    }
}

/// A continuous-time nonlinear model `dx/dt = f(x, u, d)`, `y = C x + C_d d`.
///
/// Implementing one is enough for a new plant to get the extended Kalman
/// filter and the nonlinear controller: write `f` and its Jacobians (check
/// them against finite differences in a test, e.g. with
/// [`jacobians`](Self::jacobians)), give the output matrices, and
/// discretise with [`Rk4`].
pub trait ContinuousModel {
    /// Dimensions of `x`, `u`, `d` and `y`.
    fn dims(&self) -> Dims;
    /// Writes `f(x, u, d)` into `dx` and, when `jac` is given, the non-zero
    /// entries of its Jacobians into it (they arrive zeroed; see
    /// [`RhsJacobian`]). `x`, `u`, `d`, `dx` have the lengths of
    /// [`dims`](Self::dims). Runs several times a period: must not
    /// allocate; mark it `#[inline]` so [`Rk4`] can specialise it for the
    /// model's size.
    fn rhs(
        &self,
        x: &[f64],
        u: &[f64],
        d: &[f64],
        dx: &mut [f64],
        jac: Option<&mut RhsJacobian<'_>>,
    );
    /// The output matrix `C` (`ny x nx`).
    fn c(&self) -> &DMatrix<f64>;
    /// The output matrix `C_d` (`ny x nd`; zero for an input disturbance).
    fn cd(&self) -> &DMatrix<f64>;

    /// `f(x, u, d)` and its Jacobians as matrices (design time and tests:
    /// allocates). `x`, `u`, `d` have the lengths of
    /// [`dims`](Self::dims).
    fn jacobians(&self, x: &[f64], u: &[f64], d: &[f64]) -> (DVector<f64>, Jacobians) {
        let dims = self.dims();
        let mut data = vec![0.0; dims.nx * (dims.nx + dims.nu + dims.nd)];
        let mut f = DVector::zeros(dims.nx);
        self.rhs(
            x,
            u,
            d,
            f.as_mut_slice(),
            Some(&mut RhsJacobian::new(&mut data, dims)),
        );
        (f, Jacobians::from_columns(&data, dims))
    }
}

/// A discrete-time nonlinear model `x(k+1) = F(x(k), u(k), d(k))`,
/// `y(k) = C x(k) + C_d d(k)`, at period [`ts`](Self::ts).
pub trait DiscreteModel {
    /// Dimensions of `x`, `u`, `d` and `y`.
    fn dims(&self) -> Dims;
    /// The period \[s\].
    fn ts(&self) -> f64;
    /// Writes `F(x, u, d)` into `x_next` and, when `jac` is given, the
    /// Jacobians of `F` into it. Must not allocate.
    fn step(
        &mut self,
        x: &DVector<f64>,
        u: &DVector<f64>,
        d: &DVector<f64>,
        x_next: &mut DVector<f64>,
        jac: Option<&mut Jacobians>,
    );
    /// The output matrix `C` (`ny x nx`).
    fn c(&self) -> &DMatrix<f64>;
    /// The output matrix `C_d` (`ny x nd`).
    fn cd(&self) -> &DMatrix<f64>;

    /// The linearisation at `(x, u, d)`: the discrete model of the
    /// deviations, `A = dF/dx`, `B = dF/du`, `B_d = dF/dd` with the output
    /// matrices (design time: allocates). Errors on wrong lengths or a
    /// non-finite Jacobian.
    fn linearise(
        &mut self,
        x: &DVector<f64>,
        u: &DVector<f64>,
        d: &DVector<f64>,
    ) -> Result<DiscreteLti> {
        let dims = self.dims();
        for (what, v, n) in [
            ("operating point x", x, dims.nx),
            ("operating point u", u, dims.nu),
            ("operating point d", d, dims.nd),
        ] {
            crate::validate::length(what, v, n)?;
            for &value in v.iter() {
                crate::validate::finite_value(what, value)?;
            }
        }
        let mut jac = Jacobians::zeros(dims);
        let mut next = DVector::zeros(dims.nx);
        self.step(x, u, d, &mut next, Some(&mut jac));
        if !(jac.a.iter().chain(jac.b.iter()).chain(jac.bd.iter())).all(|v| v.is_finite()) {
            return Err(CoreError::InvalidParameter {
                what: "Jacobian of the nonlinear model at the operating point",
                value: f64::NAN,
                rule: "must be finite",
            });
        }
        let ss = StateSpace::new(jac.a, jac.b, jac.bd, self.c().clone(), self.cd().clone())?;
        DiscreteLti::new(ss, self.ts())
    }
}
