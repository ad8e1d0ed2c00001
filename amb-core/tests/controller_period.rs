//! The composition of one control period: data flow, dimension checks,
//! failure handling, and no allocation after construction.

use amb_core::alloc_count::{allocations, CountingAllocator};

use amb_core::prelude::*;
use nalgebra::DVector;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

const DIMS: Dims = Dims {
    nx: 2,
    nu: 1,
    ny: 1,
    nd: 1,
};

/// Remembers what it was given: x_hat = [y, u_prev], d_hat = [10 y].
struct Recorder {
    x: DVector<f64>,
    d: DVector<f64>,
}
impl Estimator for Recorder {
    fn dims(&self) -> Dims {
        DIMS
    }
    fn update(&mut self, u_prev: &DVector<f64>, y: &DVector<f64>) -> EstimatorStatus {
        if !y[0].is_finite() {
            return EstimatorStatus::PredictedOnly(MeasurementFault::NonFinite);
        }
        self.x[0] = y[0];
        self.x[1] = u_prev[0];
        self.d[0] = 10.0 * y[0];
        EstimatorStatus::Corrected
    }
    fn x_hat(&self) -> &DVector<f64> {
        &self.x
    }
    fn d_hat(&self) -> &DVector<f64> {
        &self.d
    }
    fn reset(&mut self, x: &DVector<f64>, d: &DVector<f64>) -> Result<(), CoreError> {
        self.x.copy_from(x);
        self.d.copy_from(d);
        Ok(())
    }
}

/// x_T = [r, 0], u_T = -d_hat.
struct Shift;
impl TargetSolver for Shift {
    fn dims(&self) -> Dims {
        DIMS
    }
    fn solve(&mut self, r: &DVector<f64>, d: &DVector<f64>, t: &mut Target) -> TargetStatus {
        t.x[0] = r[0];
        t.x[1] = 0.0;
        t.u[0] = -d[0];
        TargetStatus::Exact
    }
}

/// u = u_T - (x_hat[0] - x_T[0]); fails when asked to.
struct Proportional {
    fail: bool,
}
impl MpcBackend for Proportional {
    fn dims(&self) -> Dims {
        DIMS
    }
    fn solve(
        &mut self,
        x: &DVector<f64>,
        _d: &DVector<f64>,
        t: &Target,
        u: &mut DVector<f64>,
    ) -> SolveStatus {
        if self.fail {
            u[0] = f64::NAN;
            return SolveStatus {
                outcome: SolveOutcome::Failed,
                iterations: 0,
            };
        }
        u[0] = t.u[0] - (x[0] - t.x[0]);
        SolveStatus {
            outcome: SolveOutcome::Optimal,
            iterations: 1,
        }
    }
}

fn controller(fail: bool) -> Controller<Recorder, Shift, Proportional> {
    Controller::new(
        Recorder {
            x: DVector::zeros(2),
            d: DVector::zeros(1),
        },
        Shift,
        Proportional { fail },
    )
    .unwrap()
}

#[test]
fn one_period_flows_estimator_target_backend() {
    let mut c = controller(false);
    let (r, mut u) = (DVector::from_element(1, 0.5), DVector::zeros(1));
    let st = c.step(&r, &DVector::from_element(1, 1.0), &mut u);
    // d_hat = 10, u_T = -10, u = -10 - (1 - 0.5) = -10.5
    assert_eq!(u[0], -10.5);
    assert_eq!(st.estimator, EstimatorStatus::Corrected);
    assert_eq!(st.target, TargetStatus::Exact);
    assert!(!st.held_previous_input);
    // the estimator sees the input of the previous period
    let _ = c.step(&r, &DVector::from_element(1, 0.0), &mut u);
    assert_eq!(c.estimator().x_hat()[1], -10.5);
}

#[test]
fn failed_solve_holds_the_previous_input() {
    let mut c = controller(true);
    c.set_last_input(&DVector::from_element(1, 0.25)).unwrap();
    let mut u = DVector::zeros(1);
    let st = c.step(&DVector::zeros(1), &DVector::from_element(1, 1.0), &mut u);
    assert!(st.held_previous_input);
    assert_eq!(u[0], 0.25);
    assert!(c
        .set_last_input(&DVector::from_element(1, f64::NAN))
        .is_err());
}

#[test]
fn mismatched_dimensions_are_rejected() {
    struct Wide;
    impl TargetSolver for Wide {
        fn dims(&self) -> Dims {
            Dims { nu: 2, ..DIMS }
        }
        fn solve(&mut self, _: &DVector<f64>, _: &DVector<f64>, _: &mut Target) -> TargetStatus {
            TargetStatus::Exact
        }
    }
    let e = Controller::new(
        Recorder {
            x: DVector::zeros(2),
            d: DVector::zeros(1),
        },
        Wide,
        Proportional { fail: false },
    )
    .err()
    .expect("dimension mismatch must be an error");
    assert!(matches!(
        e,
        CoreError::IncompatibleDims {
            what: "target solver",
            ..
        }
    ));
}

#[test]
fn boxed_plug_ins_compose() {
    let mut c: Controller<Box<dyn Estimator>, Box<dyn TargetSolver>, Box<dyn MpcBackend>> =
        Controller::new(
            Box::new(Recorder {
                x: DVector::zeros(2),
                d: DVector::zeros(1),
            }) as Box<dyn Estimator>,
            Box::new(Shift) as Box<dyn TargetSolver>,
            Box::new(Proportional { fail: false }) as Box<dyn MpcBackend>,
        )
        .unwrap();
    let mut u = DVector::zeros(1);
    let _ = c.step(&DVector::zeros(1), &DVector::from_element(1, 0.1), &mut u);
    assert!((u[0] - (-1.1)).abs() < 1e-15);
}

#[test]
fn step_does_not_allocate() {
    let mut c = controller(false);
    let r = DVector::from_element(1, 0.0);
    let mut y = DVector::from_element(1, 1e-6);
    let mut u = DVector::zeros(1);
    let _ = c.step(&r, &y, &mut u);
    let before = allocations();
    for k in 0..1000 {
        y[0] = if k % 7 == 0 {
            f64::NAN
        } else {
            1e-6 * k as f64
        };
        let _ = c.step(&r, &y, &mut u);
    }
    assert_eq!(allocations() - before, 0);
}

#[test]
fn a_failed_solve_uses_the_fallback_law() {
    let mut c = controller(true)
        .with_fallback(Proportional { fail: false })
        .unwrap();
    let mut u = DVector::zeros(1);
    let st = c.step(&DVector::zeros(1), &DVector::from_element(1, 1.0), &mut u);
    assert!(st.fallback_used && !st.held_previous_input);
    // the fallback's law: u_T - (x - x_T) = -10 - 1
    assert_eq!(u[0], -11.0);
    // and still no allocation per period
    let (r, y) = (DVector::zeros(1), DVector::from_element(1, 1.0));
    let before = allocations();
    for _ in 0..100 {
        let _ = c.step(&r, &y, &mut u);
    }
    assert_eq!(allocations() - before, 0);
}
