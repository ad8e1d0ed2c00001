//! The reference controller design of the paper (Tables 2 and 3, Section 4.1).

use amb_plants::one_dof::OneDofParams;
use nalgebra::DMatrix;

/// Controller design parameters of the paper's rig.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceDesign {
    /// Plant parameters (Table 1).
    pub plant: OneDofParams,
    /// Controller sample time `Ts` \[s\]; the paper runs the MPC at 5 kHz.
    pub ts: f64,
    /// Prediction and control horizon `N` (Table 3).
    pub horizon: usize,
    /// State weight `Q` on `[q [m], v [m/s]]` (Table 3).
    pub q: DMatrix<f64>,
    /// Input weight `R` on `i_c [A]` (Table 3).
    pub r: DMatrix<f64>,
    /// Input bound `|u| <= u_max` \[A\] (eq 16).
    pub u_max: f64,
    /// Process-noise covariance of the augmented state `[w_x; w_d]` (Table 2):
    /// `diag(4e-10, 4e-10, 1)` in `[m^2, (m/s)^2, N^2]`.
    pub w: DMatrix<f64>,
    /// Measurement-noise covariance `V` \[m^2\] (Table 2).
    pub v: DMatrix<f64>,
}

/// The paper's controller rate: 5 kHz (Section 4.1).
pub const PAPER_TS: f64 = 200e-6;

impl Default for ReferenceDesign {
    fn default() -> Self {
        Self {
            plant: OneDofParams::default(),
            ts: PAPER_TS,
            horizon: 12,
            q: DMatrix::from_diagonal(&nalgebra::dvector![5e6, 0.1]),
            r: DMatrix::from_element(1, 1, 1.0),
            u_max: 5.0,
            w: DMatrix::from_diagonal(&nalgebra::dvector![4e-10, 4e-10, 1.0]),
            v: DMatrix::from_element(1, 1, 4e-10),
        }
    }
}
