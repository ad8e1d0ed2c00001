//! The unconstrained OF-MPC with its estimator as an equivalent linear
//! compensator, for frequency-domain analysis.
//!
//! While no bound is active, the whole controller of one period is linear:
//! the predictor estimator (eq 13) `s_{k+1} = A_a s_k + B_a u_k + L (y_k - C_a s_k)`
//! with `s_k = [x_hat(k|k-1); d_hat(k|k-1)]`, the targets `[x_T; u_T] = T_r r + T_d d_hat`
//! (eq 17) and the first move of the unconstrained MPC
//! `u_k = u_T - [H^-1 F]_0 (x_hat - x_T) - [H^-1 F_c]_0 c`. So
//!
//! ```text
//! s_{k+1} = (A_a + B_a K_s - L C_a) s_k + L y_k + B_a K_r r_k
//! u_k     = K_s s_k + K_r r_k
//! ```
//!
//! a strictly proper compensator from `y` to `u` (the one-period delay of
//! the predictor form is inside it).

use amb_core::augment::AugmentedModel;
use amb_core::{validate, CoreError, Dims};
use nalgebra::DMatrix;

use crate::error::Result;
use crate::problem::CondensedMpc;
use crate::targets::TargetCalculator;

/// The equivalent discrete compensator (`u = K(z) y + K_r(z) r`).
#[derive(Debug, Clone, PartialEq)]
pub struct EquivalentCompensator {
    /// State matrix `A_a + B_a K_s - L C_a`.
    pub a: DMatrix<f64>,
    /// Input matrix from the measurement `y`: `L`.
    pub b_y: DMatrix<f64>,
    /// Input matrix from the reference `r`: `B_a K_r`.
    pub b_r: DMatrix<f64>,
    /// Output matrix `K_s` (`u = K_s s + K_r r`).
    pub c: DMatrix<f64>,
    /// Feed-through from the reference `K_r`.
    pub d_r: DMatrix<f64>,
    /// Sample time \[s\].
    pub ts: f64,
}

impl EquivalentCompensator {
    /// Builds the compensator of a predictor-form estimator with gain
    /// `l_predictor` (`(nx+nd) x ny`) on `model`, the targets `targets` and
    /// the unconstrained solution of `problem`.
    pub fn new(
        model: &AugmentedModel,
        l_predictor: &DMatrix<f64>,
        targets: &TargetCalculator,
        problem: &CondensedMpc,
    ) -> Result<Self> {
        let Dims { nx, nu, ny, nd } = model.dims();
        let n = nx + nd;
        validate::matrix("predictor gain L", l_predictor, n, ny)?;
        if problem.dims() != model.dims() {
            return Err(CoreError::IncompatibleDims {
                what: "MPC problem",
                expected: model.dims(),
                got: problem.dims(),
            }
            .into());
        }
        let t_r = targets.reference_map();
        // eq (17) and the periodic targets of harmonic states
        let t_d = match targets.harmonic_map() {
            Some(t_h) => targets.disturbance_map() + t_h,
            None => targets.disturbance_map().clone(),
        };
        // selectors: x_hat = E_x s, d_hat = E_d s
        let mut e_x = DMatrix::zeros(nx, n);
        e_x.view_mut((0, 0), (nx, nx)).fill_with_identity();
        let mut e_d = DMatrix::zeros(nd, n);
        e_d.view_mut((0, nx), (nd, nd)).fill_with_identity();
        let (tx_r, tu_r) = (t_r.rows(0, nx).into_owned(), t_r.rows(nx, nu).into_owned());
        let (tx_d, tu_d) = (t_d.rows(0, nx).into_owned(), t_d.rows(nx, nu).into_owned());
        let k_f = problem.hinv_f.rows(0, nu).into_owned();
        let k_c = problem.hinv_f_c.rows(0, nu).into_owned();
        let (a, b, bd) = (&problem.a, &problem.b, &problem.bd);
        let eye = DMatrix::<f64>::identity(nx, nx);
        let bd_pred = if problem.settings.disturbance_in_prediction {
            bd.clone()
        } else {
            DMatrix::zeros(nx, nd)
        };
        // in terms of s: x_T = tx_d E_d s, u_T = tu_d E_d s (+ reference parts)
        let x_t_s = &tx_d * &e_d;
        let u_t_s = &tu_d * &e_d;
        let dx0_s = &e_x - &x_t_s;
        let c_s = (a - &eye) * &x_t_s + b * &u_t_s + &bd_pred * &e_d;
        let k_s = &u_t_s - &k_f * dx0_s - &k_c * c_s;
        // reference parts
        let dx0_r = -&tx_r;
        let c_r = (a - &eye) * &tx_r + b * &tu_r;
        let k_r = &tu_r - &k_f * dx0_r - &k_c * c_r;
        let (aa, ba, ca) = (model.a(), model.b(), model.c());
        Ok(Self {
            a: aa + ba * &k_s - l_predictor * ca,
            b_y: l_predictor.clone(),
            b_r: ba * &k_r,
            c: k_s,
            d_r: k_r,
            ts: model.ts(),
        })
    }
}
