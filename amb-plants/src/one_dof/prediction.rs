//! The rig's nonlinear prediction model: eq (1) with the force of eq (2)
//! instead of its linearisation eq (3), for the extended Kalman filter and
//! the nonlinear OF-MPC (the paper's Section 6).

use amb_core::nonlinear::{ContinuousModel, RhsJacobian};
use amb_core::{validate, Dims, Result};
use nalgebra::DMatrix;

use super::params::OneDofParams;

/// The smallest air gap the model evaluates the force at, as a fraction of
/// the nominal gap `q0` \[-\]: eq (2) is singular at `|q| = q0`, beyond the
/// rig's stops; closer than this the gap is held here, so a prediction
/// from a wild estimate stays finite.
pub const MIN_GAP_FRACTION: f64 = 0.02;

/// eq (1) with eq (2): `x = [q [m], v [m/s]]` (with `current_lag`:
/// `[q, v, i [A]]`, the control current behind a first-order lag of the
/// current loops), `u = i_c` \[A\], `d` a force \[N\] (eq 10's input
/// disturbance), `y = q`:
///
/// ```text
/// dq/dt = v
/// m dv/dt = f_m(i, q) + d,   f_m = Gamma cos(alpha) ( i_1^2 / (q0 - q)^2 - i_2^2 / (q0 + q)^2 )
/// i_1 = max(i0 + i, 0),  i_2 = max(i0 - i, 0)     (a coil switches off beyond |i| = i0)
/// di/dt = (i_c - i) / tau                          (with the lag; else i = i_c)
/// ```
///
/// with `Gamma = mu0 n^2 S / 4` ([`OneDofParams::gamma`]). At `q = 0`,
/// `i = 0` its Jacobians are eq (3)'s `k_i`, `k_q` at the bias
/// ([`OneDofParams::linearised_factors`]). Where a coil switches off the
/// force has a kink; the Jacobian there is the one of the side with both
/// coils on.
#[derive(Debug, Clone, PartialEq)]
pub struct OneDofPrediction {
    /// `Gamma cos(alpha)` \[N m^2/A^2\].
    gain: f64,
    /// `q0` \[m\].
    gap: f64,
    /// `m` \[kg\].
    mass: f64,
    /// `i0` \[A\].
    bias: f64,
    /// `tau` \[s\] of the current loops' lag, if modelled.
    lag: Option<f64>,
    c: DMatrix<f64>,
    cd: DMatrix<f64>,
}

impl OneDofPrediction {
    /// The model of `params` at bias `bias_current` \[A\] (the rig's
    /// `params.bias_current`, or another for a low-bias design), with the
    /// current loops as a lag of `current_lag` \[s\] or without them.
    /// Errors name the bad parameter.
    pub fn new(params: &OneDofParams, bias_current: f64, current_lag: Option<f64>) -> Result<Self> {
        params.validate()?;
        validate::positive("bias current i0 [A]", bias_current)?;
        if let Some(tau) = current_lag {
            validate::positive("current-loop lag tau [s]", tau)?;
        }
        let nx = if current_lag.is_some() { 3 } else { 2 };
        let mut c = DMatrix::zeros(1, nx);
        c[(0, 0)] = 1.0;
        Ok(Self {
            gain: params.gamma() * params.pole_angle.cos(),
            gap: params.nominal_gap,
            mass: params.mass,
            bias: bias_current,
            lag: current_lag,
            c,
            cd: DMatrix::zeros(1, 1),
        })
    }

    /// A coil's current `max(z, 0)` and its derivative in `z` (1 at the
    /// kink: the side with the coil on) \[A\], \[-\].
    fn coil(z: f64) -> (f64, f64) {
        if z >= 0.0 {
            (z, 1.0)
        } else {
            (0.0, 0.0)
        }
    }

    /// The bias current `i0` \[A\].
    pub fn bias_current(&self) -> f64 {
        self.bias
    }

    /// The moving mass `m` \[kg\].
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// The current loops' lag \[s\], if modelled.
    pub fn current_lag(&self) -> Option<f64> {
        self.lag
    }

    /// eq (2): the force \[N\] at control current `i` \[A\] and displacement
    /// `q` \[m\], with its derivatives `df/di` \[N/A\] and `df/dq` \[N/m\].
    #[inline]
    pub fn force(&self, i: f64, q: f64) -> (f64, f64, f64) {
        let min = MIN_GAP_FRACTION * self.gap;
        // gaps of the +q and the -q magnet; held at `min` (derivative in q 0)
        let (g1, dg1) = if self.gap - q > min {
            (self.gap - q, -1.0)
        } else {
            (min, 0.0)
        };
        let (g2, dg2) = if self.gap + q > min {
            (self.gap + q, 1.0)
        } else {
            (min, 0.0)
        };
        // coil currents, switched off below zero (hard: the one-sided
        // derivative with both coils on at the kink)
        let (i1, di1) = Self::coil(self.bias + i);
        let (i2, s2) = Self::coil(self.bias - i);
        let di2 = -s2;
        // two divisions, the rest products: this runs 4 times an RK4 step
        let (r1, r2) = (1.0 / g1, 1.0 / g2);
        let (a1, a2) = (i1 * r1, i2 * r2);
        let (t1, t2) = (a1 * a1, a2 * a2);
        let f = self.gain * (t1 - t2);
        let df_di = 2.0 * self.gain * (a1 * di1 * r1 - a2 * di2 * r2);
        // d(i^2 / g^2)/dq = -2 i^2 / g^3 dg/dq
        let df_dq = 2.0 * self.gain * (t2 * r2 * dg2 - t1 * r1 * dg1);
        (f, df_di, df_dq)
    }
}

impl ContinuousModel for OneDofPrediction {
    fn dims(&self) -> Dims {
        Dims {
            nx: self.c.ncols(),
            nu: 1,
            ny: 1,
            nd: 1,
        }
    }

    #[inline(always)]
    fn rhs(
        &self,
        x: &[f64],
        u: &[f64],
        d: &[f64],
        dx: &mut [f64],
        jac: Option<&mut RhsJacobian<'_>>,
    ) {
        let (q, v) = (x[0], x[1]);
        let i = if self.lag.is_some() { x[2] } else { u[0] };
        let (f, df_di, df_dq) = self.force(i, q);
        let inv_m = 1.0 / self.mass;
        dx[0] = v;
        dx[1] = (f + d[0]) * inv_m;
        if let Some(tau) = self.lag {
            dx[2] = (u[0] - x[2]) / tau;
        }
        if let Some(j) = jac {
            j.set_x(0, 1, 1.0);
            j.set_x(1, 0, df_dq * inv_m);
            j.set_d(1, 0, inv_m);
            match self.lag {
                Some(tau) => {
                    j.set_x(1, 2, df_di * inv_m);
                    j.set_x(2, 2, -1.0 / tau);
                    j.set_u(2, 0, 1.0 / tau);
                }
                None => j.set_u(1, 0, df_di * inv_m),
            }
        }
    }

    fn c(&self) -> &DMatrix<f64> {
        &self.c
    }

    fn cd(&self) -> &DMatrix<f64> {
        &self.cd
    }
}
