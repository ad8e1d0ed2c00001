//! The amplitude of one tone in a record: the least-squares fit
//!
//! ```text
//! x(t) = a cos(phi(t)) + b sin(phi(t)) + c
//! ```
//!
//! over a stretch of samples, amplitude `sqrt(a^2 + b^2)`. With `phi = 2
//! pi f t` it measures a fixed frequency (the 1-DOF rig's 120 Hz load);
//! with `phi` the integral of a rotor's spin speed, the once-per-revolution
//! part of a run-up ([`crate::synchronous`]). Noise that is not
//! synchronous with `phi` averages out (its share falls as `sigma /
//! sqrt(samples)`).

use nalgebra::{Matrix3, Vector3};

/// Fewest periods of the tone a stretch must span for a fit.
pub const MIN_PERIODS: f64 = 3.0;

/// The fitted `(a, b, c)` of `values[k]` against `phi[k]`, or `None` when
/// `phi` spans fewer than [`MIN_PERIODS`] periods, the fit is singular or
/// any result is not finite.
pub fn fit(phi: &[f64], values: impl Fn(usize) -> f64) -> Option<(f64, f64, f64)> {
    let (first, last) = (*phi.first()?, *phi.last()?);
    let span = last - first;
    if span.is_nan() || span.abs() < MIN_PERIODS * core::f64::consts::TAU {
        return None;
    }
    let mut normal = Matrix3::<f64>::zeros();
    let mut rhs = Vector3::<f64>::zeros();
    for (k, &p) in phi.iter().enumerate() {
        let v = Vector3::new(p.cos(), p.sin(), 1.0);
        normal += v * v.transpose();
        rhs += v * values(k);
    }
    let c = normal.lu().solve(&rhs)?;
    c.iter()
        .all(|x| x.is_finite())
        .then_some((c[0], c[1], c[2]))
}

/// The amplitudes of the harmonics `orders` (each `h`: `a_h cos(h phi) +
/// b_h sin(h phi)`) of `values[k]` against `phi[k]`, fitted jointly with a
/// constant, in the order given; `None` as for [`fit`] (the span counted
/// in periods of the lowest order), or when `orders` is empty, holds a 0 or
/// a repeated order.
pub fn fit_orders(phi: &[f64], values: impl Fn(usize) -> f64, orders: &[u32]) -> Option<Vec<f64>> {
    let (first, last) = (*phi.first()?, *phi.last()?);
    let lowest = *orders.iter().min()?;
    let span = (last - first) * lowest as f64;
    let repeated = orders
        .iter()
        .enumerate()
        .any(|(i, h)| orders[..i].contains(h));
    if lowest == 0 || repeated || span.is_nan() || span.abs() < MIN_PERIODS * core::f64::consts::TAU
    {
        return None;
    }
    let n = 2 * orders.len() + 1;
    let mut normal = nalgebra::DMatrix::<f64>::zeros(n, n);
    let mut rhs = nalgebra::DVector::<f64>::zeros(n);
    let mut v = nalgebra::DVector::<f64>::zeros(n);
    for (k, &p) in phi.iter().enumerate() {
        for (j, &h) in orders.iter().enumerate() {
            let (sin, cos) = (h as f64 * p).sin_cos();
            v[2 * j] = cos;
            v[2 * j + 1] = sin;
        }
        v[n - 1] = 1.0;
        normal.ger(1.0, &v, &v, 1.0);
        rhs.axpy(values(k), &v, 1.0);
    }
    let c = normal.lu().solve(&rhs)?;
    let amps: Vec<f64> = (0..orders.len())
        .map(|j| c[2 * j].hypot(c[2 * j + 1]))
        .collect();
    amps.iter().all(|a| a.is_finite()).then_some(amps)
}

/// The amplitude of the `f_hz` \[Hz\] tone in `x` sampled at times `t` \[s\]
/// (units of `x`); `None` as for [`fit`].
pub fn amplitude(t: &[f64], x: &[f64], f_hz: f64) -> Option<f64> {
    if t.len() != x.len() || !(f_hz.is_finite() && f_hz > 0.0) {
        return None;
    }
    let w = core::f64::consts::TAU * f_hz;
    let phi: Vec<f64> = t.iter().map(|&s| w * s).collect();
    fit(&phi, |k| x[k]).map(|(a, b, _)| a.hypot(b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_tone_beside_an_offset_and_another_tone() {
        let t: Vec<f64> = (0..5000).map(|k| k as f64 * 200e-6).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&s| {
                3e-6 * (core::f64::consts::TAU * 120.0 * s + 0.4).sin()
                    + 1e-6
                    + 2e-6 * (core::f64::consts::TAU * 37.0 * s).cos()
            })
            .collect();
        let a = amplitude(&t, &x, 120.0).unwrap();
        // the 37 Hz tone leaks by its correlation over 1 s: well below 1 %
        assert!((a - 3e-6).abs() < 1e-8, "{a:e}");
        assert!(amplitude(&t[..10], &x[..10], 120.0).is_none());
        assert!(amplitude(&t, &x, 0.0).is_none());
    }

    /// A 1x and a 2x component with an offset: the joint fit returns both
    /// amplitudes; a stretch of under three periods, an order 0 and a
    /// repeated order are refused.
    #[test]
    fn fits_two_orders_jointly() {
        let phi: Vec<f64> = (0..3000)
            .map(|k| 0.013 * k as f64 + 1e-6 * (k * k) as f64)
            .collect();
        let x = |k: usize| 5e-6 * (phi[k] + 0.3).cos() + 2e-6 * (2.0 * phi[k] - 1.1).cos() + 4e-6;
        let a = fit_orders(&phi, x, &[1, 2]).unwrap();
        assert!(
            (a[0] - 5e-6).abs() < 1e-15 && (a[1] - 2e-6).abs() < 1e-15,
            "{a:?}"
        );
        let b = fit_orders(&phi, x, &[2, 1]).unwrap();
        assert!((b[0] - 2e-6).abs() < 1e-15, "{b:?}");
        assert!(fit_orders(&phi[..100], x, &[1, 2]).is_none());
        assert!(fit_orders(&phi, x, &[0, 2]).is_none());
        assert!(fit_orders(&phi, x, &[2, 2]).is_none());
        assert!(fit_orders(&phi, x, &[]).is_none());
    }
}
