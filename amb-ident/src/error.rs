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
}
