//! Eq (18) and the Kalman gain of Table 2 on the paper's plant.
//!
//! Reference values (DESIGN.md, computed independently of this project):
//! at `Ts = 1 ms`, `P = [[98338729, 805161], [805161, 10031]]` (the paper's
//! Table 3 prints [[98255756, 804198], [804198, 10020]], within 0.1 %), and
//! the predictor gain `L = [0.793, 119.16, 28325.2]` (Table 2: [1; 119], 28325).

mod paper_model;

use amb_core::augment::AugmentedModel;
use amb_core::discretise::zoh;
use amb_core::riccati::{kalman_gains, solve_dare};
use amb_core::structure::eigenvalues;
use nalgebra::{dmatrix, DMatrix};
use paper_model::{eq7, max_rel_dev};

#[test]
fn terminal_cost_matches_table_3() {
    let d = zoh(&eq7(), 1e-3).unwrap();
    let q = dmatrix![5e6, 0.0; 0.0, 0.1];
    let r = dmatrix![1.0];
    let s = solve_dare(d.a(), d.b(), &q, &r).unwrap();
    let reference = dmatrix![98338729.0, 805161.0; 805161.0, 10031.0];
    assert!(max_rel_dev(&s.p, &reference) < 2e-3, "P = {}", s.p);
    let table3 = dmatrix![98255756.0, 804198.0; 804198.0, 10020.0];
    assert!(max_rel_dev(&s.p, &table3) < 2e-3, "P = {}", s.p);

    // Independent residual, written out here rather than taken from the solver.
    let (a, b, p) = (d.a(), d.b(), &s.p);
    let btpb = (b.transpose() * p * b)[(0, 0)] + 1.0;
    let ric = a.transpose() * p * a - a.transpose() * p * b * (b.transpose() * p * a) / btpb + &q;
    assert!((p - ric).norm() / p.norm() <= 1e-10);
    assert!(s.residual <= 1e-10);

    let cl = a - b * &s.k;
    for l in eigenvalues(&cl).unwrap() {
        assert!(l.norm() < 1.0, "closed-loop pole {l}");
    }
}

#[test]
fn kalman_predictor_gain_matches_table_2() {
    let aug = AugmentedModel::new(zoh(&eq7(), 1e-3).unwrap()).unwrap();
    let w = DMatrix::from_diagonal(&nalgebra::dvector![4e-10, 4e-10, 1.0]);
    let v = dmatrix![4e-10];
    let g = kalman_gains(aug.a(), aug.c(), &w, &v, &DMatrix::zeros(3, 1)).unwrap();
    let reference = dmatrix![0.793; 119.16; 28325.2];
    assert!(
        max_rel_dev(&g.l_predictor, &reference) < 5e-3,
        "L = {}",
        g.l_predictor
    );
    // L = A_aug M for uncorrelated noise
    let l_from_m = aug.a() * &g.m_filter;
    assert!((&l_from_m - &g.l_predictor).norm() < 1e-9 * g.l_predictor.norm());
    assert!(g.error_radius < 1.0);
}

#[test]
fn badly_scaled_filter_equation_is_refined_to_a_small_residual() {
    // Output-disturbance model with Table 2's W: the disturbance variance (1)
    // is 1e10 times the state variances, which costs the doubling iteration
    // accuracy; the Newton refinement must restore it.
    let plant = zoh(&paper_model::eq7_output_disturbance(), 200e-6).unwrap();
    let aug = AugmentedModel::new(plant).unwrap();
    let w = DMatrix::from_diagonal(&nalgebra::dvector![4e-10, 4e-10, 1.0]);
    let v = dmatrix![4e-10];
    let g = kalman_gains(aug.a(), aug.c(), &w, &v, &DMatrix::zeros(3, 1)).unwrap();
    // independent residual of the filter equation
    let (a, c, s) = (aug.a(), aug.c(), &g.s);
    let inn = (c * s * c.transpose())[(0, 0)] + 4e-10;
    let ric = a * s * a.transpose() - a * s * c.transpose() * (c * s * a.transpose()) / inn + &w;
    let res = (s - ric).norm() / s.norm();
    assert!(res <= 1e-10, "residual {res:e}");
    assert!(g.error_radius < 1.0);
}
