//! Building the paper's controller (or the plain MPC) from a [`RigConfig`].

use amb_core::augment::AugmentedModel;
use amb_core::discretise::zoh;
use amb_core::traits::MpcBackend;
use amb_estimators::SteadyStateKalman;
use amb_mpc::{MpcDesign, OffsetFreeMpc};
use amb_plants::one_dof::OneDofParams;

use crate::config::RigConfig;
use crate::error::RigError;

/// Which controller a run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControllerKind {
    /// The offset-free MPC (targets from eq 17, `d_hat` in the prediction).
    OfMpc,
    /// The paper's plain MPC of Fig. 5b (targets at the origin, no disturbance).
    Mpc,
}

impl ControllerKind {
    /// The name used on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Self::OfMpc => "of-mpc",
            Self::Mpc => "mpc",
        }
    }
}

/// Which MPC backend a run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BackendKind {
    /// The exact active-set backend.
    Fast,
    /// clarabel.
    Clarabel,
}

impl BackendKind {
    /// The name used on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Self::Fast => "fast",
            Self::Clarabel => "clarabel",
        }
    }
}

/// The rig's controller: Kalman predictor, eq (17) targets, a boxed backend.
pub type RigController = OffsetFreeMpc<SteadyStateKalman, Box<dyn MpcBackend>>;

/// The design pieces: the augmented model, the Kalman predictor and the MPC
/// design, from the nominal model (eq 7 with Table 1's `k_i`, `k_q`) at
/// `controller.ts`.
pub fn design(
    cfg: &RigConfig,
    kind: ControllerKind,
) -> Result<(AugmentedModel, SteadyStateKalman, MpcDesign), RigError> {
    design_for(&cfg.params(), cfg, kind, cfg.controller.u_max)
}

/// [`design`] for another single axis `params` (e.g. one axis of the 4-DOF
/// rotor on its share of the mass) with the input bound `|u| <= u_max` \[A\]
/// and the `[controller]` weights of `cfg`.
pub fn design_for(
    params: &OneDofParams,
    cfg: &RigConfig,
    kind: ControllerKind,
    u_max: f64,
) -> Result<(AugmentedModel, SteadyStateKalman, MpcDesign), RigError> {
    let model = params.linear_model()?;
    let aug = AugmentedModel::new(zoh(&model, cfg.controller.ts)?)?;
    let kalman = SteadyStateKalman::new(&aug, cfg.kalman_settings())?;
    let mut settings = cfg.mpc_settings();
    settings.u_min.fill(-u_max);
    settings.u_max.fill(u_max);
    if kind == ControllerKind::Mpc {
        settings = settings.plain();
    }
    let mpc = MpcDesign::new(&aug, settings)?;
    Ok((aug, kalman, mpc))
}

/// Designs the controller; a failed solve falls back to the saturated LQ
/// law (and the period status says so).
pub fn build(
    cfg: &RigConfig,
    kind: ControllerKind,
    backend: BackendKind,
) -> Result<RigController, RigError> {
    let (_, kalman, design) = design(cfg, kind)?;
    let backend: Box<dyn MpcBackend> = match backend {
        BackendKind::Fast => Box::new(design.active_set_backend()?),
        BackendKind::Clarabel => Box::new(design.clarabel_backend()?),
    };
    Ok(design
        .controller(kalman, backend)?
        .with_fallback(design.lq_backend())?)
}
