//! The compositions behind `Control`: a per-axis bank acts exactly like its
//! axes run one by one; a scheduled controller switches to the nearest
//! grid design with the estimate handed over; neither allocates in a period.

mod common;

use amb_core::alloc_count::{allocations, CountingAllocator};
use amb_core::prelude::*;
use amb_estimators::{KalmanSettings, SteadyStateKalman};
use amb_mpc::compose::nearest_index;
use amb_mpc::{ActiveSetOfMpc, Formulation, MpcDesign, OfMpcSpec, PerAxis, Scheduled};
use nalgebra::{dmatrix, dvector, DMatrix, DVector};

#[global_allocator]
static ALLOC: CountingAllocator = CountingAllocator;

/// The paper's controller (Tables 2-3) on eq (7) with `k_q` [N/m].
fn controller(kq: f64) -> ActiveSetOfMpc {
    let model = AugmentedModel::new(common::plant_with(common::KI, kq, 200e-6)).unwrap();
    let w = DMatrix::from_diagonal(&dvector![4e-10, 4e-10, 1.0]);
    let kalman = SteadyStateKalman::new(&model, KalmanSettings::new(w, dmatrix![4e-10])).unwrap();
    let design = MpcDesign::new(&model, common::table3(5.0)).unwrap();
    design
        .controller(kalman, design.active_set_backend().unwrap())
        .unwrap()
}

#[test]
fn a_bank_equals_its_axes_run_alone() {
    let kqs = [11.4e3, 9e3, 13e3];
    let mut bank = PerAxis::new(kqs.iter().map(|&k| controller(k)).collect()).unwrap();
    let mut alone: Vec<_> = kqs.iter().map(|&k| controller(k)).collect();
    assert_eq!(
        bank.dims(),
        Dims {
            nx: 6,
            nu: 3,
            ny: 3,
            nd: 3
        }
    );
    let (mut u, mut u1) = (DVector::zeros(3), DVector::zeros(1));
    for k in 0..200 {
        let t = k as f64;
        let y = dvector![1e-5 * (0.1 * t).sin(), -2e-5, 3e-5 * (0.05 * t).cos()];
        let r = dvector![0.0, 1e-6, -1e-6];
        let _ = bank.step(&r, &y, &mut u);
        for (a, c) in alone.iter_mut().enumerate() {
            let _ = c.step(&dvector![r[a]], &dvector![y[a]], &mut u1);
            assert_eq!(u[a], u1[0], "input of axis {a} at period {k}");
            // states quantity-major: q of every axis, then v
            assert_eq!(bank.x_hat()[a], c.estimator().x_hat()[0]);
            assert_eq!(bank.x_hat()[3 + a], c.estimator().x_hat()[1]);
            assert_eq!(bank.d_hat()[a], c.estimator().d_hat()[0]);
        }
    }
}

#[test]
fn a_bank_reports_the_worst_axis_and_keeps_going() {
    let mut bank = PerAxis::new(vec![controller(11.4e3), controller(11.4e3)]).unwrap();
    let (r, mut u) = (DVector::zeros(2), DVector::zeros(2));
    let st = bank.step(&r, &dvector![f64::NAN, 1e-6], &mut u);
    assert!(st.measurement_rejected());
    assert!(u.iter().all(|v| v.is_finite()));
    let st = bank.step(&r, &dvector![0.0, 1e-6], &mut u);
    assert!(!st.measurement_rejected());
    let y = dvector![3e-5, -1e-3];
    let before = allocations();
    for _ in 0..100 {
        let _ = bank.step(&r, &y, &mut u);
    }
    assert_eq!(allocations() - before, 0);
    // far from the centre both axes saturate at the bound
    assert!(u.iter().all(|v| v.abs() <= 5.0));
}

#[test]
fn banks_and_schedules_refuse_bad_shapes() {
    assert!(PerAxis::<ActiveSetOfMpc>::new(vec![]).is_err());
    assert!(Scheduled::new(vec![0.0, 1.0], vec![controller(11.4e3)]).is_err());
    assert!(Scheduled::new(vec![1.0, 1.0], vec![controller(1e4), controller(1e4)]).is_err());
    assert!(Scheduled::new(vec![f64::NAN], vec![controller(1e4)]).is_err());
    // a design of the other estimator form cannot take over the state
    let model = AugmentedModel::new(common::plant_with(common::KI, 1e4, 200e-6)).unwrap();
    let w = DMatrix::from_diagonal(&dvector![4e-10, 4e-10, 1.0]);
    let filter = SteadyStateKalman::new(
        &model,
        KalmanSettings::new(w, dmatrix![4e-10]).with_form(amb_estimators::EstimatorForm::Filter),
    )
    .unwrap();
    let design = MpcDesign::new(&model, common::table3(5.0)).unwrap();
    let other_form = design
        .controller(filter, design.active_set_backend().unwrap())
        .unwrap();
    assert!(Scheduled::new(vec![0.0, 1.0], vec![controller(1e4), other_form]).is_err());
}

#[test]
fn nearest_index_keeps_the_active_design_on_a_tie() {
    let grid = [0.0, 10.0, 20.0];
    assert_eq!(nearest_index(&grid, 4.0, 2), 0);
    assert_eq!(nearest_index(&grid, 16.0, 0), 2);
    // exactly between 0 and 10: the active one stays; from elsewhere, the lower
    assert_eq!(nearest_index(&grid, 5.0, 1), 1);
    assert_eq!(nearest_index(&grid, 5.0, 0), 0);
    assert_eq!(nearest_index(&grid, 5.0, 2), 0);
    assert_eq!(nearest_index(&grid, f64::NAN, 1), 1);
    assert_eq!(nearest_index(&grid, 1e9, 0), 2);
}

#[test]
fn a_schedule_hands_the_estimate_over_without_allocating() {
    let grid = vec![0.0, 1.0, 2.0];
    let kqs = [9e3, 11.4e3, 13e3];
    let mut s = Scheduled::new(grid, kqs.iter().map(|&k| controller(k)).collect()).unwrap();
    let (r, mut u) = (DVector::zeros(1), DVector::zeros(1));
    let y = dvector![2e-5];
    for _ in 0..50 {
        let _ = s.step(&r, &y, &mut u);
    }
    let (x0, d0, u0) = (s.x_hat().clone_owned(), s.d_hat()[0], s.last_input()[0]);
    let before = allocations();
    s.schedule(1.9);
    assert_eq!(allocations() - before, 0);
    assert_eq!(s.schedule_index(), 2);
    assert_eq!(s.switches(), 1);
    assert_eq!(s.x_hat(), &x0);
    assert_eq!(s.d_hat()[0], d0);
    assert_eq!(s.last_input()[0], u0);
    let before = allocations();
    for k in 0..300 {
        s.schedule(k as f64 / 100.0);
        let _ = s.step(&r, &y, &mut u);
    }
    assert_eq!(allocations() - before, 0);
    assert_eq!(s.schedule_index(), 2);
}

#[test]
fn the_pipeline_builds_the_papers_controller() {
    // OfMpcSpec's defaults are Tables 2-3 and Section 4.1; its design equals
    // the one composed by hand
    let model = ContinuousLti::new(
        StateSpace::new(
            dmatrix![0.0, 1.0; common::KQ / common::M, 0.0],
            dmatrix![0.0; common::KI / common::M],
            dmatrix![0.0; 1.0 / common::M],
            dmatrix![1.0, 0.0],
            dmatrix![0.0],
        )
        .unwrap(),
    );
    let d = OfMpcSpec::default()
        .design(&model, f64::INFINITY, Formulation::OffsetFree)
        .unwrap();
    let mut from_spec = d.controller().unwrap();
    let mut by_hand = controller(common::KQ);
    let (r, mut u1, mut u2) = (DVector::zeros(1), DVector::zeros(1), DVector::zeros(1));
    for k in 0..100 {
        let y = dvector![1e-5 * (k as f64 * 0.2).sin()];
        let _ = from_spec.step(&r, &y, &mut u1);
        let _ = by_hand.step(&r, &y, &mut u2);
        assert_eq!(u1, u2, "period {k}");
    }
    // a spec whose weights do not fit the model is a typed error
    let bad = OfMpcSpec {
        q: vec![1.0; 3],
        ..OfMpcSpec::default()
    };
    assert!(matches!(
        bad.design(&model, 1.0, Formulation::OffsetFree),
        Err(amb_mpc::MpcError::WeightLength {
            expected: 2,
            got: 3,
            ..
        })
    ));
    // a horizon whose condensed problem cannot be built is refused up front
    for horizon in [100_000, usize::MAX] {
        let long = OfMpcSpec {
            horizon,
            ..OfMpcSpec::default()
        };
        assert!(matches!(
            long.design(&model, 1.0, Formulation::OffsetFree),
            Err(amb_mpc::MpcError::HorizonTooLong { .. })
        ));
        let mut s = common::table3(5.0);
        s.horizon = horizon;
        assert!(matches!(
            MpcDesign::new(&common::model(200e-6), s),
            Err(amb_mpc::MpcError::HorizonTooLong { .. })
        ));
    }
    // the per-axis replication repeats each entry in place
    let rep = OfMpcSpec::default().replicated(2);
    assert_eq!(rep.q, vec![5e6, 5e6, 0.1, 0.1]);
    assert_eq!(rep.w, vec![4e-10, 4e-10, 4e-10, 4e-10, 1.0, 1.0]);
}

/// After a switch the one controller of a schedule runs the new design
/// exactly: its outputs equal those of a separate controller of that
/// design started from the same estimate and last input.
/// A fresh controller on eq (7) with `k_q`, started from the estimate and
/// the last input of `s`.
fn started_like(s: &Scheduled<ActiveSetOfMpc>, kq: f64) -> ActiveSetOfMpc {
    let mut c = controller(kq);
    c.estimator_mut()
        .reset(&s.x_hat().clone_owned(), &s.d_hat().clone_owned())
        .unwrap();
    c.set_last_input(&s.last_input().clone_owned()).unwrap();
    c
}

#[test]
fn a_switch_runs_the_new_design_exactly() {
    let kqs = [9e3, 11.4e3, 13e3];
    let mut s = Scheduled::new(
        vec![0.0, 1.0, 2.0],
        kqs.iter().map(|&k| controller(k)).collect(),
    )
    .unwrap();
    let (r, mut u, mut u_ref) = (DVector::zeros(1), DVector::zeros(1), DVector::zeros(1));
    for k in 0..40 {
        let _ = s.step(&r, &dvector![1e-5 * (0.3 * k as f64).sin()], &mut u);
    }
    s.schedule(2.0);
    assert_eq!(s.schedule_index(), 2);
    let mut fresh = started_like(&s, 13e3);
    for k in 0..100 {
        // large readings make the bounds active: the QP factors are used too
        let y = dvector![2e-4 * (0.2 * k as f64).cos()];
        let _ = s.step(&r, &y, &mut u);
        let _ = fresh.step(&r, &y, &mut u_ref);
        assert_eq!(u, u_ref, "period {k}");
        assert_eq!(s.x_hat(), fresh.estimator().x_hat());
    }
    // and back: the parked design of grid point 0 was kept intact
    s.schedule(0.0);
    assert_eq!(s.schedule_index(), 0);
    let mut first = started_like(&s, 9e3);
    for k in 0..50 {
        let y = dvector![1e-4 * (0.1 * k as f64).sin()];
        let _ = s.step(&r, &y, &mut u);
        let _ = first.step(&r, &y, &mut u_ref);
        assert_eq!(u, u_ref, "period {k} after switching back");
    }
}
