//! The design report of `amb-rig design`: the library's [`DesignReport`] of
//! the design the simulations run (the one pipeline,
//! [`controller::design`]), and its text.

use crate::config::RigConfig;
use crate::controller;
use crate::error::RigError;

pub use amb_analysis::design_report::{rows, DesignReport};

/// The linear design of `cfg` at the sample time `ts` \[s\] (the config's
/// `controller.ts` for `amb-rig design` without `--ts`) as its report:
/// that of `[controller] kind` (for the nonlinear controller, its
/// fallback's OF-MPC).
pub fn compute(cfg: &RigConfig, ts: f64) -> Result<DesignReport, RigError> {
    let mut cfg = cfg.clone();
    cfg.controller.ts = ts;
    let d = controller::design(&cfg, cfg.controller.kind)?;
    Ok(DesignReport::of(&d, cfg.controller.u_max)?)
}

fn fmt_matrix(out: &mut String, name: &str, m: &[Vec<f64>]) {
    use std::fmt::Write;
    for (i, row) in m.iter().enumerate() {
        let label = if i == 0 { name } else { "" };
        let cells: Vec<String> = row.iter().map(|v| format!("{v:>16.8e}")).collect();
        let _ = writeln!(out, "  {label:<8}[{} ]", cells.join(""));
    }
}

/// Human-readable rendering of a report (the text of `amb-rig design`).
pub fn render_table(r: &DesignReport) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "1-DOF AMB design at Ts = {} s ({:.0} Hz)",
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
    let diag = |m: &[Vec<f64>]| -> String {
        let d: Vec<String> = (0..m.len()).map(|i| format!("{:e}", m[i][i])).collect();
        d.join(", ")
    };
    let _ = writeln!(
        s,
        "\nTerminal cost (eq 18), N = {}, Q = diag({}), R = diag({}), |u| <= {} A:",
        r.horizon,
        diag(&r.q),
        diag(&r.r),
        r.u_max
    );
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
        "\nKalman {} (eq 13), {} disturbance, W = diag({}), V = diag({}):",
        r.form,
        r.disturbance_model,
        diag(&r.w),
        diag(&r.v)
    );
    fmt_matrix(&mut s, "L", &r.l);
    fmt_matrix(&mut s, "M", &r.m_filter);
    let _ = writeln!(s, "  |eig(A_aug - L C_aug)| = {:?}", r.estimator_pole_abs);
    s
}
