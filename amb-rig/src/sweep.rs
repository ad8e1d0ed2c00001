//! Monte Carlo sweeps: a scenario run many times, each run on the
//! configuration with some values drawn from distributions declared in the
//! `[sweep]` section, and the percentiles of the runs' figures of merit.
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

use rand::{Rng, SeedableRng};
use rand_distr::{Distribution as _, StandardNormal};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::budget::{Budget, Deadline};
use crate::config::{ConfigError, RigConfig};
use crate::controller::{BackendKind, ControllerKind};
use crate::error::RigError;
use crate::registry::Entry;

/// The shape of a swept parameter's distribution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    /// Normal: `percent` (or `absolute`) is the standard deviation.
    Normal,
    /// Uniform: `percent` (or `absolute`) is the half-width.
    Uniform,
}

/// One swept parameter: its distribution around the configured value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spread {
    /// Normal or uniform.
    pub distribution: Shape,
    /// Spread as a percentage of the configured (nominal) value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub percent: Option<f64>,
    /// Spread in the key's own unit (give `percent` or `absolute`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub absolute: Option<f64>,
}

/// The `[sweep]` section: configuration key -> distribution.
pub type SweepSection = BTreeMap<String, Spread>;

/// Checks the section: every key names a numeric key of the
/// configuration (one of `docs/config.md`), every spread gives exactly one
/// of `percent` and `absolute`, finite and non-negative.
pub fn validate(section: &SweepSection) -> Result<(), ConfigError> {
    for (key, s) in section {
        let bad = |rule: &str| ConfigError::Value {
            key: format!("sweep.\"{key}\""),
            value: [("percent", s.percent), ("absolute", s.absolute)]
                .iter()
                .filter_map(|(n, v)| v.map(|v| format!("{n} = {v}")))
                .collect::<Vec<_>>()
                .join(", "),
            rule: rule.to_string(),
        };
        let (section_name, name) = key.rsplit_once('.').unwrap_or(("", key.as_str()));
        if crate::limits::find(section_name, name).is_none() {
            return Err(ConfigError::Parse(format!(
                "sweep.\"{key}\": not a numeric key of the configuration (docs/config.md lists them)"
            )));
        }
        match (s.percent, s.absolute) {
            (Some(v), None) | (None, Some(v)) if v.is_finite() && v >= 0.0 => {}
            (Some(_), Some(_)) | (None, None) => {
                return Err(bad("give exactly one of percent and absolute"))
            }
            _ => return Err(bad("must be finite and >= 0")),
        }
    }
    Ok(())
}

/// The generator of run `index` of a sweep with `seed` (SplitMix64 of the
/// pair, so neighbouring seeds and runs give unrelated streams).
fn run_seed(seed: u64, index: u64) -> u64 {
    let mut z = seed
        ^ index
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(0x6A09_E667_F3BC_C909);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The numeric value at dotted `key` of the serialised configuration.
fn lookup<'a>(table: &'a mut toml::Table, key: &str) -> Option<&'a mut toml::Value> {
    let mut parts = key.split('.');
    let mut here = table.get_mut(parts.next()?)?;
    for p in parts {
        here = here.as_table_mut()?.get_mut(p)?;
    }
    matches!(here, toml::Value::Float(_) | toml::Value::Integer(_)).then_some(here)
}

/// A swept parameter as run: key, nominal value, distribution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Parameter {
    /// Configuration key.
    pub key: String,
    /// The configured value, around which the draws spread.
    pub nominal: f64,
    /// The distribution.
    #[serde(flatten)]
    pub spread: Spread,
}

/// One run of a sweep.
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

/// Percentiles of one figure of merit over the runs that have it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// `<level or run>: <figure>`, e.g. `i_d = 0.25 A (noisy): settling_time_s`.
    pub name: String,
    /// Runs with a value.
    pub n: usize,
    /// Runs without one (`null`: e.g. never settled).
    pub missing: usize,
    /// Smallest value.
    pub min: f64,
    /// 5th percentile (linear interpolation between order statistics).
    pub p5: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest value.
    pub max: f64,
    /// Mean.
    pub mean: f64,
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

/// Percentile `p` in `[0, 1]` of sorted `v` (linear between order
/// statistics, "type 7").
fn percentile(v: &[f64], p: f64) -> f64 {
    if v.len() == 1 {
        return v[0];
    }
    let h = p * (v.len() - 1) as f64;
    let (lo, frac) = (h.floor() as usize, h - h.floor());
    let hi = (lo + 1).min(v.len() - 1);
    v[lo] + frac * (v[hi] - v[lo])
}

fn summarise(records: &[RunRecord]) -> Vec<Summary> {
    let mut names: Vec<&String> = Vec::new();
    for r in records {
        for k in r.metrics.keys() {
            if !names.contains(&k) {
                names.push(k);
            }
        }
    }
    names
        .into_iter()
        .filter_map(|name| {
            let mut v: Vec<f64> = records
                .iter()
                .filter_map(|r| r.metrics.get(name).copied().flatten())
                .filter(|x| x.is_finite())
                .collect();
            let ran = records.iter().filter(|r| r.outcome != "invalid").count();
            if v.is_empty() {
                return None;
            }
            v.sort_by(f64::total_cmp);
            Some(Summary {
                name: name.clone(),
                n: v.len(),
                missing: ran - v.len(),
                min: v[0],
                p5: percentile(&v, 0.05),
                p50: percentile(&v, 0.5),
                p95: percentile(&v, 0.95),
                max: v[v.len() - 1],
                mean: v.iter().sum::<f64>() / v.len() as f64,
            })
        })
        .collect()
}

/// The configuration of run `index`: the drawn values set, the noise
/// seeds of the run; or why the draw is not a valid configuration.
fn draw(
    cfg: &RigConfig,
    parameters: &[Parameter],
    seed: u64,
    index: usize,
) -> (Vec<f64>, Result<RigConfig, String>) {
    let mut rng = rand::rngs::StdRng::seed_from_u64(run_seed(seed, index as u64));
    let values: Vec<f64> = parameters
        .iter()
        .map(|p| {
            let width = p
                .spread
                .absolute
                .unwrap_or_else(|| p.nominal.abs() * p.spread.percent.unwrap_or(0.0) / 100.0);
            let unit: f64 = match p.spread.distribution {
                Shape::Normal => StandardNormal.sample(&mut rng),
                Shape::Uniform => rng.random_range(-1.0..=1.0),
            };
            p.nominal + width * unit
        })
        .collect();
    // 53 bits: a seed must be an integer TOML and f64 hold exactly
    let noise_seed: u64 = rng.random::<u64>() >> 11;
    let built = (|| -> Result<RigConfig, String> {
        let mut base = cfg.clone();
        base.sweep.clear();
        let mut table = toml::Table::try_from(&base).map_err(|e| e.to_string())?;
        for (p, &v) in parameters.iter().zip(&values) {
            let slot =
                lookup(&mut table, &p.key).ok_or_else(|| format!("{}: no such key", p.key))?;
            *slot = match slot {
                // an integer key (a seed, a horizon) takes the nearest integer
                toml::Value::Integer(_) => toml::Value::Integer(v.round() as i64),
                _ => toml::Value::Float(v),
            };
        }
        let mut run: RigConfig = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| e.to_string())?;
        run.plant.sensor.seed = noise_seed;
        run.rotor.plant.sensor.seed = noise_seed;
        run.validate().map_err(|e| e.to_string())?;
        Ok(run)
    })();
    (values, built)
}

fn one_run(
    entry: &Entry,
    cfg: &RigConfig,
    parameters: &[Parameter],
    seed: u64,
    index: usize,
    deadline: Option<Instant>,
) -> RunRecord {
    let (values, built) = draw(cfg, parameters, seed, index);
    let invalid = |values: Vec<f64>, error: String| RunRecord {
        index,
        values,
        outcome: "invalid".into(),
        error: Some(error),
        metrics: BTreeMap::new(),
    };
    let run_cfg = match built {
        Ok(c) => c,
        Err(e) => return invalid(values, e),
    };
    // the command's deadline, on this worker thread
    let remaining = deadline.map_or(f64::INFINITY, |d| {
        d.saturating_duration_since(Instant::now()).as_secs_f64()
    });
    let _deadline = Deadline::start(remaining);
    let result = entry
        .run(&run_cfg, ControllerKind::OfMpc, BackendKind::Fast)
        .and_then(|o| o.json(entry));
    match result {
        Err(e) => invalid(values, e.to_string()),
        Ok(json) => RunRecord {
            index,
            values,
            outcome: if diverged(&json) {
                "diverged"
            } else if touched_down(&json) {
                "touchdown"
            } else {
                "ok"
            }
            .into(),
            error: None,
            metrics: figures(&json),
        },
    }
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

/// Runs `indices` of the sweep of `entry` on `cfg` with `seed`, one after
/// the other on this thread: the records a distributed sweep's task
/// returns. Run `i` is the same whichever task runs it.
pub fn run_indices(
    cfg: &RigConfig,
    entry: &'static Entry,
    seed: u64,
    indices: &[usize],
) -> Result<Vec<RunRecord>, RigError> {
    let parameters = parameters(cfg)?;
    Ok(indices
        .iter()
        .map(|&i| one_run(entry, cfg, &parameters, seed, i, None))
        .collect())
}

/// The report of a sweep of `runs` runs from its records (in any order:
/// they are sorted by index; each index must appear once).
pub fn report(
    cfg: &RigConfig,
    entry: &'static Entry,
    runs: usize,
    seed: u64,
    mut records: Vec<RunRecord>,
) -> Result<SweepReport, RigError> {
    records.sort_by_key(|r| r.index);
    let complete = records.len() == runs && records.iter().enumerate().all(|(k, r)| r.index == k);
    if !complete {
        return Err(RigError::Unsupported(format!(
            "a sweep of {runs} runs needs each of the runs 0..{runs} once; got {} records",
            records.len()
        )));
    }
    let count = |o: &str| records.iter().filter(|r| r.outcome == o).count();
    Ok(SweepReport {
        scenario: entry.name,
        runs,
        seed,
        parameters: parameters(cfg)?,
        touchdowns: count("touchdown"),
        divergences: count("diverged"),
        invalid: count("invalid"),
        metrics: summarise(&records),
        records,
    })
}

/// Runs `entry` `runs` times on `cfg` with the `[sweep]` draws of `seed`,
/// on `threads` threads (0: one per core), within `budget`.
pub fn sweep(
    cfg: &RigConfig,
    entry: &'static Entry,
    runs: usize,
    seed: u64,
    threads: usize,
    budget: &Budget,
) -> Result<SweepReport, RigError> {
    if runs == 0 {
        return Err(RigError::Unsupported("--runs must be at least 1".into()));
    }
    let parameters = parameters(cfg)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RigError::Unsupported(format!("--threads {threads}: {e}")))?;
    let workers = pool.current_num_threads().max(1);
    let mut estimate = crate::budget::estimate(cfg, entry, BackendKind::Fast)?;
    for t in &mut estimate.terms {
        t.seconds *= runs as f64 / workers.min(runs) as f64;
        t.bytes *= workers.min(runs) as f64;
        t.what = format!("{} x {runs} runs", t.what);
    }
    estimate.check(budget)?;
    let deadline = Instant::now().checked_add(
        std::time::Duration::try_from_secs_f64(budget.seconds).unwrap_or(std::time::Duration::MAX),
    );
    let records: Vec<RunRecord> = pool.install(|| {
        (0..runs)
            .into_par_iter()
            .map(|i| one_run(entry, cfg, &parameters, seed, i, deadline))
            .collect()
    });
    if let Some(past) = records.iter().find(|r| {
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
    report(cfg, entry, runs, seed, records)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate_between_order_statistics() {
        let v: Vec<f64> = (1..=11).map(f64::from).collect();
        assert_eq!(percentile(&v, 0.5), 6.0);
        assert_eq!(percentile(&v, 0.05), 1.5);
        assert_eq!(percentile(&v, 0.95), 10.5);
        assert_eq!(percentile(&[4.0], 0.95), 4.0);
    }

    #[test]
    fn run_seeds_differ_and_repeat() {
        assert_eq!(run_seed(7, 3), run_seed(7, 3));
        assert_ne!(run_seed(7, 3), run_seed(7, 4));
        assert_ne!(run_seed(7, 3), run_seed(8, 3));
    }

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

    #[test]
    fn draws_follow_their_distributions() {
        // 2000 draws: uniform within +-10 %, normal with a 5 % sigma
        let mut cfg = RigConfig::default();
        let mass = cfg.plant.params.mass;
        let ki = cfg.plant.params.force_current_factor;
        cfg.sweep.insert(
            "plant.params.mass".into(),
            Spread {
                distribution: Shape::Uniform,
                percent: Some(10.0),
                absolute: None,
            },
        );
        cfg.sweep.insert(
            "plant.params.force_current_factor".into(),
            Spread {
                distribution: Shape::Normal,
                percent: Some(5.0),
                absolute: None,
            },
        );
        let params: Vec<Parameter> = cfg
            .sweep
            .iter()
            .map(|(k, s)| Parameter {
                key: k.clone(),
                nominal: if k.ends_with("mass") { mass } else { ki },
                spread: *s,
            })
            .collect();
        let (mut ms, mut ks) = (Vec::new(), Vec::new());
        for i in 0..2000 {
            let (v, c) = draw(&cfg, &params, 11, i);
            let c = c.unwrap();
            // BTreeMap order: force_current_factor, then mass
            assert_eq!(c.plant.params.force_current_factor, v[0]);
            assert_eq!(c.plant.params.mass, v[1]);
            ks.push(v[0]);
            ms.push(v[1]);
        }
        assert!(ms.iter().all(|m| (m / mass - 1.0).abs() <= 0.1 + 1e-12));
        let mean = ks.iter().sum::<f64>() / ks.len() as f64;
        let sd = (ks.iter().map(|k| (k - mean).powi(2)).sum::<f64>() / ks.len() as f64).sqrt();
        // the sample sigma of 2000 normal draws is within 5 % of the true one
        assert!((sd / (0.05 * ki) - 1.0).abs() < 0.05, "{sd}");
        assert!((mean / ki - 1.0).abs() < 0.005, "{mean}");
    }
}
