//! The error type of `amb-analysis`.

use thiserror::Error;

/// An analysis could not be made.
#[derive(Debug, Error)]
pub enum AnalysisError {
    /// A model check failed (a discretisation, an eigenvalue computation,
    /// the finite-element rotor).
    #[error("design: {0}")]
    Core(#[from] amb_core::CoreError),
    /// A controller design failed.
    #[error("mpc: {0}")]
    Mpc(#[from] amb_mpc::MpcError),
    /// An option is outside its range: `what` names it and its value.
    #[error("{what}: {rule}")]
    Invalid {
        /// The option and its value, e.g. `modes 0`.
        what: String,
        /// The rule it broke.
        rule: String,
    },
    /// A simulated measurement could not give its figure (the rig touched
    /// down during a sine injection).
    #[error("{0}")]
    Experiment(String),
}

impl From<amb_rotor::RotorError> for AnalysisError {
    fn from(e: amb_rotor::RotorError) -> Self {
        match e {
            amb_rotor::RotorError::Core(e) => Self::Core(e),
            amb_rotor::RotorError::Mpc(e) => Self::Mpc(e),
        }
    }
}
