//! Frequency responses of discrete-time LTI systems and loop margins.
//!
//! The response of `x+ = A x + B u`, `y = C x + D u` at angular frequency
//! `omega` \[rad/s\] is `C (e^{j omega Ts} I - A)^-1 B + D`.

use nalgebra::{Complex, DMatrix};

/// Frequency response of a SISO discrete system at `omega` \[rad/s\] with
/// sample time `ts` \[s\]. Design-time (allocates).
pub fn siso_response(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: f64,
    ts: f64,
    omega: f64,
) -> Complex<f64> {
    let n = a.nrows();
    let z = Complex::from_polar(1.0, omega * ts);
    let mut m = a.map(|v| Complex::new(-v, 0.0));
    for i in 0..n {
        m[(i, i)] += z;
    }
    let bc = b.map(|v| Complex::new(v, 0.0));
    let x = m.lu().solve(&bc);
    let g = match x {
        Some(x) => (c.map(|v| Complex::new(v, 0.0)) * x)[(0, 0)],
        None => Complex::new(f64::INFINITY, 0.0),
    };
    g + Complex::new(d, 0.0)
}

/// Log-spaced frequencies \[Hz\] from `f_min` to `f_max`, `n` points.
pub fn log_space(f_min: f64, f_max: f64, n: usize) -> Vec<f64> {
    let (a, b) = (f_min.ln(), f_max.ln());
    (0..n)
        .map(|k| (a + (b - a) * k as f64 / (n.max(2) - 1) as f64).exp())
        .collect()
}

/// Stability margins read off a loop transfer `L(j omega)` on a grid.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Margins {
    /// Upper gain margin \[dB\]: how much the loop gain may grow, at the
    /// phase crossover with `|L| < 1` nearest to instability; `None` if none.
    pub gain_margin_db: Option<f64>,
    /// Lower gain margin \[dB\] (negative): how much the loop gain may shrink
    /// (open-loop unstable plants need a minimum gain); `None` if none.
    pub lower_gain_margin_db: Option<f64>,
    /// Phase margin \[deg\] at the gain crossover with the smallest margin.
    pub phase_margin_deg: Option<f64>,
    /// Frequency of that gain crossover \[Hz\].
    pub crossover_hz: Option<f64>,
}

/// Margins of the loop `l[k]` sampled at `f_hz[k]` (negative feedback,
/// `S = 1 / (1 + L)`), by linear interpolation between grid points.
pub fn margins(f_hz: &[f64], l: &[Complex<f64>]) -> Margins {
    let mut m = Margins::default();
    for k in 1..l.len() {
        let (l0, l1) = (l[k - 1], l[k]);
        // phase crossover: L crosses the negative real axis (Im changes sign, Re < 0)
        if l0.im.signum() != l1.im.signum() && l0.im != 0.0 {
            let t = l0.im / (l0.im - l1.im);
            let re = l0.re + t * (l1.re - l0.re);
            if re < 0.0 {
                let gm = -20.0 * (-re).log10();
                if gm > 0.0 {
                    m.gain_margin_db = Some(m.gain_margin_db.map_or(gm, |g: f64| g.min(gm)));
                } else {
                    m.lower_gain_margin_db =
                        Some(m.lower_gain_margin_db.map_or(gm, |g: f64| g.max(gm)));
                }
            }
        }
        // gain crossover: |L| crosses 1
        let (a0, a1) = (l0.norm(), l1.norm());
        if (a0 - 1.0) * (a1 - 1.0) < 0.0 {
            let t = (1.0 - a0) / (a1 - a0);
            let li = l0 + (l1 - l0) * t;
            let pm = 180.0 - li.arg().to_degrees().abs();
            if m.phase_margin_deg.is_none_or(|p| pm < p) {
                m.phase_margin_deg = Some(pm);
                m.crossover_hz = Some(f_hz[k - 1] + t * (f_hz[k] - f_hz[k - 1]));
            }
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn first_order_lag_matches_its_closed_form() {
        // x+ = a x + u, y = x: G = 1 / (z - a)
        let (a, ts, w) = (0.5, 1e-3, 300.0);
        let g = siso_response(&dmatrix![a], &dmatrix![1.0], &dmatrix![1.0], 0.0, ts, w);
        let z = Complex::from_polar(1.0, w * ts);
        let want = Complex::new(1.0, 0.0) / (z - a);
        assert!((g - want).norm() < 1e-14);
    }

    #[test]
    fn margins_of_a_known_loop() {
        // L = k / (1 + s)^3 on a dense grid: phase crossover at w = sqrt(3),
        // |L| = k / 8 there; k = 4 gives 6.02 dB
        let f = log_space(0.01, 10.0, 4000);
        let l: Vec<Complex<f64>> = f
            .iter()
            .map(|&hz| {
                let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * hz);
                Complex::new(4.0, 0.0) / ((s + 1.0) * (s + 1.0) * (s + 1.0))
            })
            .collect();
        let m = margins(&f, &l);
        assert!((m.gain_margin_db.unwrap() - 20.0 * 2f64.log10()).abs() < 1e-3);
        assert!(m.phase_margin_deg.unwrap() > 0.0);
    }
}
