//! Monte Carlo sweeps of a scenario on the library's study engine
//! ([`amb_study::Study`]): each run on the configuration with some values
//! drawn from distributions declared in the `[sweep]` section, and the
//! percentiles of the runs' figures of merit. This module maps the dotted
//! configuration keys to the engine's parameters and a scenario's result
//! JSON to its metrics; the draws, the records and the percentiles are the
//! engine's.
//!
//! ```toml
//! [sweep]
//! "plant.params.force_current_factor" = { distribution = "normal", percent = 5.0 }
//! "plant.params.mass" = { distribution = "uniform", percent = 10.0 }
//! "plant.sensor.noise_rms" = { distribution = "uniform", absolute = 0.2e-6 }
//! ```
//!
//! A key is any numeric key of the configuration (`docs/config.md`); what
//! it changes is what the configuration says of it: `force_current_factor`
//! and `negative_stiffness` enter only the design model (the plant's force
//! follows its geometry), so they model an identification error; the mass,
//! the bias current and the sensor noise change the plant (and the mass the
//! design too). `normal`: the nominal value plus a normal draw whose
//! standard deviation is `percent` % of the nominal (or `absolute`, in the
//! key's unit); `uniform`: plus a uniform draw within that half-width.
//!
//! Run `i` draws from a generator seeded by `(seed, i)` alone and gets its
//! own sensor-noise seed, so a sweep gives the same result for a seed
//! whatever the number of threads. A draw outside the key's documented
//! range, or a design that fails on it, is an invalid run: counted and
//! reported with its error, not raised.

use std::collections::BTreeMap;
use std::time::Instant;

use amb_study::{Draw, Metrics, Outcome, Parameter, Study, StudyReport, Summary};
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::budget::{Budget, Deadline};
use crate::config::{ConfigError, RigConfig};
use crate::controller::BackendKind;
use crate::entry::Entry;
use crate::error::RigError;

pub use amb_study::{Shape, Spread};

pub use crate::config::sweep::{validate, SweepSection};

/// The numeric value at dotted `key` of the serialised configuration.
fn lookup<'a>(table: &'a mut toml::Table, key: &str) -> Option<&'a mut toml::Value> {
    let mut parts = key.split('.');
    let mut here = table.get_mut(parts.next()?)?;
    for p in parts {
        here = here.as_table_mut()?.get_mut(p)?;
    }
    matches!(here, toml::Value::Float(_) | toml::Value::Integer(_)).then_some(here)
}

/// One run of a sweep, as JSON (and as a distributed task returns it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Run index (0-based).
    pub index: usize,
    /// The drawn values, in the order of [`SweepReport::parameters`].
    pub values: Vec<f64>,
    /// `ok`, `touchdown`, `diverged` or `invalid`.
    pub outcome: String,
    /// Why the run was invalid (a draw out of range, a failed design).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The run's figures of merit by name (see [`SweepReport::metrics`]);
    /// `null` where the run has none (no settling within the level).
    pub metrics: BTreeMap<String, Option<f64>>,
}

/// The JSON of `amb-rig sweep --json` (`--out DIR` writes it as
/// `DIR/sweep.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepReport {
    /// The scenario swept.
    pub scenario: &'static str,
    /// Runs.
    pub runs: usize,
    /// The seed of the draws.
    pub seed: u64,
    /// The swept parameters.
    pub parameters: Vec<Parameter>,
    /// Runs that touched down.
    pub touchdowns: usize,
    /// Runs whose plant state became non-finite.
    pub divergences: usize,
    /// Runs that could not run (draw out of range, failed design).
    pub invalid: usize,
    /// Percentiles of every figure of merit.
    pub metrics: Vec<Summary>,
    /// Every run.
    pub records: Vec<RunRecord>,
}

/// A scenario run's metrics: its figures of merit (read from its result
/// JSON) and how it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioMetrics {
    /// Ok, touchdown or diverged.
    pub outcome: Outcome,
    /// The figures by unique name.
    pub figures: BTreeMap<String, Option<f64>>,
}

impl Metrics for ScenarioMetrics {
    fn figures(&self) -> Vec<(String, Option<f64>)> {
        self.figures.iter().map(|(k, v)| (k.clone(), *v)).collect()
    }

    fn outcome(&self) -> Outcome {
        self.outcome
    }
}

/// The figures of merit kept from a 1-DOF level.
const LEVEL_FIGURES: [&str; 5] = [
    "settling_time_s",
    "steady_offset_m",
    "peak_displacement_m",
    "estimation_ratio",
    "max_abs_u_a",
];
/// The figures of merit kept from a rotor run.
const ROTOR_FIGURES: [&str; 3] = ["liftoff_s", "centred_s", "touchdown_s"];

/// The figures of merit of a result JSON, by unique name.
fn figures(result: &Value) -> BTreeMap<String, Option<f64>> {
    let mut out = BTreeMap::new();
    let mut insert = |base: &str, figure: &str, v: &Value| {
        let mut name = format!("{base}: {figure}");
        let mut k = 2;
        while out.contains_key(&name) {
            name = format!("{base} ({k}): {figure}");
            k += 1;
        }
        out.insert(name, v.as_f64());
    };
    if let Some(levels) = result.get("levels").and_then(Value::as_array) {
        for level in levels {
            let label = level
                .get("label")
                .and_then(Value::as_str)
                .unwrap_or("level");
            for f in LEVEL_FIGURES {
                if let Some(v) = level.get(f) {
                    insert(label, f, v);
                }
            }
        }
    }
    if result.get("kind").and_then(Value::as_str) == Some("rotor") {
        for run in result
            .get("runs")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            let arch = run
                .get("architecture")
                .and_then(Value::as_str)
                .unwrap_or("run");
            for f in ROTOR_FIGURES {
                if let Some(v) = run.get(f) {
                    insert(arch, f, v);
                }
            }
        }
    }
    out
}

fn touched_down(result: &Value) -> bool {
    let listed = |key: &str| {
        result
            .get(key)
            .and_then(Value::as_array)
            .is_some_and(|a| !a.is_empty())
    };
    listed("touchdowns")
        || result
            .get("runs")
            .and_then(Value::as_array)
            .is_some_and(|runs| {
                runs.iter()
                    .any(|r| r.get("touchdown_s").is_some_and(|t| !t.is_null()))
            })
}

fn diverged(result: &Value) -> bool {
    result
        .get("divergences")
        .and_then(Value::as_array)
        .is_some_and(|a| !a.is_empty())
        || result
            .get("runs")
            .and_then(Value::as_array)
            .is_some_and(|runs| {
                runs.iter()
                    .any(|r| r.get("diverged_s").is_some_and(|t| !t.is_null()))
            })
}

/// The configuration of `draw`: the drawn values set at their keys, the
/// run's noise seed; or why it is not a valid configuration.
fn configure(cfg: &RigConfig, parameters: &[Parameter], draw: &Draw) -> Result<RigConfig, String> {
    let mut base = cfg.clone();
    base.sweep.clear();
    let mut table = toml::Table::try_from(&base).map_err(|e| e.to_string())?;
    for (p, &v) in parameters.iter().zip(&draw.values) {
        let slot = lookup(&mut table, &p.key).ok_or_else(|| format!("{}: no such key", p.key))?;
        *slot = match slot {
            // an integer key (a seed, a horizon) takes the nearest integer
            toml::Value::Integer(_) => toml::Value::Integer(v.round() as i64),
            _ => toml::Value::Float(v),
        };
    }
    let mut run: RigConfig = toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| e.to_string())?;
    run.plant.sensor.seed = draw.noise_seed;
    run.rotor.plant.sensor.seed = draw.noise_seed;
    run.validate().map_err(|e| e.to_string())?;
    Ok(run)
}

/// One scenario run on a draw, within `deadline` (the command's, on this
/// worker thread).
fn run_scenario(
    entry: &Entry,
    cfg: &RigConfig,
    parameters: &[Parameter],
    draw: &Draw,
    deadline: Option<Instant>,
) -> Result<ScenarioMetrics, String> {
    let run_cfg = configure(cfg, parameters, draw)?;
    let remaining = deadline.map_or(f64::INFINITY, |d| {
        d.saturating_duration_since(Instant::now()).as_secs_f64()
    });
    let _deadline = Deadline::start(remaining);
    let json = entry
        .run(&run_cfg, run_cfg.controller.kind, BackendKind::Fast)
        .and_then(|o| o.json(entry))
        .map_err(|e| e.to_string())?;
    Ok(ScenarioMetrics {
        outcome: if diverged(&json) {
            Outcome::Diverged
        } else if touched_down(&json) {
            Outcome::Touchdown
        } else {
            Outcome::Ok
        },
        figures: figures(&json),
    })
}

/// The swept parameters of `cfg`'s `[sweep]` section with their
/// configured (nominal) values; an error when the section is empty.
pub fn parameters(cfg: &RigConfig) -> Result<Vec<Parameter>, RigError> {
    if cfg.sweep.is_empty() {
        return Err(RigError::Unsupported(
            "the configuration has no [sweep] section: declare the distributions to draw from (see `amb-rig sweep --help`)".into(),
        ));
    }
    let mut table = toml::Table::try_from(cfg)
        .map_err(|e| RigError::Config(ConfigError::Parse(e.to_string())))?;
    cfg.sweep
        .iter()
        .map(|(key, spread)| {
            let nominal = lookup(&mut table, key)
                .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
                .ok_or_else(|| {
                    RigError::Config(ConfigError::Parse(format!(
                        "sweep.\"{key}\": not a numeric key of the configuration"
                    )))
                })?;
            Ok(Parameter {
                key: key.clone(),
                nominal,
                spread: *spread,
            })
        })
        .collect()
}

/// The study of `runs` runs of `cfg`'s `[sweep]` with `seed`.
fn study(cfg: &RigConfig, runs: usize, seed: u64) -> Result<Study, RigError> {
    Ok(Study::new(parameters(cfg)?, runs, seed)?)
}

fn to_json_record(r: amb_study::RunRecord<ScenarioMetrics>) -> RunRecord {
    RunRecord {
        index: r.index,
        values: r.values,
        outcome: r.outcome.name().into(),
        error: r.error,
        metrics: r.metrics.map(|m| m.figures).unwrap_or_default(),
    }
}

fn from_json_record(r: RunRecord) -> amb_study::RunRecord<ScenarioMetrics> {
    let outcome = match r.outcome.as_str() {
        "ok" => Outcome::Ok,
        "touchdown" => Outcome::Touchdown,
        "diverged" => Outcome::Diverged,
        _ => Outcome::Invalid,
    };
    amb_study::RunRecord {
        index: r.index,
        values: r.values,
        outcome,
        error: r.error,
        metrics: (outcome != Outcome::Invalid).then_some(ScenarioMetrics {
            outcome,
            figures: r.metrics,
        }),
    }
}

fn to_report(entry: &'static Entry, r: StudyReport<ScenarioMetrics>) -> SweepReport {
    SweepReport {
        scenario: entry.name,
        runs: r.runs,
        seed: r.seed,
        parameters: r.parameters,
        touchdowns: r.touchdowns,
        divergences: r.divergences,
        invalid: r.invalid,
        metrics: r.metrics,
        records: r.records.into_iter().map(to_json_record).collect(),
    }
}

/// Runs `indices` of the sweep of `entry` on `cfg` with `seed`, one after
/// the other on this thread: the records a distributed sweep's task
/// returns. Run `i` is the same whichever task runs it.
pub fn run_indices(
    cfg: &RigConfig,
    entry: &'static Entry,
    seed: u64,
    indices: &[usize],
) -> Result<Vec<RunRecord>, RigError> {
    let runs = indices.iter().max().map_or(1, |&i| i + 1);
    let study = study(cfg, runs, seed)?;
    let exp = |d: &Draw| run_scenario(entry, cfg, study.parameters(), d, None);
    Ok(study
        .run_indices(&exp, indices)
        .into_iter()
        .map(to_json_record)
        .collect())
}

/// The report of a sweep of `runs` runs from its records (in any order:
/// they are sorted by index; each index must appear once).
pub fn report(
    cfg: &RigConfig,
    entry: &'static Entry,
    runs: usize,
    seed: u64,
    records: Vec<RunRecord>,
) -> Result<SweepReport, RigError> {
    let study = study(cfg, runs, seed)?;
    let records = records.into_iter().map(from_json_record).collect();
    Ok(to_report(entry, study.report(records)?))
}

/// Runs `entry` `runs` times on `cfg` with the `[sweep]` draws of `seed`,
/// on `threads` threads (0: one per core; at most
/// [`amb_study::THREADS_PER_CORE`] per core), within `budget`.
pub fn sweep(
    cfg: &RigConfig,
    entry: &'static Entry,
    runs: usize,
    seed: u64,
    threads: usize,
    budget: &Budget,
) -> Result<SweepReport, RigError> {
    let study = study(cfg, runs, seed)?;
    let workers = Study::threads(threads)?;
    let mut estimate = crate::budget::estimate(cfg, entry, cfg.controller.kind, BackendKind::Fast)?;
    for t in &mut estimate.terms {
        t.seconds *= runs as f64 / workers.min(runs) as f64;
        t.bytes *= workers.min(runs) as f64;
        t.what = format!("{} x {runs} runs", t.what);
    }
    estimate.check(budget)?;
    let deadline = Instant::now().checked_add(
        std::time::Duration::try_from_secs_f64(budget.seconds).unwrap_or(std::time::Duration::MAX),
    );
    let exp = |d: &Draw| run_scenario(entry, cfg, study.parameters(), d, deadline);
    let report = study.run(&exp, workers)?;
    if let Some(past) = report.records.iter().find(|r| {
        r.error
            .as_deref()
            .is_some_and(|e| e.contains("time budget"))
    }) {
        return Err(RigError::Budget(format!(
            "the sweep went past its time budget at run {} ({}); raise --time-budget or lower --runs",
            past.index,
            past.error.as_deref().unwrap_or("")
        )));
    }
    Ok(to_report(entry, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_section_names_numeric_keys_and_one_spread() {
        let ok = |text: &str| RigConfig::from_toml(text).map(|_| ());
        assert!(ok(
            "[sweep]\n\"plant.params.mass\" = { distribution = \"normal\", percent = 5.0 }\n"
        )
        .is_ok());
        let e =
            ok("[sweep]\n\"plant.params.colour\" = { distribution = \"normal\", percent = 5.0 }\n")
                .unwrap_err()
                .to_string();
        assert!(e.contains("plant.params.colour"), "{e}");
        let e = ok("[sweep]\n\"plant.params.mass\" = { distribution = \"normal\", percent = 5.0, absolute = 0.1 }\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("exactly one"), "{e}");
        let e =
            ok("[sweep]\n\"plant.params.mass\" = { distribution = \"normal\", percent = -5.0 }\n")
                .unwrap_err()
                .to_string();
        assert!(e.contains(">= 0"), "{e}");
        assert!(ok(
            "[sweep]\n\"plant.params.mass\" = { distribution = \"cauchy\", percent = 5.0 }\n"
        )
        .is_err());
    }

    /// The drawn values land at their dotted keys of the configuration.
    #[test]
    fn draws_set_their_keys() {
        let mut cfg = RigConfig::default();
        cfg.sweep
            .insert("plant.params.mass".into(), Spread::uniform_percent(10.0));
        cfg.sweep.insert(
            "plant.params.force_current_factor".into(),
            Spread::normal_percent(5.0),
        );
        let study = study(&cfg, 20, 11).unwrap();
        for i in 0..20 {
            let d = study.draw(i);
            let c = configure(&cfg, study.parameters(), &d).unwrap();
            // BTreeMap order: force_current_factor, then mass
            assert_eq!(c.plant.params.force_current_factor, d.values[0]);
            assert_eq!(c.plant.params.mass, d.values[1]);
            assert_eq!(c.plant.sensor.seed, d.noise_seed);
        }
    }
}
