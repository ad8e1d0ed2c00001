//! The `[sweep]` section: configuration key -> distribution of
//! `amb-rig sweep` ([`crate::sweep`]).

use std::collections::BTreeMap;

use amb_study::Spread;

use super::error::ConfigError;

/// The `[sweep]` section: configuration key -> distribution.
pub type SweepSection = BTreeMap<String, Spread>;

/// Checks the section: every key names a numeric key of the
/// configuration (one of `docs/config.md`), every spread gives exactly one
/// of `percent` and `absolute`, finite and non-negative.
pub fn validate(section: &SweepSection) -> Result<(), ConfigError> {
    for (key, s) in section {
        let (section_name, name) = key.rsplit_once('.').unwrap_or(("", key.as_str()));
        if crate::limits::find(section_name, name).is_none() {
            return Err(ConfigError::Parse(format!(
                "sweep.\"{key}\": not a numeric key of the configuration (docs/config.md lists them)"
            )));
        }
        s.validate(key).map_err(|e| match e {
            amb_study::StudyError::Spread { value, rule, .. } => ConfigError::Value {
                key: format!("sweep.\"{key}\""),
                value,
                rule: rule.to_string(),
            },
            other => ConfigError::Parse(other.to_string()),
        })?;
    }
    Ok(())
}
