//! One period of the nonlinear OF-MPC (extended Kalman filter on eq (2),
//! Newton target, one real-time iteration with the condensed box QP, and
//! the linear OF-MPC beside it as the fallback) on the paper's 1-DOF rig
//! (5 kHz, N = 12, |u| <= 5 A): at the centre and with Fig 7's 20 N load
//! (a coil off); then the whole period over 10,000 states along a
//! closed-loop run of Fig 7's staircase (per state the best of 5): median,
//! p99 and max, and the active-set iterations; first the parts: an RK4
//! step with and without sensitivities, the iteration, the target, the EKF,
//! `BoxQp::refactor` and the rollout.
//!
//! Run: `cargo bench -p amb-mpc --bench nonlinear`

use std::hint::black_box;
use std::time::Instant;

use amb_core::nonlinear::Rk4;
use amb_core::traits::{Control, Plant};
use amb_mpc::nonlinear::NonlinearOfMpc;
use amb_mpc::{Formulation, OfMpcSpec};
use amb_plants::one_dof::{OneDofAmb, OneDofConfig, OneDofParams, OneDofPrediction};
use amb_plants::Schedule;
use criterion::Criterion;
use nalgebra::{DMatrix, DVector};

/// The paper's design (N = 12, |u| <= 5 A, Table 2) as the nonlinear
/// OF-MPC beside its OF-MPC.
fn controller() -> NonlinearOfMpc<Rk4<OneDofPrediction>> {
    let p = OneDofParams::default();
    let s = OfMpcSpec::default();
    let model = Rk4::new(
        OneDofPrediction::new(&p, p.bias_current, None).unwrap(),
        s.ts,
        1,
    )
    .unwrap();
    let linear = s
        .design(
            &p.linear_model().unwrap(),
            p.nominal_gap,
            Formulation::OffsetFree,
        )
        .unwrap()
        .controller()
        .unwrap();
    NonlinearOfMpc::from_spec(model, &s, p.nominal_gap, Box::new(linear)).unwrap()
}

fn bench_parts(c: &mut Criterion) {
    use amb_core::nonlinear::{DiscreteModel, Jacobians};
    let p = OneDofParams::default();
    let mut m = Rk4::new(
        OneDofPrediction::new(&p, p.bias_current, None).unwrap(),
        200e-6,
        1,
    )
    .unwrap();
    let (x, u, d) = (
        DVector::from_column_slice(&[1e-5, 0.0]),
        DVector::from_element(1, 0.3),
        DVector::from_element(1, 2.0),
    );
    let mut next = DVector::zeros(2);
    let mut jac = Jacobians::zeros(m.dims());
    c.bench_function("nonlinear/rk4_step_with_jacobians", |b| {
        b.iter(|| m.step(black_box(&x), &u, &d, &mut next, Some(&mut jac)))
    });
    c.bench_function("nonlinear/rk4_step", |b| {
        b.iter(|| m.step(black_box(&x), &u, &d, &mut next, None))
    });
    let ctl = controller();
    let mut rti = ctl.rti().clone();
    let (xt, ut) = (DVector::zeros(2), DVector::from_element(1, -0.1));
    c.bench_function("nonlinear/part/rti_iterate", |b| {
        b.iter(|| rti.iterate(black_box(&x), &d, &xt, &ut))
    });
    let mut target = ctl.target().clone();
    let (lo, hi) = (
        DVector::from_element(1, -5.0),
        DVector::from_element(1, 5.0),
    );
    let r = DVector::zeros(1);
    c.bench_function("nonlinear/part/target", |b| {
        b.iter(|| target.solve(black_box(&r), &d, &lo, &hi))
    });
    let mut est = ctl.estimator().clone();
    let y = DVector::from_element(1, 1e-6);
    c.bench_function("nonlinear/part/ekf", |b| {
        b.iter(|| amb_core::traits::Estimator::update(&mut est, black_box(&u), &y))
    });
    let h0 = DMatrix::from_fn(12, 12, |i, j| {
        if i == j {
            20.0
        } else {
            1.0 / (1.0 + (i as f64 - j as f64).abs())
        }
    });
    let mut qp = amb_mpc::qp::BoxQp::new(h0.clone(), 50).unwrap();
    c.bench_function("nonlinear/part/qp_refactor", |b| {
        b.iter(|| qp.refactor(black_box(&h0)))
    });
    let mut rl = ctl.rti().clone();
    c.bench_function("nonlinear/part/rollout_with_jacobians", |b| {
        b.iter(|| rl.rollout(black_box(&x), &d, &xt, &ut, true))
    });
}

fn bench_periods(c: &mut Criterion) {
    for (name, x, d) in [("centred", [0.0, 0.0], 0.0), ("load_20n", [0.0, 0.0], 20.0)] {
        let mut ctl = controller();
        let (x0, d0) = (DVector::from_column_slice(&x), DVector::from_element(1, d));
        let (r, y) = (DVector::zeros(1), DVector::from_element(1, x[0]));
        let mut u = DVector::zeros(1);
        // settle the target and the iteration at this state first
        ctl.reset(&x0, &d0).unwrap();
        for _ in 0..50 {
            let _ = ctl.step(&r, &y, &mut u);
        }
        c.bench_function(&format!("nonlinear/period/{name}"), |b| {
            b.iter(|| black_box(ctl.step(black_box(&r), black_box(&y), &mut u)))
        });
    }
}

/// The estimates, disturbance and reference of a closed-loop run of the
/// staircase (2 N steps to 20 N, 0.25 s a level), one every period from 0.05 s.
fn states() -> Vec<(DVector<f64>, DVector<f64>, f64)> {
    let cfg = OneDofConfig {
        external_force: Schedule::steps(
            0.0,
            (1..=10)
                .map(|k| (0.25 * k as f64 - 0.2, 2.0 * k as f64))
                .collect(),
        )
        .unwrap(),
        ..Default::default()
    };
    let ts = OfMpcSpec::default().ts;
    let mut plant = OneDofAmb::new(cfg).unwrap();
    let mut ctl = controller();
    ctl.reset(&DVector::zeros(2), &DVector::zeros(1)).unwrap();
    let (r, mut y, mut u) = (DVector::zeros(1), DVector::zeros(1), DVector::zeros(1));
    let mut out = Vec::new();
    for k in 0..10_250 {
        plant.measure(&mut y);
        let _ = ctl.step(&r, &y, &mut u);
        let _ = plant.step(&u, ts);
        if k >= 250 {
            out.push((ctl.x_hat().clone(), ctl.d_hat().clone(), y[0]));
        }
    }
    out
}

fn whole_period_distribution() {
    let states = states();
    let mut ctl = controller();
    let r = DVector::zeros(1);
    let mut y = DVector::zeros(1);
    let mut u = DVector::zeros(1);
    let mut times = Vec::with_capacity(states.len());
    let mut iterations = Vec::with_capacity(states.len());
    for (x, d, meas) in &states {
        y[0] = *meas;
        let mut best = f64::INFINITY;
        for _ in 0..5 {
            ctl.reset(x, d).unwrap();
            let t0 = Instant::now();
            let st = black_box(ctl.step(&r, &y, &mut u));
            best = best.min(t0.elapsed().as_secs_f64());
            iterations.push(st.solve.iterations);
        }
        times.push(best * 1e9);
    }
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    iterations.sort();
    let q = |v: &[f64], p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    println!(
        "nonlinear/whole_period over {} closed-loop states (best of 5 each): median {:.0} ns, p99 {:.0} ns, max {:.0} ns; active-set iterations median {}, max {}",
        times.len(),
        q(&times, 0.5),
        q(&times, 0.99),
        times[times.len() - 1],
        iterations[iterations.len() / 2],
        iterations[iterations.len() - 1]
    );
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    bench_parts(&mut c);
    bench_periods(&mut c);
    c.final_summary();
    whole_period_distribution();
}
