//! A design in another scalar: `Design<.., f64>::cast::<f32>()` rounds
//! every number once (as reading the `f64` bytes into an `f32` design
//! does), e.g. to run the single-precision run time on a PC beside the
//! double-precision one.

use crate::design::{Design, Fused, Harmonics, Saturation};
use crate::real::Real;

fn v<T: Real, U: Real, const N: usize>(x: &[T; N]) -> [U; N] {
    x.map(|e| U::from_f64(e.to_f64()))
}

fn m<T: Real, U: Real, const R: usize, const C: usize>(x: &[[T; C]; R]) -> [[U; C]; R] {
    x.map(|r| v(&r))
}

impl<const NA: usize, const NU: usize, const NY: usize, T: Real> Fused<NA, NU, NY, T> {
    /// The same blocks in `U`.
    pub fn cast<U: Real>(&self) -> Fused<NA, NU, NY, U> {
        Fused {
            zz: m(&self.zz),
            zu: m(&self.zu),
            zy: m(&self.zy),
            ze: m(&self.ze),
            ez: m(&self.ez),
            eu: m(&self.eu),
            ey: m(&self.ey),
            ee: m(&self.ee),
        }
    }
}

impl<
        const NX: usize,
        const ND: usize,
        const NA: usize,
        const NU: usize,
        const NY: usize,
        const NZ: usize,
        T: Real,
    > Design<NX, ND, NA, NU, NY, NZ, T>
{
    /// The same design in the scalar `U`, every number rounded once to
    /// the nearest `U` (the flags, counts and iteration caps unchanged).
    pub fn cast<U: Real>(&self) -> Design<NX, ND, NA, NU, NY, NZ, U> {
        Design {
            ts: U::from_f64(self.ts.to_f64()),
            filter: self.filter,
            max_abs_measurement: U::from_f64(self.max_abs_measurement.to_f64()),
            corrected: self.corrected.cast(),
            open_loop: self.open_loop.cast(),
            t_xr: m(&self.t_xr),
            t_xd: m(&self.t_xd),
            t_ur: m(&self.t_ur),
            t_ud: m(&self.t_ud),
            least_squares: self.least_squares,
            saturation: self.saturation.as_ref().map(|s| Saturation {
                h_inv: m(&s.h_inv),
                h: m(&s.h),
                g_t_qs: m(&s.g_t_qs),
                g_d: m(&s.g_d),
                s_u: m(&s.s_u),
                s_d: m(&s.s_d),
                max_iterations: s.max_iterations,
            }),
            u_min: v(&self.u_min),
            u_max: v(&self.u_max),
            a: m(&self.a),
            b: m(&self.b),
            bd: m(&self.bd),
            disturbance_in_prediction: self.disturbance_in_prediction,
            hinv_f_cols: m(&self.hinv_f_cols),
            hinv_f_c_cols: m(&self.hinv_f_c_cols),
            h_inv: m(&self.h_inv),
            h: m(&self.h),
            max_iterations: self.max_iterations,
            lq_gain: m(&self.lq_gain),
            has_fallback: self.has_fallback,
            harmonics: self.harmonics.as_ref().map(|h| Harmonics {
                fundamental_hz: U::from_f64(h.fundamental_hz.to_f64()),
                order: h.order,
                rotation: m(&h.rotation),
                t_xh: m(&h.t_xh),
                t_uh: m(&h.t_uh),
                bound_shift: m(&h.bound_shift),
                c_d: m(&h.c_d),
                m_c_d: m(&h.m_c_d),
            }),
        }
    }
}
