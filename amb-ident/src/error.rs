//! The error type of `amb-ident`.

use thiserror::Error;

/// A trace cannot give what was asked of it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IdentError {
    /// The trace lacks a column, its time does not advance by the sample
    /// time, or it holds too little information; the message names the
    /// column or the row (rows counted as in a CSV file with a header:
    /// the first sample is row 2).
    #[error("{0}")]
    Data(String),
    /// The trace does not determine the parameters: a singular or
    /// ill-conditioned fit, non-finite estimates, intervals of zero width;
    /// the message says which and what to add to the experiment.
    #[error("not identifiable from this trace: {0}")]
    Unidentifiable(String),
    /// An estimate breaks what physics requires of it.
    #[error("the fit gives {quantity} = {value:e}, which {rule}: the trace does not fit the model (check the columns' units and signs, and the excitation)")]
    Unphysical {
        /// The quantity, e.g. `mass [kg]`.
        quantity: &'static str,
        /// Its estimate.
        value: f64,
        /// The rule it breaks.
        rule: &'static str,
    },
}
