//! The nonlinear OF-MPC as one [`Control`]: the extended Kalman filter,
//! the nonlinear target and one real-time iteration a period, with the
//! linear OF-MPC running beside it as the fallback.

use amb_core::controller::PeriodStatus;
use amb_core::nonlinear::DiscreteModel;
use amb_core::riccati::solve_dare;
use amb_core::traits::{Control, Estimator, SolveOutcome};
use amb_core::{CoreError, Dims};
use amb_estimators::{ExtendedKalman, KalmanSettings, OperatingPoint};
use nalgebra::{DMatrix, DVector};

use super::rti::Rti;
use super::spec::NonlinearMpcSpec;
use super::target::NonlinearTarget;
use crate::error::{MpcError, Result};
use crate::spec::OfMpcSpec;

/// The nonlinear offset-free MPC (the paper's Section 6 outlook). A period
/// ([`Control::step`]):
///
/// 1. the extended Kalman filter on the model augmented with the input
///    disturbance (eq 10) takes `(u(k-1), y(k))`: `x_hat`, `d_hat`;
/// 2. the nonlinear target `(x_T, u_T)` at the reference with `d_hat`
///    ([`NonlinearTarget`], bounded to the input box);
/// 3. one real-time iteration from the shifted last solution ([`Rti`]):
///    `u(k) = u_0`.
///
/// The linear OF-MPC given as `fallback` runs every period beside it (its
/// own estimator told the input actually applied); when the iteration
/// fails (non-finite data, a QP that cannot be factorised) its input is
/// applied and [`PeriodStatus::fallback_used`] says so. The work of a
/// period is fixed apart from the QP's capped active-set iterations; no
/// allocation.
pub struct NonlinearOfMpc<M> {
    estimator: ExtendedKalman<M>,
    target: NonlinearTarget<M>,
    rti: Rti<M>,
    fallback: Box<dyn Control + Send>,
    dims: Dims,
    ts: f64,
    u_last: DVector<f64>,
    u_lin: DVector<f64>,
}

impl<M: DiscreteModel + Clone> NonlinearOfMpc<M> {
    /// The controller of `model` with the estimator noise `estimator`
    /// (the linear filter's `W` of `[x; d]` and `V`), the problem `spec`
    /// and the linear OF-MPC `fallback` (same inputs and outputs). The
    /// terminal weight starts at eq (18)'s solution for the model
    /// linearised at the origin. Errors name the bad field.
    pub fn new(
        mut model: M,
        estimator: KalmanSettings,
        spec: NonlinearMpcSpec,
        fallback: Box<dyn Control + Send>,
    ) -> Result<Self> {
        let dims = model.dims();
        spec.validate(dims)?;
        let fd = fallback.dims();
        if fd.nu != dims.nu || fd.ny != dims.ny {
            return Err(CoreError::IncompatibleDims {
                what: "fallback controller of the nonlinear OF-MPC",
                expected: dims,
                got: fd,
            }
            .into());
        }
        let at = OperatingPoint::origin(dims);
        let lin = model.linearise(&at.x, &at.u, &at.d)?;
        let ss = lin.state_space();
        let p0 = solve_dare(ss.a(), ss.b(), &spec.q, &spec.r)?.p;
        let ekf = ExtendedKalman::new(model.clone(), estimator, &at)?;
        let target = NonlinearTarget::new(model.clone(), spec.target_iterations, &at.x, &at.u);
        let ts = model.ts();
        let rti = Rti::new(model, spec, &p0, &at.u).ok_or(MpcError::Core(CoreError::Singular {
            what: "the nonlinear MPC's input weight R",
        }))?;
        Ok(Self {
            estimator: ekf,
            target,
            rti,
            fallback,
            dims,
            ts,
            u_last: DVector::zeros(dims.nu),
            u_lin: DVector::zeros(dims.nu),
        })
    }

    /// The controller of `model` with the weights, bound, horizon and
    /// noise of the linear design's `spec` ([`NonlinearMpcSpec::from_spec`];
    /// the estimator's `W = diag(spec.w)`, `V = spec.v I`, `spec.form`, and
    /// readings beyond `max_abs_measurement` rejected, as
    /// [`OfMpcSpec::design`] does), beside the linear OF-MPC `fallback`.
    pub fn from_spec(
        model: M,
        spec: &OfMpcSpec,
        max_abs_measurement: f64,
        fallback: Box<dyn Control + Send>,
    ) -> Result<Self> {
        let dims = model.dims();
        if spec.w.len() != dims.n_aug() {
            return Err(CoreError::InvalidParameter {
                what: "number of process-noise variances w for the nonlinear model",
                value: spec.w.len() as f64,
                rule: "must equal the nonlinear model's nx + nd",
            }
            .into());
        }
        let mut estimator = KalmanSettings::new(
            DMatrix::from_diagonal(&DVector::from_column_slice(&spec.w)),
            DMatrix::identity(dims.ny, dims.ny) * spec.v,
        )
        .with_form(spec.form);
        estimator.max_abs_measurement = max_abs_measurement;
        Self::new(
            model,
            estimator,
            NonlinearMpcSpec::from_spec(spec, dims)?,
            fallback,
        )
    }

    /// The real-time iteration (its inputs, terminal weight, spec).
    pub fn rti(&self) -> &Rti<M> {
        &self.rti
    }

    /// The target calculation (the last `x_T`, `u_T`).
    pub fn target(&self) -> &NonlinearTarget<M> {
        &self.target
    }

    /// The extended Kalman filter.
    pub fn estimator(&self) -> &ExtendedKalman<M> {
        &self.estimator
    }

    /// The linear fallback.
    pub fn fallback(&self) -> &dyn Control {
        self.fallback.as_ref()
    }
}

impl<M: DiscreteModel + Clone> Control for NonlinearOfMpc<M> {
    fn dims(&self) -> Dims {
        self.dims
    }

    fn sample_time(&self) -> Option<f64> {
        Some(self.ts)
    }

    fn step(&mut self, r: &DVector<f64>, y: &DVector<f64>, u: &mut DVector<f64>) -> PeriodStatus {
        let estimator = self.estimator.update(&self.u_last, y);
        // the fallback's own status is not reported: it sees the same y
        let _ = self.fallback.step(r, y, &mut self.u_lin);
        let target = self.target.solve(
            r,
            self.estimator.d_hat(),
            &self.rti.spec().u_min,
            &self.rti.spec().u_max,
        );
        self.rti.shift();
        let solve = self.rti.iterate(
            self.estimator.x_hat(),
            self.estimator.d_hat(),
            self.target.x(),
            self.target.u(),
        );
        let nu = self.dims.nu;
        let rti_u = self.rti.inputs().rows(0, nu);
        let usable = solve.outcome != SolveOutcome::Failed && rti_u.iter().all(|v| v.is_finite());
        if usable {
            u.copy_from(&rti_u);
        } else {
            u.copy_from(&self.u_lin);
        }
        let spec = self.rti.spec();
        for i in 0..nu {
            u[i] = if u[i].is_finite() {
                u[i].clamp(spec.u_min[i], spec.u_max[i])
            } else {
                0.0
            };
        }
        self.u_last.copy_from(u);
        let _ = self.fallback.set_last_input(u);
        PeriodStatus {
            estimator,
            target,
            solve,
            fallback_used: !usable,
            held_previous_input: false,
        }
    }

    fn x_hat(&self) -> &DVector<f64> {
        self.estimator.x_hat()
    }

    fn d_hat(&self) -> &DVector<f64> {
        self.estimator.d_hat()
    }

    fn reset(&mut self, x_hat: &DVector<f64>, d_hat: &DVector<f64>) -> amb_core::Result<()> {
        self.estimator.reset(x_hat, d_hat)?;
        let fd = self.fallback.dims();
        if fd.nx == x_hat.len() && fd.nd == d_hat.len() {
            self.fallback.reset(x_hat, d_hat)?;
        }
        Ok(())
    }

    fn last_input(&self) -> &DVector<f64> {
        &self.u_last
    }

    fn set_last_input(&mut self, u: &DVector<f64>) -> amb_core::Result<()> {
        amb_core::validate::length("last input of the nonlinear OF-MPC", u, self.dims.nu)?;
        if u.iter().any(|v| !v.is_finite()) {
            return Err(CoreError::InvalidParameter {
                what: "last input of the nonlinear OF-MPC",
                value: f64::NAN,
                rule: "must be finite",
            });
        }
        self.u_last.copy_from(u);
        self.fallback.set_last_input(u)
    }
}
