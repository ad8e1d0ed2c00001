//! The moving mass between its backup-bearing stops, and how the 1-DOF
//! plants split a held-input step into current-loop periods.

use amb_core::traits::PlantStatus;

/// The start of a [`Plant::step`](amb_core::traits::Plant::step) of the
/// 1-DOF plants: the control current to apply (`u`, or 0 A when `u` is not
/// finite) and the status with the rejection reported.
#[inline]
pub(crate) fn held_input(u: f64) -> (f64, PlantStatus) {
    let rejected = !u.is_finite();
    (
        if rejected { 0.0 } else { u },
        PlantStatus {
            input_rejected: rejected,
            ..PlantStatus::default()
        },
    )
}

/// Calls `period(h)` for consecutive current-loop periods of length `h`
/// covering `dt` \[s\] (the last one shorter when `period` does not divide
/// `dt`); nothing for a `dt` that is not finite and positive. `period(h)`
/// returns whether the mass touched a stop; the result is whether any did.
#[inline]
pub(crate) fn for_each_period(dt: f64, period: f64, mut step: impl FnMut(f64) -> bool) -> bool {
    let mut touched = false;
    if !(dt.is_finite() && dt > 0.0) {
        return touched;
    }
    // at most ceil(dt / period) + 1 periods, whatever the rounding: a
    // period too small to change `remaining` cannot loop forever
    let max_periods = (dt / period).ceil().min(u32::MAX as f64) as u64 + 1;
    let mut remaining = dt;
    for _ in 0..max_periods {
        if remaining <= 1e-12 * dt {
            break;
        }
        let h = remaining.min(period);
        touched |= step(h);
        remaining -= h;
    }
    touched
}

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
