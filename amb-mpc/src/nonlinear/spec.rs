//! The nonlinear MPC's weights, horizon, bounds and fixed iteration counts.

use amb_core::{validate, CoreError, Dims};
use nalgebra::{DMatrix, DVector};

use crate::error::Result;
use crate::spec::OfMpcSpec;

/// The nonlinear OF-MPC problem of one period (the paper's eq (15)-(16)
/// with eq (2) in the prediction):
///
/// ```text
/// min  sum_{k=0}^{N-1} (x_k - x_T)' Q (x_k - x_T) + (u_k - u_T)' R (u_k - u_T)
///        + (x_N - x_T)' P (x_N - x_T)
/// s.t. x_{k+1} = F(x_k, u_k, d_hat),  x_0 = x_hat,  u_min <= u_k <= u_max
/// ```
///
/// with `P` from the Riccati equation (eq 18) of the model linearised at
/// the target, and `(x_T, u_T)` the nonlinear steady state at the
/// reference with the disturbance estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearMpcSpec {
    /// Horizon `N` (the paper: 12).
    pub horizon: usize,
    /// State weight `Q` (`nx x nx`, symmetric PSD; the paper's Table 2:
    /// `diag(1e6 1/m^2, 1 s^2/m^2)` scale).
    pub q: DMatrix<f64>,
    /// Input weight `R` (`nu x nu`, symmetric PD) \[1/A^2\].
    pub r: DMatrix<f64>,
    /// Lower input bounds (`nu`) \[A\].
    pub u_min: DVector<f64>,
    /// Upper input bounds (`nu`) \[A\].
    pub u_max: DVector<f64>,
    /// Active-set iteration cap of the period's QP.
    pub max_iterations: u32,
    /// Newton steps of the target calculation a period, from the last
    /// period's target (2 suffice on the rig: Newton converges
    /// quadratically from a target that moves little in a period).
    pub target_iterations: usize,
    /// Riccati recursion steps of the terminal cost a period at the
    /// target's linearisation, from the last period's `P` (2 on the rig):
    /// the cost converges to eq (18)'s while the target stays.
    pub riccati_iterations: usize,
}

impl NonlinearMpcSpec {
    /// The problem of the linear design's `spec` (its horizon, diagonal
    /// `Q` from `spec.q`, `R = r I`, `|u| <= u_max`) for a model of `dims`,
    /// with an active-set cap of 50 and 2 Newton and 2 Riccati steps a
    /// period. Errors when `spec.q` does not have `nx` entries or the spec has
    /// harmonic states (the nonlinear model has the constant disturbance only).
    pub fn from_spec(spec: &OfMpcSpec, dims: Dims) -> Result<Self> {
        if spec.harmonic.is_some() {
            return Err(CoreError::InvalidParameter {
                what: "harmonic disturbance states of the spec, for the nonlinear OF-MPC",
                value: spec.harmonic.as_ref().map_or(0, |h| h.harmonics.len()) as f64,
                rule: "the nonlinear OF-MPC models the constant input disturbance of eq (10) only: no harmonic section",
            }
            .into());
        }
        if spec.q.len() != dims.nx {
            return Err(CoreError::InvalidParameter {
                what: "number of state weights q for the nonlinear model",
                value: spec.q.len() as f64,
                rule: "must equal the nonlinear model's nx",
            }
            .into());
        }
        let out = Self {
            horizon: spec.horizon,
            q: DMatrix::from_diagonal(&DVector::from_column_slice(&spec.q)),
            r: DMatrix::identity(dims.nu, dims.nu) * spec.r,
            u_min: DVector::from_element(dims.nu, -spec.u_max),
            u_max: DVector::from_element(dims.nu, spec.u_max),
            max_iterations: 50,
            target_iterations: 2,
            riccati_iterations: 2,
        };
        out.validate(dims)?;
        Ok(out)
    }

    /// Checks every field against `dims`; the error names the field and
    /// the rule.
    pub fn validate(&self, dims: Dims) -> Result<()> {
        if self.horizon == 0 || self.horizon > 200 {
            return Err(CoreError::InvalidParameter {
                what: "nonlinear MPC horizon N",
                value: self.horizon as f64,
                rule: "must be in 1..=200",
            }
            .into());
        }
        validate::psd("nonlinear MPC state weight Q", &self.q, dims.nx)?;
        validate::psd("nonlinear MPC input weight R", &self.r, dims.nu)?;
        if self.r.clone().cholesky().is_none() {
            return Err(CoreError::InvalidParameter {
                what: "nonlinear MPC input weight R",
                value: validate::min_eigenvalue(&self.r),
                rule: "must be positive definite",
            }
            .into());
        }
        validate::length("nonlinear MPC u_min", &self.u_min, dims.nu)?;
        validate::length("nonlinear MPC u_max", &self.u_max, dims.nu)?;
        for (lo, hi) in self.u_min.iter().zip(self.u_max.iter()) {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(CoreError::InvalidParameter {
                    what: "nonlinear MPC input bounds u_min < u_max [A]",
                    value: *lo,
                    rule: "must be finite with u_min < u_max",
                }
                .into());
            }
        }
        if self.max_iterations == 0 {
            return Err(CoreError::InvalidParameter {
                what: "nonlinear MPC active-set iteration cap",
                value: 0.0,
                rule: "must be >= 1",
            }
            .into());
        }
        for (what, n) in [
            (
                "nonlinear MPC target Newton steps a period",
                self.target_iterations,
            ),
            (
                "nonlinear MPC Riccati steps a period",
                self.riccati_iterations,
            ),
        ] {
            if n == 0 || n > 100 {
                return Err(CoreError::InvalidParameter {
                    what,
                    value: n as f64,
                    rule: "must be in 1..=100",
                }
                .into());
            }
        }
        Ok(())
    }
}
