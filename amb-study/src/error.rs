//! The error type of `amb-study`.

use thiserror::Error;

/// A study that cannot be run as asked.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StudyError {
    /// A parameter's spread is not one finite, non-negative value.
    #[error("{key}: {value}: {rule}")]
    Spread {
        /// The parameter.
        key: String,
        /// The spread as given.
        value: String,
        /// The rule it broke.
        rule: &'static str,
    },
    /// No run asked for.
    #[error("--runs must be at least 1")]
    NoRuns,
    /// More threads than the engine allows.
    #[error("--threads {requested}: at most {max} (4 x the {cores} cores available)")]
    Threads {
        /// Threads asked for.
        requested: usize,
        /// The bound.
        max: usize,
        /// The available parallelism.
        cores: usize,
    },
    /// The thread pool could not be built.
    #[error("--threads {threads}: {message}")]
    Pool {
        /// Threads asked for.
        threads: usize,
        /// Why.
        message: String,
    },
    /// The records given to [`crate::Study::report`] are not each run once.
    #[error("a study of {runs} runs needs each of the runs 0..{runs} once; got {got} records")]
    Records {
        /// Runs of the study.
        runs: usize,
        /// Records given.
        got: usize,
    },
}
