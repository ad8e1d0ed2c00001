//! Coils and their PI current loops (Section 4.1).

/// Parameters of one PI current loop driving a coil through an H-bridge.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct CurrentLoopParams {
    /// Proportional gain `K_p` \[V/A\] (the paper: 55).
    pub kp: f64,
    /// Integral time `tau_i` \[s\]; `None` uses `L0 / R` (the paper's choice).
    pub tau_i: Option<f64>,
    /// H-bridge output limit `|V| <= v_max` \[V\] (the paper's 24 V bus).
    pub v_max: f64,
    /// Loop rate \[Hz\] (the paper: 20 kHz, the PWM frequency); at most
    /// [`MAX_RATE_HZ`](Self::MAX_RATE_HZ). The plants integrate one step per
    /// loop period, so the rate is also their cost.
    pub rate_hz: f64,
}

impl Default for CurrentLoopParams {
    fn default() -> Self {
        Self {
            kp: 55.0,
            tau_i: None,
            v_max: 24.0,
            rate_hz: 20e3,
        }
    }
}

impl CurrentLoopParams {
    /// The highest loop rate accepted \[Hz\]: 1 MHz, fifty times the paper's
    /// PWM and above any H-bridge of a magnetic bearing.
    pub const MAX_RATE_HZ: f64 = 1e6;

    /// Checks every value; the error names the parameter and the rule.
    pub fn validate(&self) -> amb_core::Result<()> {
        use amb_core::validate::positive;
        positive("current loop K_p [V/A]", self.kp)?;
        if let Some(t) = self.tau_i {
            positive("current loop tau_i [s]", t)?;
        }
        positive("H-bridge voltage limit [V]", self.v_max)?;
        positive("current loop rate [Hz]", self.rate_hz)?;
        if self.rate_hz > Self::MAX_RATE_HZ {
            return Err(amb_core::CoreError::InvalidParameter {
                what: "current loop rate [Hz]",
                value: self.rate_hz,
                rule: "must be at most 1 MHz (the plants integrate one step per loop period)",
            });
        }
        Ok(())
    }
}

impl CurrentLoopParams {
    /// Checks that this PI loop, run at [`rate_hz`](Self::rate_hz) on the
    /// coil of `params` (resistance `R`, inductance `L0`) with integral time
    /// `tau_i` \[s\] and `substeps` RK4 steps per loop period, is a stable
    /// discrete system. With the voltage held over the period `h`, the coil
    /// current obeys `i+ = a i + b V` with `a = exp(-R h / L0)` and
    /// `b = (1 - a) / R`; the loop `V = K_p e + I`, `I+ = I + K_p h/tau_i e`
    /// has the characteristic polynomial `z^2 - T z + D` with
    /// `T = 1 + a - b K_p` and `D = a - b K_p + b K_p h / tau_i`, stable iff
    /// `|D| < 1` and `|T| < 1 + D` (Jury). The RK4 step `h / substeps` must
    /// also be inside RK4's real stability interval, `R h_s / L0 < 2.78`.
    /// Without this check a loop gain too high for its coil (or an
    /// inductance of 1e-20 H) drives the currents to infinity.
    pub fn check_discrete(
        &self,
        params: &super::OneDofParams,
        tau_i: f64,
        substeps: usize,
    ) -> amb_core::Result<()> {
        let h = 1.0 / self.rate_hz;
        let (r, l) = (params.coil_resistance, params.coil_inductance);
        let x = r * h / (l * substeps.max(1) as f64);
        if x.is_nan() || x >= 2.78 {
            return Err(amb_core::CoreError::InvalidParameter {
                what: "coil time constant L0/R per RK4 substep [s]",
                value: l / r,
                rule: "R h_sub / L0 must be below 2.78 (RK4's stability limit): raise the inductance, the loop rate or the substeps",
            });
        }
        let a = (-r * h / l).exp();
        let bk = (1.0 - a) / r * self.kp;
        let t = 1.0 + a - bk;
        let d = a - bk + bk * h / tau_i;
        if !(d.abs() < 1.0 && t.abs() < 1.0 + d) {
            return Err(amb_core::CoreError::InvalidParameter {
                what: "current loop K_p [V/A]",
                value: self.kp,
                rule: "makes the discrete PI current loop unstable on this coil (Jury: |D| < 1 and |T| < 1 + D with a = exp(-R h/L0)): lower K_p or raise the loop rate",
            });
        }
        Ok(())
    }
}

/// A discrete PI current controller with anti-windup by conditional
/// integration: `V = sat(K_p e + I)`, `I += K_p T/tau_i e` only while the
/// output is not saturated in the direction of `e`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiCurrentController {
    kp: f64,
    ki_ts: f64,
    v_max: f64,
    integral: f64,
}

impl PiCurrentController {
    /// A controller with gain `kp` \[V/A\], integral time `tau_i` \[s\], period
    /// `ts` \[s\] and output limit `v_max` \[V\].
    pub fn new(kp: f64, tau_i: f64, ts: f64, v_max: f64) -> Self {
        Self {
            kp,
            ki_ts: kp * ts / tau_i,
            v_max,
            integral: 0.0,
        }
    }

    /// Voltage command \[V\] for reference and measured current \[A\].
    #[inline]
    pub fn update(&mut self, i_ref: f64, i_meas: f64) -> f64 {
        let e = i_ref - i_meas;
        let v = self.kp * e + self.integral;
        let sat = v.clamp(-self.v_max, self.v_max);
        // integrate unless that would push further into saturation
        if sat == v || (v > self.v_max && e < 0.0) || (v < -self.v_max && e > 0.0) {
            self.integral += self.ki_ts * e;
        }
        sat
    }

    /// Sets the integrator so that the output is `v` \[V\] at zero error
    /// (bumpless start at a known operating point).
    pub fn preset(&mut self, v: f64) {
        self.integral = v.clamp(-self.v_max, self.v_max);
    }

    /// The integrator state \[V\].
    pub fn integral(&self) -> f64 {
        self.integral
    }
}

/// The coil's electrical equation `L di/dt = V - R i - e_m`, with a current
/// that cannot reverse (the drive's diodes clamp it at zero).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coil {
    /// Resistance `R` \[Ohm\].
    pub resistance: f64,
    /// Nominal inductance `L0` \[H\].
    pub inductance: f64,
}

impl Coil {
    /// `di/dt` \[A/s\] for voltage `v` \[V\], current `i` \[A\], back-EMF `emf` \[V\]
    /// and inverse inductance `inv_l = 1/L` \[1/H\]; zero when the current is
    /// at zero and would go negative.
    #[inline]
    pub fn di_dt(&self, v: f64, i: f64, emf: f64, inv_l: f64) -> f64 {
        let d = (v - self.resistance * i - emf) * inv_l;
        if i <= 0.0 && d < 0.0 {
            0.0
        } else {
            d
        }
    }
}
