//! Harmonic (rotating) disturbance states: the internal model of a
//! disturbance at `h f` for a fundamental `f` \[Hz\] (a rotor's spin
//! frequency `Omega / 2 pi`) and chosen orders `h`.
//!
//! The paper's disturbance state is constant (eq 10: `d(k+1) = d(k)`), so
//! by the internal-model principle the loop is offset-free for constant
//! loads. A disturbance at `omega = 2 pi h f` is generated in the same way by
//! an oscillator pair `xi = [xi_c, xi_s]` with
//!
//! ```text
//! xi(k+1) = R(theta) xi(k),   R(theta) = | cos theta  -sin theta |,   theta = omega Ts
//!                                        | sin theta   cos theta |
//! ```
//!
//! whose first component is the disturbance: on the **input** side it is a
//! force added to each of the plant's disturbance channels (the columns of
//! `B_d`: unbalance), on the **output** side a signal added to each
//! measured output (sensor runout). A pair per channel carries both the
//! amplitude and the phase; for a rotor, the pairs of the `x` and `y`
//! channels of one bearing plane are the forward and the backward whirl
//! circles of that plane in other coordinates (`x + j y` split into
//! `e^{+j omega t}` and `e^{-j omega t}` is a fixed orthogonal change of the
//! four states), so the model holds both whirl directions.
//!
//! [`AugmentedModel::with_harmonics`](crate::augment::AugmentedModel::with_harmonics)
//! appends the pairs to the constant states and checks what makes them
//! estimable: below the Nyquist frequency, not at 0 Hz (where a pair is the
//! constant state again), not on a pole of the plant, and the PBH test of
//! the augmented pair at `e^{+- j theta}` (the analogue of eq 12 at
//! `lambda = 1`).

use crate::error::{CoreError, Result};

/// The highest harmonic order accepted.
pub const MAX_HARMONIC_ORDER: u32 = 16;

/// Where a harmonic disturbance acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum HarmonicSide {
    /// A force through `B_d` (mass unbalance: `m e Omega^2` at 1x).
    Input,
    /// A signal added to each measurement through `C_d` (sensor runout).
    Output,
}

impl HarmonicSide {
    /// `input` or `output`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Input => "input",
            Self::Output => "output",
        }
    }
}

/// One harmonic of the disturbance model: order `h` on one side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Harmonic {
    /// Order `h >= 1`: the disturbance is at `h f` \[Hz\].
    pub order: u32,
    /// Input (force) or output (sensor) side.
    pub side: HarmonicSide,
}

/// The harmonic part of a disturbance model: the fundamental frequency and
/// the harmonics on either side. Each harmonic adds one oscillator pair per
/// channel (per column of `B_d` on the input side, per output on the output
/// side), after the constant states, in the order of `harmonics`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct HarmonicSet {
    /// Fundamental frequency `f` \[Hz\] (a rotor's `Omega / 2 pi`; `h f` is
    /// the frequency of harmonic `h`).
    pub fundamental_hz: f64,
    /// The harmonics (at least one, no two alike).
    pub harmonics: Vec<Harmonic>,
}

impl HarmonicSet {
    /// One harmonic of order `order` on `side` at `order * fundamental_hz`.
    pub fn single(fundamental_hz: f64, order: u32, side: HarmonicSide) -> Self {
        Self {
            fundamental_hz,
            harmonics: vec![Harmonic { order, side }],
        }
    }

    /// The same set at another fundamental (a scheduled design's grid point).
    pub fn at(&self, fundamental_hz: f64) -> Self {
        Self {
            fundamental_hz,
            harmonics: self.harmonics.clone(),
        }
    }

    /// Checks the set against a sample time `ts` \[s\]: the fundamental
    /// finite and > 0 (at 0 Hz a pair is the constant state again), orders
    /// in `1..=MAX_HARMONIC_ORDER` and none twice on one side, every `h f`
    /// below the Nyquist frequency `1 / (2 Ts)`.
    pub fn validate(&self, ts: f64) -> Result<()> {
        crate::validate::positive("sample time Ts [s]", ts)?;
        if self.harmonics.is_empty() {
            return Err(CoreError::InvalidParameter {
                what: "number of harmonics",
                value: 0.0,
                rule: "a harmonic disturbance model needs at least one harmonic",
            });
        }
        if !(self.fundamental_hz.is_finite() && self.fundamental_hz > 0.0) {
            return Err(CoreError::InvalidParameter {
                what: "harmonic fundamental frequency f [Hz]",
                value: self.fundamental_hz,
                rule: "must be finite and > 0 (at 0 Hz an oscillator pair is the constant \
                       disturbance state again)",
            });
        }
        for (i, h) in self.harmonics.iter().enumerate() {
            if h.order == 0 || h.order > MAX_HARMONIC_ORDER {
                return Err(CoreError::InvalidParameter {
                    what: "harmonic order h",
                    value: f64::from(h.order),
                    rule: "must be an integer in 1..=16",
                });
            }
            if self.harmonics[..i].contains(h) {
                return Err(CoreError::InvalidParameter {
                    what: "harmonic order h",
                    value: f64::from(h.order),
                    rule: "appears twice on the same side",
                });
            }
            if self.angle(*h, ts) >= core::f64::consts::PI {
                return Err(CoreError::InvalidParameter {
                    what: "harmonic frequency h f [Hz]",
                    value: self.frequency_hz(*h),
                    rule: "must be below the Nyquist frequency 1 / (2 Ts) of the controller",
                });
            }
        }
        Ok(())
    }

    /// `h f` \[Hz\] of harmonic `h`.
    pub fn frequency_hz(&self, h: Harmonic) -> f64 {
        f64::from(h.order) * self.fundamental_hz
    }

    /// The rotation angle per period `theta = 2 pi h f Ts` \[rad\].
    pub fn angle(&self, h: Harmonic, ts: f64) -> f64 {
        2.0 * core::f64::consts::PI * self.frequency_hz(h) * ts
    }

    /// Number of oscillator states for a plant with `nd` disturbance
    /// channels and `ny` outputs: 2 per channel per harmonic.
    pub fn states(&self, nd: usize, ny: usize) -> usize {
        self.harmonics
            .iter()
            .map(|h| match h.side {
                HarmonicSide::Input => 2 * nd,
                HarmonicSide::Output => 2 * ny,
            })
            .sum()
    }
}

/// What one disturbance state of an augmented model is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DisturbanceState {
    /// The constant disturbance of eq (10) on channel `channel` (a column
    /// of the plant's `B_d` / `C_d`).
    Constant {
        /// Index of the channel.
        channel: usize,
    },
    /// One component of an oscillator pair.
    Harmonic {
        /// The harmonic.
        harmonic: Harmonic,
        /// The channel: a column of `B_d` (input side) or an output (output side).
        channel: usize,
        /// `false` for the cosine (the disturbance itself), `true` for the sine.
        quadrature: bool,
    },
}

impl DisturbanceState {
    /// `true` for a constant state.
    pub fn is_constant(self) -> bool {
        matches!(self, Self::Constant { .. })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_the_rule() {
        let ts = 200e-6;
        assert!(HarmonicSet::single(120.0, 1, HarmonicSide::Input)
            .validate(ts)
            .is_ok());
        for (set, rule) in [
            (HarmonicSet::single(0.0, 1, HarmonicSide::Input), "0 Hz"),
            (
                HarmonicSet::single(f64::NAN, 1, HarmonicSide::Input),
                "finite",
            ),
            (
                HarmonicSet::single(2500.0, 1, HarmonicSide::Input),
                "Nyquist",
            ),
            (
                HarmonicSet::single(900.0, 3, HarmonicSide::Output),
                "Nyquist",
            ),
            (HarmonicSet::single(100.0, 0, HarmonicSide::Input), "1..=16"),
            (
                HarmonicSet {
                    fundamental_hz: 100.0,
                    harmonics: vec![],
                },
                "at least one",
            ),
            (
                HarmonicSet {
                    fundamental_hz: 100.0,
                    harmonics: vec![
                        Harmonic {
                            order: 1,
                            side: HarmonicSide::Input,
                        };
                        2
                    ],
                },
                "twice",
            ),
        ] {
            let e = set.validate(ts).unwrap_err().to_string();
            assert!(e.contains(rule), "{e}");
        }
        // 2499 Hz is below 2500 Hz
        assert!(HarmonicSet::single(2499.0, 1, HarmonicSide::Input)
            .validate(ts)
            .is_ok());
    }

    #[test]
    fn states_count_pairs_per_channel() {
        let set = HarmonicSet {
            fundamental_hz: 100.0,
            harmonics: vec![
                Harmonic {
                    order: 1,
                    side: HarmonicSide::Input,
                },
                Harmonic {
                    order: 2,
                    side: HarmonicSide::Output,
                },
            ],
        };
        assert_eq!(set.states(4, 4), 16);
        assert_eq!(set.states(1, 1), 4);
    }
}
