//! One run of a study.

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "lowercase")
)]
pub enum Outcome {
    /// It ran and gave its figures.
    Ok,
    /// It ran, and the rotor or the rig touched down.
    Touchdown,
    /// It ran, and the plant state became non-finite.
    Diverged,
    /// It could not run (a draw out of range, a failed design).
    Invalid,
}

impl Outcome {
    /// The name in records and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ok => "ok",
            Self::Touchdown => "touchdown",
            Self::Diverged => "diverged",
            Self::Invalid => "invalid",
        }
    }
}

/// One run: its index, the drawn values, how it ended and its metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRecord<M> {
    /// Run index (0-based).
    pub index: usize,
    /// The drawn values, in the order of the study's parameters.
    pub values: Vec<f64>,
    /// How it ended ([`crate::Metrics::outcome`], or invalid).
    pub outcome: Outcome,
    /// Why the run was invalid.
    pub error: Option<String>,
    /// The experiment's metrics (`None` for an invalid run).
    pub metrics: Option<M>,
}
