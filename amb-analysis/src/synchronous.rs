//! The once-per-revolution (1×) part of a rotor trace: the unbalance
//! response, apart from sensor noise and slow motion. Over a stretch of
//! samples the displacement of each axis is fitted by least squares as
//!
//! ```text
//! s(t) = a cos(phi(t)) + b sin(phi(t)) + c,     phi(t) = integral of Omega dt
//! ```
//!
//! and the 1× amplitude is `sqrt(a^2 + b^2)`. Noise that is not
//! synchronous with the spin averages out over the revolutions of the
//! stretch (its share falls as `sigma / sqrt(samples)`).

/// One recorded sample of a rotor run, as the fit reads it.
pub trait RotorSample {
    /// Time \[s\].
    fn t(&self) -> f64;
    /// Spin speed \[rad/s\].
    fn spin(&self) -> f64;
    /// Displacements `[x_A, x_B, y_A, y_B]` \[m\].
    fn s(&self) -> [f64; 4];
}

/// Fewest revolutions a stretch must span for a fit.
pub const MIN_REVOLUTIONS: f64 = crate::tone::MIN_PERIODS;

/// The 1× amplitude of each axis `[x_A, x_B, y_A, y_B]` \[m\] over
/// `samples` (in time order), or `None` when they span fewer than
/// [`MIN_REVOLUTIONS`] or the fit is singular.
pub fn amplitudes<S: RotorSample>(samples: &[S]) -> Option<[f64; 4]> {
    let phi = spin_angle(samples)?;
    let mut out = [0.0; 4];
    for (k, amp) in out.iter_mut().enumerate() {
        let (a, b, _) = crate::tone::fit(&phi, |i| samples[i].s()[k])?;
        *amp = a.hypot(b);
    }
    out.iter().all(|a| a.is_finite()).then_some(out)
}

/// The amplitudes of the harmonics `orders` (`h x` the spin) of each axis
/// `[x_A, x_B, y_A, y_B]` \[m\] over `samples`, fitted jointly with a
/// constant ([`crate::tone::fit_orders`]; a 2x runout does not leak into
/// the 1x figure), one entry per order; `None` as for [`amplitudes`].
pub fn order_amplitudes<S: RotorSample>(samples: &[S], orders: &[u32]) -> Option<Vec<[f64; 4]>> {
    let phi = spin_angle(samples)?;
    let mut out = vec![[0.0; 4]; orders.len()];
    for k in 0..4 {
        let amps = crate::tone::fit_orders(&phi, |i| samples[i].s()[k], orders)?;
        for (o, a) in out.iter_mut().zip(amps) {
            o[k] = a;
        }
    }
    Some(out)
}

/// The spin angle at each sample, from 0 at the first (the trapezoidal
/// rule over the recorded speed) \[rad\].
fn spin_angle<S: RotorSample>(samples: &[S]) -> Option<Vec<f64>> {
    let first = samples.first()?;
    let mut phi = Vec::with_capacity(samples.len());
    let (mut angle, mut last) = (0.0, first);
    for x in samples {
        angle += 0.5 * (x.spin() + last.spin()) * (x.t() - last.t());
        phi.push(angle);
        last = x;
    }
    Some(phi)
}

/// Per bearing `[A, B]`: the RMS of the x and y 1× amplitudes \[m\] (the
/// radius of a circular orbit).
pub fn per_bearing(axes: [f64; 4]) -> [f64; 2] {
    [
        ((axes[0].powi(2) + axes[2].powi(2)) / 2.0).sqrt(),
        ((axes[1].powi(2) + axes[3].powi(2)) / 2.0).sqrt(),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Sample {
        t: f64,
        spin: f64,
        s: [f64; 4],
    }

    impl RotorSample for Sample {
        fn t(&self) -> f64 {
            self.t
        }
        fn spin(&self) -> f64 {
            self.spin
        }
        fn s(&self) -> [f64; 4] {
            self.s
        }
    }

    fn sample(t: f64, spin: f64, s: [f64; 4]) -> Sample {
        Sample { t, spin, s }
    }

    /// A ramping speed, orbits of known radius and phase at each bearing,
    /// an offset and a fast non-synchronous tone: the fit returns the radii.
    #[test]
    fn fit_recovers_the_synchronous_amplitude() {
        let ts = 2e-4;
        let (w0, alpha) = (1000.0, 2000.0); // rad/s, rad/s^2
        let samples: Vec<Sample> = (0..2000)
            .map(|k| {
                let t = k as f64 * ts;
                let phi = w0 * t + 0.5 * alpha * t * t;
                let tone = 0.3e-6 * (2.0 * core::f64::consts::PI * 1234.5 * t).sin();
                let s = [
                    2e-6 * (phi + 0.4).cos() + 1e-6 + tone,
                    1e-6 * (phi - 1.0).cos() - tone,
                    2e-6 * (phi + 0.4).sin() - 3e-6,
                    1e-6 * (phi - 1.0).sin(),
                ];
                sample(t, w0 + alpha * t, s)
            })
            .collect();
        let a = amplitudes(&samples).unwrap();
        for (got, want) in a.iter().zip([2e-6, 1e-6, 2e-6, 1e-6]) {
            assert!((got - want).abs() < 0.01 * want, "{a:?}");
        }
        let b = per_bearing(a);
        assert!((b[0] - 2e-6).abs() < 0.02e-6 && (b[1] - 1e-6).abs() < 0.01e-6);
        // under three revolutions: no fit
        assert!(amplitudes(&samples[..50]).is_none());
    }
}
