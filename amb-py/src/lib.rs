//! The Python module `amb` (its native part, `amb._native`): designs,
//! controllers, the loop analysis, identification and studies of the `amb`
//! library crates, and the rig's scenarios, with numpy arrays in SI units.
//! The Python package in `python/amb` re-exports it and carries the type
//! stubs.
//!
//! Only the scenario bindings (`run`, `scenarios`, the scenario sweeps, the
//! whole configuration file) go through the `amb-rig` shell, in [`rig`]
//! behind the `rig` feature (on by default); `cargo tree
//! --no-default-features` of this crate has no amb-rig, and everything
//! else still builds.

#![warn(missing_docs)]

mod alloc_count;
mod config;
mod controller;
mod convert;
mod error;
mod library;
#[cfg(feature = "rig")]
mod rig;

use pyo3::prelude::*;

/// The native module; `python/amb/__init__.py` re-exports it as `amb`.
#[pymodule]
mod _native {
    use pyo3::prelude::*;

    #[pymodule_export]
    use crate::controller::Controller;
    #[pymodule_export]
    use crate::library::analyse;
    #[pymodule_export]
    use crate::library::design;
    #[pymodule_export]
    use crate::library::export;
    #[pymodule_export]
    use crate::library::identify;
    #[pymodule_export]
    use crate::library::study;

    #[cfg(feature = "rig")]
    #[pymodule_export]
    use crate::rig::default_config;
    #[cfg(feature = "rig")]
    #[pymodule_export]
    use crate::rig::run;
    #[cfg(feature = "rig")]
    #[pymodule_export]
    use crate::rig::scenarios;
    #[cfg(feature = "rig")]
    #[pymodule_export]
    use crate::rig::sil;
    #[cfg(feature = "rig")]
    #[pymodule_export]
    use crate::rig::sweep;
    #[cfg(feature = "rig")]
    #[pymodule_export]
    use crate::rig::sweep_chunk;
    #[cfg(feature = "rig")]
    #[pymodule_export]
    use crate::rig::sweep_report;
    #[cfg(feature = "rig")]
    #[pymodule_export]
    use crate::rig::with_keys;

    /// Heap allocations made by the Rust side since the module loaded
    /// (a counting allocator; the tests check that `Controller.step` adds
    /// none).
    #[pyfunction]
    fn rust_allocations() -> u64 {
        crate::alloc_count::count()
    }

    /// The crate version.
    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))
    }
}
