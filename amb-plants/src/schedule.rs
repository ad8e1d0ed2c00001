//! Time schedules for disturbance inputs: piecewise constant (a
//! disturbance current stepped in at 0.1 s, a load staircase, a
//! bias-current schedule), plus optional sine tones (an identification
//! excitation: a stepped sine added to the control current).

use amb_core::CoreError;

/// A value in time: piecewise constant (`initial` until the first step,
/// then each step's value from its time on), plus the sine tones active at
/// that time.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    initial: f64,
    /// `(time [s], value)`, strictly increasing in time.
    steps: Vec<(f64, f64)>,
    /// Sine tones added to the steps' value.
    tones: Vec<Tone>,
}

/// A sine `amplitude sin(2 pi f_hz (t - start))` on `[start, end)` \[s\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tone {
    /// Start \[s\] (the phase is zero there).
    pub start: f64,
    /// End \[s\] (exclusive).
    pub end: f64,
    /// Frequency \[Hz\].
    pub f_hz: f64,
    /// Amplitude, in the schedule's unit.
    pub amplitude: f64,
}

impl Schedule {
    /// A constant value.
    pub fn constant(value: f64) -> Self {
        Self {
            initial: value,
            steps: Vec::new(),
            tones: Vec::new(),
        }
    }

    /// `initial` until the first step time, then the steps' values.
    /// Times must be finite and strictly increasing, values finite.
    pub fn steps(initial: f64, steps: Vec<(f64, f64)>) -> Result<Self, CoreError> {
        if !initial.is_finite() {
            return Err(CoreError::InvalidParameter {
                what: "schedule initial value",
                value: initial,
                rule: "must be finite",
            });
        }
        let mut last = f64::NEG_INFINITY;
        for &(t, v) in &steps {
            if !(t.is_finite() && t > last) {
                return Err(CoreError::InvalidParameter {
                    what: "schedule step time [s]",
                    value: t,
                    rule: "must be finite and strictly increasing",
                });
            }
            if !v.is_finite() {
                return Err(CoreError::InvalidParameter {
                    what: "schedule step value",
                    value: v,
                    rule: "must be finite",
                });
            }
            last = t;
        }
        Ok(Self {
            initial,
            steps,
            tones: Vec::new(),
        })
    }

    /// The schedule with `tones` added (each finite, `start < end`,
    /// frequency > 0).
    pub fn with_tones(mut self, tones: Vec<Tone>) -> Result<Self, CoreError> {
        for t in &tones {
            let bad = |what: &'static str, value: f64, rule: &'static str| {
                Err(CoreError::InvalidParameter { what, value, rule })
            };
            if !(t.start.is_finite() && t.end.is_finite() && t.start < t.end) {
                return bad(
                    "tone start [s]",
                    t.start,
                    "must be finite and before its end",
                );
            }
            if !(t.f_hz.is_finite() && t.f_hz > 0.0) {
                return bad("tone frequency [Hz]", t.f_hz, "must be finite and > 0");
            }
            if !t.amplitude.is_finite() {
                return bad("tone amplitude", t.amplitude, "must be finite");
            }
        }
        self.tones = tones;
        Ok(self)
    }

    /// A single step from `before` to `after` at time `t` \[s\].
    pub fn step_at(t: f64, before: f64, after: f64) -> Result<Self, CoreError> {
        Self::steps(before, vec![(t, after)])
    }

    /// The value at time `t` \[s\]. Allocation-free; `O(log steps +
    /// tones)`.
    pub fn at(&self, t: f64) -> f64 {
        let idx = self.steps.partition_point(|&(ts, _)| ts <= t);
        let base = if idx == 0 {
            self.initial
        } else {
            self.steps[idx - 1].1
        };
        self.tones
            .iter()
            .filter(|tone| tone.start <= t && t < tone.end)
            .fold(base, |v, tone| {
                v + tone.amplitude
                    * (2.0 * core::f64::consts::PI * tone.f_hz * (t - tone.start)).sin()
            })
    }

    /// The step times \[s\].
    pub fn times(&self) -> impl Iterator<Item = f64> + '_ {
        self.steps.iter().map(|s| s.0)
    }
}

impl Default for Schedule {
    fn default() -> Self {
        Self::constant(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn piecewise_constant() {
        let s = Schedule::steps(0.0, vec![(0.1, 0.25), (0.5, 0.0)]).unwrap();
        assert_eq!(s.at(0.0), 0.0);
        assert_eq!(s.at(0.0999), 0.0);
        assert_eq!(s.at(0.1), 0.25);
        assert_eq!(s.at(0.3), 0.25);
        assert_eq!(s.at(0.7), 0.0);
        assert!(Schedule::steps(0.0, vec![(0.2, 1.0), (0.1, 2.0)]).is_err());
        assert!(Schedule::steps(f64::NAN, vec![]).is_err());
    }

    #[test]
    fn tones_add_to_the_steps_inside_their_window() {
        let s = Schedule::step_at(1.0, 0.0, 2.0)
            .unwrap()
            .with_tones(vec![Tone {
                start: 0.5,
                end: 1.5,
                f_hz: 1.0,
                amplitude: 0.1,
            }])
            .unwrap();
        assert_eq!(s.at(0.25), 0.0);
        assert!((s.at(0.75) - 0.1).abs() < 1e-12); // a quarter period in
        assert!((s.at(1.25) - (2.0 - 0.1)).abs() < 1e-12);
        assert_eq!(s.at(1.5), 2.0);
        let bad = Schedule::constant(0.0).with_tones(vec![Tone {
            start: 1.0,
            end: 1.0,
            f_hz: 5.0,
            amplitude: 0.1,
        }]);
        assert!(bad.is_err());
    }
}
