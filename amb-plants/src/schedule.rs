//! Piecewise-constant time schedules for disturbance inputs (a disturbance
//! current stepped in at 0.1 s, a load staircase, a bias-current schedule).

use amb_core::CoreError;

/// A value that is piecewise constant in time: `initial` until the first
/// step, then each step's value from its time on.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    initial: f64,
    /// `(time [s], value)`, strictly increasing in time.
    steps: Vec<(f64, f64)>,
}

impl Schedule {
    /// A constant value.
    pub fn constant(value: f64) -> Self {
        Self {
            initial: value,
            steps: Vec::new(),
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
        Ok(Self { initial, steps })
    }

    /// A single step from `before` to `after` at time `t` \[s\].
    pub fn step_at(t: f64, before: f64, after: f64) -> Result<Self, CoreError> {
        Self::steps(before, vec![(t, after)])
    }

    /// The value at time `t` \[s\]. Allocation-free; `O(log steps)`.
    pub fn at(&self, t: f64) -> f64 {
        let idx = self.steps.partition_point(|&(ts, _)| ts <= t);
        if idx == 0 {
            self.initial
        } else {
            self.steps[idx - 1].1
        }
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
}
