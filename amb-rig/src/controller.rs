//! Building the paper's controller (or the plain MPC) from a [`RigConfig`]
//! through the library's one design pipeline ([`OfMpcSpec::design`]).

use amb_core::traits::{Control, MpcBackend};
use amb_estimators::SteadyStateKalman;
use std::collections::BTreeMap;

use amb_core::nonlinear::Rk4;
use amb_mpc::nonlinear::NonlinearOfMpc;
use amb_mpc::{DesignArtefact, OfMpcDesign, OfMpcSpec, OffsetFreeMpc};
use amb_plants::one_dof::OneDofPrediction;

use crate::config::RigConfig;
use crate::error::RigError;

/// Which controller a run uses: `--controller`, else `[controller] kind`
/// (the library's [`amb_mpc::ControllerKind`]).
pub use amb_mpc::ControllerKind;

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

/// Which code runs the controller's period.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Runtime {
    /// The std controller of `amb-mpc` (nalgebra, heap buffers).
    #[default]
    Std,
    /// The exported design on the `no_std` run time of `amb-embedded`, the
    /// code a controller board runs (active set only; the paper's shape,
    /// N = 12).
    Embedded,
    /// [`Embedded`](Self::Embedded) in single precision
    /// (`amb_embedded::Design<.., f32>`, as on a single-precision FPU).
    EmbeddedF32,
}

impl Runtime {
    /// The name used on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Self::Std => "std",
            Self::Embedded => "embedded",
            Self::EmbeddedF32 => "embedded-f32",
        }
    }
}

/// The rig's controller: Kalman predictor, eq (17) targets, a boxed backend
/// (`Send`: the controller may move to another thread, e.g. with the
/// Python GIL released).
pub type RigController = OffsetFreeMpc<SteadyStateKalman, Box<dyn MpcBackend + Send>>;

/// The design of the 1-DOF rig: the pipeline on the nominal model (eq 7
/// with Table 1's `k_i`, `k_q`) with the `[controller]` section; readings
/// beyond the air gap are rejected.
pub fn design(cfg: &RigConfig, kind: ControllerKind) -> Result<OfMpcDesign, RigError> {
    Ok(cfg.controller.design(
        &cfg.params().linear_model()?,
        cfg.plant.params.nominal_gap,
        kind.formulation(),
    )?)
}

/// The `[controller]` spec with the rotor's input bound `rotor.u_max`.
pub fn rotor_spec(cfg: &RigConfig) -> OfMpcSpec {
    OfMpcSpec {
        u_max: cfg.rotor.u_max,
        ..cfg.controller.clone()
    }
}

/// The nonlinear OF-MPC of the 1-DOF rig: eq (2) of the rig's parameters
/// at the design bias (one RK4 step a period, the coil switch-off as the
/// plant has it) with the `[controller]` weights, noise and bound
/// ([`NonlinearOfMpc::from_spec`]), and the configuration's OF-MPC as its
/// fallback.
pub fn nonlinear(cfg: &RigConfig) -> Result<NonlinearOfMpc<Rk4<OneDofPrediction>>, RigError> {
    let p = cfg.params();
    let model = Rk4::new(
        OneDofPrediction::new(&p, p.bias_current, None)?,
        cfg.controller.ts,
        1,
    )?;
    let fallback = build(cfg, ControllerKind::OfMpc, BackendKind::Fast)?;
    Ok(NonlinearOfMpc::from_spec(
        model,
        &cfg.controller,
        cfg.plant.params.nominal_gap,
        Box::new(fallback),
    )?)
}

/// Designs the linear controller (the OF-MPC or the plain MPC; the
/// nonlinear one is [`nonlinear`]); a failed solve falls back to the
/// saturated LQ law (and the period status says so).
pub fn build(
    cfg: &RigConfig,
    kind: ControllerKind,
    backend: BackendKind,
) -> Result<RigController, RigError> {
    if kind == ControllerKind::Nonlinear {
        return Err(RigError::Unsupported(
            "the nonlinear OF-MPC is not a linear design: build it with controller::nonlinear"
                .into(),
        ));
    }
    let d = design(cfg, kind)?;
    let backend: Box<dyn MpcBackend + Send> = match backend {
        BackendKind::Fast => Box::new(d.mpc.active_set_backend()?),
        BackendKind::Clarabel => Box::new(d.mpc.clarabel_backend()?),
    };
    Ok(d.controller_with(backend)?)
}

/// The controller of a run on `runtime`: [`build`] for the std run time;
/// for the embedded one the design exported as bytes
/// ([`artefact`]) and loaded by `amb-embedded`, which runs
/// the active set (`backend` must be [`BackendKind::Fast`]) and is compiled
/// for the paper's shape with N = 12, with its constant disturbance state
/// alone or with one harmonic pair.
pub fn build_control(
    cfg: &RigConfig,
    kind: ControllerKind,
    backend: BackendKind,
    runtime: Runtime,
) -> Result<Box<dyn Control>, RigError> {
    if kind == ControllerKind::Nonlinear {
        if backend != BackendKind::Fast || runtime != Runtime::Std {
            return Err(RigError::Unsupported(
                "--controller nonlinear runs its own active set on the std run time: drop --backend / --runtime".into(),
            ));
        }
        return Ok(Box::new(nonlinear(cfg)?));
    }
    match runtime {
        Runtime::Std => Ok(Box::new(build(cfg, kind, backend)?)),
        Runtime::Embedded | Runtime::EmbeddedF32 => {
            if backend != BackendKind::Fast {
                return Err(RigError::Unsupported(
                    "--runtime embedded runs its own active set: drop --backend clarabel".into(),
                ));
            }
            if cfg.controller.horizon != 12 {
                return Err(RigError::Unsupported(format!(
                    "--runtime embedded is built for the paper's horizon N = 12 (amb_embedded::PaperDesign), controller.horizon is {}",
                    cfg.controller.horizon
                )));
            }
            embedded(&artefact(cfg, kind)?, runtime)
        }
    }
}

/// The exported design `a` on the embedded run time (`runtime`: f64 or
/// f32) as a [`Control`]: the paper's rig with one constant disturbance
/// state (nd 1), or with one harmonic pair besides (nd 3, f64 only), at
/// N = 12.
pub fn embedded(a: &DesignArtefact, runtime: Runtime) -> Result<Box<dyn Control>, RigError> {
    if a.dims.nx != 2 || a.dims.nu != 1 || a.dims.ny != 1 || a.horizon != 12 {
        return Err(RigError::Unsupported(format!(
            "the embedded run time is built for the 1-DOF rig at N = 12 (nx 2, nu 1, ny 1); this design has nx {}, nu {}, ny {}, N {}",
            a.dims.nx, a.dims.nu, a.dims.ny, a.horizon
        )));
    }
    let bytes = a.to_bytes();
    match (a.dims.nd, runtime) {
        (1, Runtime::EmbeddedF32) => Ok(Box::new(
            amb::deploy::EmbeddedPaperControlF32::from_bytes(&bytes)?,
        )),
        (_, Runtime::EmbeddedF32) => Err(RigError::Unsupported(format!(
            "--runtime embedded-f32 is built for the paper's rig with one constant disturbance state (nd 1); this design has nd {}",
            a.dims.nd
        ))),
        (1, _) => Ok(Box::new(amb::deploy::EmbeddedPaperControl::from_bytes(
            &bytes,
        )?)),
        (3, _) => Ok(Box::new(amb::deploy::EmbeddedHarmonicControl::from_bytes(
            &bytes,
        )?)),
        (nd, _) => Err(RigError::Unsupported(format!(
            "--runtime embedded is built for the paper's rig with one constant disturbance state, or with one harmonic pair besides (nd 1 or 3); this design has nd {nd}"
        ))),
    }
}

/// The bias currents \[A\] of the bias-scheduled designs (Fig. 5's range).
pub const BIAS_GRID: [f64; 5] = [0.3, 0.4, 0.5, 0.6, 0.7];

/// A bank of `kind` designs, one per bias of [`BIAS_GRID`], switched on the
/// plant's bias current without a bump ([`amb_mpc::Scheduled`]: the
/// estimate and the last input carry over). The design at bias `i0` scales
/// the configured `k_i` and `k_q` (Table 1's, at `plant.params.bias_current`)
/// as eq (2)'s linearisation does: `k_i ~ i0`, `k_q ~ i0^2`.
pub fn bias_scheduled(
    cfg: &RigConfig,
    kind: ControllerKind,
) -> Result<amb_mpc::Scheduled<amb_mpc::ActiveSetOfMpc>, RigError> {
    let p = &cfg.plant.params;
    let designs = BIAS_GRID
        .iter()
        .map(|&i0| {
            let mut c = cfg.clone();
            let scale = i0 / p.bias_current;
            c.plant.params.force_current_factor = p.force_current_factor * scale;
            c.plant.params.negative_stiffness = p.negative_stiffness * scale * scale;
            Ok(design(&c, kind)?.controller()?)
        })
        .collect::<Result<Vec<_>, RigError>>()?;
    Ok(amb_mpc::Scheduled::new(BIAS_GRID.to_vec(), designs)?)
}

/// The artefact of the configuration's design (`kind`: the OF-MPC or the
/// plain MPC), with the plant parameters and the spec as provenance.
pub fn artefact(cfg: &RigConfig, kind: ControllerKind) -> Result<DesignArtefact, RigError> {
    let design = design(cfg, kind)?;
    let mut plant = BTreeMap::new();
    if let Ok(serde_json::Value::Object(map)) = serde_json::to_value(cfg.plant.params) {
        for (k, v) in map {
            if let Some(x) = v.as_f64() {
                plant.insert(k, x);
            }
        }
    }
    Ok(DesignArtefact::new(
        &design,
        cfg.controller.ts,
        Some(cfg.controller.clone()),
        plant,
    )?)
}
