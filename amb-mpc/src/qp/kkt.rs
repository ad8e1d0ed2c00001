use nalgebra::{DMatrix, DVector};

/// KKT residual of `z` for `min 1/2 z'Hz + q'z, lb <= z <= ub`: the largest
/// of the bound violations and the stationarity violations of
/// `g = H z + q` (free: `|g_i|`; at a lower bound: `max(-g_i, 0)`; at an
/// upper bound: `max(g_i, 0)`). A component counts as at a bound within
/// `bound_tol`. Zero exactly at the optimum; an independent check of any
/// backend.
pub fn kkt_residual(
    h: &DMatrix<f64>,
    q: &DVector<f64>,
    lb: &DVector<f64>,
    ub: &DVector<f64>,
    z: &DVector<f64>,
    bound_tol: f64,
) -> f64 {
    let g = h * z + q;
    let mut worst = 0.0f64;
    for i in 0..z.len() {
        let primal = (lb[i] - z[i]).max(z[i] - ub[i]).max(0.0);
        let at_lb = (z[i] - lb[i]).abs() <= bound_tol;
        let at_ub = (z[i] - ub[i]).abs() <= bound_tol;
        let dual = match (at_lb, at_ub) {
            (true, true) => 0.0,
            (true, false) => (-g[i]).max(0.0),
            (false, true) => g[i].max(0.0),
            (false, false) => g[i].abs(),
        };
        worst = worst.max(primal).max(dual);
    }
    worst
}
