//! Soft state bounds (e.g. the displacement within the backup-bearing
//! clearance) with an exact penalty, through the clarabel backend.

mod common;

use amb_core::prelude::*;
use amb_mpc::{ActiveSetBackend, CondensedMpc, MpcDesign, MpcError, MpcSettings, SoftStateBounds};
use nalgebra::{dvector, DVector};

fn bounded(q_max: f64) -> MpcSettings {
    let mut s = common::table3(5.0);
    s.state_bounds = Some(SoftStateBounds {
        x_min: dvector![-q_max, f64::NEG_INFINITY],
        x_max: dvector![q_max, f64::INFINITY],
        rho: 1e8,
        rho_quadratic: 1e6,
    });
    s
}

/// Largest predicted |q_j| (j = 1..N) for the deviation sequence `z` from `x0`
/// with zero targets, simulated here from the model.
fn predicted_peak(design: &MpcDesign, x0: &DVector<f64>, z: &DVector<f64>) -> f64 {
    let p = design.problem();
    let mut x = x0.clone();
    let mut peak = 0.0f64;
    for j in 0..p.horizon() {
        x = p.model_a() * &x + p.model_b() * z.rows(j, 1);
        peak = peak.max(x[0].abs());
    }
    peak
}

#[test]
fn feasible_bounds_are_met_exactly() {
    let model = common::model(200e-6);
    let q_max = 60e-6;
    let free = MpcDesign::new(&model, common::table3(5.0)).unwrap();
    let soft = MpcDesign::new(&model, bounded(q_max)).unwrap();
    let (mut cf, mut cs) = (
        free.clarabel_backend().unwrap(),
        soft.clarabel_backend().unwrap(),
    );
    // 55 um moving outwards at 5 mm/s: the unbounded MPC overshoots 60 um
    let x0 = dvector![55e-6, 0.005];
    let (t, d, mut u) = (Target::zeros(2, 1), dvector![0.0], DVector::zeros(1));
    assert!(cf.solve(&x0, &d, &t, &mut u).is_usable());
    let free_peak = predicted_peak(&free, &x0, cf.last_deviation_sequence());
    assert!(
        free_peak > q_max,
        "the test needs an overshoot, got {free_peak:e}"
    );
    let st = cs.solve(&x0, &d, &t, &mut u);
    assert_eq!(st.outcome, SolveOutcome::Optimal);
    let soft_peak = predicted_peak(&soft, &x0, cs.last_deviation_sequence());
    assert!(
        soft_peak <= q_max * (1.0 + 1e-6),
        "peak {soft_peak:e} > {q_max:e}"
    );
    assert!(
        cs.last_violations().amax() < 1e-10,
        "violations {}",
        cs.last_violations().amax()
    );
    assert!(u[0].abs() <= 5.0);
}

#[test]
fn infeasible_bounds_are_violated_as_little_as_the_penalty_allows() {
    let model = common::model(200e-6);
    let soft = MpcDesign::new(&model, bounded(60e-6)).unwrap();
    let mut cs = soft.clarabel_backend().unwrap();
    // already beyond the bound and flying out: no input can keep q_1 inside
    let x0 = dvector![100e-6, 0.3];
    let mut u = DVector::zeros(1);
    let st = cs.solve(&x0, &dvector![0.0], &Target::zeros(2, 1), &mut u);
    assert!(st.is_usable());
    assert!(cs.last_violations().amax() > 1e-6);
    assert_eq!(u[0], u[0].clamp(-5.0, 5.0));
    // pushing back as hard as allowed
    assert!(u[0] < -4.99, "u = {}", u[0]);
}

#[test]
fn the_active_set_backend_refuses_state_bounds() {
    let model = common::model(200e-6);
    let p = CondensedMpc::new(&model, bounded(60e-6)).unwrap();
    assert!(matches!(
        ActiveSetBackend::new(p),
        Err(MpcError::Unsupported(_))
    ));
    // bad bounds are typed errors
    let mut s = bounded(60e-6);
    if let Some(b) = &mut s.state_bounds {
        b.x_min[0] = 1e-3;
    }
    assert!(matches!(
        CondensedMpc::new(&model, s),
        Err(MpcError::EmptyBounds { index: 0, .. })
    ));
}
