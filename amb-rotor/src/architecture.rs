//! The two architectures of the rigid rotor's controller.

/// Which architecture.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Architecture {
    /// Four per-axis controllers ([`crate::decentralised()`]).
    Decentralised,
    /// One coupled controller with a speed grid ([`crate::centralised()`]).
    Centralised,
}

impl Architecture {
    /// Both, in report order.
    pub const ALL: [Architecture; 2] = [Architecture::Decentralised, Architecture::Centralised];

    /// The name used in JSON, CSV file names and plots.
    pub fn name(self) -> &'static str {
        match self {
            Self::Decentralised => "decentralised",
            Self::Centralised => "centralised",
        }
    }
}
