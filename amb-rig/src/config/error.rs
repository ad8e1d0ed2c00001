//! Configuration errors, and the limits other sections share.

use amb_core::CoreError;

/// A configuration error, naming the key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// The TOML text does not parse or has unknown keys / wrong types.
    #[error("config: {0}")]
    Parse(String),
    /// A value is outside its admissible range.
    #[error("config: {key} = {value}: {rule}")]
    Value {
        /// The key, e.g. `controller.ts`, or the section when the library
        /// check names the quantity in `value`.
        key: String,
        /// The value as written.
        value: String,
        /// The rule it broke.
        rule: String,
    },
}

/// The longest controller period accepted \[s\]: 10 ms. The rig's
/// open-loop pole `sqrt(k_q / m)` = 58 rad/s (the rotor's are faster) must be
/// sampled well within its time constant (17 ms) for the ZOH design and the
/// Riccati equations to be meaningful; the paper runs at 0.2 ms.
pub const MAX_TS: f64 = 0.01;

pub(crate) fn bad(key: &str, value: String, rule: &str) -> ConfigError {
    ConfigError::Value {
        key: key.to_string(),
        value,
        rule: rule.to_string(),
    }
}

pub(crate) fn core_to_config(section: &str, e: CoreError) -> ConfigError {
    match e {
        CoreError::InvalidParameter { what, value, rule } => ConfigError::Value {
            key: section.to_string(),
            value: format!("{what} = {}", amb_core::error::readable(value)),
            rule: rule.to_string(),
        },
        other => ConfigError::Value {
            key: section.to_string(),
            value: String::new(),
            rule: other.to_string(),
        },
    }
}
