//! Frequency-domain analysis of a designed 1-DOF loop: the
//! unconstrained OF-MPC with its Kalman predictor as an LTI compensator,
//! the loop with the plant's nominal model including the current loop and
//! the sample-and-hold, sensitivity peak and zone (ISO 14839-3 style),
//! margins, and a simulated sine injection at the sensor output of the
//! nonlinear rig that measures `S` from time data.

use std::f64::consts::PI;

use amb_core::discretise::zoh;
use amb_core::frequency::{log_space, margins, siso_response};
use amb_core::model::{ContinuousLti, StateSpace};
use amb_core::structure::spectral_radius;
use amb_core::traits::Plant;
use amb_mpc::analysis::EquivalentCompensator;
use amb_mpc::OfMpcDesign;
use amb_plants::one_dof::{OneDofAmb, OneDofConfig};
use nalgebra::{Complex, DMatrix, DVector};

use crate::error::AnalysisError;

/// Zone limits of the peak output sensitivity (linear): A/B, B/C, C/D. The
/// commonly cited ISO 14839-3 values; configurable because the standard's
/// text is not reproduced here.
pub const ZONE_LIMITS: [f64; 3] = [3.0, 4.0, 5.0];

/// The zone of a peak sensitivity for the given limits.
pub fn zone(peak: f64, limits: [f64; 3]) -> &'static str {
    if peak < limits[0] {
        "A"
    } else if peak < limits[1] {
        "B"
    } else if peak < limits[2] {
        "C"
    } else {
        "D"
    }
}

/// One frequency point of the analytic loop.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct FrequencyPoint {
    /// Frequency \[Hz\].
    pub f_hz: f64,
    /// `|L|` \[dB\].
    pub loop_db: f64,
    /// `arg L` \[deg\].
    pub loop_phase_deg: f64,
    /// `|S|` \[dB\].
    pub sensitivity_db: f64,
    /// `|T|` \[dB\].
    pub complementary_db: f64,
}

/// One measured point of the injection.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct InjectionPoint {
    /// Frequency \[Hz\].
    pub f_hz: f64,
    /// `|S|` estimated from the simulated time data \[dB\].
    pub measured_db: f64,
    /// Analytic `|S|` at the same frequency \[dB\].
    pub analytic_db: f64,
}

/// The analysis of one design (`amb-rig analyse --json` prints it).
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct AnalysisReport {
    /// Controller sample time \[s\].
    pub ts_s: f64,
    /// Peak `|S|` (linear).
    pub peak_sensitivity: f64,
    /// Peak `|S|` \[dB\].
    pub peak_sensitivity_db: f64,
    /// Frequency of the peak \[Hz\].
    pub peak_frequency_hz: f64,
    /// Zone of the peak (A-D).
    pub zone: String,
    /// Zone limits used (linear).
    pub zone_limits: [f64; 3],
    /// Upper gain margin \[dB\].
    pub gain_margin_db: Option<f64>,
    /// Lower gain margin \[dB\] (the loop needs at least this much gain).
    pub lower_gain_margin_db: Option<f64>,
    /// Phase margin \[deg\].
    pub phase_margin_deg: Option<f64>,
    /// Gain crossover \[Hz\].
    pub crossover_hz: Option<f64>,
    /// Spectral radius of the closed loop (< 1: stable).
    pub closed_loop_radius: f64,
    /// Closed-loop current-loop time constant used in the plant model \[s\].
    pub current_loop_tau_s: f64,
    /// The analytic curves.
    pub frequency_response: Vec<FrequencyPoint>,
    /// The injection measurement.
    pub injection: Vec<InjectionPoint>,
    /// Largest |measured - analytic| \[dB\] at injection points away from the
    /// peak (outside 0.7-1.4 times the peak frequency).
    pub injection_max_deviation_db: f64,
}

/// The nominal plant from control-current reference to displacement with
/// the closed current loop as a first-order lag `1 / (1 + s L0/K_p)`
/// (the PI zero cancels the coil pole), discretised with the controller's
/// zero-order hold.
fn plant_with_current_loop(
    plant: &OneDofConfig,
    ts: f64,
) -> Result<(StateSpace, f64), AnalysisError> {
    let p = &plant.params;
    let tau = p.coil_inductance / plant.current_loop.kp;
    let (m, ki, kq) = (p.mass, p.force_current_factor, p.negative_stiffness);
    let a = DMatrix::from_row_slice(
        3,
        3,
        &[0.0, 1.0, 0.0, kq / m, 0.0, ki / m, 0.0, 0.0, -1.0 / tau],
    );
    let b = DMatrix::from_row_slice(3, 1, &[0.0, 0.0, 1.0 / tau]);
    let c = DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]);
    let ss = StateSpace::without_disturbance(a, b, c)?;
    let d = zoh(&ContinuousLti::new(ss), ts)?;
    Ok((d.state_space().clone(), tau))
}

/// The loop's pieces: discrete plant and compensator.
pub struct Loop {
    plant: StateSpace,
    comp: EquivalentCompensator,
    ts: f64,
    tau: f64,
}

impl Loop {
    /// The loop of `design` (its period) with `plant`'s nominal model and
    /// current loop.
    pub fn new(plant: &OneDofConfig, design: &OfMpcDesign) -> Result<Self, AnalysisError> {
        let ts = design.model.ts();
        let d = design;
        let comp = EquivalentCompensator::new(
            &d.model,
            d.kalman.design().predictor_gain(),
            d.mpc.target_calculator(),
            d.mpc.problem(),
        )?;
        let (plant, tau) = plant_with_current_loop(plant, ts)?;
        Ok(Self {
            plant,
            comp,
            ts,
            tau,
        })
    }

    /// Loop transfer `L = -G K` at `f` \[Hz\] (negative feedback, `S = 1/(1+L)`).
    pub fn loop_at(&self, f: f64) -> Complex<f64> {
        let w = 2.0 * PI * f;
        let g = siso_response(
            self.plant.a(),
            self.plant.b(),
            self.plant.c(),
            0.0,
            self.ts,
            w,
        );
        let k = siso_response(&self.comp.a, &self.comp.b_y, &self.comp.c, 0.0, self.ts, w);
        -(g * k)
    }

    /// Spectral radius of the sampled closed loop.
    pub fn closed_loop_radius(&self) -> Result<f64, AnalysisError> {
        let (np, nk) = (self.plant.a().nrows(), self.comp.a.nrows());
        let mut m = DMatrix::zeros(np + nk, np + nk);
        m.view_mut((0, 0), (np, np)).copy_from(self.plant.a());
        m.view_mut((0, np), (np, nk))
            .copy_from(&(self.plant.b() * &self.comp.c));
        m.view_mut((np, 0), (nk, np))
            .copy_from(&(&self.comp.b_y * self.plant.c()));
        m.view_mut((np, np), (nk, nk)).copy_from(&self.comp.a);
        Ok(spectral_radius(&m)?)
    }
}

fn db(x: f64) -> f64 {
    20.0 * x.log10()
}

/// Measures `|S|` at `f` \[Hz\] by injecting `amp` \[m\] at the sensor output of
/// the nonlinear rig `plant` (noise off) run by `design`'s controller, and
/// correlating the signal the controller sees with the injection over
/// whole periods.
pub fn inject(
    plant: &OneDofConfig,
    design: &OfMpcDesign,
    f: f64,
    amp: f64,
) -> Result<f64, AnalysisError> {
    let ts = design.model.ts();
    let mut ctl = design.controller()?;
    let mut plant_cfg = plant.clone();
    plant_cfg.sensor.noise_rms = 0.0;
    let mut plant = OneDofAmb::new(plant_cfg)?;
    let period = 1.0 / f;
    let settle = (8.0 * period).max(0.1);
    let cycles = (0.2 / period).ceil().max(10.0);
    let t_end = settle + cycles * period;
    let steps = (t_end / ts).round() as usize;
    let (r, mut y, mut u) = (DVector::zeros(1), DVector::zeros(1), DVector::zeros(1));
    let w = 2.0 * PI * f;
    let (mut xn, mut xy) = (Complex::new(0.0, 0.0), Complex::new(0.0, 0.0));
    for k in 0..steps {
        let t = k as f64 * ts;
        plant.measure(&mut y);
        let n = amp * (w * t).sin();
        y[0] += n;
        let _ = ctl.step(&r, &y, &mut u);
        if t >= settle {
            let e = Complex::from_polar(1.0, -w * t);
            xn += e * n;
            xy += e * y[0];
        }
        if plant.step(&u, ts).touchdown {
            return Err(AnalysisError::Experiment(format!(
                "sine injection at {f} Hz: the rig touched down"
            )));
        }
    }
    Ok((xy / xn).norm())
}

/// The full analysis of `design` (an offset-free design) on `plant`.
pub fn analyse(
    plant: &OneDofConfig,
    design: &OfMpcDesign,
) -> Result<AnalysisReport, AnalysisError> {
    let lp = Loop::new(plant, design)?;
    let ts = design.model.ts();
    let nyquist = 0.5 / ts;
    let f = log_space(1.0, 0.995 * nyquist, 600);
    let l: Vec<Complex<f64>> = f.iter().map(|&x| lp.loop_at(x)).collect();
    let one = Complex::new(1.0, 0.0);
    let s: Vec<f64> = l.iter().map(|&x| (one / (one + x)).norm()).collect();
    let (k_peak, peak) =
        s.iter().copied().enumerate().fold(
            (0, 0.0f64),
            |acc, (k, v)| if v > acc.1 { (k, v) } else { acc },
        );
    let m = margins(&f, &l);
    let frequency_response = f
        .iter()
        .zip(&l)
        .map(|(&hz, &x)| FrequencyPoint {
            f_hz: hz,
            loop_db: db(x.norm()),
            loop_phase_deg: x.arg().to_degrees(),
            sensitivity_db: db((one / (one + x)).norm()),
            complementary_db: db((x / (one + x)).norm()),
        })
        .collect();
    let f_peak = f[k_peak];
    let mut injection = Vec::new();
    for hz in log_space(5.0, 0.8 * nyquist, 14) {
        let measured = inject(plant, design, hz, 2e-6)?;
        let analytic = (one / (one + lp.loop_at(hz))).norm();
        injection.push(InjectionPoint {
            f_hz: hz,
            measured_db: db(measured),
            analytic_db: db(analytic),
        });
    }
    let injection_max_deviation_db = injection
        .iter()
        .filter(|p| p.f_hz < 0.7 * f_peak || p.f_hz > 1.4 * f_peak)
        .map(|p| (p.measured_db - p.analytic_db).abs())
        .fold(0.0, f64::max);
    Ok(AnalysisReport {
        ts_s: ts,
        peak_sensitivity: peak,
        peak_sensitivity_db: db(peak),
        peak_frequency_hz: f_peak,
        zone: zone(peak, ZONE_LIMITS).into(),
        zone_limits: ZONE_LIMITS,
        gain_margin_db: m.gain_margin_db,
        lower_gain_margin_db: m.lower_gain_margin_db,
        phase_margin_deg: m.phase_margin_deg,
        crossover_hz: m.crossover_hz,
        closed_loop_radius: lp.closed_loop_radius()?,
        current_loop_tau_s: lp.tau,
        frequency_response,
        injection,
        injection_max_deviation_db,
    })
}
