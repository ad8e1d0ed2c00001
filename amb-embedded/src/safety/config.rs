//! The supervisor's limits and rates, checked once at start-up.

/// Limits and rates of the [`Supervisor`](super::Supervisor) for `NY`
/// measured positions. Every field is in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafetyConfig<const NY: usize> {
    /// Controller period \[s\].
    pub ts: f64,
    /// Where each measured position rests on its backup bearing \[m\]
    /// (e.g. `-clearance`): levitation starts and landing ends there.
    pub rest: [f64; NY],
    /// Rate of the reference ramp from rest to the commanded position
    /// \[m/s\].
    pub lift_speed: f64,
    /// Rate of the reference ramp down to rest when landing \[m/s\].
    pub land_speed: f64,
    /// Distance \[m\] within which the measurement counts as arrived at the
    /// ramp's end (levitated, or landed).
    pub arrive_tolerance: f64,
    /// Periods in a row within [`arrive_tolerance`](Self::arrive_tolerance)
    /// that make an arrival.
    pub arrive_periods: u32,
    /// Extra time \[s\] after a landing ramp ends before the currents are
    /// cut anyway (a rotor held off its bearing by a load).
    pub land_timeout: f64,
    /// Periods without a fresh sample that make
    /// [`Fault::StaleMeasurement`](super::Fault::StaleMeasurement).
    pub stale_periods: u32,
    /// Largest plausible `abs(y)` \[m\].
    pub max_abs_measurement: f64,
    /// Periods in a row out of range (or non-finite) that make
    /// [`Fault::MeasurementOutOfRange`](super::Fault::MeasurementOutOfRange).
    pub out_of_range_periods: u32,
    /// Periods in a row with no MPC input (fallback law or held input)
    /// that make [`Fault::SolverFallbacks`](super::Fault::SolverFallbacks).
    pub fallback_streak: u32,
    /// Largest commanded `abs(u)` \[A\].
    pub max_abs_current: f64,
    /// Periods without a finite speed that make
    /// [`Fault::SpeedLost`](super::Fault::SpeedLost); 0: the loop has no
    /// speed signal and none is expected.
    pub speed_timeout_periods: u32,
}

/// A [`SafetyConfig`] field that breaks its rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafetyConfigError {
    /// The field.
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// The rule it breaks.
    pub rule: &'static str,
}

impl core::fmt::Display for SafetyConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "safety {} = {}: {}", self.field, self.value, self.rule)
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), SafetyConfigError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SafetyConfigError {
            field,
            value,
            rule: "must be finite and > 0",
        })
    }
}

fn at_least_one(field: &'static str, value: u32) -> Result<(), SafetyConfigError> {
    if value >= 1 {
        Ok(())
    } else {
        Err(SafetyConfigError {
            field,
            value: f64::from(value),
            rule: "must be at least 1 period",
        })
    }
}

impl<const NY: usize> SafetyConfig<NY> {
    /// Defaults for a rig with clearance `clearance` \[m\] (the rotor rests
    /// at `-clearance`), current bound `u_max` \[A\] and period `ts` \[s\]:
    /// lift at 2 mm/s, land at 1 mm/s, arrived within 5 % of the
    /// clearance for 10 ms, 5 periods without a sample or 3 out of range
    /// (at 1.5 times the clearance) fault, 25 periods of fallbacks land,
    /// overcurrent at 1.2 `u_max`, no speed signal.
    pub fn for_rig(clearance: f64, u_max: f64, ts: f64) -> Self {
        let periods = |s: f64| {
            let n = libm::ceil(s / ts);
            if n.is_finite() && n >= 1.0 && n < f64::from(u32::MAX) {
                n as u32
            } else {
                1
            }
        };
        Self {
            ts,
            rest: [-clearance; NY],
            lift_speed: 2e-3,
            land_speed: 1e-3,
            arrive_tolerance: 0.05 * clearance,
            arrive_periods: periods(0.01),
            land_timeout: 0.2,
            stale_periods: 5,
            max_abs_measurement: 1.5 * clearance,
            out_of_range_periods: 3,
            fallback_streak: 25,
            max_abs_current: 1.2 * u_max,
            speed_timeout_periods: 0,
        }
    }

    /// Checks every field; the error names the first that breaks its rule.
    pub fn check(&self) -> Result<(), SafetyConfigError> {
        positive("ts [s]", self.ts)?;
        positive("lift_speed [m/s]", self.lift_speed)?;
        positive("land_speed [m/s]", self.land_speed)?;
        positive("arrive_tolerance [m]", self.arrive_tolerance)?;
        positive("max_abs_measurement [m]", self.max_abs_measurement)?;
        positive("max_abs_current [A]", self.max_abs_current)?;
        if !(self.land_timeout.is_finite() && self.land_timeout >= 0.0) {
            return Err(SafetyConfigError {
                field: "land_timeout [s]",
                value: self.land_timeout,
                rule: "must be finite and >= 0",
            });
        }
        for &r in &self.rest {
            if !(r.is_finite() && libm::fabs(r) < self.max_abs_measurement) {
                return Err(SafetyConfigError {
                    field: "rest [m]",
                    value: r,
                    rule: "must be finite and inside max_abs_measurement",
                });
            }
        }
        at_least_one("arrive_periods", self.arrive_periods)?;
        at_least_one("stale_periods", self.stale_periods)?;
        at_least_one("out_of_range_periods", self.out_of_range_periods)?;
        at_least_one("fallback_streak", self.fallback_streak)?;
        Ok(())
    }
}
