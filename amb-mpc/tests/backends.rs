//! The backends against each other and against independent checks.

mod common;

use amb_core::prelude::*;
use amb_mpc::qp::kkt_residual;
use amb_mpc::{MpcDesign, TargetCalculator};
use nalgebra::{dvector, DVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

#[test]
fn unconstrained_mpc_equals_the_lq_law() {
    let model = common::model(200e-6);
    let design = MpcDesign::new(&model, common::table3(5.0)).unwrap();
    let mut fast = design.active_set_backend().unwrap();
    let mut tc = design.target_calculator().clone();
    let k = design.problem().lq_gain().clone();
    let mut rng = StdRng::seed_from_u64(1);
    let mut t = Target::zeros(2, 1);
    let mut u = DVector::zeros(1);
    for _ in 0..1000 {
        let x = dvector![rng.random_range(-2e-4..2e-4), rng.random_range(-0.02..0.02)];
        let d = dvector![rng.random_range(-5.0..5.0)];
        let r = dvector![rng.random_range(-5e-5..5e-5)];
        let _ = tc.solve(&r, &d, &mut t);
        let st = fast.solve(&x, &d, &t, &mut u);
        let lq = t.u[0] - (&k * (&x - &t.x))[0];
        if lq.abs() < 4.0 {
            // with terminal cost P the unconstrained optimum is the LQ law
            assert_eq!(st.outcome, SolveOutcome::Unconstrained, "x {x} lq {lq}");
            assert!(
                (u[0] - lq).abs() <= 1e-12 * (1.0 + lq.abs()),
                "{} vs {lq}",
                u[0]
            );
        }
    }
}

#[test]
fn fast_matches_clarabel_and_satisfies_kkt_on_10000_random_states() {
    let model = common::model(200e-6);
    // bounds tightened to 1 A so that many states hit them
    let design = MpcDesign::new(&model, common::table3(1.0)).unwrap();
    let mut fast = design.active_set_backend().unwrap();
    let mut reference = design.clarabel_backend().unwrap();
    let mut tc: TargetCalculator = design.target_calculator().clone();
    let h = design.problem().hessian().clone();
    let mut rng = StdRng::seed_from_u64(0x00ac_7195);
    let (mut t, mut u_fast, mut u_ref) =
        (Target::zeros(2, 1), DVector::zeros(1), DVector::zeros(1));
    let (mut active, mut max_diff, mut max_kkt, mut max_iter) = (0usize, 0.0f64, 0.0f64, 0u32);
    let cases = 10_000;
    for _ in 0..cases {
        let x = dvector![rng.random_range(-3e-4..3e-4), rng.random_range(-0.05..0.05)];
        let d = dvector![rng.random_range(-8.0..8.0)];
        let r = dvector![rng.random_range(-1e-4..1e-4)];
        let _ = tc.solve(&r, &d, &mut t);
        let sf = fast.solve(&x, &d, &t, &mut u_fast);
        let sr = reference.solve(&x, &d, &t, &mut u_ref);
        assert!(sf.is_usable() && sr.is_usable(), "{sf:?} {sr:?}");
        assert_ne!(sf.outcome, SolveOutcome::IterationLimit);
        if sf.outcome == SolveOutcome::Optimal {
            active += 1;
        }
        max_iter = max_iter.max(sf.iterations);
        max_diff = max_diff.max((u_fast[0] - u_ref[0]).abs());
        // the QP of eq (15)-(16) formed here from the problem's matrices
        let pr = design.problem();
        let c = pr.model_a() * &t.x + pr.model_b() * &t.u + pr.model_bd() * &d - &t.x;
        let q = pr.f() * (&x - &t.x) + pr.f_c() * c;
        let (lb, ub) = pr.bounds(&t.u);
        let kkt = kkt_residual(&h, &q, &lb, &ub, fast.last_deviation_sequence(), 1e-12);
        assert!(kkt.is_finite());
        max_kkt = max_kkt.max(kkt);
    }
    eprintln!(
        "active {:.1} %, max |u_fast - u_clarabel| = {max_diff:e} A, max KKT residual {max_kkt:e}, max iterations {max_iter}",
        100.0 * active as f64 / cases as f64
    );
    assert!(
        active as f64 >= 0.3 * cases as f64,
        "only {active} cases with active bounds"
    );
    assert!(max_diff <= 1e-6, "max |u difference| = {max_diff:e}");
    assert!(max_kkt <= 1e-9, "max KKT residual = {max_kkt:e}");
}

#[test]
fn lq_backend_clips_and_says_so() {
    let model = common::model(200e-6);
    let design = MpcDesign::new(&model, common::table3(5.0)).unwrap();
    let mut lq = design.lq_backend();
    let mut u = DVector::zeros(1);
    let st = lq.solve(
        &dvector![1e-2, 0.0],
        &dvector![0.0],
        &Target::zeros(2, 1),
        &mut u,
    );
    assert_eq!(st.outcome, SolveOutcome::Saturated);
    assert_eq!(u[0], -5.0);
    let st = lq.solve(
        &dvector![f64::NAN, 0.0],
        &dvector![0.0],
        &Target::zeros(2, 1),
        &mut u,
    );
    assert_eq!(st.outcome, SolveOutcome::Failed);
}

#[test]
fn non_finite_state_fails_without_touching_u() {
    let model = common::model(200e-6);
    let design = MpcDesign::new(&model, common::table3(5.0)).unwrap();
    let mut fast = design.active_set_backend().unwrap();
    let mut u = DVector::from_element(1, 0.7);
    let st = fast.solve(
        &dvector![f64::NAN, 0.0],
        &dvector![0.0],
        &Target::zeros(2, 1),
        &mut u,
    );
    assert_eq!(st.outcome, SolveOutcome::Failed);
    assert_eq!(u[0], 0.7);
}
