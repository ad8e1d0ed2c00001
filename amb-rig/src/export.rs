//! `amb-rig export`: the design every scenario runs, as a deployable
//! artefact ([`DesignArtefact`]): JSON for outside tools
//! (`docs/design.schema.json`), Rust `const` data for a firmware crate, or
//! bytes for `amb_embedded::Design::from_bytes`.

use std::collections::BTreeMap;
use std::path::Path;

use amb_mpc::DesignArtefact;

use crate::config::RigConfig;
use crate::controller::{self, ControllerKind};
use crate::error::RigError;

/// The file format of `amb-rig export`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// JSON (the artefact with its provenance).
    Json,
    /// Rust source: `pub static DESIGN: amb_embedded::Design<..>`.
    Rust,
    /// The byte layout of `amb-embedded`.
    Bin,
}

/// The artefact of the configuration's design (`kind`: the OF-MPC or the
/// plain MPC), with the plant parameters and the spec as provenance.
pub fn artefact(cfg: &RigConfig, kind: ControllerKind) -> Result<DesignArtefact, RigError> {
    let design = controller::design(cfg, kind)?;
    let mut plant = BTreeMap::new();
    if let Ok(serde_json::Value::Object(map)) = serde_json::to_value(cfg.plant.params) {
        for (k, v) in map {
            if let Some(x) = v.as_f64() {
                plant.insert(k, x);
            }
        }
    }
    Ok(DesignArtefact::new(
        &design,
        cfg.controller.ts,
        Some(cfg.controller.clone()),
        plant,
    )?)
}

/// Writes the artefact of `cfg` to `out` in `format` (atomically).
pub fn export(cfg: &RigConfig, format: Format, out: &Path) -> Result<(), RigError> {
    let a = artefact(cfg, ControllerKind::OfMpc)?;
    match format {
        Format::Json => crate::output::write_text(out, &serde_json::to_string_pretty(&a)?),
        Format::Rust => crate::output::write_text(out, &a.to_rust()),
        Format::Bin => crate::output::atomic(out, |tmp| {
            std::fs::write(tmp, a.to_bytes()).map_err(|e| crate::output::io_err(tmp, e))
        }),
    }
}
