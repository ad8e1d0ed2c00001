//! `update` allocates nothing after construction, for both estimators and
//! both forms, with good and bad data mixed (a counting global allocator).

mod common;

use amb_core::alloc_count::{allocations, CountingAllocator};

use amb_core::prelude::*;
use amb_estimators::{EstimatorForm, SteadyStateKalman, TimeVaryingKalman};
use nalgebra::{DMatrix, DVector};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn exercise(est: &mut dyn Estimator) -> usize {
    let mut u = DVector::zeros(1);
    let mut y = DVector::zeros(1);
    let _ = est.update(&u, &y);
    let before = allocations();
    for k in 0..2000 {
        y[0] = match k % 11 {
            3 => f64::NAN,
            7 => 1.0, // out of range
            _ => 1e-6 * (k as f64 * 0.01).sin(),
        };
        u[0] = if k % 13 == 5 { f64::INFINITY } else { 0.1 };
        let _ = est.update(&u, &y);
    }
    allocations() - before
}

#[test]
fn update_never_allocates() {
    let model = AugmentedModel::new(common::plant(200e-6)).unwrap();
    for form in [EstimatorForm::Predictor, EstimatorForm::Filter] {
        for cross in [false, true] {
            let mut settings = common::table2().with_form(form);
            settings.max_abs_measurement = 0.6e-3;
            if cross {
                settings.cross = Some(DMatrix::from_column_slice(3, 1, &[1e-10, 0.0, 1e-5]));
            }
            let mut ss = SteadyStateKalman::new(&model, settings.clone()).unwrap();
            assert_eq!(exercise(&mut ss), 0, "steady-state {form:?} cross={cross}");
            let mut tv = TimeVaryingKalman::new(&model, settings).unwrap();
            assert_eq!(exercise(&mut tv), 0, "time-varying {form:?} cross={cross}");
        }
    }
}
