//! The finite-element rotor's whirl frequencies
//! against speed on isotropic spring bearings ([`amb_plants::flexible`]),
//! the critical speeds where forward modes cross the once-per-revolution
//! line, and the mode shapes.

use amb_plants::flexible::{whirl_modes, FeRotor, FlexibleShaft, Whirl};
use amb_plants::rotor::RotorParams;
use amb_rotor::rpm_to_rad_s;

use crate::error::AnalysisError;

/// What a Campbell analysis computes.
#[derive(Debug, Clone, PartialEq)]
pub struct CampbellOptions {
    /// Isotropic stiffness of each bearing \[N/m\].
    pub bearing_stiffness: f64,
    /// Speeds \[rpm\] (ascending).
    pub speeds_rpm: Vec<f64>,
    /// Modes per speed.
    pub modes: usize,
}

/// Largest number of speeds (each an eigenproblem of the spinning rotor,
/// about 60 ms on the default mesh).
pub const MAX_SPEEDS: usize = 500;
/// Largest number of modes per speed.
pub const MAX_MODES: usize = 200;
/// Stiffest bearing analysed \[N/m\]: a hundred times a stiff
/// rolling-element bearing (about 1e9 N/m). Beyond it the bearing terms
/// swamp the shaft's in double precision: at 1e100 N/m a mode of 3.8e51 Hz
/// came out, at 1e300 N/m none (issue 36).
pub const MAX_BEARING_STIFFNESS: f64 = 1e11;

impl CampbellOptions {
    /// The default speeds: 0 to `top_rpm` in 1000 rpm steps (and the top
    /// speed) \[rpm\].
    pub fn default_speeds(top_rpm: f64) -> Vec<f64> {
        let top = top_rpm.abs();
        let mut v: Vec<f64> = (0..)
            .map(|k| 1000.0 * k as f64)
            .take_while(|&s| s < top)
            .collect();
        v.push(top);
        v
    }

    /// Checks the options against their ranges (the Campbell diagram
    /// does too, before it starts): the bearing stiffness, the speeds and
    /// the number of modes.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        let bad = |what: &str, rule: &str| AnalysisError::Invalid {
            what: what.to_string(),
            rule: rule.to_string(),
        };
        if !(self.bearing_stiffness.is_finite()
            && (0.0..=MAX_BEARING_STIFFNESS).contains(&self.bearing_stiffness))
        {
            return Err(bad(
                &format!("--bearing-stiffness {:e}", self.bearing_stiffness),
                "must be finite, >= 0 and at most 1e11 N/m (a hundred times a stiff rolling-element bearing; beyond it the eigenproblem loses the rotor's modes to rounding)",
            ));
        }
        if self.speeds_rpm.is_empty()
            || self.speeds_rpm.len() > MAX_SPEEDS
            || self
                .speeds_rpm
                .iter()
                .any(|s| !s.is_finite() || s.abs() > 2e5)
            || self.speeds_rpm.windows(2).any(|w| w[1] <= w[0])
        {
            return Err(bad(
                &format!("--speeds-rpm {:?}", self.speeds_rpm),
                "needs 1 to 500 speeds (about 60 ms each), strictly ascending, within +-200,000 rpm",
            ));
        }
        if !(1..=MAX_MODES).contains(&self.modes) {
            return Err(bad(
                &format!("--modes {}", self.modes),
                "must be in 1..=200",
            ));
        }
        Ok(())
    }
}

/// A mode at one speed.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ModeAtSpeed {
    /// Damped natural frequency \[Hz\].
    pub frequency_hz: f64,
    /// Damping ratio \[-\].
    pub damping_ratio: f64,
    /// `forward` or `backward`.
    pub whirl: Whirl,
    /// Displacement at each node \[-\] (largest 1).
    pub shape: Vec<f64>,
}

/// A forward mode crossing the 1× line (`f = rpm / 60`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct CriticalSpeed {
    /// Speed \[rpm\] (linear interpolation between the speeds).
    pub rpm: f64,
    /// Frequency there \[Hz\] (`rpm / 60`).
    pub frequency_hz: f64,
    /// Index of the mode (in ascending frequency) that crosses.
    pub mode: usize,
}

/// The Campbell diagram's data (`campbell --json`).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct CampbellReport {
    /// Isotropic bearing stiffness \[N/m\].
    pub bearing_stiffness_n_per_m: f64,
    /// Speeds \[rpm\].
    pub speeds_rpm: Vec<f64>,
    /// For each speed the lowest non-zero whirl frequencies \[Hz\],
    /// ascending.
    pub frequencies_hz: Vec<Vec<f64>>,
    /// For each speed its modes.
    pub modes: Vec<Vec<ModeAtSpeed>>,
    /// Node positions of the mode shapes \[m\].
    pub nodes_m: Vec<f64>,
    /// Bearing planes `[A, B]` \[m\].
    pub bearings_m: [f64; 2],
    /// Sensor planes \[m\].
    pub sensors_m: [f64; 2],
    /// Backup-bearing planes \[m\].
    pub backup_bearings_m: [f64; 2],
    /// Critical speeds within the speed range.
    pub critical_speeds: Vec<CriticalSpeed>,
    /// Reduced models of the free rotor at rest, at one plane's ports.
    pub model_reduction: ReductionReport,
}

/// One reduced model's size and error.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ReducedOrder {
    /// States of the bending part per plane (the rigid part, 4 states a
    /// plane, is kept exactly).
    pub bending_states: usize,
    /// Largest relative error `||H - H_r||_F / ||H||_F` of the port
    /// response (actuator forces to sensor and actuator displacements)
    /// over the band \[-\].
    pub max_relative_error: f64,
}

/// Modal and balanced truncation of the free rotor's bending part at rest
/// ([`amb_plants::flexible::reduction`]).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ReductionReport {
    /// The band of the error \[Hz\]: 10 Hz to 1.15 times the first free
    /// bending frequency.
    pub band_hz: [f64; 2],
    /// The largest Hankel singular values of one plane's bending part \[m/N\].
    pub hankel_singular_values: Vec<f64>,
    /// Modal truncation to the first 1, 2, 3 bending modes.
    pub modal: Vec<ReducedOrder>,
    /// Balanced truncation to 2, 4, 6 states.
    pub balanced: Vec<ReducedOrder>,
}

/// Reduces the free rotor `fe` with `shaft`'s material damping (see
/// [`ReductionReport`]).
pub fn reduction(fe: &FeRotor, shaft: &FlexibleShaft) -> Result<ReductionReport, AnalysisError> {
    use amb_plants::flexible::reduction::{
        balanced_truncation, frf_error, modal_flexible, plane_flexible, plane_modes,
    };
    let full = plane_flexible(fe, shaft.mass_damping, shaft.stiffness_damping)?;
    let (w, _) = plane_modes(fe)?;
    let top = 1.15 * w[2] / core::f64::consts::TAU;
    let freqs: Vec<f64> = (0..200)
        .map(|k| 10.0 * (top / 10.0).powf(k as f64 / 199.0))
        .collect();
    let modal = [1, 2, 3]
        .iter()
        .map(|&k| {
            Ok(ReducedOrder {
                bending_states: 2 * k,
                max_relative_error: frf_error(fe, &modal_flexible(&full, k), &freqs)?,
            })
        })
        .collect::<Result<Vec<_>, AnalysisError>>()?;
    let mut hsv = Vec::new();
    let balanced = [2, 4, 6]
        .iter()
        .map(|&r| {
            let (reduced, s) = balanced_truncation(&full, r)?;
            hsv = s;
            Ok(ReducedOrder {
                bending_states: r,
                max_relative_error: frf_error(fe, &reduced, &freqs)?,
            })
        })
        .collect::<Result<Vec<_>, AnalysisError>>()?;
    hsv.truncate(12);
    Ok(ReductionReport {
        band_hz: [10.0, top],
        hankel_singular_values: hsv,
        modal,
        balanced,
    })
}

/// The FE rotor of `rotor`'s geometry and `shaft`'s mesh and material on
/// springs of `options.bearing_stiffness` at each speed of
/// `options.speeds_rpm`.
pub fn campbell(
    rotor: &RotorParams,
    shaft: &FlexibleShaft,
    options: &CampbellOptions,
) -> Result<CampbellReport, AnalysisError> {
    options.validate()?;
    let fe = FeRotor::new(rotor, shaft)?;
    let modes = options
        .speeds_rpm
        .iter()
        .map(|&rpm| {
            Ok(whirl_modes(
                &fe,
                options.bearing_stiffness,
                rpm_to_rad_s(rpm),
                options.modes,
            )?
            .into_iter()
            .map(|m| ModeAtSpeed {
                frequency_hz: m.frequency_hz,
                damping_ratio: m.damping_ratio,
                whirl: m.whirl,
                shape: m.shape,
            })
            .collect::<Vec<_>>())
        })
        .collect::<Result<Vec<_>, AnalysisError>>()?;
    let frequencies_hz = modes
        .iter()
        .map(|ms| ms.iter().map(|m| m.frequency_hz).collect())
        .collect();
    let critical_speeds = critical_speeds(&options.speeds_rpm, &modes);
    let at = |k: [usize; 2]| k.map(|i| fe.nodes[i]);
    Ok(CampbellReport {
        bearing_stiffness_n_per_m: options.bearing_stiffness,
        speeds_rpm: options.speeds_rpm.clone(),
        frequencies_hz,
        nodes_m: fe.nodes.clone(),
        bearings_m: at(fe.bearing_nodes),
        sensors_m: at(fe.sensor_nodes),
        backup_bearings_m: at(fe.backup_nodes),
        modes,
        critical_speeds,
        model_reduction: reduction(&fe, shaft)?,
    })
}

/// Where the `k`-th lowest mode, forward at both ends of a speed
/// interval, crosses `f = rpm / 60` inside it.
fn critical_speeds(speeds: &[f64], modes: &[Vec<ModeAtSpeed>]) -> Vec<CriticalSpeed> {
    let mut out = Vec::new();
    for (w, m) in speeds.windows(2).zip(modes.windows(2)) {
        for (k, (a, b)) in m[0].iter().zip(&m[1]).enumerate() {
            if a.whirl != Whirl::Forward || b.whirl != Whirl::Forward {
                continue;
            }
            let (ga, gb) = (a.frequency_hz - w[0] / 60.0, b.frequency_hz - w[1] / 60.0);
            if ga > 0.0 && gb <= 0.0 {
                let t = ga / (ga - gb);
                let rpm = w[0] + t * (w[1] - w[0]);
                out.push(CriticalSpeed {
                    rpm,
                    frequency_hz: rpm / 60.0,
                    mode: k,
                });
            }
        }
    }
    out
}

/// A plain-text summary.
pub fn summary(r: &CampbellReport) -> String {
    let mut s = format!(
        "FE rotor ({} nodes) on bearings of {:e} N/m: whirl frequencies [Hz]\n",
        r.nodes_m.len(),
        r.bearing_stiffness_n_per_m
    );
    for (rpm, ms) in r.speeds_rpm.iter().zip(&r.modes) {
        let f: Vec<String> = ms
            .iter()
            .map(|m| {
                let tag = match m.whirl {
                    Whirl::Forward => "F",
                    Whirl::Backward => "B",
                };
                format!("{:.1}{tag}", m.frequency_hz)
            })
            .collect();
        s.push_str(&format!("  {rpm:>8.0} rpm: {}\n", f.join(" ")));
    }
    if r.critical_speeds.is_empty() {
        s.push_str("  no forward mode crosses the 1x line in this speed range\n");
    }
    let m = &r.model_reduction;
    s.push_str(&format!(
        "  model reduction of the free rotor at rest ({:.0}-{:.0} Hz, error of the port response):\n",
        m.band_hz[0], m.band_hz[1]
    ));
    for (kind, rows) in [("modal", &m.modal), ("balanced", &m.balanced)] {
        let cells: Vec<String> = rows
            .iter()
            .map(|o| {
                format!(
                    "{} states {:.2} %",
                    o.bending_states,
                    100.0 * o.max_relative_error
                )
            })
            .collect();
        s.push_str(&format!("    {kind:8}: {}\n", cells.join(", ")));
    }
    s.push_str(&format!(
        "    Hankel singular values [m/N]: {}\n",
        m.hankel_singular_values
            .iter()
            .take(6)
            .map(|h| format!("{h:.3e}"))
            .collect::<Vec<_>>()
            .join(" ")
    ));
    for c in &r.critical_speeds {
        s.push_str(&format!(
            "  critical speed {:.0} rpm (mode {}, {:.1} Hz)\n",
            c.rpm, c.mode, c.frequency_hz
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_out_of_range_are_refused_naming_the_flag() {
        let ok = CampbellOptions {
            bearing_stiffness: 2e6,
            speeds_rpm: vec![0.0, 1000.0],
            modes: 4,
        };
        assert!(ok.validate().is_ok());
        for k in [1e100, 1e300, f64::INFINITY, -1.0, 1.0001e11] {
            let e = CampbellOptions {
                bearing_stiffness: k,
                ..ok.clone()
            }
            .validate()
            .unwrap_err()
            .to_string();
            assert!(
                e.contains("--bearing-stiffness") && e.contains("1e11"),
                "{k}: {e}"
            );
        }
        assert!(CampbellOptions {
            bearing_stiffness: MAX_BEARING_STIFFNESS,
            ..ok.clone()
        }
        .validate()
        .is_ok());
        let e = CampbellOptions { modes: 0, ..ok }.validate().unwrap_err();
        assert!(e.to_string().contains("--modes 0"), "{e}");
    }
}
