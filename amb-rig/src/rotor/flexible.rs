//! The flexible rotor in the rig: the finite-element plant
//! ([`FlexibleRotorAmb`](amb_plants::flexible::FlexibleRotorAmb)), the two centralised designs it is run with, and
//! their linear closed loops against speed.
//!
//! Both designs are OF-MPCs on the current-loop-lagged model in bearing
//! coordinates with the sensors where they are (20 mm outboard of the
//! actuators by default), scheduled on a speed grid like the rigid
//! rotor's centralised controller; they differ in the prediction model:
//!
//! * `rigid-model`: the rigid-body modes only (the 4-DOF model, its
//!   outputs at the sensor planes), blind to the bending modes;
//! * `flexible-model`: the rigid-body modes and the first two bending
//!   modes of each plane ([`ModalRotor::bearing_lti`]: those below the
//!   Nyquist frequency), so that the predictions, the Kalman filter and
//!   the cost see them, with a weight on the bending rates that damps
//!   them.
//!
//! The analysis also closes the decentralised per-axis controllers
//! (designed for the rigid rotor with collocated sensors, reading the
//! sensor planes as if they were the bearings).
//!
//! The linear analysis closes each design's equivalent compensator with
//! the plant's own reduced model (`[rotor.flexible_control]
//! plant_bending_modes`, default 4) and its current loops, discretised at
//! the controller period: the worst damping ratio of all oscillatory
//! poles, that of the bending modes (spillover), and the ISO 14839-3 peak
//! of each axis's sensitivity.

use amb_core::discretise::zoh;
use amb_core::model::StateSpace;
use amb_mpc::{ActiveSetOfMpc, Formulation, OfMpcDesign, OfMpcSpec, Scheduled};
use amb_plants::flexible::reduction::ModalRotor;
use amb_plants::flexible::{FeRotor, FlexibleAmbConfig};
use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

use super::config::rpm_to_rad_s;
use super::stability::{closed_loop_poles, equivalent, figures, Compensator, LoopFigures};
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

fn modal(cfg: &RigConfig, bending: usize) -> Result<ModalRotor, RigError> {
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
fn lagged(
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

fn designs(cfg: &RigConfig, which: FlexDesign) -> Result<Vec<OfMpcDesign>, RigError> {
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

/// One design's closed loop with the flexible plant model at one speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FlexLoop {
    /// Spectral radius and worst damping of every oscillatory pole, with
    /// every bending mode of the plant model (those above the Nyquist
    /// frequency appear aliased, with their material damping).
    pub figures: LoopFigures,
    /// The same with the plant's modes below the Nyquist frequency only
    /// (the ones a controller at this period can act on).
    pub in_band: LoopFigures,
    /// Smallest damping ratio of the in-band loop's poles at or above 80 %
    /// of the first free bending frequency (the bending modes) \[-\].
    pub bending_damping: f64,
    /// Its frequency \[Hz\].
    pub bending_damping_hz: f64,
    /// Peak of each axis's sensitivity `|S_ii|` up to the Nyquist
    /// frequency, `[x_A, x_B, y_A, y_B]` \[dB\] (ISO 14839-3: zone A below
    /// 9.5 dB); `None` for an unstable loop.
    pub peak_sensitivity_db: Option<[f64; 4]>,
}

/// The three controllers at one speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FlexPoint {
    /// Speed \[rpm\].
    pub rpm: f64,
    /// The four per-axis rigid designs.
    pub decentralised: FlexLoop,
    /// The centralised design on the rigid model.
    pub rigid_model: FlexLoop,
    /// The centralised design on the flexible model.
    pub flexible_model: FlexLoop,
}

/// How many of the plant's bending modes (per plane) lie below the
/// controller's Nyquist frequency (free rotor, at rest).
fn in_band_modes(cfg: &RigConfig) -> Result<usize, RigError> {
    let fe = FeRotor::new(&cfg.rotor.plant.rotor, &cfg.rotor.flexible)?;
    let (w, _) = amb_plants::flexible::reduction::plane_modes(&fe)?;
    let nyquist = core::f64::consts::PI / cfg.controller.ts;
    Ok(w[2..]
        .iter()
        .take(cfg.rotor.flexible_control.plant_bending_modes)
        .filter(|&&x| x < nyquist)
        .count())
}

/// The first free bending frequency of the FE rotor \[Hz\].
fn first_bending_hz(cfg: &RigConfig) -> Result<f64, RigError> {
    let fe = FeRotor::new(&cfg.rotor.plant.rotor, &cfg.rotor.flexible)?;
    let (w, _) = amb_plants::flexible::reduction::plane_modes(&fe)?;
    Ok(w[2] / core::f64::consts::TAU)
}

/// Peak `|S_ii|` of `u = C_k (zI - A_k)^-1 B_y y` on the plant `p`
/// (`y = C (zI - Phi)^-1 Gamma u`), over frequencies up to Nyquist.
fn peak_sensitivity(p: &StateSpace, k: &Compensator, ts: f64) -> [f64; 4] {
    let to_c = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
    let (pa, pb, pc) = (to_c(p.a()), to_c(p.b()), to_c(p.c()));
    let (ka, kb, kc) = (to_c(&k.a), to_c(&k.b_y), to_c(&k.c));
    let nyq = 0.5 / ts;
    let mut peak = [0.0f64; 4];
    for j in 0..400 {
        let f = 1.0 * (nyq / 1.0).powf(j as f64 / 399.0) * 0.999;
        let z = Complex::from_polar(1.0, core::f64::consts::TAU * f * ts);
        let solve = |a: &DMatrix<Complex<f64>>, b: &DMatrix<Complex<f64>>| {
            let n = a.nrows();
            (DMatrix::<Complex<f64>>::identity(n, n) * z - a)
                .lu()
                .solve(b)
        };
        let (Some(gp), Some(gk)) = (solve(&pa, &pb), solve(&ka, &kb)) else {
            continue;
        };
        let plant = &pc * gp;
        let ctrl = &kc * gk;
        // the loop u = K y, y = P u: output sensitivity (I - P K)^-1
        let l = DMatrix::<Complex<f64>>::identity(4, 4) - &plant * ctrl;
        if let Some(s) = l.try_inverse() {
            for (i, pk) in peak.iter_mut().enumerate() {
                *pk = pk.max(s[(i, i)].norm());
            }
        }
    }
    peak.map(|p| 20.0 * p.max(1e-300).log10())
}

/// Both designs closed with the flexible plant model at each speed of
/// `rpms` (each with the grid design nearest to the speed).
pub fn analysis(cfg: &RigConfig, rpms: &[f64]) -> Result<Vec<FlexPoint>, RigError> {
    let ts = cfg.controller.ts;
    let grid = cfg.rotor.speed_grid_rpm.clone();
    let plant_modal = modal(cfg, cfg.rotor.flexible_control.plant_bending_modes)?;
    let in_band_modal = modal(cfg, in_band_modes(cfg)?)?;
    let bending_from = 0.8 * first_bending_hz(cfg)?;
    let dec = super::stability::decentralised_compensator(cfg)?;
    let comps: Vec<Vec<Compensator>> = FlexDesign::ALL
        .iter()
        .map(|&d| {
            designs(cfg, d)?
                .iter()
                .map(equivalent)
                .collect::<Result<Vec<_>, _>>()
        })
        .collect::<Result<_, RigError>>()?;
    rpms.iter()
        .map(|&rpm| {
            let w = rpm_to_rad_s(rpm);
            let p = zoh(&lagged(cfg, &plant_modal, w)?, ts)?
                .state_space()
                .clone();
            let pb = zoh(&lagged(cfg, &in_band_modal, w)?, ts)?
                .state_space()
                .clone();
            let g = amb_mpc::compose::nearest_index(&grid, rpm, 0);
            let one = |k: &Compensator| -> Result<FlexLoop, RigError> {
                let poles = closed_loop_poles(&p, k)?;
                let band = closed_loop_poles(&pb, k)?;
                let (bending_damping, bending_damping_hz) = band
                    .iter()
                    .filter_map(|&z| super::stability::pole_damping(z, ts))
                    .filter(|(_, f)| *f >= bending_from)
                    .fold(
                        (f64::INFINITY, f64::NAN),
                        |w, x| if x.0 < w.0 { x } else { w },
                    );
                let figures = figures(&poles, ts);
                Ok(FlexLoop {
                    in_band: super::stability::figures(&band, ts),
                    bending_damping,
                    bending_damping_hz,
                    peak_sensitivity_db: (figures.spectral_radius < 1.0)
                        .then(|| peak_sensitivity(&p, k, ts)),
                    figures,
                })
            };
            Ok(FlexPoint {
                rpm,
                decentralised: one(&dec)?,
                rigid_model: one(&comps[0][g])?,
                flexible_model: one(&comps[1][g])?,
            })
        })
        .collect()
}

/// The sweep's worst figures of one controller: over every speed, the
/// spectral radius, the in-band and bending damping ratios, and the
/// sensitivity peak.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FlexWorst {
    /// Largest spectral radius \[-\].
    pub spectral_radius: f64,
    /// Smallest in-band damping ratio \[-\], its speed \[rpm\] and
    /// frequency \[Hz\].
    pub in_band_damping: (f64, f64, f64),
    /// Smallest bending-mode damping ratio \[-\] and its speed \[rpm\].
    pub bending_damping: (f64, f64),
    /// Largest sensitivity peak over the axes \[dB\] (`None`: unstable
    /// somewhere).
    pub peak_sensitivity_db: Option<f64>,
}

/// The worst figures of `pick` over `points`.
pub fn worst(points: &[FlexPoint], pick: Pick) -> Option<FlexWorst> {
    let first = points.first()?;
    let mut w = FlexWorst {
        spectral_radius: 0.0,
        in_band_damping: (f64::INFINITY, first.rpm, f64::NAN),
        bending_damping: (f64::INFINITY, first.rpm),
        peak_sensitivity_db: Some(f64::NEG_INFINITY),
    };
    for p in points {
        let l = pick(p);
        w.spectral_radius = w.spectral_radius.max(l.figures.spectral_radius);
        if l.in_band.worst_damping < w.in_band_damping.0 {
            w.in_band_damping = (l.in_band.worst_damping, p.rpm, l.in_band.worst_damping_hz);
        }
        if l.bending_damping < w.bending_damping.0 {
            w.bending_damping = (l.bending_damping, p.rpm);
        }
        w.peak_sensitivity_db = match (w.peak_sensitivity_db, l.peak_sensitivity_db) {
            (Some(a), Some(s)) => Some(s.iter().copied().fold(a, f64::max)),
            _ => None,
        };
    }
    Some(w)
}

/// Picks one controller's loop out of a [`FlexPoint`].
pub type Pick = fn(&FlexPoint) -> &FlexLoop;

/// The three controllers of a [`FlexPoint`], with their names.
pub const CONTROLLERS: [(&str, Pick); 3] = [
    ("decentralised", |p| &p.decentralised),
    ("rigid-model", |p| &p.rigid_model),
    ("flexible-model", |p| &p.flexible_model),
];
