//! [`MpcSettings`] by named fields: what each number is stays on the
//! page (`input_bound(5.0)`, not a bare `5.0` in fourth place).
//!
//! ```
//! use amb_mpc::MpcSettings;
//! use nalgebra::{dmatrix, DMatrix, dvector};
//!
//! // Tables 2-3: N = 12, Q = diag(5e6, 0.1), R = 1, |u| <= 5 A
//! let s = MpcSettings::builder()
//!     .horizon(12)
//!     .state_weight(DMatrix::from_diagonal(&dvector![5e6, 0.1]))
//!     .input_weight(dmatrix![1.0])
//!     .input_bound(5.0)
//!     .build()?;
//! assert_eq!(s.u_max[0], 5.0);
//! # Ok::<(), amb_mpc::MpcError>(())
//! ```

use nalgebra::{DMatrix, DVector};

use crate::error::{MpcError, Result};
use crate::settings::{MpcSettings, SoftStateBounds, TargetMode};
use crate::targets::HarmonicObjective;

/// Builds [`MpcSettings`]; `horizon`, `state_weight`, `input_weight` and
/// the input bounds are required, everything else has the defaults of
/// [`MpcSettings::new`] (the Riccati terminal cost of eq 18, offset-free
/// targets, the disturbance in the prediction).
#[derive(Debug, Clone, Default)]
#[must_use = "a builder does nothing until build()"]
pub struct MpcSettingsBuilder {
    horizon: Option<usize>,
    q: Option<DMatrix<f64>>,
    r: Option<DMatrix<f64>>,
    p: Option<DMatrix<f64>>,
    bounds: Option<Bounds>,
    plain: bool,
    target_weights: (Option<DMatrix<f64>>, Option<DMatrix<f64>>),
    state_bounds: Option<SoftStateBounds>,
    harmonic_objective: HarmonicObjective,
}

#[derive(Debug, Clone)]
enum Bounds {
    Symmetric(f64),
    Explicit(DVector<f64>, DVector<f64>),
}

impl MpcSettings {
    /// A builder with named fields (see [`MpcSettingsBuilder`]).
    pub fn builder() -> MpcSettingsBuilder {
        MpcSettingsBuilder::default()
    }
}

impl MpcSettingsBuilder {
    /// Prediction horizon `N` (eq 15; the paper: 12).
    pub fn horizon(mut self, n: usize) -> Self {
        self.horizon = Some(n);
        self
    }

    /// State weight `Q` (`nx x nx`, symmetric, >= 0; eq 15).
    pub fn state_weight(mut self, q: DMatrix<f64>) -> Self {
        self.q = Some(q);
        self
    }

    /// Input weight `R` (`nu x nu`, symmetric, > 0; eq 15).
    pub fn input_weight(mut self, r: DMatrix<f64>) -> Self {
        self.r = Some(r);
        self
    }

    /// Terminal weight `P` instead of the Riccati solution of eq (18).
    pub fn terminal_weight(mut self, p: DMatrix<f64>) -> Self {
        self.p = Some(p);
        self
    }

    /// Symmetric input bounds `|u_i| <= u_abs_max` (units of `u`, \[A\] for
    /// the rig; one value for every input).
    pub fn input_bound(mut self, u_abs_max: f64) -> Self {
        self.bounds = Some(Bounds::Symmetric(u_abs_max));
        self
    }

    /// Input bounds `u_min <= u <= u_max` per input.
    pub fn input_bounds(mut self, u_min: DVector<f64>, u_max: DVector<f64>) -> Self {
        self.bounds = Some(Bounds::Explicit(u_min, u_max));
        self
    }

    /// The paper's plain MPC (Fig. 5b): targets at the origin, no
    /// disturbance in the prediction.
    pub fn plain(mut self) -> Self {
        self.plain = true;
        self
    }

    /// Weights `Q_s` (`ny x ny`) and `R_s` (`nu x nu`) of the
    /// least-squares and minimum-norm targets.
    pub fn target_weights(mut self, q_s: DMatrix<f64>, r_s: DMatrix<f64>) -> Self {
        self.target_weights = (Some(q_s), Some(r_s));
        self
    }

    /// Soft state bounds (the clarabel backend).
    pub fn soft_state_bounds(mut self, bounds: SoftStateBounds) -> Self {
        self.state_bounds = Some(bounds);
        self
    }

    /// What the periodic targets of harmonic disturbance states keep at
    /// zero (default: centring).
    pub fn harmonic_objective(mut self, objective: HarmonicObjective) -> Self {
        self.harmonic_objective = objective;
        self
    }

    /// The settings; [`MpcError::Incomplete`] names a required field that
    /// was not given. The numbers are checked against a model by
    /// [`MpcSettings::validate`] when a design uses them.
    pub fn build(self) -> Result<MpcSettings> {
        let horizon = self.horizon.ok_or(MpcError::Incomplete("horizon"))?;
        let q = self.q.ok_or(MpcError::Incomplete("state_weight"))?;
        let r = self.r.ok_or(MpcError::Incomplete("input_weight"))?;
        let bounds = self
            .bounds
            .ok_or(MpcError::Incomplete("input_bound or input_bounds"))?;
        let mut s = match bounds {
            Bounds::Symmetric(b) => MpcSettings::new(horizon, q, r, b),
            Bounds::Explicit(lo, hi) => {
                let mut s = MpcSettings::new(horizon, q, r, 0.0);
                s.u_min = lo;
                s.u_max = hi;
                s
            }
        };
        s.p = self.p;
        if self.plain {
            s = s.plain();
        } else {
            s.target = TargetMode::OffsetFree;
        }
        (s.target_output_weight, s.target_input_weight) = self.target_weights;
        s.state_bounds = self.state_bounds;
        s.harmonic_objective = self.harmonic_objective;
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{dmatrix, dvector};

    #[test]
    fn the_builder_gives_what_new_gives_and_names_what_is_missing() {
        let q = DMatrix::from_diagonal(&dvector![5e6, 0.1]);
        let built = MpcSettings::builder()
            .horizon(12)
            .state_weight(q.clone())
            .input_weight(dmatrix![1.0])
            .input_bound(5.0)
            .build()
            .unwrap();
        assert_eq!(built, MpcSettings::new(12, q.clone(), dmatrix![1.0], 5.0));
        let plain = MpcSettings::builder()
            .horizon(12)
            .state_weight(q.clone())
            .input_weight(dmatrix![1.0])
            .input_bounds(dvector![-1.0], dvector![2.0])
            .plain()
            .build()
            .unwrap();
        assert_eq!(plain.target, TargetMode::Origin);
        assert!(!plain.disturbance_in_prediction);
        assert_eq!((plain.u_min[0], plain.u_max[0]), (-1.0, 2.0));
        let missing = MpcSettings::builder().horizon(12).state_weight(q).build();
        assert!(matches!(missing, Err(MpcError::Incomplete("input_weight"))));
    }
}
