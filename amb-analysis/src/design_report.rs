//! What a design is: its model, weights, terminal cost (eq 18), LQ gain,
//! Kalman gains (eq 13), the rank of eq (12) and the poles, as one typed
//! report (matrices as row-major nested arrays, SI units).

use amb_core::riccati::solve_dare;
use amb_core::structure::eigenvalues;
use amb_mpc::spec::form_str;
use amb_mpc::OfMpcDesign;
use nalgebra::DMatrix;

use crate::error::AnalysisError;

/// The quantities of one design, with the settings they came from. Matrices are nested arrays, row-major, in SI
/// units.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct DesignReport {
    /// Controller sample time \[s\].
    pub ts_s: f64,
    /// Horizon `N` (Table 3).
    pub horizon: usize,
    /// State weight `Q` (Table 3).
    pub q: Vec<Vec<f64>>,
    /// Input weight `R` (Table 3).
    pub r: Vec<Vec<f64>>,
    /// Input bound `|u| <= u_max` \[A\] (eq 16).
    pub u_max: f64,
    /// Process-noise covariance `W` of `[x; d]` (Table 2).
    pub w: Vec<Vec<f64>>,
    /// Measurement-noise covariance `V` \[m^2\] (Table 2).
    pub v: Vec<Vec<f64>>,
    /// Disturbance model of the augmentation (eq 10): `input` or `output`.
    pub disturbance_model: &'static str,
    /// Estimator form: `predictor` (eq 13) or `filter`.
    pub form: &'static str,
    /// Discrete state matrix `A` (eq 9).
    pub a: Vec<Vec<f64>>,
    /// Discrete input matrix `B` \[m/A, m/(s A)\].
    pub b: Vec<Vec<f64>>,
    /// Discrete disturbance matrix `B_d` \[m/N, m/(s N)\].
    pub bd: Vec<Vec<f64>>,
    /// Terminal cost `P` from eq (18) (Table 3 at `Ts = 1 ms`).
    pub p: Vec<Vec<f64>>,
    /// LQ gain `K = (R + B'PB)^-1 B'PA`, `u = -K x` \[A/m, A s/m\].
    pub k: Vec<Vec<f64>>,
    /// Magnitudes of the eigenvalues of `A - B K`.
    pub closed_loop_pole_abs: Vec<f64>,
    /// Relative residual of the Riccati solution.
    pub riccati_residual: f64,
    /// Rank of eq (12) for the input-disturbance model (must be nx + nd = 3).
    pub rank_eq12: usize,
    /// Kalman predictor gain `L = A_aug S C' (C S C' + V)^-1` for the
    /// covariances `W`, `V` (Table 2 at `Ts = 1 ms`), as a column `[L_x; L_d]`.
    pub l: Vec<Vec<f64>>,
    /// Kalman filter gain `M = S C' (C S C' + V)^-1`.
    pub m_filter: Vec<Vec<f64>>,
    /// Magnitudes of the eigenvalues of the predictor error dynamics `A_aug - L C_aug`.
    pub estimator_pole_abs: Vec<f64>,
}

/// Row-major nested arrays of a matrix.
pub fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn sorted_abs(m: &DMatrix<f64>) -> Result<Vec<f64>, AnalysisError> {
    let mut v: Vec<f64> = eigenvalues(m)?.iter().map(|l| l.norm()).collect();
    v.sort_by(|a, b| b.total_cmp(a));
    Ok(v)
}

impl DesignReport {
    /// The report of `d`, designed with the input bound `u_max` \[A\].
    pub fn of(d: &OfMpcDesign, u_max: f64) -> Result<Self, AnalysisError> {
        let ts = d.model.ts();
        let plant = d.model.plant();
        let problem = d.mpc.problem();
        let s = problem.settings();
        let ks = d.kalman.design().settings();
        let lq = solve_dare(plant.a(), plant.b(), &s.q, &s.r)?;
        let gains = d.kalman.design().gains();
        let err_dyn = d.model.a() - &gains.l_predictor * d.model.c();
        Ok(Self {
            ts_s: ts,
            horizon: problem.horizon(),
            q: rows(&s.q),
            r: rows(&s.r),
            u_max,
            w: rows(&ks.w),
            v: rows(&ks.v),
            disturbance_model: match d.model.kind() {
                amb_core::augment::DisturbanceModel::Input => "input",
                amb_core::augment::DisturbanceModel::Output => "output",
                amb_core::augment::DisturbanceModel::General => "general",
            },
            form: form_str(ks.form),
            a: rows(plant.a()),
            b: rows(plant.b()),
            bd: rows(plant.bd()),
            p: rows(problem.terminal_weight()),
            k: rows(problem.lq_gain()),
            closed_loop_pole_abs: sorted_abs(&lq.closed_loop(plant.a(), plant.b()))?,
            riccati_residual: lq.residual,
            rank_eq12: d.model.rank_eq12(),
            l: rows(&gains.l_predictor),
            m_filter: rows(&gains.m_filter),
            estimator_pole_abs: sorted_abs(&err_dyn)?,
        })
    }
}
