//! The bindings of the library crates: the design (`amb-mpc` through
//! `amb-analysis`'s report), the export (`amb_mpc::DesignArtefact`), the
//! loop analysis (`amb-analysis`), identification (`amb-ident`) and the
//! study engine (`amb-study`). None of them goes through `amb-rig`.

use std::collections::BTreeMap;

use amb::analysis::design_report::DesignReport;
use amb::analysis::paper_tables::{is_paper_design, L_X1_NOTE, PAPER_L, PAPER_P};
use amb::ident::Trace;
use amb::mpc::DesignArtefact;
use amb::study::{Draw, Metrics, Parameter, Spread, Study};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::{json, Value};

use crate::config::LoopConfig;
use crate::convert::to_py;
use crate::error::value_err;

fn json_err(e: serde_json::Error) -> PyErr {
    pyo3::exceptions::PyRuntimeError::new_err(e.to_string())
}

/// The loop of `config` with `ts` \[s\] (if given) as the controller period.
fn loop_config(config: Option<&str>, ts: Option<f64>) -> PyResult<LoopConfig> {
    let mut c = LoopConfig::from_toml(config)?;
    if let Some(ts) = ts {
        c.controller.ts = ts;
        c.controller.validate().map_err(value_err)?;
    }
    Ok(c)
}

/// The design of the configuration (`amb-rig design --json`'s keys: `a`,
/// `b`, `bd`, `q`, `r`, `p`, `k`, `l`, `m_filter`, ...; `lq_gain` is `k`),
/// matrices as 2-D numpy arrays; at `ts = 1e-3` with the paper's weights,
/// the paper's Tables 2-3 under `paper_tables`. `ts`: sample time [s]
/// overriding `controller.ts`.
#[pyfunction]
#[pyo3(signature = (config=None, ts=None))]
pub fn design(py: Python<'_>, config: Option<&str>, ts: Option<f64>) -> PyResult<Py<PyAny>> {
    let c = loop_config(config, ts)?;
    let report = py.detach(|| -> PyResult<DesignReport> {
        DesignReport::of(&c.design()?, c.controller.u_max).map_err(value_err)
    })?;
    let mut v = serde_json::to_value(&report).map_err(json_err)?;
    if let Value::Object(map) = &mut v {
        if let Some(k) = map.get("k").cloned() {
            map.insert("lq_gain".into(), k);
        }
        if is_paper_design(&c.plant.params, &c.controller) && c.controller.ts == 1e-3 {
            map.insert(
                "paper_tables".into(),
                json!({ "paper_p": PAPER_P, "paper_l": PAPER_L, "note": L_X1_NOTE }),
            );
        }
    }
    to_py(py, &v)
}

/// The design artefact of the configuration (`amb-rig export`, schema
/// `docs/design.schema.json`): everything a run time needs, with
/// provenance; matrices as numpy arrays.
#[pyfunction]
#[pyo3(signature = (config=None))]
pub fn export(py: Python<'_>, config: Option<&str>) -> PyResult<Py<PyAny>> {
    let c = loop_config(config, None)?;
    let artefact = py.detach(|| -> PyResult<DesignArtefact> {
        let design = c.design()?;
        let mut plant = BTreeMap::new();
        if let Ok(Value::Object(map)) = serde_json::to_value(c.plant.params) {
            for (k, v) in map {
                if let Some(x) = v.as_f64() {
                    plant.insert(k, x);
                }
            }
        }
        DesignArtefact::new(&design, c.controller.ts, Some(c.controller.clone()), plant)
            .map_err(value_err)
    })?;
    let v = serde_json::to_value(&artefact).map_err(json_err)?;
    to_py(py, &v)
}

/// The loop analysis of the configuration's design (`amb-rig analyse
/// --json`): sensitivity peak and its ISO 14839-3 zone, margins, the
/// closed loop's spectral radius, the analytic curves and the sine
/// injection on the simulated rig.
#[pyfunction]
#[pyo3(signature = (config=None))]
pub fn analyse(py: Python<'_>, config: Option<&str>) -> PyResult<Py<PyAny>> {
    let c = loop_config(config, None)?;
    let report = py.detach(|| -> PyResult<_> {
        amb::analysis::one_dof::analyse(&c.plant, &c.design()?).map_err(value_err)
    })?;
    let v = serde_json::to_value(&report).map_err(json_err)?;
    to_py(py, &v)
}

/// A column of floats (any sequence or 1-D array), or `None`.
fn column(name: &str, v: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Vec<f64>>> {
    v.filter(|v| !v.is_none())
        .map(|v| {
            v.extract::<Vec<f64>>()
                .map_err(|_| PyTypeError::new_err(format!("{name}: expected a sequence of floats")))
        })
        .transpose()
}

/// `k_i` [N/A], `k_q` [N/m] and (with a varying known force) the mass [kg]
/// with 95 % intervals from a closed-loop trace, one sample per controller
/// period: time `t` [s], measurement `y` [m], and the current as the
/// reference `u` [A] plus an optional `excitation` [A] added to it, or as
/// the coil currents `i1`, `i2` [A]; optionally the known `force` [N]. The
/// configuration gives the mass (without a known force), the current
/// loop's lag and the period (`ts` overrides it). The keys of `amb-rig
/// identify --json`.
#[pyfunction]
#[pyo3(signature = (t, y, u=None, excitation=None, i1=None, i2=None, force=None, config=None, ts=None))]
#[allow(clippy::too_many_arguments)]
pub fn identify(
    py: Python<'_>,
    t: &Bound<'_, PyAny>,
    y: &Bound<'_, PyAny>,
    u: Option<&Bound<'_, PyAny>>,
    excitation: Option<&Bound<'_, PyAny>>,
    i1: Option<&Bound<'_, PyAny>>,
    i2: Option<&Bound<'_, PyAny>>,
    force: Option<&Bound<'_, PyAny>>,
    config: Option<&str>,
    ts: Option<f64>,
) -> PyResult<Py<PyAny>> {
    let c = loop_config(config, ts)?;
    let coil_currents = match (column("i1", i1)?, column("i2", i2)?) {
        (Some(a), Some(b)) => Some((a, b)),
        (None, None) => None,
        _ => {
            return Err(PyValueError::new_err(
                "give both coil currents i1 and i2, or neither",
            ))
        }
    };
    let trace = Trace {
        t: column("t", Some(t))?.unwrap_or_default(),
        y: column("y", Some(y))?.unwrap_or_default(),
        u: column("u", u)?,
        excitation: column("excitation", excitation)?,
        coil_currents,
        force: column("force", force)?,
    };
    let r = py
        .detach(|| amb::ident::identify(&trace, &c.plant, c.controller.ts))
        .map_err(value_err)?;
    let v = serde_json::to_value(&r).map_err(json_err)?;
    to_py(py, &v)
}

/// A Python experiment's figures: a dict of name -> float or None.
struct Figures(Vec<(String, Option<f64>)>);

impl Metrics for Figures {
    fn figures(&self) -> Vec<(String, Option<f64>)> {
        self.0.clone()
    }
}

/// One parameter from a dict `{"key", "nominal", "distribution":
/// "normal" | "uniform", "percent" | "absolute"}`.
fn parameter(d: &Bound<'_, PyAny>) -> PyResult<Parameter> {
    let d = d.cast::<PyDict>().map_err(|_| {
        PyTypeError::new_err(
            "a parameter is a dict with key, nominal, distribution and percent or absolute",
        )
    })?;
    let get = |k: &str| d.get_item(k);
    let key: String = get("key")?
        .ok_or_else(|| PyValueError::new_err("a parameter needs its key"))?
        .extract()?;
    let nominal: f64 = get("nominal")?
        .ok_or_else(|| PyValueError::new_err(format!("{key}: needs its nominal value")))?
        .extract()?;
    let distribution: String = get("distribution")?
        .ok_or_else(|| PyValueError::new_err(format!("{key}: needs a distribution")))?
        .extract()?;
    let percent: Option<f64> = get("percent")?.map(|v| v.extract()).transpose()?;
    let absolute: Option<f64> = get("absolute")?.map(|v| v.extract()).transpose()?;
    let distribution = match distribution.as_str() {
        "normal" => amb::study::Shape::Normal,
        "uniform" => amb::study::Shape::Uniform,
        other => {
            return Err(PyValueError::new_err(format!(
                "{key}: distribution {other:?}: expected \"normal\" or \"uniform\""
            )))
        }
    };
    Ok(Parameter {
        key,
        nominal,
        spread: Spread {
            distribution,
            percent,
            absolute,
        },
    })
}

/// A Monte Carlo study of a Python experiment on the library's engine
/// (`amb_study::Study`): `parameters` is a list of dicts `{"key",
/// "nominal", "distribution": "normal" | "uniform", "percent" |
/// "absolute"}`; `experiment(values, index, noise_seed)` gets the drawn
/// values (a list, in the order of `parameters`) and returns a dict of
/// figures (name -> float or None); an exception makes the run invalid,
/// with its text. Run `i` draws from `(seed, i)` alone. Returns the
/// parameters, the counts, the percentiles of every figure (`metrics`)
/// and every run (`records`).
#[pyfunction]
#[pyo3(signature = (parameters, runs, experiment, seed=0))]
pub fn study(
    py: Python<'_>,
    parameters: &Bound<'_, PyList>,
    runs: usize,
    experiment: Py<PyAny>,
    seed: u64,
) -> PyResult<Py<PyAny>> {
    let params = parameters
        .iter()
        .map(|p| parameter(&p))
        .collect::<PyResult<Vec<_>>>()?;
    let study = Study::new(params, runs, seed).map_err(value_err)?;
    let exp = |d: &Draw| -> Result<Figures, String> {
        Python::attach(|py| {
            let out = experiment
                .call1(py, (d.values.clone(), d.index, d.noise_seed))
                .map_err(|e| e.to_string())?;
            let dict = out
                .bind(py)
                .cast::<PyDict>()
                .map_err(|_| "the experiment must return a dict of figures".to_string())?;
            dict.iter()
                .map(|(k, v)| {
                    let name: String = k.extract().map_err(|e: PyErr| e.to_string())?;
                    let value: Option<f64> =
                        v.extract().map_err(|e: PyErr| format!("{name}: {e}"))?;
                    Ok((name, value))
                })
                .collect::<Result<Vec<_>, String>>()
                .map(Figures)
        })
    };
    // the engine's one worker attaches to the interpreter for each run
    let report = py.detach(|| study.run(&exp, 1)).map_err(value_err)?;
    let records: Vec<Value> = report
        .records
        .iter()
        .map(|r| {
            let figures: serde_json::Map<String, Value> = r
                .metrics
                .as_ref()
                .map(|m| m.0.iter().map(|(k, v)| (k.clone(), json!(v))).collect())
                .unwrap_or_default();
            json!({
                "index": r.index,
                "values": r.values,
                "outcome": r.outcome.name(),
                "error": r.error,
                "metrics": figures,
            })
        })
        .collect();
    let v = json!({
        "runs": report.runs,
        "seed": report.seed,
        "parameters": report.parameters,
        "invalid": report.invalid,
        "metrics": report.metrics,
        "records": records,
    });
    to_py(py, &v)
}
