//! The Python module `amb` (its native part, `amb._native`): designs,
//! controllers and the rig's scenarios of the `amb` crates, with numpy
//! arrays in SI units. The Python package in `python/amb` re-exports it and
//! carries the type stubs.

#![warn(missing_docs)]

mod alloc_count;
mod controller;
mod convert;
mod error;

use pyo3::prelude::*;

/// The native module; `python/amb/__init__.py` re-exports it as `amb`.
#[pymodule]
mod _native {
    use amb_rig::config::RigConfig;
    use amb_rig::controller::{BackendKind, ControllerKind, Runtime};
    use pyo3::prelude::*;

    use crate::convert::{to_py, traces};
    use crate::error::to_py_err;

    #[pymodule_export]
    use crate::controller::Controller;

    /// The configuration from TOML text (`None`: the defaults); missing
    /// keys take the defaults.
    pub(crate) fn config(text: Option<&str>) -> PyResult<RigConfig> {
        match text {
            None => Ok(RigConfig::default()),
            Some(t) => RigConfig::from_toml(t).map_err(|e| to_py_err(e.into())),
        }
    }

    /// The default configuration as TOML, every key with its unit and
    /// valid range in a comment (what `amb-rig config` prints).
    #[pyfunction]
    fn default_config() -> String {
        RigConfig::default().to_commented_toml()
    }

    /// The design of the configuration, the keys of `amb-rig design --json`
    /// (`a`, `b`, `bd`, `q`, `r`, `p`, `k`, `l`, `m_filter`, ...; `lq_gain`
    /// is `k`), matrices as 2-D numpy arrays. `ts`: sample time [s]
    /// overriding `controller.ts`.
    #[pyfunction]
    #[pyo3(signature = (config=None, ts=None))]
    fn design(py: Python<'_>, config: Option<&str>, ts: Option<f64>) -> PyResult<Py<PyAny>> {
        let cfg = self::config(config)?;
        let ts = ts.unwrap_or(cfg.controller.ts);
        let mut v = py
            .detach(|| amb_rig::design::design_json(&cfg, ts))
            .map_err(to_py_err)?;
        if let Some(k) = v.get("k").cloned() {
            if let serde_json::Value::Object(map) = &mut v {
                map.insert("lq_gain".into(), k);
            }
        }
        to_py(py, &v)
    }

    /// Runs scenario `name` (`amb-rig list`) and returns the object of
    /// `amb-rig run NAME --json`, plus `traces`: for each run, its trace
    /// columns (the CSV's names, SI units) as numpy arrays.
    #[pyfunction]
    #[pyo3(signature = (scenario, config=None))]
    fn run(py: Python<'_>, scenario: &str, config: Option<&str>) -> PyResult<Py<PyAny>> {
        let cfg = self::config(config)?;
        let entry = amb_rig::registry::find(scenario).map_err(to_py_err)?;
        let (json, outcome) = py
            .detach(|| -> Result<_, amb_rig::error::RigError> {
                let budget = amb_rig::budget::Budget::default();
                amb_rig::budget::estimate(&cfg, entry, BackendKind::Fast)?.check(&budget)?;
                // a run that goes past the budget is stopped, as on the CLI
                let _deadline = amb_rig::budget::Deadline::start(budget.seconds);
                let outcome =
                    entry.run_on(&cfg, ControllerKind::OfMpc, BackendKind::Fast, Runtime::Std)?;
                Ok((outcome.json(entry)?, outcome))
            })
            .map_err(to_py_err)?;
        let result = to_py(py, &json)?;
        result.bind(py).set_item("traces", traces(py, &outcome)?)?;
        Ok(result)
    }

    /// The design artefact of the configuration (`amb-rig export`, schema
    /// `docs/design.schema.json`): everything a run time needs, with
    /// provenance; matrices as numpy arrays.
    #[pyfunction]
    #[pyo3(signature = (config=None))]
    fn export(py: Python<'_>, config: Option<&str>) -> PyResult<Py<PyAny>> {
        let cfg = self::config(config)?;
        let artefact = py
            .detach(|| amb_rig::export::artefact(&cfg, ControllerKind::OfMpc))
            .map_err(to_py_err)?;
        let v = serde_json::to_value(&artefact).map_err(|e| to_py_err(e.into()))?;
        to_py(py, &v)
    }

    /// A Monte Carlo sweep run here (rayon threads; 0: one per core): the
    /// object of `amb-rig sweep --json` (parameters, percentiles, every
    /// run). `config` must have a `[sweep]` section.
    #[pyfunction]
    #[pyo3(signature = (scenario, runs, seed=0, config=None, threads=0))]
    fn sweep(
        py: Python<'_>,
        scenario: &str,
        runs: usize,
        seed: u64,
        config: Option<&str>,
        threads: usize,
    ) -> PyResult<Py<PyAny>> {
        let cfg = self::config(config)?;
        let entry = amb_rig::registry::find(scenario).map_err(to_py_err)?;
        let report = py
            .detach(|| amb_rig::sweep::sweep(&cfg, entry, runs, seed, threads, &Default::default()))
            .map_err(to_py_err)?;
        let v = serde_json::to_value(&report).map_err(|e| to_py_err(e.into()))?;
        to_py(py, &v)
    }

    /// Runs `indices` of a sweep one after the other (a distributed
    /// sweep's task) and returns their records as JSON text (exact floats,
    /// cheap to ship between processes). Run `i` is the same on any worker.
    #[pyfunction]
    #[pyo3(signature = (scenario, seed, indices, config=None))]
    fn sweep_chunk(
        py: Python<'_>,
        scenario: &str,
        seed: u64,
        indices: Vec<usize>,
        config: Option<&str>,
    ) -> PyResult<String> {
        let cfg = self::config(config)?;
        let entry = amb_rig::registry::find(scenario).map_err(to_py_err)?;
        let records = py
            .detach(|| amb_rig::sweep::run_indices(&cfg, entry, seed, &indices))
            .map_err(to_py_err)?;
        serde_json::to_string(&records).map_err(|e| to_py_err(e.into()))
    }

    /// The report of a sweep of `runs` runs from the records of its chunks
    /// (JSON texts of [`sweep_chunk`], in any order): the same object as
    /// [`sweep`] gives for the seed.
    #[pyfunction]
    #[pyo3(signature = (scenario, runs, seed, chunks, config=None))]
    fn sweep_report(
        py: Python<'_>,
        scenario: &str,
        runs: usize,
        seed: u64,
        chunks: Vec<String>,
        config: Option<&str>,
    ) -> PyResult<Py<PyAny>> {
        let cfg = self::config(config)?;
        let entry = amb_rig::registry::find(scenario).map_err(to_py_err)?;
        let mut records = Vec::new();
        for c in &chunks {
            let part: Vec<amb_rig::sweep::RunRecord> =
                serde_json::from_str(c).map_err(|e| to_py_err(e.into()))?;
            records.extend(part);
        }
        let report = amb_rig::sweep::report(&cfg, entry, runs, seed, records).map_err(to_py_err)?;
        let v = serde_json::to_value(&report).map_err(|e| to_py_err(e.into()))?;
        to_py(py, &v)
    }

    /// `config` (TOML text; `None`: the defaults) with the dotted keys of
    /// `overrides` set (e.g. `{"controller.horizon": 8}`), as TOML text;
    /// the result is checked as any configuration is.
    #[pyfunction]
    #[pyo3(signature = (overrides, config=None))]
    fn with_keys(
        overrides: &Bound<'_, pyo3::types::PyDict>,
        config: Option<&str>,
    ) -> PyResult<String> {
        let mut table: toml::Table = match config {
            Some(t) => t.parse().map_err(|e: toml::de::Error| {
                pyo3::exceptions::PyValueError::new_err(e.to_string())
            })?,
            None => toml::Table::new(),
        };
        for (k, v) in overrides.iter() {
            let key: String = k.extract()?;
            let value = if let Ok(b) = v.extract::<bool>() {
                toml::Value::Boolean(b)
            } else if let Ok(i) = v.extract::<i64>() {
                toml::Value::Integer(i)
            } else if let Ok(f) = v.extract::<f64>() {
                toml::Value::Float(f)
            } else if let Ok(s) = v.extract::<String>() {
                toml::Value::String(s)
            } else if let Ok(list) = v.extract::<Vec<f64>>() {
                toml::Value::Array(list.into_iter().map(toml::Value::Float).collect())
            } else {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "{key}: a value must be a bool, number, string or list of numbers"
                )));
            };
            let mut parts: Vec<&str> = key.split('.').collect();
            let last = parts.pop().unwrap_or_default();
            let mut here = &mut table;
            for p in parts {
                here = here
                    .entry(p)
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                    .as_table_mut()
                    .ok_or_else(|| {
                        pyo3::exceptions::PyValueError::new_err(format!(
                            "{key}: {p} is not a section"
                        ))
                    })?;
            }
            here.insert(last.to_string(), value);
        }
        let text = toml::to_string(&table)
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
        // check it as a configuration
        self::config(Some(&text))?;
        Ok(text)
    }

    /// The scenario names, in the order of `amb-rig list`.
    #[pyfunction]
    fn scenarios() -> Vec<&'static str> {
        amb_rig::registry::names()
    }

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
