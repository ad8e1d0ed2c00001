//! Settings of the MPC problem (eq 15-16) and its target calculation (eq 17).

use amb_core::{validate, Dims};
use nalgebra::{DMatrix, DVector};

use crate::error::{MpcError, Result};
use crate::targets::HarmonicObjective;

/// Where the MPC's targets come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum TargetMode {
    /// Offset-free: targets from eq (17), shifted by the disturbance estimate.
    #[default]
    OffsetFree,
    /// The paper's plain MPC of Fig. 5b: `x_T = 0`, `u_T = 0`.
    Origin,
}

/// Settings of the constrained MPC of eq (15)-(16).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MpcSettings {
    /// Prediction and control horizon `N` (Table 3: 12).
    pub horizon: usize,
    /// State weight `Q` (`nx x nx`, symmetric PSD; Table 3: `diag(5e6, 0.1)`).
    pub q: DMatrix<f64>,
    /// Input weight `R` (`nu x nu`, symmetric PD; Table 3: 1).
    pub r: DMatrix<f64>,
    /// Terminal weight `P`; `None` solves eq (18) for it.
    pub p: Option<DMatrix<f64>>,
    /// Lower input bound `u_min` (`nu`, \[A\]; eq 16: -5 A).
    pub u_min: DVector<f64>,
    /// Upper input bound `u_max` (`nu`, \[A\]; eq 16: +5 A).
    pub u_max: DVector<f64>,
    /// Offset-free targets or the origin.
    pub target: TargetMode,
    /// Keep `d_hat` in the prediction model. `true` is the offset-free
    /// formulation (eq 16: `d_{j+1} = d_j`, `d_0 = d_hat`); the paper's plain
    /// MPC is `target = Origin` with `false` ("no knowledge about ...
    /// disturbance forces"); `Origin` with `true` is the alternative reading.
    pub disturbance_in_prediction: bool,
    /// Output weight `Q_s` of the least-squares target (`ny x ny`, used when
    /// there are more outputs than inputs or the bounds are active).
    pub target_output_weight: Option<DMatrix<f64>>,
    /// Input weight `R_s` of the minimum-norm target (`nu x nu`, used when
    /// there are more inputs than outputs).
    pub target_input_weight: Option<DMatrix<f64>>,
    /// Optional soft bounds on the predicted states `x_1 .. x_N` (e.g. the
    /// displacement within the backup-bearing clearance). Supported by the
    /// clarabel backend.
    pub state_bounds: Option<SoftStateBounds>,
    /// What the periodic targets of harmonic disturbance states keep at
    /// zero (centring by default; ignored by models without them).
    #[cfg_attr(feature = "serde", serde(default))]
    pub harmonic_objective: HarmonicObjective,
}

/// Soft state bounds `x_min - e <= x_j <= x_max + e`, `e >= 0`, with the
/// exact penalty `rho * sum(e) + rho_quadratic / 2 * |e|^2` in the cost: as
/// long as the hard-bounded problem is feasible and `rho` exceeds the
/// largest multiplier of the hard bounds, the soft problem has the same
/// solution; otherwise the violation is the smallest the penalty allows.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SoftStateBounds {
    /// Lower bounds (`nx`, SI units of the states; `-inf` for none).
    pub x_min: DVector<f64>,
    /// Upper bounds (`nx`; `+inf` for none).
    pub x_max: DVector<f64>,
    /// Linear (exact) penalty weight per unit violation.
    pub rho: f64,
    /// Quadratic penalty weight (small; keeps the problem strictly convex).
    pub rho_quadratic: f64,
}

impl MpcSettings {
    /// Settings with horizon `n`, weights `q`, `r`, symmetric bounds
    /// `|u_i| <= u_abs_max` \[A\], the Riccati terminal cost and offset-free targets.
    pub fn new(horizon: usize, q: DMatrix<f64>, r: DMatrix<f64>, u_abs_max: f64) -> Self {
        let nu = r.nrows();
        Self {
            horizon,
            q,
            r,
            p: None,
            u_min: DVector::from_element(nu, -u_abs_max),
            u_max: DVector::from_element(nu, u_abs_max),
            target: TargetMode::OffsetFree,
            disturbance_in_prediction: true,
            target_output_weight: None,
            target_input_weight: None,
            state_bounds: None,
            harmonic_objective: HarmonicObjective::Centring,
        }
    }

    /// The paper's plain MPC (Fig. 5b): targets at the origin, no
    /// disturbance in the prediction.
    pub fn plain(mut self) -> Self {
        self.target = TargetMode::Origin;
        self.disturbance_in_prediction = false;
        self
    }

    /// The largest condensed problem accepted: `N nu <= 1000` decision
    /// variables (a Hessian of 8 MB and seconds of design time; the paper's
    /// is 12).
    pub const MAX_DECISION_VARIABLES: usize = 1000;

    /// Checks every field against the model dimensions.
    pub fn validate(&self, dims: Dims) -> Result<()> {
        if self.horizon == 0 {
            return Err(MpcError::Horizon(0));
        }
        if self
            .horizon
            .checked_mul(dims.nu)
            .is_none_or(|m| m > Self::MAX_DECISION_VARIABLES)
        {
            return Err(MpcError::HorizonTooLong {
                horizon: self.horizon,
                nu: dims.nu,
                max: Self::MAX_DECISION_VARIABLES,
            });
        }
        validate::psd("Q", &self.q, dims.nx)?;
        validate::pd("R", &self.r, dims.nu)?;
        if let Some(p) = &self.p {
            validate::psd("P", p, dims.nx)?;
        }
        validate::length("u_min", &self.u_min, dims.nu)?;
        validate::length("u_max", &self.u_max, dims.nu)?;
        for i in 0..dims.nu {
            let (lo, hi) = (self.u_min[i], self.u_max[i]);
            if lo.is_nan() || hi.is_nan() || lo >= hi {
                return Err(MpcError::EmptyBounds {
                    index: i,
                    min: lo,
                    max: hi,
                });
            }
        }
        if let Some(qs) = &self.target_output_weight {
            validate::pd("target output weight Q_s", qs, dims.ny)?;
        }
        if let Some(rs) = &self.target_input_weight {
            validate::pd("target input weight R_s", rs, dims.nu)?;
        }
        if let Some(sb) = &self.state_bounds {
            validate::length("state bound x_min", &sb.x_min, dims.nx)?;
            validate::length("state bound x_max", &sb.x_max, dims.nx)?;
            for i in 0..dims.nx {
                let (lo, hi) = (sb.x_min[i], sb.x_max[i]);
                if lo.is_nan() || hi.is_nan() || lo >= hi {
                    return Err(MpcError::EmptyBounds {
                        index: i,
                        min: lo,
                        max: hi,
                    });
                }
            }
            validate::positive("soft state bound penalty rho", sb.rho)?;
            validate::positive("soft state bound penalty rho_quadratic", sb.rho_quadratic)?;
        }
        Ok(())
    }
}
