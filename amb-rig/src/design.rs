//! The design report: everything `amb-rig design` prints.

use amb_core::augment::AugmentedModel;
use amb_core::discretise::zoh;
use amb_core::riccati::{kalman_gains, solve_dare};
use amb_core::structure::eigenvalues;
use amb_core::Result;
use nalgebra::DMatrix;
use serde::Serialize;

use crate::reference::ReferenceDesign;

/// The design quantities of the reference configuration at one sample time.
/// Matrices are nested arrays, row-major, in SI units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignReport {
    /// Controller sample time \[s\].
    pub ts_s: f64,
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
    /// Kalman predictor gain `L = A_aug S C' (C S C' + V)^-1` for Table 2's
    /// covariances (Table 2 at `Ts = 1 ms`), as a column `[L_x; L_d]`.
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

fn sorted_abs(m: &DMatrix<f64>) -> Vec<f64> {
    let mut v: Vec<f64> = eigenvalues(m).iter().map(|l| l.norm()).collect();
    v.sort_by(|a, b| b.total_cmp(a));
    v
}

impl DesignReport {
    /// Computes the report for `design` (its `ts` is the sample time).
    pub fn compute(design: &ReferenceDesign) -> Result<Self> {
        let model = design.plant.linear_model()?;
        let disc = zoh(&model, design.ts)?;
        let lq = solve_dare(disc.a(), disc.b(), &design.q, &design.r)?;
        let aug = AugmentedModel::new(disc.clone())?;
        let n = aug.a().nrows();
        let kal = kalman_gains(
            aug.a(),
            aug.c(),
            &design.w,
            &design.v,
            &DMatrix::zeros(n, aug.c().nrows()),
        )?;
        let err_dyn = aug.a() - &kal.l_predictor * aug.c();
        Ok(Self {
            ts_s: design.ts,
            a: rows(disc.a()),
            b: rows(disc.b()),
            bd: rows(disc.bd()),
            p: rows(&lq.p),
            k: rows(&lq.k),
            closed_loop_pole_abs: sorted_abs(&lq.closed_loop(disc.a(), disc.b())),
            riccati_residual: lq.residual,
            rank_eq12: aug.rank_eq12(),
            l: rows(&kal.l_predictor),
            m_filter: rows(&kal.m_filter),
            estimator_pole_abs: sorted_abs(&err_dyn),
        })
    }
}

fn fmt_matrix(out: &mut String, name: &str, m: &[Vec<f64>]) {
    use std::fmt::Write;
    for (i, row) in m.iter().enumerate() {
        let label = if i == 0 { name } else { "" };
        let cells: Vec<String> = row.iter().map(|v| format!("{v:>16.8e}")).collect();
        let _ = writeln!(out, "  {label:<8}[{} ]", cells.join(""));
    }
}

/// Human-readable rendering of a report.
pub fn render_table(r: &DesignReport) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Reference 1-DOF AMB design at Ts = {} s ({:.0} Hz)",
        r.ts_s,
        1.0 / r.ts_s
    );
    let _ = writeln!(
        s,
        "\nDiscrete model (ZOH, eq 9), x = [q m, v m/s], u = i_c A, d = N:"
    );
    fmt_matrix(&mut s, "A", &r.a);
    fmt_matrix(&mut s, "B", &r.b);
    fmt_matrix(&mut s, "B_d", &r.bd);
    let _ = writeln!(s, "\nTerminal cost (eq 18), Q = diag(5e6, 0.1), R = 1:");
    fmt_matrix(&mut s, "P", &r.p);
    fmt_matrix(&mut s, "K", &r.k);
    let _ = writeln!(s, "  |eig(A - B K)| = {:?}", r.closed_loop_pole_abs);
    let _ = writeln!(s, "  relative residual = {:e}", r.riccati_residual);
    let _ = writeln!(
        s,
        "\nInput-disturbance model: rank eq (12) = {} (needs 3)",
        r.rank_eq12
    );
    let _ = writeln!(
        s,
        "\nKalman predictor (eq 13), W = diag(4e-10, 4e-10, 1), V = 4e-10:"
    );
    fmt_matrix(&mut s, "L", &r.l);
    fmt_matrix(&mut s, "M", &r.m_filter);
    let _ = writeln!(s, "  |eig(A_aug - L C_aug)| = {:?}", r.estimator_pole_abs);
    s
}
