//! The paper's Tables 2 and 3 (the Kalman gain and the terminal cost of
//! its design at the 1 ms its numbers correspond to, DESIGN.md), to stand
//! beside a recomputation.

use amb_mpc::OfMpcSpec;
use amb_plants::one_dof::OneDofParams;

/// The paper's Table 3 `P`.
pub const PAPER_P: [[f64; 2]; 2] = [[98255756.0, 804198.0], [804198.0, 10020.0]];
/// The paper's Table 2 `[L_x; L_d]`.
pub const PAPER_L: [f64; 3] = [1.0, 119.0, 28325.0];

/// Why the recomputed `L_x1` differs from the paper's, printed with every
/// comparison.
pub const L_X1_NOTE: &str = "L_x1: the paper prints 1; the same filter Riccati equation gives 0.793 while L_x2 and L_d agree to 0.14 % and 0.001 %, so the printed 1 reads as a rounding in the paper's table, not another design (the design uses the computed gain).";

/// Whether `params` and `spec` are the paper's design (Table 1's plant,
/// Tables 2-3's weights, noise covariances, horizon and estimator form;
/// any sample time and bound), so that its values can stand beside the
/// paper's.
pub fn is_paper_design(params: &OneDofParams, spec: &OfMpcSpec) -> bool {
    let p = OfMpcSpec::default();
    spec.horizon == p.horizon
        && spec.q == p.q
        && spec.r == p.r
        && spec.w == p.w
        && spec.v == p.v
        && spec.form == p.form
        && *params == OneDofParams::default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_the_papers_design_and_a_weight_change_is_not() {
        let spec = OfMpcSpec::default();
        assert!(is_paper_design(&OneDofParams::default(), &spec));
        let softer = OfMpcSpec {
            q: vec![1e6, 0.1],
            ..spec
        };
        assert!(!is_paper_design(&OneDofParams::default(), &softer));
    }
}
