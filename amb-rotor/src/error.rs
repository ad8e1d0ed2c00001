//! The error type of `amb-rotor`.

use thiserror::Error;

/// A design of the rotor's controllers failed.
#[derive(Debug, Error)]
pub enum RotorError {
    /// A model check failed (the rotor, its finite-element model, a
    /// discretisation).
    #[error("design: {0}")]
    Core(#[from] amb_core::CoreError),
    /// The design pipeline refused the weights or the model.
    #[error("mpc: {0}")]
    Mpc(#[from] amb_mpc::MpcError),
}
