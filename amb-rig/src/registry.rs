//! The one scenario registry: every experiment `amb-rig` runs is one
//! [`Entry`] (name, description, and what it is: its spec or setup and
//! its report text). The command line's names, `amb-rig list`,
//! `amb-rig reproduce`, the JSON output and the tests all read this table.
//!
//! The entries live next to their specs: the paper's experiments in
//! [`crate::paper::ENTRIES`], the rotor's in
//! [`crate::rotor::scenarios::ENTRIES`], and the two design-time ones
//! (`tables`, `faults`) here. [`ALL`] lists them in report order.

use std::path::Path;

use serde_json::Value;

use crate::config::RigConfig;
use crate::controller::{BackendKind, ControllerKind, Runtime};
use crate::error::RigError;
use crate::faults::FaultResult;
use crate::output::tables::Tables;
use crate::rotor::scenario::{FinishedRotorRun, RotorReport};
use crate::scenario::Scenario;

pub use crate::entry::{Entry, Kind, PaperEntry};
use crate::simulate::{simulate_on, FinishedRun, ScenarioReport};

/// Version of the JSON result schema (`docs/result.schema.json`); 2 added
/// `backup_clearance_m` to the rotor results, 3 the damping ratios and
/// speed-error margins of the rotor's stability sweep.
pub const SCHEMA_VERSION: u32 = 3;

/// The wall-clock keys of a result: how fast this machine ran, not what the
/// scenario gives. [`Outcome::json`] leaves them out unless asked
/// (`--timing`), so that a result is the same byte for byte on every run.
pub const TIMING_KEYS: [&str; 3] = [
    "solve_time_us",
    "real_time_factor",
    "controller_period_median_ns",
];

fn strip_timing(v: &mut Value) {
    match v {
        Value::Object(map) => {
            for k in TIMING_KEYS {
                map.remove(k);
            }
            map.values_mut().for_each(strip_timing);
        }
        Value::Array(items) => items.iter_mut().for_each(strip_timing),
        _ => {}
    }
}

/// `tables` and `faults`.
const DESIGN_ENTRIES: [Entry; 2] = [
    Entry {
        name: "tables",
        description: "Tables 2 and 3: P and the Kalman gain recomputed at Ts = 1 ms next to the paper's",
        kind: Kind::Tables,
    },
    Entry {
        name: "faults",
        description: "Sensor dropouts, spikes and freezes, a failing solver, an open coil: recovery or touchdown",
        kind: Kind::Faults,
    },
];

/// Every scenario, in report order.
pub static ALL: [&[Entry]; 7] = [
    &crate::paper::ENTRIES,
    &crate::harmonic::ENTRIES,
    &crate::nonlinear::ENTRIES,
    &crate::large_stroke::ENTRIES,
    &DESIGN_ENTRIES,
    &crate::rotor::scenarios::ENTRIES,
    &crate::ident::ENTRIES,
];

/// Every entry, in report order.
pub fn entries() -> impl Iterator<Item = &'static Entry> {
    ALL.iter().flat_map(|group| group.iter())
}

/// The names, in report order.
pub fn names() -> Vec<&'static str> {
    entries().map(|e| e.name).collect()
}

/// The entry called `name`.
pub fn find(name: &str) -> Result<&'static Entry, RigError> {
    entries()
        .find(|e| e.name == name)
        .ok_or_else(|| RigError::UnknownScenario(name.into(), names().join(", ")))
}

/// What a scenario produced.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// 1-DOF runs.
    Paper {
        /// The scenario as run.
        scenario: Scenario,
        /// Its metrics.
        report: ScenarioReport,
        /// The traces.
        runs: Vec<FinishedRun>,
    },
    /// Rotor runs.
    Rotor {
        /// Its metrics.
        report: RotorReport,
        /// The traces.
        runs: Vec<FinishedRotorRun>,
    },
    /// The recomputed tables.
    Tables(Box<Tables>),
    /// The fault cases.
    Faults(Vec<FaultResult>),
}

fn to_value<T: serde::Serialize>(v: &T) -> Result<Value, RigError> {
    Ok(serde_json::to_value(v)?)
}

impl Entry {
    /// Runs the scenario on `cfg`; `controller` and `backend` apply to the
    /// paper's scenarios only (fig5 runs both controllers whatever is asked).
    pub fn run(
        &self,
        cfg: &RigConfig,
        controller: ControllerKind,
        backend: BackendKind,
    ) -> Result<Outcome, RigError> {
        self.run_on(cfg, controller, backend, Runtime::Std)
    }

    /// [`run`](Self::run) with the paper scenarios' controllers on
    /// `runtime`.
    pub fn run_on(
        &self,
        cfg: &RigConfig,
        controller: ControllerKind,
        backend: BackendKind,
        runtime: Runtime,
    ) -> Result<Outcome, RigError> {
        Ok(match self.kind {
            Kind::Paper(p) => {
                let scenario = (p.build)(cfg)?;
                let (report, runs) = simulate_on(cfg, &scenario, controller, backend, runtime)?;
                Outcome::Paper {
                    scenario,
                    report,
                    runs,
                }
            }
            Kind::Rotor(_) => {
                let (report, runs) = crate::rotor::scenario::run_scenario(cfg, self.name)?;
                Outcome::Rotor { report, runs }
            }
            Kind::Tables => Outcome::Tables(Box::new(Tables::compute(cfg)?)),
            Kind::Faults => Outcome::Faults(crate::faults::run_all(cfg)?),
        })
    }
}

impl Outcome {
    /// The JSON result (`docs/result.schema.json`): `schema_version`,
    /// `scenario`, `description` and `kind` on every result, then the
    /// kind's own keys; deterministic (the [`TIMING_KEYS`] left out).
    pub fn json(&self, entry: &Entry) -> Result<Value, RigError> {
        let mut v = self.json_with_timing(entry)?;
        strip_timing(&mut v);
        Ok(v)
    }

    /// [`json`](Self::json) with the wall-clock figures ([`TIMING_KEYS`]).
    pub fn json_with_timing(&self, entry: &Entry) -> Result<Value, RigError> {
        let mut v = match self {
            Outcome::Paper { report, .. } => to_value(report)?,
            Outcome::Rotor { report, .. } => to_value(report)?,
            Outcome::Tables(t) => to_value(t.as_ref())?,
            Outcome::Faults(cases) => serde_json::json!({ "cases": to_value(cases)? }),
        };
        if let Value::Object(map) = &mut v {
            map.insert("schema_version".into(), SCHEMA_VERSION.into());
            map.insert("scenario".into(), entry.name.into());
            map.insert("description".into(), entry.description.into());
            map.insert("kind".into(), entry.kind.name().into());
        }
        Ok(v)
    }

    /// Whether the scenario finished but a run touched down or diverged
    /// (for `faults`: a case expected to be survivable did not recover):
    /// `amb-rig run` exits with code 3 then.
    pub fn tripped(&self) -> bool {
        match self {
            Outcome::Paper { report, .. } => {
                !report.touchdowns.is_empty() || !report.divergences.is_empty()
            }
            Outcome::Rotor { report, .. } => report
                .runs
                .iter()
                .any(|r| r.touchdown_s.is_some() || r.diverged_s.is_some()),
            Outcome::Tables(_) => false,
            Outcome::Faults(cases) => cases
                .iter()
                .any(|c| c.survivable && c.outcome != "recovered"),
        }
    }

    /// A plain-text summary.
    pub fn summary(&self) -> String {
        match self {
            Outcome::Paper {
                scenario, report, ..
            } => crate::output::summary(scenario, report),
            Outcome::Rotor { report, .. } => crate::rotor::scenario::summary(report),
            Outcome::Tables(t) => t.markdown(),
            Outcome::Faults(cases) => crate::faults::table(cases),
        }
    }

    /// Writes the traces, plots and `result.json` (deterministic, or with
    /// the wall-clock figures when `timing`) into `dir`.
    pub fn write(
        &self,
        entry: &Entry,
        dir: &Path,
        cfg: &RigConfig,
        timing: bool,
    ) -> Result<(), RigError> {
        std::fs::create_dir_all(dir).map_err(|e| crate::io::io_err(dir, e))?;
        match self {
            Outcome::Paper { scenario, runs, .. } => {
                crate::output::write_scenario(dir, cfg, scenario, runs)?
            }
            Outcome::Rotor { report, runs } => {
                crate::rotor::output::write_rotor_scenario(dir, report, runs)?
            }
            Outcome::Tables(_) | Outcome::Faults(_) => {}
        }
        let path = dir.join("result.json");
        let v = if timing {
            self.json_with_timing(entry)?
        } else {
            self.json(entry)?
        };
        let text = serde_json::to_string_pretty(&v)?;
        crate::io::write_text(&path, &text)
    }
}
