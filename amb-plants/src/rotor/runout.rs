//! Sensor runout: the part of a displacement sensor's reading that comes
//! from the rotor's track (its out-of-roundness, an eccentric or tilted
//! sensor track, electrical runout of an eddy-current probe) rather than
//! from the rotor's motion. It turns with the rotor: sensor `k` reads the
//! displacement plus `sum_h a_hk cos(h theta + phi_hk)`, `theta` the
//! rotor's angle of rotation \[rad\].
//!
//! A track seen by the two sensors of one bearing plane (x at 0, y at 90
//! degrees) gives the y sensor the same amplitude and the phase `phi_x - h
//! pi / 2` ([`RunoutHarmonic::track`]): a 1x eccentric track appears as a
//! forward circular orbit of the track's centre, a 2x elliptic one as a
//! backward one.

use amb_core::{CoreError, Result};

/// Largest harmonic order of a runout component (16x at 30,000 rpm is 8
/// kHz, beyond any position loop's bandwidth).
pub const MAX_RUNOUT_ORDER: u32 = 16;

/// Most runout components of one plant.
pub const MAX_RUNOUT_HARMONICS: usize = 16;

/// One harmonic of the runout of the four sensors `[x_A, x_B, y_A, y_B]`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct RunoutHarmonic {
    /// Order `h`: the component turns at `h` times the spin (1..=16).
    pub order: u32,
    /// Amplitude at each sensor `[x_A, x_B, y_A, y_B]` \[m\].
    pub amplitude: [f64; 4],
    /// Phase at each sensor \[rad\] at `theta = 0`.
    pub phase: [f64; 4],
}

impl RunoutHarmonic {
    /// The runout of a track seen by both sensors of each plane: amplitude
    /// `amplitude[j]` \[m\] and x phase `phase[j]` \[rad\] at plane `j`
    /// (`[A, B]`), the y sensor 90 degrees on (`phi_y = phi_x - h pi / 2`).
    pub fn track(order: u32, amplitude: [f64; 2], phase: [f64; 2]) -> Self {
        let lag = order as f64 * core::f64::consts::FRAC_PI_2;
        Self {
            order,
            amplitude: [amplitude[0], amplitude[1], amplitude[0], amplitude[1]],
            phase: [phase[0], phase[1], phase[0] - lag, phase[1] - lag],
        }
    }

    /// Checks the order (1..=16), the amplitudes (finite, >= 0) and the
    /// phases (finite).
    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_RUNOUT_ORDER).contains(&self.order) {
            return Err(CoreError::InvalidParameter {
                what: "sensor runout order",
                value: self.order as f64,
                rule: "must be in 1..=16",
            });
        }
        for &a in &self.amplitude {
            amb_core::validate::non_negative("sensor runout amplitude [m]", a)?;
        }
        for &p in &self.phase {
            amb_core::validate::finite_value("sensor runout phase [rad]", p)?;
        }
        Ok(())
    }
}

/// Checks every component and their number (at most 16), and that the
/// summed amplitude at each sensor stays below `clearance` \[m\] (a runout
/// as large as the backup clearance is a broken sensor track).
pub fn validate_runout(runout: &[RunoutHarmonic], clearance: f64) -> Result<()> {
    if runout.len() > MAX_RUNOUT_HARMONICS {
        return Err(CoreError::InvalidParameter {
            what: "number of sensor runout components",
            value: runout.len() as f64,
            rule: "must be at most 16",
        });
    }
    for h in runout {
        h.validate()?;
    }
    for k in 0..4 {
        let sum: f64 = runout.iter().map(|h| h.amplitude[k]).sum();
        if sum >= clearance {
            return Err(CoreError::InvalidParameter {
                what: "summed sensor runout amplitude [m]",
                value: sum,
                rule: "must be smaller than the backup clearance",
            });
        }
    }
    Ok(())
}

/// The runout of the four sensors at rotor angle `theta` \[rad\] \[m\].
pub fn runout_at(runout: &[RunoutHarmonic], theta: f64) -> [f64; 4] {
    let mut r = [0.0; 4];
    for h in runout {
        let arg = h.order as f64 * theta;
        for (k, rk) in r.iter_mut().enumerate() {
            *rk += h.amplitude[k] * (arg + h.phase[k]).cos();
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 1x eccentric track is the track centre's forward circle: `(e cos
    /// theta, e sin theta)` at both sensors of a plane.
    #[test]
    fn an_eccentric_track_is_a_forward_circle() {
        let e = 5e-6;
        let r = [RunoutHarmonic::track(1, [e, e], [0.0, 0.0])];
        for k in 0..16 {
            let theta = 0.4 * k as f64;
            let s = runout_at(&r, theta);
            assert!((s[0] - e * theta.cos()).abs() < 1e-18);
            assert!((s[2] - e * theta.sin()).abs() < 1e-18);
            assert!((s[0].hypot(s[2]) - e).abs() < 1e-18);
        }
    }

    /// A 2x elliptic track seen from the y sensor is the x reading a
    /// quarter turn later (the same point of the track under it).
    #[test]
    fn the_y_sensor_sees_the_track_a_quarter_turn_later() {
        let r = [RunoutHarmonic::track(2, [2e-6, 1e-6], [0.3, -1.0])];
        for k in 0..16 {
            let theta = 0.37 * k as f64;
            let now = runout_at(&r, theta);
            let before = runout_at(&r, theta - core::f64::consts::FRAC_PI_2);
            assert!((now[2] - before[0]).abs() < 1e-18, "{now:?} {before:?}");
            assert!((now[3] - before[1]).abs() < 1e-18);
        }
    }

    #[test]
    fn bad_components_are_refused_by_name() {
        let ok = RunoutHarmonic::track(1, [1e-6, 1e-6], [0.0, 0.0]);
        assert!(validate_runout(&[ok], 250e-6).is_ok());
        let zero = RunoutHarmonic { order: 0, ..ok };
        assert!(format!("{:?}", validate_runout(&[zero], 250e-6)).contains("order"));
        let nan = RunoutHarmonic {
            phase: [f64::NAN; 4],
            ..ok
        };
        assert!(format!("{:?}", validate_runout(&[nan], 250e-6)).contains("phase"));
        let big = RunoutHarmonic::track(1, [300e-6, 0.0], [0.0, 0.0]);
        assert!(format!("{:?}", validate_runout(&[big], 250e-6)).contains("summed"));
    }
}
