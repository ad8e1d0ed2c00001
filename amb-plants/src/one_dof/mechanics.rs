//! The moving mass between its backup-bearing stops.

/// Applies the stops at `+-clearance` \[m\] to `(q, v)` \[m, m/s\]: a perfectly
/// inelastic contact (the mass stays on the stop while pushed into it).
/// Returns `true` when the mass is on a stop.
#[inline]
pub fn apply_stops(q: &mut f64, v: &mut f64, clearance: f64) -> bool {
    if *q >= clearance {
        *q = clearance;
        if *v > 0.0 {
            *v = 0.0;
        }
        true
    } else if *q <= -clearance {
        *q = -clearance;
        if *v < 0.0 {
            *v = 0.0;
        }
        true
    } else {
        false
    }
}

/// One classical Runge-Kutta step of `x' = f(x)` over `h`.
#[inline]
pub fn rk4<const N: usize>(x: &mut [f64; N], h: f64, f: impl Fn(&[f64; N]) -> [f64; N]) {
    let k1 = f(x);
    let mut tmp = [0.0; N];
    for i in 0..N {
        tmp[i] = x[i] + 0.5 * h * k1[i];
    }
    let k2 = f(&tmp);
    for i in 0..N {
        tmp[i] = x[i] + 0.5 * h * k2[i];
    }
    let k3 = f(&tmp);
    for i in 0..N {
        tmp[i] = x[i] + h * k3[i];
    }
    let k4 = f(&tmp);
    for i in 0..N {
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}
