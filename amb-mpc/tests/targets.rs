//! Eq (17) target calculation.

mod common;

use amb_core::prelude::*;
use amb_mpc::{targets::TargetKind, MpcSettings, TargetCalculator, TargetMode};
use nalgebra::{dmatrix, dvector, DMatrix, DVector};

#[test]
fn one_dof_targets_match_the_closed_form() {
    let model = common::model(200e-6);
    let mut tc = TargetCalculator::new(&model, &common::table3(5.0)).unwrap();
    assert_eq!(tc.kind(), TargetKind::Square);
    let mut t = Target::zeros(2, 1);
    for (r, d) in [(0.0, 0.0), (0.0, 3.5), (50e-6, -2.0), (-100e-6, 10.0)] {
        let st = tc.solve(&dvector![r], &dvector![d], &mut t);
        assert_eq!(st, TargetStatus::Exact);
        // x_T = [r, 0], u_T = -(k_q r + d) / k_i
        let u = -(common::KQ * r + d) / common::KI;
        assert!((t.x[0] - r).abs() <= 1e-15 + 1e-9 * r.abs());
        assert!(t.x[1].abs() < 1e-12);
        assert!(
            (t.u[0] - u).abs() <= 1e-9 * u.abs().max(1e-3),
            "u_T {} vs {u}",
            t.u[0]
        );
    }
}

#[test]
fn infeasible_target_is_saturated_and_reported() {
    let model = common::model(200e-6);
    let mut tc = TargetCalculator::new(&model, &common::table3(5.0)).unwrap();
    let mut t = Target::zeros(2, 1);
    // d = 100 N needs u_T = -7.3 A, beyond 5 A
    let st = tc.solve(&dvector![0.0], &dvector![100.0], &mut t);
    assert_eq!(st, TargetStatus::Saturated);
    assert!((t.u[0] + 5.0).abs() < 1e-12, "{}", t.u[0]);
    // the state target is the steady state under u_T = -5 A: k_q q + k_i u + d = 0
    let q = -(common::KI * t.u[0] + 100.0) / common::KQ;
    assert!((t.x[0] - q).abs() < 1e-12, "{} vs {q}", t.x[0]);
    // a non-finite request keeps the previous target
    let prev = t.clone();
    assert_eq!(
        tc.solve(&dvector![f64::NAN], &dvector![0.0], &mut t),
        TargetStatus::Rejected
    );
    assert_eq!(t, prev);
}

#[test]
fn plain_mpc_targets_are_the_origin() {
    let model = common::model(200e-6);
    let mut tc = TargetCalculator::new(&model, &common::table3(5.0).plain()).unwrap();
    let mut t = Target::zeros(2, 1);
    let _ = tc.solve(&dvector![1e-4], &dvector![3.0], &mut t);
    assert_eq!(t, Target::zeros(2, 1));
    assert_eq!(tc.kind(), TargetKind::Origin);
}

/// A stable 2-state plant with two inputs and one output (nu > ny), or one
/// input and two outputs (ny > nu).
fn non_square(nu: usize, ny: usize) -> AugmentedModel {
    let a = dmatrix![0.9, 0.1; 0.0, 0.8];
    let b = if nu == 2 {
        dmatrix![1.0, 0.0; 0.0, 1.0]
    } else {
        dmatrix![1.0; 0.5]
    };
    let c = if ny == 2 {
        dmatrix![1.0, 0.0; 0.0, 1.0]
    } else {
        dmatrix![1.0, 1.0]
    };
    let ss = StateSpace::new(a, b, dmatrix![0.0; 1.0], c, DMatrix::zeros(ny, 1)).unwrap();
    AugmentedModel::new(DiscreteLti::new(ss, 1e-3).unwrap()).unwrap()
}

fn settings(nu: usize) -> MpcSettings {
    MpcSettings::new(5, DMatrix::identity(2, 2), DMatrix::identity(nu, nu), 100.0)
}

#[test]
fn minimum_norm_target_tracks_exactly_with_the_smallest_input() {
    let model = non_square(2, 1);
    let mut tc = TargetCalculator::new(&model, &settings(2)).unwrap();
    assert_eq!(tc.kind(), TargetKind::MinimumNorm);
    let mut t = Target::zeros(2, 2);
    let (r, d) = (dvector![1.0], dvector![0.3]);
    assert_eq!(tc.solve(&r, &d, &mut t), TargetStatus::Exact);
    let p = model.plant();
    // steady state and exact tracking
    let ss = (p.a() - DMatrix::identity(2, 2)) * &t.x + p.b() * &t.u + p.bd() * &d;
    assert!(ss.norm() < 1e-12);
    assert!(((p.c() * &t.x)[0] - 1.0).abs() < 1e-12);
    // minimum norm: u_T orthogonal to the null space of the steady-state gain
    let g = p.c() * (DMatrix::identity(2, 2) - p.a()).try_inverse().unwrap() * p.b();
    let null = dvector![g[(0, 1)], -g[(0, 0)]];
    assert!(t.u.dot(&null).abs() < 1e-10 * t.u.norm());
}

#[test]
fn least_squares_target_when_outputs_outnumber_inputs() {
    let model = non_square(1, 2);
    let mut tc = TargetCalculator::new(&model, &settings(1)).unwrap();
    assert_eq!(tc.kind(), TargetKind::LeastSquares);
    let mut t = Target::zeros(2, 1);
    let (r, d) = (dvector![1.0, -1.0], dvector![0.0]);
    assert_eq!(tc.solve(&r, &d, &mut t), TargetStatus::LeastSquares);
    // independent: brute-force scan of the 1-D steady-state family
    let p = model.plant();
    let s = (DMatrix::identity(2, 2) - p.a()).try_inverse().unwrap() * p.b();
    let cost = |u: f64| (p.c() * &s * u - &r).norm_squared();
    let best = (-20000..20000)
        .map(|i| i as f64 * 1e-4)
        .min_by(|a, b| cost(*a).total_cmp(&cost(*b)))
        .unwrap();
    assert!((t.u[0] - best).abs() < 1e-4, "{} vs {best}", t.u[0]);
}

#[test]
fn bad_target_settings_are_errors() {
    let model = common::model(200e-6);
    let mut s = common::table3(5.0);
    s.u_min = DVector::from_element(1, 1.0);
    s.u_max = DVector::from_element(1, -1.0);
    assert!(matches!(
        TargetCalculator::new(&model, &s),
        Err(amb_mpc::MpcError::EmptyBounds { index: 0, .. })
    ));
    let mut s = common::table3(5.0);
    s.horizon = 0;
    assert!(matches!(
        TargetCalculator::new(&model, &s),
        Err(amb_mpc::MpcError::Horizon(0))
    ));
    let _ = TargetMode::OffsetFree;
}
