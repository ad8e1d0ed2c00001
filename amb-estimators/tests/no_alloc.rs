//! `update` allocates nothing after construction, for both estimators and
//! both forms, with good and bad data mixed (a counting global allocator).

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use amb_core::prelude::*;
use amb_estimators::{EstimatorForm, SteadyStateKalman, TimeVaryingKalman};
use nalgebra::{DMatrix, DVector};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;

fn exercise(est: &mut dyn Estimator) -> usize {
    let mut u = DVector::zeros(1);
    let mut y = DVector::zeros(1);
    est.update(&u, &y);
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for k in 0..2000 {
        y[0] = match k % 11 {
            3 => f64::NAN,
            7 => 1.0, // out of range
            _ => 1e-6 * (k as f64 * 0.01).sin(),
        };
        u[0] = if k % 13 == 5 { f64::INFINITY } else { 0.1 };
        est.update(&u, &y);
    }
    ALLOCATIONS.load(Ordering::SeqCst) - before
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
