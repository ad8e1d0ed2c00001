//! The distributions parameters are drawn from.

use crate::error::StudyError;

/// The shape of a parameter's distribution.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "lowercase")
)]
pub enum Shape {
    /// Normal: the spread is the standard deviation.
    Normal,
    /// Uniform: the spread is the half-width.
    Uniform,
}

/// A parameter's distribution around its nominal value: the shape and the
/// spread, either relative (`percent` of the nominal) or absolute (in the
/// parameter's own unit); exactly one of the two.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Spread {
    /// Normal or uniform.
    pub distribution: Shape,
    /// Spread as a percentage of the nominal value \[%\].
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub percent: Option<f64>,
    /// Spread in the parameter's own unit.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub absolute: Option<f64>,
}

impl Spread {
    /// A normal distribution with a standard deviation of `percent` % of
    /// the nominal value.
    pub fn normal_percent(percent: f64) -> Self {
        Self {
            distribution: Shape::Normal,
            percent: Some(percent),
            absolute: None,
        }
    }

    /// A uniform distribution of half-width `percent` % of the nominal value.
    pub fn uniform_percent(percent: f64) -> Self {
        Self {
            distribution: Shape::Uniform,
            percent: Some(percent),
            absolute: None,
        }
    }

    /// A normal distribution with the standard deviation `sigma` (the
    /// parameter's unit).
    pub fn normal_absolute(sigma: f64) -> Self {
        Self {
            distribution: Shape::Normal,
            percent: None,
            absolute: Some(sigma),
        }
    }

    /// A uniform distribution of half-width `half_width` (the parameter's
    /// unit).
    pub fn uniform_absolute(half_width: f64) -> Self {
        Self {
            distribution: Shape::Uniform,
            percent: None,
            absolute: Some(half_width),
        }
    }

    /// Checks that exactly one of `percent` and `absolute` is given, finite
    /// and non-negative; `key` names the parameter in the error.
    pub fn validate(&self, key: &str) -> Result<(), StudyError> {
        let bad = |rule: &'static str| StudyError::Spread {
            key: key.to_string(),
            value: [("percent", self.percent), ("absolute", self.absolute)]
                .iter()
                .filter_map(|(n, v)| v.map(|v| format!("{n} = {v}")))
                .collect::<Vec<_>>()
                .join(", "),
            rule,
        };
        match (self.percent, self.absolute) {
            (Some(v), None) | (None, Some(v)) if v.is_finite() && v >= 0.0 => Ok(()),
            (Some(_), Some(_)) | (None, None) => {
                Err(bad("give exactly one of percent and absolute"))
            }
            _ => Err(bad("must be finite and >= 0")),
        }
    }

    /// The width of the distribution around `nominal`: the standard
    /// deviation (normal) or the half-width (uniform).
    pub fn width(&self, nominal: f64) -> f64 {
        self.absolute
            .unwrap_or_else(|| nominal.abs() * self.percent.unwrap_or(0.0) / 100.0)
    }
}

/// A drawn parameter: its name, nominal value and distribution.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Parameter {
    /// The parameter's name (the rig uses the configuration key).
    pub key: String,
    /// The nominal value, around which the draws spread.
    pub nominal: f64,
    /// The distribution.
    #[cfg_attr(feature = "serde", serde(flatten))]
    pub spread: Spread,
}
