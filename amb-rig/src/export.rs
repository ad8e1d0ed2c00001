//! `amb-rig export`: the design every scenario runs, as a deployable
//! artefact ([`amb_mpc::DesignArtefact`]): JSON for outside tools
//! (`docs/design.schema.json`), Rust `const` data for a firmware crate, or
//! bytes for `amb_embedded::Design::from_bytes`.

use std::path::Path;

use crate::config::RigConfig;
pub use crate::controller::artefact;
use crate::controller::ControllerKind;
use crate::error::RigError;

/// The file format of `amb-rig export`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// JSON (the artefact with its provenance).
    Json,
    /// Rust source: `pub static DESIGN: amb_embedded::Design<..>`.
    Rust,
    /// Rust source in single precision:
    /// `pub static DESIGN: amb_embedded::Design<.., f32>`.
    RustF32,
    /// The byte layout of `amb-embedded`.
    Bin,
}

/// Writes the artefact of `cfg` to `out` in `format` (atomically).
pub fn export(cfg: &RigConfig, format: Format, out: &Path) -> Result<(), RigError> {
    if cfg.controller.kind == ControllerKind::Nonlinear {
        return Err(RigError::Unsupported(
            "[controller] kind = \"nonlinear\": the nonlinear OF-MPC is not an exportable design (the embedded run time and the C ABI run the linear OF-MPC); export with kind = \"of-mpc\" or \"mpc\"".into(),
        ));
    }
    let a = artefact(cfg, cfg.controller.kind)?;
    match format {
        Format::Json => crate::io::write_text(out, &serde_json::to_string_pretty(&a)?),
        Format::Rust => crate::io::write_text(out, &a.to_rust()),
        Format::RustF32 => crate::io::write_text(out, &a.to_rust_f32()),
        Format::Bin => crate::io::atomic(out, |tmp| {
            std::fs::write(tmp, a.to_bytes()).map_err(|e| crate::io::io_err(tmp, e))
        }),
    }
}
