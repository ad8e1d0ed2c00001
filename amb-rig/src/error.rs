//! The error type of `amb-rig`.

use thiserror::Error;

use crate::config::ConfigError;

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
    /// A combination of options that is not offered.
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// Writing output failed.
    #[error("output {path}: {message}")]
    Output {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
}
