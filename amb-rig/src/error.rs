//! The error type of `amb-rig`.

use thiserror::Error;

use crate::config::error::ConfigError;

/// Errors of the rig: configuration, design, output.
#[derive(Debug, Error)]
pub enum RigError {
    /// Bad configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A model or design check failed.
    #[error("design: {0}")]
    Core(#[from] amb_core::CoreError),
    /// Estimator design failed.
    #[error("estimator: {0}")]
    Estimator(#[from] amb_estimators::EstimatorError),
    /// MPC design failed.
    #[error("mpc: {0}")]
    Mpc(#[from] amb_mpc::MpcError),
    /// Unknown scenario name.
    #[error("unknown scenario '{0}' (known: {1})")]
    UnknownScenario(String, String),
    /// The command would exceed its time or memory budget (refused before
    /// it starts), or a run ran past the time budget (stopped).
    #[error("budget: {0}")]
    Budget(String),
    /// A command-line value outside its range (`amb-rig` exits 2, as for
    /// the usage errors the argument parser finds).
    #[error("usage: {0}")]
    Usage(String),
    /// A combination of options that is not offered.
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// Reading an input file (a configuration) failed.
    #[error("reading {}: {source}", path.display())]
    Input {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// Writing an output file or directory failed.
    #[error("writing {}: {source}", path.display())]
    Output {
        /// The file or directory.
        path: std::path::PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// Writing a CSV trace failed.
    #[error("writing {}: {source}", path.display())]
    Csv {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        #[source]
        source: csv::Error,
    },
    /// Drawing a plot failed.
    #[error("plotting {}: {message}", path.display())]
    Plot {
        /// The file.
        path: std::path::PathBuf,
        /// The plotting backend's message.
        message: String,
    },
    /// Standard output was closed by its reader (e.g. `| head`): the
    /// command stops quietly.
    #[error("standard output closed")]
    ClosedPipe,
    /// Encoding a result as JSON failed.
    #[error("JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// A data file (a recorded trace) is not what the command needs: a
    /// missing column, a bad number, time that does not advance by the
    /// design's sample time; the message names the column or row.
    #[error("{}: {message}", path.display())]
    Data {
        /// The file.
        path: std::path::PathBuf,
        /// What is wrong, and where.
        message: String,
    },
    /// A simulated experiment could not give its figure.
    #[error("{0}")]
    Experiment(String),
}

impl From<amb_rotor::RotorError> for RigError {
    fn from(e: amb_rotor::RotorError) -> Self {
        match e {
            amb_rotor::RotorError::Core(e) => Self::Core(e),
            amb_rotor::RotorError::Mpc(e) => Self::Mpc(e),
        }
    }
}

impl From<amb_analysis::AnalysisError> for RigError {
    fn from(e: amb_analysis::AnalysisError) -> Self {
        use amb_analysis::AnalysisError as A;
        match e {
            A::Core(e) => Self::Core(e),
            A::Mpc(e) => Self::Mpc(e),
            e @ A::Invalid { .. } => Self::Unsupported(e.to_string()),
            A::Experiment(m) => Self::Experiment(m),
        }
    }
}

impl From<amb_study::StudyError> for RigError {
    fn from(e: amb_study::StudyError) -> Self {
        Self::Unsupported(e.to_string())
    }
}
