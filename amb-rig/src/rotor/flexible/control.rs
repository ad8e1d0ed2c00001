//! `[rotor.flexible_control]`, the two designs and their scheduled
//! controllers.

use amb_mpc::{ActiveSetOfMpc, Formulation, OfMpcDesign, OfMpcSpec, Scheduled};
use amb_plants::flexible::reduction::ModalRotor;
use amb_plants::flexible::{FeRotor, FlexibleAmbConfig};
use serde::{Deserialize, Serialize};

use crate::config::{bad, ConfigError, RigConfig};
use crate::controller::rotor_spec;
use crate::error::RigError;

/// `[rotor.flexible_control]`: how many bending modes the flexible plant
/// and the flexible design keep, and the design's weights on them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FlexibleControl {
    /// Bending modes per plane in the plant and in the analysis' plant
    /// model (default 4).
    pub plant_bending_modes: usize,
    /// Bending modes per plane in the flexible design's model (default 2:
    /// the ones below the Nyquist frequency of the 0.2 ms period).
    pub model_bending_modes: usize,
    /// State weights on each bending mode's amplitude and its rate
    /// `[b, b']` (default `[0, 5e3]`, in `1/m^2`, `s^2/m^2`: damping, no
    /// stiffness).
    pub q_bending: [f64; 2],
    /// Process-noise variances on them `[b, b']` (default `[1e-12, 1e-3]`
    /// in `m^2`, `(m/s)^2`). More (a faster filter) damps the bending modes
    /// more in the linear loop but passes more sensor noise to the
    /// currents: at `1e-1` the rotor no longer lifts off cleanly.
    pub w_bending: [f64; 2],
    /// Process-noise variance of the disturbance forces \[N^2\] (default
    /// 100; `[rotor.centralised]`'s 1 leaves a slow pole, 87 ms, between
    /// the static bending and the load estimate).
    pub w_disturbance: f64,
}

impl Default for FlexibleControl {
    fn default() -> Self {
        Self {
            plant_bending_modes: 4,
            model_bending_modes: 2,
            q_bending: [0.0, 5e3],
            w_bending: [1e-12, 1e-3],
            w_disturbance: 100.0,
        }
    }
}

impl FlexibleControl {
    pub(crate) fn validate(&self) -> Result<(), ConfigError> {
        if !(1..=20).contains(&self.plant_bending_modes) {
            return Err(bad(
                "rotor.flexible_control.plant_bending_modes",
                self.plant_bending_modes.to_string(),
                "must be in 1..=20",
            ));
        }
        if self.model_bending_modes > self.plant_bending_modes {
            return Err(bad(
                "rotor.flexible_control.model_bending_modes",
                self.model_bending_modes.to_string(),
                "must be at most plant_bending_modes (the model cannot have modes the plant lacks)",
            ));
        }
        for (key, v) in [
            ("rotor.flexible_control.q_bending", self.q_bending),
            ("rotor.flexible_control.w_bending", self.w_bending),
        ] {
            if v.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
                return Err(bad(
                    key,
                    format!("{v:?}"),
                    "entries must be finite and >= 0",
                ));
            }
        }
        if !(self.w_disturbance.is_finite() && self.w_disturbance > 0.0) {
            return Err(bad(
                "rotor.flexible_control.w_disturbance",
                self.w_disturbance.to_string(),
                "must be finite and > 0 N^2",
            ));
        }
        Ok(())
    }
}

/// The two designs run on the flexible rotor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlexDesign {
    /// Rigid-body modes only.
    RigidModel,
    /// Rigid-body modes and `model_bending_modes` bending modes.
    FlexibleModel,
}

impl FlexDesign {
    /// Both, in report order.
    pub const ALL: [FlexDesign; 2] = [FlexDesign::RigidModel, FlexDesign::FlexibleModel];

    /// The name in JSON, file names and plots.
    pub fn name(self) -> &'static str {
        match self {
            Self::RigidModel => "rigid-model",
            Self::FlexibleModel => "flexible-model",
        }
    }

    fn bending(self, cfg: &RigConfig) -> usize {
        match self {
            Self::RigidModel => 0,
            Self::FlexibleModel => cfg.rotor.flexible_control.model_bending_modes,
        }
    }
}

/// The plant of the flexible scenarios: `rigid` (loads, spin, start) with
/// `[rotor.flexible]`'s shaft.
pub fn plant_config(
    cfg: &RigConfig,
    rigid: amb_plants::rotor::RotorAmbConfig,
) -> FlexibleAmbConfig {
    FlexibleAmbConfig {
        rigid,
        shaft: cfg.rotor.flexible,
        bending_modes: cfg.rotor.flexible_control.plant_bending_modes,
    }
}

pub(super) fn modal(cfg: &RigConfig, bending: usize) -> Result<ModalRotor, RigError> {
    let fe = FeRotor::new(&cfg.rotor.plant.rotor, &cfg.rotor.flexible)?;
    let s = &cfg.rotor.flexible;
    Ok(ModalRotor::new(
        &fe,
        bending,
        s.mass_damping,
        s.stiffness_damping,
    )?)
}

/// The spec of a model with `bending` modes a plane: `[rotor.centralised]`'s
/// per-axis weights on `s, v, i` (its current-loop model), the bending
/// weights on `b, b'` and the disturbance noise of
/// `[rotor.flexible_control]`.
fn spec(cfg: &RigConfig, bending: usize) -> OfMpcSpec {
    let c = &cfg.rotor.centralised;
    let fc = &cfg.rotor.flexible_control;
    let (qs, qv, qi) = (c.q[0], c.q[1], c.q.get(2).copied().unwrap_or(0.0));
    let (ws, wv) = (c.w[0], c.w[1]);
    let wi = if c.w.len() == 4 { c.w[2] } else { 1e-6 };
    let wd = fc.w_disturbance;
    let rep = |v: f64, n: usize| std::iter::repeat_n(v, n);
    let b = 2 * bending;
    let q = rep(qs, 4)
        .chain(rep(fc.q_bending[0], b))
        .chain(rep(qv, 4))
        .chain(rep(fc.q_bending[1], b))
        .chain(rep(qi, 4))
        .collect();
    let w = rep(ws, 4)
        .chain(rep(fc.w_bending[0], b))
        .chain(rep(wv, 4))
        .chain(rep(fc.w_bending[1], b))
        .chain(rep(wi, 4))
        .chain(rep(wd, 4))
        .collect();
    OfMpcSpec {
        q,
        w,
        ..rotor_spec(cfg)
    }
}

/// The model with the current loops the designs and the analysis use:
/// `m` at `omega` \[rad/s\] in bearing coordinates, lagged.
pub(super) fn lagged(
    cfg: &RigConfig,
    m: &ModalRotor,
    omega: f64,
) -> Result<amb_core::model::ContinuousLti, RigError> {
    let p = &cfg.rotor.plant.actuator;
    Ok(
        m.bearing_lti(omega, p.force_current_factor, p.negative_stiffness)?
            .with_input_lag(cfg.rotor.plant.current_loop_lag())?,
    )
}

pub(super) fn designs(cfg: &RigConfig, which: FlexDesign) -> Result<Vec<OfMpcDesign>, RigError> {
    let bending = which.bending(cfg);
    let m = modal(cfg, bending)?;
    let spec = spec(cfg, bending);
    cfg.rotor
        .speed_grid()
        .iter()
        .map(|&w| {
            Ok(spec.design(
                &lagged(cfg, &m, w)?,
                cfg.rotor.plant.actuator.nominal_gap,
                Formulation::OffsetFree,
            )?)
        })
        .collect()
}

/// The scheduled controller of `which` (one design per grid speed).
pub fn controller(
    cfg: &RigConfig,
    which: FlexDesign,
) -> Result<Scheduled<ActiveSetOfMpc>, RigError> {
    let ctl = designs(cfg, which)?
        .iter()
        .map(OfMpcDesign::controller)
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Scheduled::new(cfg.rotor.speed_grid(), ctl)?)
}
