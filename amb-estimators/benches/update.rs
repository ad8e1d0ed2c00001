//! One estimator `update` for the paper's 1-DOF model (3 augmented states)
//! and a 4-axis block model (8 states + 4 disturbances = 12).
//!
//! Run: `cargo bench -p amb-estimators --bench update`

use std::hint::black_box;

use amb_core::prelude::*;
use amb_estimators::{EstimatorForm, KalmanSettings, SteadyStateKalman, TimeVaryingKalman};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{dmatrix, DMatrix, DVector};

/// Eq (7) (Table 1) repeated on `axes` independent axes, at 5 kHz.
fn model(axes: usize) -> AugmentedModel {
    let (m, ki, kq) = (3.41, 13.65, 11400.0);
    let one_a = dmatrix![0.0, 1.0; kq / m, 0.0];
    let (nx, nd) = (2 * axes, axes);
    let mut a = DMatrix::zeros(nx, nx);
    let mut b = DMatrix::zeros(nx, axes);
    let mut bd = DMatrix::zeros(nx, nd);
    let mut c = DMatrix::zeros(axes, nx);
    for i in 0..axes {
        a.view_mut((2 * i, 2 * i), (2, 2)).copy_from(&one_a);
        b[(2 * i + 1, i)] = ki / m;
        bd[(2 * i + 1, i)] = 1.0 / m;
        c[(i, 2 * i)] = 1.0;
    }
    let ss = StateSpace::new(a, b, bd, c, DMatrix::zeros(axes, nd)).unwrap();
    AugmentedModel::new(zoh(&ContinuousLti::new(ss), 200e-6).unwrap()).unwrap()
}

fn settings(axes: usize, form: EstimatorForm) -> KalmanSettings {
    let mut w = DMatrix::zeros(3 * axes, 3 * axes);
    for i in 0..2 * axes {
        w[(i, i)] = 4e-10;
    }
    for i in 2 * axes..3 * axes {
        w[(i, i)] = 1.0;
    }
    KalmanSettings::new(w, DMatrix::identity(axes, axes) * 4e-10).with_form(form)
}

fn bench(c: &mut Criterion) {
    for (axes, label) in [(1usize, "1dof_n3"), (4, "4axis_n12")] {
        let m = model(axes);
        let u = DVector::from_element(axes, 0.1);
        let y = DVector::from_element(axes, 1e-6);
        for form in [EstimatorForm::Predictor, EstimatorForm::Filter] {
            let mut ss = SteadyStateKalman::new(&m, settings(axes, form)).unwrap();
            c.bench_function(&format!("steady_state/{form:?}/{label}"), |bch| {
                bch.iter(|| black_box(ss.update(black_box(&u), black_box(&y))))
            });
        }
        let mut tv = TimeVaryingKalman::new(&m, settings(axes, EstimatorForm::Filter)).unwrap();
        c.bench_function(&format!("time_varying/Filter/{label}"), |bch| {
            bch.iter(|| black_box(tv.update(black_box(&u), black_box(&y))))
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
