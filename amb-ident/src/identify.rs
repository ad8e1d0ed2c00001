//! Commissioning: identify the bearing's force-current factor `k_i` and
//! negative stiffness `k_q` (and the moving mass, where a known force acts)
//! from closed-loop data.
//!
//! The model is eq (2) linearised at the centre, `m q'' = k_q q + k_i i_c +
//! F`. Differentiating noisy samples is hopeless at 5 kHz, so the fit uses
//! state-variable filters (Young's method): the measurement `y`, the control
//! current `i_c` and the known force `F` all pass through the same
//! low-pass `F(s) = w_f^3 / (s + w_f)^3` (ZOH-discretised), whose states
//! give the filtered signal and its first two derivatives; the model then
//! holds between the filtered signals,
//! `(s^2 F) y = (k_q/m) (F y) + (k_i/m) (F i_c) + (1/m) (F F)`, and least
//! squares give the three ratios (two, with the mass from the
//! configuration, when no known force varies). In closed loop the feedback
//! puts the sensor noise into the current, which biases least squares;
//! when the excitation is recorded (`i_d_a`) the fit uses instrumental
//! variables built from it and the known force instead, which the noise
//! does not reach. The 95 % confidence intervals come from the spread of
//! the estimates over ten interleaved blocks of 50 ms chunks (Student's t
//! with 9 degrees of freedom), which holds however coloured the residual
//! is.
//!
//! Input ([`Trace`]): time, measurement, and the control current either as
//! the reference `u` plus an optional excitation added to it (held over
//! each period and passed through the closed current loop's lag `L0 / K_p`
//! of the plant configuration), or as the coil currents (`i_c = (i1 - i2) /
//! 2`, used when they are recorded); optionally the known force.
//!
//! Both estimates are solved through a QR factorisation of the
//! (column-scaled) instruments, never through normal equations:
//! `theta = (Q' Phi)^-1 Q' y` with `Z = Q R`, which is least squares when
//! the regressors are their own instruments (`Z = Phi`).

use amb_plants::one_dof::OneDofConfig;
use nalgebra::{DMatrix, DVector, Vector3};

use crate::error::IdentError;
use crate::trace::Trace;

/// Corner of the state-variable filters \[Hz\].
pub const FILTER_HZ: f64 = 40.0;
/// Blocks of the confidence intervals, and Student's t(0.975, blocks - 1).
const BLOCKS: usize = 10;
const T_975_9: f64 = 2.262;

/// The identified values (named as in the plant configuration) with their
/// 95 % confidence half-widths; `amb-rig identify --json` prints it.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Identified {
    /// `k_i` \[N/A\].
    pub force_current_factor: f64,
    /// Half-width of its 95 % confidence interval \[N/A\].
    pub force_current_factor_ci95: f64,
    /// `k_q` \[N/m\].
    pub negative_stiffness: f64,
    /// Half-width of its 95 % confidence interval \[N/m\].
    pub negative_stiffness_ci95: f64,
    /// The moving mass \[kg\]: identified when a known force varies in the
    /// data, else the configuration's.
    pub mass: f64,
    /// Half-width of its 95 % confidence interval \[kg\] (`null`: taken
    /// from the configuration).
    pub mass_ci95: Option<f64>,
    /// `identified` or `configuration`.
    pub mass_source: &'static str,
    /// The configuration's (design model's) values, for comparison.
    pub configured: Configured,
    /// Which columns gave the control current.
    pub current_from: &'static str,
    /// Rows used (after the filters settle; rows with a non-finite value
    /// and their filter transients are left out).
    pub rows_used: usize,
    /// Corner of the state-variable filters \[Hz\].
    pub filter_hz: f64,
    /// RMS of the fit's residual over the RMS of `(s^2 F) y` (0: exact).
    pub relative_residual: f64,
    /// Condition number of the column-scaled system the estimate solves
    /// (largest over smallest singular value) \[-\]: near 1 the data separate
    /// the parameters well, above about 1e6 they barely do; above
    /// [`MAX_CONDITION`] the fit is refused.
    pub condition_number: f64,
}

/// The largest condition number of a fit that is reported; a worse one is
/// [`IdentError::Unidentifiable`] (in double precision its estimates carry
/// no significant digit beyond the fourth).
pub const MAX_CONDITION: f64 = 1e12;

/// An estimate and the condition number of the system it solved.
struct Fit {
    theta: Vec<f64>,
    condition: f64,
}

/// The configured values next to the identified ones.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Configured {
    /// The configuration's `force_current_factor` \[N/A\].
    pub force_current_factor: f64,
    /// The configuration's `negative_stiffness` \[N/m\].
    pub negative_stiffness: f64,
    /// The configuration's `mass` \[kg\].
    pub mass: f64,
}

/// The third-order state-variable filter, discretised exactly for an input
/// held over each period (ZOH) or linear between samples (first-order
/// hold): `x(k+1) = A x(k) + B s(k) + B1 (s(k+1) - s(k))` with
/// `x = [F s, s F s, s^2 F s]`, optionally behind a first-order lag
/// `1 / (1 + s tau)` (the closed current loop, when the input is the
/// current reference).
struct Svf {
    a: DMatrix<f64>,
    /// ZOH input gain (the input held over the period).
    b: DVector<f64>,
    /// First-order-hold gain on the input's change over the period.
    b1: DVector<f64>,
    /// The input is sampled from a continuous signal (first-order hold)
    /// rather than held.
    foh: bool,
}

impl Svf {
    fn new(wf: f64, lag: Option<f64>, ts: f64, foh: bool) -> Self {
        // controllable form of wf^3 / (s + wf)^3, driven by the input or by
        // the lag's output (state 3); two extra states give the ZOH and FOH
        // input gains from one matrix exponential
        let n = if lag.is_some() { 4 } else { 3 };
        let mut m = DMatrix::<f64>::zeros(n + 2, n + 2);
        m[(0, 1)] = 1.0;
        m[(1, 2)] = 1.0;
        m[(2, 0)] = -wf.powi(3);
        m[(2, 1)] = -3.0 * wf * wf;
        m[(2, 2)] = -3.0 * wf;
        match lag {
            Some(tau) => {
                m[(2, 3)] = wf.powi(3);
                m[(3, 3)] = -1.0 / tau;
                m[(3, 4)] = 1.0 / tau;
            }
            None => m[(2, 3)] = wf.powi(3),
        }
        m[(n, n + 1)] = 1.0 / ts;
        let e = (m * ts).exp();
        Self {
            a: e.view((0, 0), (n, n)).into_owned(),
            b: e.view((0, n), (n, 1)).column(0).into_owned(),
            b1: e.view((0, n + 1), (n, 1)).column(0).into_owned(),
            foh,
        }
    }

    /// The filter's first three states after each sample of `s`.
    fn run(&self, s: &[f64]) -> Vec<Vector3<f64>> {
        let mut x = DVector::zeros(self.a.nrows());
        (0..s.len())
            .map(|k| {
                // states at sample k, then advance over [t_k, t_k+1)
                let out = Vector3::new(x[0], x[1], x[2]);
                let change = if self.foh && k + 1 < s.len() {
                    s[k + 1] - s[k]
                } else {
                    0.0
                };
                x = &self.a * &x + &self.b * s[k] + &self.b1 * change;
                out
            })
            .collect()
    }
}

/// Least squares `y = Phi theta` over rows `rows` of the regressors (the
/// instrumental-variable solve with the regressors as their own
/// instruments).
fn solve(phi: &[Vec<f64>], y: &[f64], rows: &[usize]) -> Option<Fit> {
    solve_iv(phi, phi, y, rows)
}

/// The columns `cols` over `rows`, each scaled to unit largest magnitude,
/// and the scales.
fn scaled(cols: &[Vec<f64>], rows: &[usize]) -> (DMatrix<f64>, Vec<f64>) {
    let d: Vec<f64> = cols
        .iter()
        .map(|c| {
            rows.iter()
                .map(|&k| c[k].abs())
                .fold(0.0, f64::max)
                .max(f64::MIN_POSITIVE)
        })
        .collect();
    let m = DMatrix::from_fn(rows.len(), cols.len(), |i, j| cols[j][rows[i]] / d[j]);
    (m, d)
}

/// Instrumental variables `theta = (Z' Phi)^-1 Z' y` over `rows`: with
/// instruments built from the excitation alone (uncorrelated with the
/// sensor noise that the feedback puts into the current), the estimate
/// has none of the bias closed-loop least squares has. Solved through the
/// QR factorisation `Z = Q R` of the scaled instruments as
/// `theta = (Q' Phi)^-1 Q' y` (`R'` cancels), without forming `Z' Phi`.
fn solve_iv(phi: &[Vec<f64>], z: &[Vec<f64>], y: &[f64], rows: &[usize]) -> Option<Fit> {
    if rows.len() < phi.len() || phi.len() != z.len() {
        return None;
    }
    let (p, d) = scaled(phi, rows);
    let (zs, _) = scaled(z, rows);
    let q = zs.qr().q();
    let rhs = DVector::from_iterator(rows.len(), rows.iter().map(|&k| y[k]));
    let square = q.transpose() * &p;
    let sv = square.singular_values();
    let condition = sv.max() / sv.min();
    let theta = square.qr().solve(&(q.transpose() * rhs))?;
    let theta: Vec<f64> = (0..phi.len()).map(|j| theta[j] / d[j]).collect();
    theta
        .iter()
        .all(|t| t.is_finite())
        .then_some(Fit { theta, condition })
}

/// Identifies `k_i`, `k_q` (and the mass) from `trace`, sampled at `ts`
/// \[s\], with `plant`'s mass (when no known force varies) and current-loop
/// lag; `plant`'s `k_i`, `k_q` and mass are reported beside the result.
pub fn identify(trace: &Trace, plant: &OneDofConfig, ts: f64) -> Result<Identified, IdentError> {
    let data = IdentError::Data;
    trace.check(ts)?;
    let y = &trace.y;
    // the current reference u + i_d is held over each period and reaches
    // the coils through the closed current loop (a lag L0 / K_p, about half
    // a period): modelled exactly, it is a better input than the coil
    // currents sampled at the start of the period, which lag the force of
    // that period; coil currents alone are used when no command is recorded
    let tau = plant.params.coil_inductance / plant.current_loop.kp;
    let (current, current_from, lag): (Vec<f64>, &'static str, Option<f64>) =
        match (&trace.u, &trace.coil_currents) {
            (_, Some((i1, i2))) => (
                i1.iter().zip(i2).map(|(a, b)| 0.5 * (a - b)).collect(),
                "the coil currents (i1_a - i2_a) / 2",
                None,
            ),
            (Some(u), None) => match &trace.excitation {
                Some(e) => (
                    u.iter().zip(e).map(|(a, b)| a + b).collect(),
                    "the reference u_a + i_d_a through the current loop's lag",
                    Some(tau),
                ),
                None => (u.clone(), "the reference u_a through the current loop's lag", Some(tau)),
            },
            _ => {
                return Err(data(
                    "no control current: give the command u_a (with i_d_a, an excitation added to it) or the coil currents i1_a, i2_a".into(),
                ))
            }
        };
    let zero = vec![0.0; y.len()];
    let force = trace.force.as_ref().unwrap_or(&zero);
    let force_varies = force
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::MAX, f64::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    let force_varies = force_varies.1 - force_varies.0 > 1e-9;

    let wf = 2.0 * core::f64::consts::PI * FILTER_HZ;
    // the measurement and the coil currents are samples of continuous
    // signals (first-order hold); a current reference and the known force
    // are held over each period
    let svf = Svf::new(wf, None, ts, true);
    let svf_current = Svf::new(wf, lag, ts, lag.is_none());
    let svf_held = Svf::new(wf, None, ts, false);
    // a non-finite sample breaks the filters: filter the finite stretches
    // and leave out each stretch's first 10 filter time constants
    let settle = (10.0 / wf / ts).ceil() as usize;
    let finite = |k: usize| y[k].is_finite() && current[k].is_finite() && force[k].is_finite();
    let mut fy = vec![Vector3::zeros(); y.len()];
    let mut fi = fy.clone();
    let mut ff = fy.clone();
    let mut rows = Vec::new();
    let mut k = 0;
    while k < y.len() {
        if !finite(k) {
            k += 1;
            continue;
        }
        let start = k;
        while k < y.len() && finite(k) {
            k += 1;
        }
        for (out, s, f) in [
            (&mut fy, y, &svf),
            (&mut fi, &current, &svf_current),
            (&mut ff, force, &svf_held),
        ] {
            let states = f.run(&s[start..k]);
            out[start..k].copy_from_slice(&states);
        }
        rows.extend((start + settle).min(k)..k);
    }
    if rows.len() < 20 * BLOCKS {
        return Err(data(format!(
            "{} usable rows: too few to identify (at least {} after the filters settle)",
            rows.len(),
            20 * BLOCKS
        )));
    }
    let target: Vec<f64> = fy.iter().map(|x| x[2]).collect();
    let mut phi = vec![
        fy.iter().map(|x| x[0]).collect::<Vec<f64>>(),
        fi.iter().map(|x| x[0]).collect(),
    ];
    if force_varies {
        phi.push(ff.iter().map(|x| x[0]).collect());
    }
    // instruments: the recorded excitation (filtered, and its filtered
    // derivative) and the known force, none of which the sensor noise
    // reaches
    let excitation: Option<Vec<Vector3<f64>>> = trace.excitation.as_ref().and_then(|e| {
        let varies = e.iter().any(|v| v.is_finite() && v.abs() > 1e-12);
        varies.then(|| {
            let clean: Vec<f64> = e
                .iter()
                .map(|v| if v.is_finite() { *v } else { 0.0 })
                .collect();
            svf_held.run(&clean)
        })
    });
    let instruments: Option<Vec<Vec<f64>>> = excitation.as_ref().map(|fe| {
        let mut z = vec![
            fe.iter().map(|x| x[0]).collect::<Vec<f64>>(),
            fe.iter().map(|x| x[1]).collect(),
        ];
        if force_varies {
            z.push(ff.iter().map(|x| x[0]).collect());
        }
        z
    });
    let estimate = |rows: &[usize]| match &instruments {
        Some(z) => solve_iv(&phi, z, &target, rows),
        None => solve(&phi, &target, rows),
    };
    let mass_cfg = plant.params.mass;
    // (k_i, k_q, m) from the ratios
    let physical = |theta: &[f64]| -> [f64; 3] {
        let m = if force_varies {
            1.0 / theta[2]
        } else {
            mass_cfg
        };
        [theta[1] * m, theta[0] * m, m]
    };
    let singular = || {
        IdentError::Unidentifiable(
            "the data do not excite the model (singular fit): add an excitation to the control current"
                .into(),
        )
    };
    let fit = |rows: &[usize]| -> Result<[f64; 3], IdentError> {
        estimate(rows)
            .map(|f| physical(&f.theta))
            .ok_or_else(singular)
    };
    let whole = estimate(&rows).ok_or_else(singular)?;
    if whole.condition.is_nan() || whole.condition > MAX_CONDITION {
        return Err(IdentError::Unidentifiable(format!(
            "the fit's condition number is {:e} (at most {MAX_CONDITION:e}): the regressors are nearly dependent; excite more frequencies or vary the known force",
            whole.condition
        )));
    }
    let all = physical(&whole.theta);
    for (quantity, value, ok, rule) in [
        (
            "k_i [N/A]",
            all[0],
            all[0] > 0.0,
            "must be > 0 (a current pulls the rotor towards the coil it drives)",
        ),
        (
            "k_q [N/m]",
            all[1],
            all[1] > 0.0,
            "must be > 0 (the bias flux pulls the rotor towards the nearer coil, eq 3)",
        ),
        ("mass [kg]", all[2], all[2] > 0.0, "must be > 0"),
    ] {
        if !ok || !value.is_finite() {
            return Err(IdentError::Unphysical {
                quantity,
                value,
                rule,
            });
        }
    }
    // ten interleaved blocks of 50 ms chunks: each sees every part of the
    // excitation, and chunks much longer than the filters' memory are
    // close to independent
    let chunk = ((0.05 / ts).round() as usize).max(1);
    let per_block: Vec<[f64; 3]> = (0..BLOCKS)
        .map(|b| {
            let mine: Vec<usize> = rows
                .iter()
                .enumerate()
                .filter(|(pos, _)| (pos / chunk) % BLOCKS == b)
                .map(|(_, &k)| k)
                .collect();
            fit(&mine)
        })
        .collect::<Result<_, _>>()?;
    let ci = |j: usize, what: &str| -> Result<f64, IdentError> {
        let mean = per_block.iter().map(|p| p[j]).sum::<f64>() / BLOCKS as f64;
        let var =
            per_block.iter().map(|p| (p[j] - mean).powi(2)).sum::<f64>() / (BLOCKS - 1) as f64;
        let half = T_975_9 * (var / BLOCKS as f64).sqrt();
        if half.is_finite() && half > 0.0 {
            Ok(half)
        } else {
            Err(IdentError::Unidentifiable(format!(
                "the interval of {what} is {half:e} wide: the ten blocks of the data give no spread to estimate it from (a repeated or constant trace)"
            )))
        }
    };
    let theta = whole.theta;
    let (mut r2, mut t2) = (0.0, 0.0);
    for &k in &rows {
        let model: f64 = phi.iter().zip(&theta).map(|(p, t)| p[k] * t).sum();
        r2 += (target[k] - model).powi(2);
        t2 += target[k].powi(2);
    }
    if t2.is_nan() || t2 <= 0.0 {
        return Err(IdentError::Unidentifiable(
            "the filtered acceleration of the measurement is zero: the rotor does not move in this trace".into(),
        ));
    }
    Ok(Identified {
        force_current_factor: all[0],
        force_current_factor_ci95: ci(0, "k_i")?,
        negative_stiffness: all[1],
        negative_stiffness_ci95: ci(1, "k_q")?,
        mass: all[2],
        mass_ci95: force_varies.then(|| ci(2, "the mass")).transpose()?,
        mass_source: if force_varies {
            "identified"
        } else {
            "configuration"
        },
        configured: Configured {
            force_current_factor: plant.params.force_current_factor,
            negative_stiffness: plant.params.negative_stiffness,
            mass: mass_cfg,
        },
        current_from,
        rows_used: rows.len(),
        filter_hz: FILTER_HZ,
        relative_residual: (r2 / t2).sqrt(),
        condition_number: whole.condition,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear plant `m q'' = k_q q + k_i i_c` whose current follows the
    /// held reference through the configuration's current-loop lag (RK4,
    /// 20 substeps), stabilised by a PD law, excited by two tones on the
    /// current and no known force: the fit must return the simulated `k_i`,
    /// `k_q` with the configuration's mass.
    /// The linear plant's closed-loop trace (see the test below): `sign`
    /// flips the recorded current, as a wrongly wired column would.
    fn linear_trace(sign: f64) -> (Trace, OneDofConfig, f64, f64, f64) {
        let plant = OneDofConfig::default();
        let (m, ki, kq, ts) = (plant.params.mass, 12.0, 10_000.0, 2e-4);
        let tau = plant.params.coil_inductance / plant.current_loop.kp;
        let (mut q, mut v, mut i) = (0.0f64, 0.0f64, 0.0f64);
        let mut trace = Trace::default();
        let (mut excitation, mut current) = (Vec::new(), Vec::new());
        for k in 0..40_000 {
            let t = k as f64 * ts;
            let e = 0.05 * (2.0 * std::f64::consts::PI * 7.0 * t).sin()
                + 0.05 * (2.0 * std::f64::consts::PI * 31.0 * t).sin();
            let u = -(2.0 * kq / ki) * q - 30.0 * v;
            trace.t.push(t);
            trace.y.push(q);
            current.push(sign * u);
            excitation.push(sign * e);
            let r = u + e;
            let h = ts / 20.0;
            let f = |q: f64, v: f64, i: f64| (v, (kq * q + ki * i) / m, (r - i) / tau);
            for _ in 0..20 {
                let k1 = f(q, v, i);
                let k2 = f(q + 0.5 * h * k1.0, v + 0.5 * h * k1.1, i + 0.5 * h * k1.2);
                let k3 = f(q + 0.5 * h * k2.0, v + 0.5 * h * k2.1, i + 0.5 * h * k2.2);
                let k4 = f(q + h * k3.0, v + h * k3.1, i + h * k3.2);
                q += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
                v += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
                i += h / 6.0 * (k1.2 + 2.0 * k2.2 + 2.0 * k3.2 + k4.2);
            }
        }
        trace.u = Some(current);
        trace.excitation = Some(excitation);
        (trace, plant, ki, kq, ts)
    }

    /// A linear plant `m q'' = k_q q + k_i i_c` whose current follows the
    /// held reference through the configuration's current-loop lag (RK4,
    /// 20 substeps), stabilised by a PD law, excited by two tones on the
    /// current and no known force: the fit must return the simulated `k_i`,
    /// `k_q` with the configuration's mass, and a well-conditioned system.
    #[test]
    fn recovers_a_linear_plant_without_a_known_force() {
        let (trace, plant, ki, kq, ts) = linear_trace(1.0);
        let r = identify(&trace, &plant, ts).unwrap();
        assert_eq!(r.mass_source, "configuration");
        assert!(r.mass_ci95.is_none());
        assert!((r.force_current_factor / ki - 1.0).abs() < 2e-3, "{r:?}");
        assert!((r.negative_stiffness / kq - 1.0).abs() < 5e-3, "{r:?}");
        assert!(
            r.condition_number >= 1.0 && r.condition_number < 1e3,
            "{r:?}"
        );
        assert!(r.force_current_factor_ci95 > 0.0 && r.negative_stiffness_ci95 > 0.0);
    }

    /// No nonsense as a result: a current column of the wrong sign gives a
    /// negative k_i, refused naming it; a trace in which nothing moves is
    /// refused, not reported as a zero-width result.
    #[test]
    fn unphysical_and_empty_fits_are_refused() {
        let (trace, plant, _, _, ts) = linear_trace(-1.0);
        let e = identify(&trace, &plant, ts).unwrap_err();
        assert!(
            matches!(
                e,
                IdentError::Unphysical {
                    quantity: "k_i [N/A]",
                    ..
                }
            ),
            "{e}"
        );
        let n = 4000;
        let still = Trace {
            t: (0..n).map(|k| k as f64 * ts).collect(),
            y: vec![0.0; n],
            u: Some(vec![0.0; n]),
            excitation: Some(vec![0.0; n]),
            ..Trace::default()
        };
        let e = identify(&still, &plant, ts).unwrap_err();
        assert!(matches!(e, IdentError::Unidentifiable(_)), "{e}");
    }

    /// The QR solves on data a line fits exactly: least squares and
    /// instrumental variables (another basis of the same span) give the
    /// parameters back to rounding, however differently the regressors are
    /// scaled; a regressor without information is refused.
    #[test]
    fn the_qr_solves_are_exact_on_exact_data_and_refuse_singular_ones() {
        let n = 500;
        let x1: Vec<f64> = (0..n).map(|k| (k as f64 * 0.1).sin()).collect();
        let x2: Vec<f64> = (0..n).map(|k| 1e-6 * (k as f64 * 0.37).cos()).collect();
        let y: Vec<f64> = (0..n).map(|k| 3.0 * x1[k] - 2e6 * x2[k]).collect();
        let rows: Vec<usize> = (0..n).collect();
        let phi = vec![x1.clone(), x2.clone()];
        let t = solve(&phi, &y, &rows).unwrap().theta;
        assert!(
            (t[0] - 3.0).abs() < 1e-12 && (t[1] / -2e6 - 1.0).abs() < 1e-12,
            "{t:?}"
        );
        let z = vec![
            x1.iter().zip(&x2).map(|(a, b)| a + 1e6 * b).collect(),
            x2.clone(),
        ];
        let t = solve_iv(&phi, &z, &y, &rows).unwrap().theta;
        assert!(
            (t[0] - 3.0).abs() < 1e-11 && (t[1] / -2e6 - 1.0).abs() < 1e-11,
            "{t:?}"
        );
        assert!(solve(&[x1, vec![0.0; n]], &y, &rows).is_none());
        assert!(solve(&phi, &y, &rows[..1]).is_none());
    }
}
