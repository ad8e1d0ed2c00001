//! The composition that runs one control period (Section 4.1, steps a-c).
//!
//! ```text
//! y(k) -> Estimator.update(u(k-1), y(k)) -> x_hat, d_hat          (eq 13)
//! r(k), d_hat -> TargetSolver -> x_T, u_T                        (eq 17)
//! x_hat, d_hat, x_T, u_T -> MpcBackend -> u(k) = u_0*            (eq 15-16)
//! ```

use nalgebra::DVector;

use crate::dims::Dims;
use crate::error::{CoreError, Result};
use crate::traits::{
    incompatible_design, Control, Estimator, EstimatorStatus, MpcBackend, Redesign, SolveOutcome,
    SolveStatus, Target, TargetSolver, TargetStatus,
};

/// What happened in one control period.
#[must_use = "a period reports rejected measurements, fallbacks and held inputs"]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PeriodStatus {
    /// Whether the measurement was used.
    pub estimator: EstimatorStatus,
    /// How the target was found.
    pub target: TargetStatus,
    /// How the MPC solve ended.
    pub solve: SolveStatus,
    /// `true` when the backend gave no usable (finite) input and the
    /// fallback law supplied it.
    pub fallback_used: bool,
    /// `true` when neither the backend nor a fallback gave a usable input
    /// and the previous input was held instead.
    pub held_previous_input: bool,
}

impl PeriodStatus {
    /// `true` when the measurement was not used (rejected as non-finite or
    /// out of range).
    pub fn measurement_rejected(&self) -> bool {
        matches!(self.estimator, EstimatorStatus::PredictedOnly(_))
    }

    /// `true` when the backend's input was not applied (the fallback law
    /// acted, or the previous input was held).
    pub fn backend_bypassed(&self) -> bool {
        self.fallback_used || self.held_previous_input
    }

    /// The worse of two statuses, field by field (for a bank of
    /// controllers acting in one period): a rejected measurement over a used
    /// one, `Rejected > Saturated > LeastSquares > Exact` targets,
    /// `Failed > IterationLimit > Saturated > Optimal > Unconstrained`
    /// solves (iterations: the larger), and either flag set.
    pub fn worst(self, other: PeriodStatus) -> PeriodStatus {
        fn est(s: EstimatorStatus) -> u8 {
            match s {
                EstimatorStatus::Corrected => 0,
                EstimatorStatus::InputRejected => 1,
                EstimatorStatus::PredictedOnly(_) => 2,
            }
        }
        fn tgt(s: TargetStatus) -> u8 {
            match s {
                TargetStatus::Exact => 0,
                TargetStatus::LeastSquares => 1,
                TargetStatus::Saturated => 2,
                TargetStatus::Rejected => 3,
            }
        }
        fn sol(s: SolveOutcome) -> u8 {
            match s {
                SolveOutcome::Unconstrained => 0,
                SolveOutcome::Optimal => 1,
                SolveOutcome::Saturated => 2,
                SolveOutcome::IterationLimit => 3,
                SolveOutcome::Failed => 4,
            }
        }
        PeriodStatus {
            estimator: if est(other.estimator) > est(self.estimator) {
                other.estimator
            } else {
                self.estimator
            },
            target: if tgt(other.target) > tgt(self.target) {
                other.target
            } else {
                self.target
            },
            solve: SolveStatus {
                outcome: if sol(other.solve.outcome) > sol(self.solve.outcome) {
                    other.solve.outcome
                } else {
                    self.solve.outcome
                },
                iterations: self.solve.iterations.max(other.solve.iterations),
            },
            fallback_used: self.fallback_used || other.fallback_used,
            held_previous_input: self.held_previous_input || other.held_previous_input,
        }
    }
}

/// An offset-free controller composed of an estimator, a target solver and
/// an MPC backend. Owns every buffer it needs: [`step`](Controller::step)
/// does not allocate (provided the plug-ins do not).
pub struct Controller<E, T, M> {
    estimator: E,
    target_solver: T,
    backend: M,
    fallback: Option<Box<dyn MpcBackend + Send>>,
    /// The targets of the last period (the solver writes them in place).
    last_target: Target,
    u: DVector<f64>,
    u_candidate: DVector<f64>,
}

impl<E: core::fmt::Debug, T: core::fmt::Debug, M: core::fmt::Debug> core::fmt::Debug
    for Controller<E, T, M>
{
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Controller")
            .field("estimator", &self.estimator)
            .field("target_solver", &self.target_solver)
            .field("backend", &self.backend)
            .field("has_fallback", &self.fallback.is_some())
            .field("last_target", &self.last_target)
            .field("u", &self.u)
            .finish()
    }
}

impl<E: Estimator, T: TargetSolver, M: MpcBackend> Controller<E, T, M> {
    /// Composes the three plug-ins; their dimensions must agree.
    pub fn new(estimator: E, target_solver: T, backend: M) -> Result<Self> {
        let dims = estimator.dims();
        if target_solver.dims() != dims {
            return Err(CoreError::IncompatibleDims {
                what: "target solver",
                expected: dims,
                got: target_solver.dims(),
            });
        }
        if backend.dims() != dims {
            return Err(CoreError::IncompatibleDims {
                what: "MPC backend",
                expected: dims,
                got: backend.dims(),
            });
        }
        Ok(Self {
            estimator,
            target_solver,
            backend,
            fallback: None,
            last_target: Target::zeros(dims.nx, dims.nu),
            u: DVector::zeros(dims.nu),
            u_candidate: DVector::zeros(dims.nu),
        })
    }

    /// Adds a fallback law (for example the saturated LQ law), used in a
    /// period where the backend fails or returns a non-finite input. Boxed
    /// once here; the period itself does not allocate.
    pub fn with_fallback(mut self, fallback: impl MpcBackend + Send + 'static) -> Result<Self> {
        let dims = self.estimator.dims();
        if fallback.dims() != dims {
            return Err(CoreError::IncompatibleDims {
                what: "fallback backend",
                expected: dims,
                got: fallback.dims(),
            });
        }
        self.fallback = Some(Box::new(fallback));
        Ok(self)
    }

    /// One control period: estimate with the input applied during the last
    /// period and the new measurement `y` (`ny`), compute targets for the
    /// reference `r` (`ny`), solve the MPC, and write `u(k)` (`nu`) into `u`.
    ///
    /// If the backend reports [`Failed`](crate::traits::SolveOutcome::Failed)
    /// or returns a non-finite input, the fallback law (if any) supplies the
    /// input and [`PeriodStatus::fallback_used`] is set; if there is none or
    /// it fails too, the previous input is held and
    /// [`PeriodStatus::held_previous_input`] is set.
    ///
    /// # Panics
    /// If `r`, `y` or `u` has the wrong length.
    #[track_caller]
    pub fn step(
        &mut self,
        r: &DVector<f64>,
        y: &DVector<f64>,
        u: &mut DVector<f64>,
    ) -> PeriodStatus {
        let dims = self.estimator.dims();
        assert!(
            r.len() == dims.ny && y.len() == dims.ny && u.len() == dims.nu,
            "Controller::step: r, y must have length ny = {}, u length nu = {}",
            dims.ny,
            dims.nu
        );
        let estimator = self.estimator.update(&self.u, y);
        let target = self
            .target_solver
            .solve(r, self.estimator.d_hat(), &mut self.last_target);
        let solve = self.backend.solve(
            self.estimator.x_hat(),
            self.estimator.d_hat(),
            &self.last_target,
            &mut self.u_candidate,
        );
        let mut usable = solve.is_usable() && self.u_candidate.iter().all(|v| v.is_finite());
        let mut fallback_used = false;
        if !usable {
            if let Some(fb) = &mut self.fallback {
                let st = fb.solve(
                    self.estimator.x_hat(),
                    self.estimator.d_hat(),
                    &self.last_target,
                    &mut self.u_candidate,
                );
                usable = st.is_usable() && self.u_candidate.iter().all(|v| v.is_finite());
                fallback_used = usable;
            }
        }
        if usable {
            self.u.copy_from(&self.u_candidate);
        }
        u.copy_from(&self.u);
        PeriodStatus {
            estimator,
            target,
            solve,
            fallback_used,
            held_previous_input: !usable,
        }
    }

    /// The estimator.
    pub fn estimator(&self) -> &E {
        &self.estimator
    }
    /// The estimator, mutably (e.g. to reset it).
    pub fn estimator_mut(&mut self) -> &mut E {
        &mut self.estimator
    }
    /// The target solver.
    pub fn target_solver(&self) -> &T {
        &self.target_solver
    }
    /// The MPC backend.
    pub fn backend(&self) -> &M {
        &self.backend
    }
    /// The targets `(x_T, u_T)` of the last period.
    pub fn last_target(&self) -> &Target {
        &self.last_target
    }
    /// The input of the last period (`u(k-1)` for the next call).
    pub fn last_input(&self) -> &DVector<f64> {
        &self.u
    }
    /// Sets the input the estimator will be told was applied last.
    pub fn set_last_input(&mut self, u: &DVector<f64>) -> Result<()> {
        crate::validate::length("last input u", u, self.u.len())?;
        if u.iter().any(|v| !v.is_finite()) {
            return Err(CoreError::InvalidParameter {
                what: "last input u",
                value: f64::NAN,
                rule: "must be finite",
            });
        }
        self.u.copy_from(u);
        Ok(())
    }
}

impl<E: Estimator, T: TargetSolver, M: MpcBackend> Control for Controller<E, T, M> {
    fn dims(&self) -> Dims {
        self.estimator.dims()
    }
    fn sample_time(&self) -> Option<f64> {
        self.backend.sample_time()
    }
    fn step(&mut self, r: &DVector<f64>, y: &DVector<f64>, u: &mut DVector<f64>) -> PeriodStatus {
        Controller::step(self, r, y, u)
    }
    fn x_hat(&self) -> &DVector<f64> {
        self.estimator.x_hat()
    }
    fn d_hat(&self) -> &DVector<f64> {
        self.estimator.d_hat()
    }
    fn reset(&mut self, x_hat: &DVector<f64>, d_hat: &DVector<f64>) -> Result<()> {
        self.estimator.reset(x_hat, d_hat)
    }
    fn last_input(&self) -> &DVector<f64> {
        Controller::last_input(self)
    }
    fn set_last_input(&mut self, u: &DVector<f64>) -> Result<()> {
        Controller::set_last_input(self, u)
    }
    fn follow(&mut self, f_hz: f64) -> bool {
        self.estimator.follow(f_hz)
    }
}

/// The design data of a [`Controller`] whose plug-ins implement
/// [`Redesign`], with its fallback law (moved as a box: no copy).
pub struct ControllerDesign<E, T, M> {
    /// The estimator's design.
    pub estimator: E,
    /// The target solver's design.
    pub target_solver: T,
    /// The backend's design.
    pub backend: M,
    /// The fallback law, whole (a small law: its gain and one `nx` buffer).
    pub fallback: Option<Box<dyn MpcBackend + Send>>,
}

impl<E, T, M> Redesign for Controller<E, T, M>
where
    E: Estimator + Redesign,
    T: TargetSolver + Redesign,
    M: MpcBackend + Redesign,
{
    type Design = ControllerDesign<E::Design, T::Design, M::Design>;

    fn into_design(self) -> Self::Design {
        ControllerDesign {
            estimator: self.estimator.into_design(),
            target_solver: self.target_solver.into_design(),
            backend: self.backend.into_design(),
            fallback: self.fallback,
        }
    }

    fn accepts(&self, d: &Self::Design) -> bool {
        self.estimator.accepts(&d.estimator)
            && self.target_solver.accepts(&d.target_solver)
            && self.backend.accepts(&d.backend)
            && self.fallback.is_some() == d.fallback.is_some()
            && d.fallback
                .as_ref()
                .is_none_or(|f| f.dims() == self.estimator.dims())
    }

    fn swap_design(&mut self, d: &mut Self::Design) -> Result<()> {
        if !self.accepts(d) {
            return Err(incompatible_design("controller design"));
        }
        self.estimator.swap_design(&mut d.estimator)?;
        self.target_solver.swap_design(&mut d.target_solver)?;
        self.backend.swap_design(&mut d.backend)?;
        core::mem::swap(&mut self.fallback, &mut d.fallback);
        Ok(())
    }
}
