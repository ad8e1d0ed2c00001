//! One design of the paper's controller: the condensed problem and the
//! target calculation, from which backends and controllers are built.

use amb_core::augment::AugmentedModel;
use amb_core::controller::Controller;
use amb_core::traits::{Estimator, MpcBackend};

use crate::backend::{ActiveSetBackend, ClarabelBackend, LqBackend};
use crate::error::Result;
use crate::problem::CondensedMpc;
use crate::settings::MpcSettings;
use crate::targets::TargetCalculator;

/// The offset-free MPC of the paper: an estimator (any [`Estimator`]), the
/// target calculation of eq (17) and an MPC backend (any [`MpcBackend`]),
/// run in the order of Section 4.1 by [`Controller::step`].
pub type OffsetFreeMpc<E, B> = Controller<E, TargetCalculator, B>;

/// The design-time product: condensed MPC problem plus target calculator.
#[derive(Debug, Clone)]
pub struct MpcDesign {
    problem: CondensedMpc,
    targets: TargetCalculator,
}

impl MpcDesign {
    /// Designs the MPC (eq 15-16, terminal cost eq 18) and the target
    /// calculation (eq 17) for the plant inside `model`.
    pub fn new(model: &AugmentedModel, settings: MpcSettings) -> Result<Self> {
        let targets = TargetCalculator::new(model, &settings)?;
        let problem = CondensedMpc::new(model, settings)?;
        Ok(Self { problem, targets })
    }

    /// The condensed problem.
    pub fn problem(&self) -> &CondensedMpc {
        &self.problem
    }

    /// The target calculator of this design (eq 17); clone it for a
    /// controller of your own (each controller owns one).
    pub fn target_calculator(&self) -> &TargetCalculator {
        &self.targets
    }

    /// The fast, exact, allocation-free backend.
    pub fn active_set_backend(&self) -> Result<ActiveSetBackend> {
        ActiveSetBackend::new(self.problem.clone())
    }

    /// The clarabel reference backend.
    pub fn clarabel_backend(&self) -> Result<ClarabelBackend> {
        ClarabelBackend::new(self.problem.clone())
    }

    /// The clipped LQ law.
    pub fn lq_backend(&self) -> LqBackend {
        LqBackend::new(&self.problem)
    }

    /// Composes a controller from `estimator` and `backend`.
    pub fn controller<E: Estimator, B: MpcBackend>(
        &self,
        estimator: E,
        backend: B,
    ) -> Result<OffsetFreeMpc<E, B>> {
        Ok(Controller::new(estimator, self.targets.clone(), backend)?)
    }
}
