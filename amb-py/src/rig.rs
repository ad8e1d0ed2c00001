//! The bindings that go through the `amb-rig` shell (feature `rig`, on by
//! default): the scenarios (`run`, `scenarios`), the scenario sweeps on
//! the study engine (`sweep`, `sweep_chunk`, `sweep_report`: the dotted
//! configuration keys of `[sweep]` are the rig's), and the whole
//! configuration file (`default_config`, `with_keys`). Everything else of
//! the module binds the library crates.

use amb_rig::config::RigConfig;
use amb_rig::controller::{BackendKind, Runtime};
use amb_rig::registry::Outcome;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::to_py;
use crate::error::to_py_err;

/// The configuration from TOML text (`None`: the defaults); missing keys
/// take the defaults.
fn config(text: Option<&str>) -> PyResult<RigConfig> {
    match text {
        None => Ok(RigConfig::default()),
        Some(t) => RigConfig::from_toml(t).map_err(|e| to_py_err(e.into())),
    }
}

/// The default configuration as TOML, every key with its unit and valid
/// range in a comment (what `amb-rig config` prints).
#[pyfunction]
pub fn default_config() -> String {
    RigConfig::default().to_commented_toml()
}

/// Runs scenario `name` (`amb-rig list`) and returns the object of
/// `amb-rig run NAME --json`, plus `traces`: for each run, its trace
/// columns (the CSV's names, SI units) as numpy arrays.
#[pyfunction]
#[pyo3(signature = (scenario, config=None))]
pub fn run(py: Python<'_>, scenario: &str, config: Option<&str>) -> PyResult<Py<PyAny>> {
    let cfg = self::config(config)?;
    let entry = amb_rig::registry::find(scenario).map_err(to_py_err)?;
    let (json, outcome) = py
        .detach(|| -> Result<_, amb_rig::error::RigError> {
            let budget = amb_rig::budget::Budget::default();
            // the config's [controller] kind, as on the CLI without --controller
            let kind = cfg.controller.kind;
            amb_rig::budget::estimate(&cfg, entry, kind, BackendKind::Fast)?.check(&budget)?;
            // a run that goes past the budget is stopped, as on the CLI
            let _deadline = amb_rig::budget::Deadline::start(budget.seconds);
            let outcome = entry.run_on(&cfg, kind, BackendKind::Fast, Runtime::Std)?;
            Ok((outcome.json(entry)?, outcome))
        })
        .map_err(to_py_err)?;
    let result = to_py(py, &json)?;
    result.bind(py).set_item("traces", traces(py, &outcome)?)?;
    Ok(result)
}

/// A Monte Carlo sweep of a scenario run here (rayon threads; 0: one per
/// core): the object of `amb-rig sweep --json` (parameters, percentiles,
/// every run). `config` must have a `[sweep]` section.
#[pyfunction]
#[pyo3(signature = (scenario, runs, seed=0, config=None, threads=0))]
pub fn sweep(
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

/// Runs `indices` of a sweep one after the other (a distributed sweep's
/// task) and returns their records as JSON text (exact floats, cheap to
/// ship between processes). Run `i` is the same on any worker.
#[pyfunction]
#[pyo3(signature = (scenario, seed, indices, config=None))]
pub fn sweep_chunk(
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
/// (JSON texts of `sweep_chunk`, in any order): the same object as `sweep`
/// gives for the seed.
#[pyfunction]
#[pyo3(signature = (scenario, runs, seed, chunks, config=None))]
pub fn sweep_report(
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
/// `overrides` set (e.g. `{"controller.horizon": 8}`), as TOML text; the
/// result is checked as any configuration is.
#[pyfunction]
#[pyo3(signature = (overrides, config=None))]
pub fn with_keys(overrides: &Bound<'_, PyDict>, config: Option<&str>) -> PyResult<String> {
    let value_err = |e: String| pyo3::exceptions::PyValueError::new_err(e);
    let mut table: toml::Table = match config {
        Some(t) => t
            .parse()
            .map_err(|e: toml::de::Error| value_err(e.to_string()))?,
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
            return Err(value_err(format!(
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
                .ok_or_else(|| value_err(format!("{key}: {p} is not a section")))?;
        }
        here.insert(last.to_string(), value);
    }
    let text = toml::to_string(&table).map_err(|e| value_err(e.to_string()))?;
    // check it as a configuration
    self::config(Some(&text))?;
    Ok(text)
}

/// Runs run `run` (its first when `None`) of the 1-DOF scenario
/// `scenario` over software in the loop on UDP loopback (`amb-rig sil`:
/// the plant server and the real-time loop in two threads) for
/// `duration` seconds (the run's when `None`), and returns the object of
/// `amb-rig sil --json` (timing, link and server counters, the safety
/// layer's end state, the levels against the in-process simulation) plus
/// `periods`: the loop's per-period columns as numpy arrays.
#[pyfunction]
#[pyo3(signature = (scenario="fig7", run=None, duration=None, loss=0.0, config=None, realtime=true))]
pub fn sil(
    py: Python<'_>,
    scenario: &str,
    run: Option<&str>,
    duration: Option<f64>,
    loss: f64,
    config: Option<&str>,
    realtime: bool,
) -> PyResult<Py<PyAny>> {
    let cfg = self::config(config)?;
    if !(0.0..=0.5).contains(&loss) {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "loss must be a probability within 0 to 0.5, got {loss}"
        )));
    }
    let settings = amb_rig::sil::LoopSettings {
        realtime,
        faults: amb_rt::plant_server::LinkFaults {
            loss_probability: loss,
            seed: 0x5EED,
            ..Default::default()
        },
        ..Default::default()
    };
    let (json, outcome) = py
        .detach(|| -> Result<_, amb_rig::error::RigError> {
            let pick = amb_rig::sil::select(&cfg, scenario, run, duration)?;
            let o = amb_rig::sil::sil(pick, &settings)?;
            Ok((amb_rig::sil::json(&o)?, o))
        })
        .map_err(to_py_err)?;
    let out = to_py(py, &json)?;
    let t0 = outcome
        .rt
        .report
        .records
        .first()
        .map_or(0, |r| r.deadline_ns);
    let periods = columns(
        py,
        &[
            "t_s",
            "fresh",
            "y_m",
            "r_m",
            "u_a",
            "d_hat_n",
            "jitter_us",
            "compute_us",
        ],
        outcome.rt.report.records.iter().map(|r| {
            [
                (r.deadline_ns - t0) as f64 * 1e-9,
                f64::from(u8::from(r.fresh)),
                r.y[0],
                r.r[0],
                r.u[0],
                r.d_hat0,
                (r.woke_ns - r.deadline_ns) as f64 * 1e-3,
                (r.done_ns - r.read_ns) as f64 * 1e-3,
            ]
        }),
    )?;
    out.bind(py).set_item("periods", periods)?;
    Ok(out)
}

/// The scenario names, in the order of `amb-rig list`.
#[pyfunction]
pub fn scenarios() -> Vec<&'static str> {
    amb_rig::registry::names()
}

/// The columns `names` of `rows` as a dict of numpy arrays.
fn columns<const N: usize>(
    py: Python<'_>,
    names: &[&str; N],
    rows: impl Iterator<Item = [f64; N]>,
) -> PyResult<Py<PyDict>> {
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); N];
    for r in rows {
        for (c, v) in cols.iter_mut().zip(r) {
            c.push(v);
        }
    }
    let d = PyDict::new(py);
    for (name, c) in names.iter().zip(cols) {
        d.set_item(*name, PyArray1::from_vec(py, c))?;
    }
    Ok(d.unbind())
}

/// Every run's trace of `outcome`, by run label (1-DOF) or architecture
/// (rotor); empty for the scenarios without traces (tables, faults).
pub fn traces(py: Python<'_>, outcome: &Outcome) -> PyResult<Py<PyDict>> {
    let d = PyDict::new(py);
    match outcome {
        Outcome::Paper { runs, .. } => {
            for run in runs {
                let s = &run.result.samples;
                let cols = columns(
                    py,
                    &amb_rig::output::TRACE_HEADER,
                    s.iter().map(amb_rig::output::trace_row),
                )?;
                d.set_item(&run.spec.label, cols)?;
            }
        }
        Outcome::Rotor { runs, .. } => {
            for run in runs {
                let s = &run.result.samples;
                let cols = columns(
                    py,
                    &amb_rig::rotor::output::HEADER,
                    s.iter().map(amb_rig::rotor::output::row),
                )?;
                d.set_item(run.architecture, cols)?;
            }
        }
        _ => {}
    }
    Ok(d.unbind())
}
