//! The linear loops of the flexible rotor's three controllers with the
//! finite-element plant model against speed.
//!
//! The analysis closes each design's equivalent compensator with the
//! plant's own reduced model ([`FlexibleSpec::plant_bending_modes`](amb_rotor::FlexibleSpec::plant_bending_modes),
//! default 4) and its current loops, discretised at the controller period:
//! the worst damping ratio of all oscillatory poles, that of the bending
//! modes (spillover), and the ISO 14839-3 peak of each axis's sensitivity.
//! It also closes the decentralised per-axis controllers (designed for the
//! rigid rotor with collocated sensors, reading the sensor planes as if
//! they were the bearings).

use amb_core::discretise::zoh;
use amb_core::model::StateSpace;
use nalgebra::{Complex, DMatrix};

use amb_rotor::{rpm_to_rad_s, FlexDesign, RotorControlSpec, SynchronousSpec};

use crate::error::AnalysisError;
use crate::rotor_stability::{
    closed_loop_poles, decentralised_compensator, equivalent, figures, pole_damping, Compensator,
    LoopFigures, SynchronousPoint,
};

/// One design's closed loop with the flexible plant model at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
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
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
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
fn in_band_modes(cfg: &RotorControlSpec) -> Result<usize, AnalysisError> {
    let fe = cfg.fe_rotor()?;
    let (w, _) = amb_plants::flexible::reduction::plane_modes(&fe)?;
    let nyquist = core::f64::consts::PI / cfg.ts();
    Ok(w[2..]
        .iter()
        .take(cfg.flexible.plant_bending_modes)
        .filter(|&&x| x < nyquist)
        .count())
}

/// The first free bending frequency of the FE rotor \[Hz\].
fn first_bending_hz(cfg: &RotorControlSpec) -> Result<f64, AnalysisError> {
    let fe = cfg.fe_rotor()?;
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
pub fn analysis(cfg: &RotorControlSpec, rpms: &[f64]) -> Result<Vec<FlexPoint>, AnalysisError> {
    let ts = cfg.ts();
    let grid = cfg.speed_grid_rpm.clone();
    let plant_modal = cfg.modal(cfg.flexible.plant_bending_modes)?;
    let in_band_modal = cfg.modal(in_band_modes(cfg)?)?;
    let bending_from = 0.8 * first_bending_hz(cfg)?;
    let dec = decentralised_compensator(cfg)?;
    let comps: Vec<Vec<Compensator>> = FlexDesign::ALL
        .iter()
        .map(|&d| {
            cfg.flexible_designs(d)?
                .iter()
                .map(equivalent)
                .collect::<Result<Vec<_>, _>>()
        })
        .collect::<Result<_, AnalysisError>>()?;
    rpms.iter()
        .map(|&rpm| {
            let w = rpm_to_rad_s(rpm);
            let p = zoh(&cfg.lagged(&plant_modal, w)?, ts)?
                .state_space()
                .clone();
            let pb = zoh(&cfg.lagged(&in_band_modal, w)?, ts)?
                .state_space()
                .clone();
            let g = amb_mpc::compose::nearest_index(&grid, rpm, 0);
            let one = |k: &Compensator| -> Result<FlexLoop, AnalysisError> {
                let poles = closed_loop_poles(&p, k)?;
                let band = closed_loop_poles(&pb, k)?;
                let (bending_damping, bending_damping_hz) = band
                    .iter()
                    .filter_map(|&z| pole_damping(z, ts))
                    .filter(|(_, f)| *f >= bending_from)
                    .fold(
                        (f64::INFINITY, f64::NAN),
                        |w, x| if x.0 < w.0 { x } else { w },
                    );
                let in_band = figures(&band, ts);
                let figures = figures(&poles, ts);
                Ok(FlexLoop {
                    in_band,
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

/// The closed loops of the flexible design `which` with the harmonic
/// states of `sync` (unbalance compensation: current-free or centring; or
/// runout rejection) at each of `rpms`, matched (designed and turning at
/// that speed), with the finite-element plant model of the bending modes
/// below Nyquist (as [`FlexLoop::in_band`]: a mode beyond it aliases, and
/// keeps its structural damping whatever the controller does): the worst
/// damping of those poles.
pub fn synchronous_sweep(
    cfg: &RotorControlSpec,
    which: FlexDesign,
    sync: &SynchronousSpec,
    rpms: &[f64],
) -> Result<Vec<SynchronousPoint>, AnalysisError> {
    let ts = cfg.ts();
    let plant_modal = cfg.modal(in_band_modes(cfg)?)?;
    rpms.iter()
        .map(|&rpm| {
            let w = rpm_to_rad_s(rpm);
            let k = equivalent(&cfg.flexible_synchronous_design(which, sync, w)?)?;
            let p = zoh(&cfg.lagged(&plant_modal, w)?, ts)?
                .state_space()
                .clone();
            Ok(SynchronousPoint {
                rpm,
                figures: figures(&closed_loop_poles(&p, &k)?, ts),
            })
        })
        .collect()
}

/// The sweep's worst figures of one controller: over every speed, the
/// spectral radius, the in-band and bending damping ratios, and the
/// sensitivity peak.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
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
