//! Running a scenario: builds the controllers, runs each run, evaluates levels.

use serde::Serialize;

use crate::config::RigConfig;
use crate::controller::{self, BackendKind, ControllerKind, Runtime};
use crate::error::RigError;
use crate::metrics::{evaluate, LevelMetrics};
use crate::runner::{run_scheduled, Drive, RunResult};
use crate::scenario::{RunSpec, Scenario};

/// Solve-time statistics \[us\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SolveTimes {
    /// Median of the controller period's wall time \[us\].
    pub median: f64,
    /// Maximum \[us\].
    pub max: f64,
}

/// The JSON object of `amb-rig run NAME --json`.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioReport {
    /// Scenario name.
    pub scenario: String,
    /// Controller (`of-mpc` or `mpc`; fig5 always runs both).
    pub controller: String,
    /// Backend (`fast` or `clarabel`).
    pub backend: String,
    /// Run time of the controller (`std`, or `embedded`: the exported
    /// design on `amb-embedded`).
    pub runtime: String,
    /// Controller sample time \[s\].
    pub ts_s: f64,
    /// Levels in the scenario's order.
    pub levels: Vec<LevelMetrics>,
    /// Controller period wall time.
    pub solve_time_us: SolveTimes,
    /// Simulated time / wall time over all runs.
    pub real_time_factor: f64,
    /// Touchdowns `(run label, time [s])`.
    pub touchdowns: Vec<(String, f64)>,
    /// Runs whose plant state became non-finite `(run label, time [s])`:
    /// the configuration drove the model beyond its validity; the run
    /// ended there.
    pub divergences: Vec<(String, f64)>,
}

/// A finished run with its spec.
#[derive(Debug, Clone)]
pub struct FinishedRun {
    /// The spec.
    pub spec: RunSpec,
    /// The controller used.
    pub controller: ControllerKind,
    /// The result.
    pub result: RunResult,
    /// Its levels' metrics.
    pub metrics: Vec<LevelMetrics>,
}

/// The configuration of one run: `cfg` with the run's own design and
/// plant parameters, when it has them.
pub fn run_config<'a>(cfg: &'a RigConfig, spec: &RunSpec) -> std::borrow::Cow<'a, RigConfig> {
    if spec.design.is_none() && spec.params.is_none() {
        return std::borrow::Cow::Borrowed(cfg);
    }
    let mut c = cfg.clone();
    if let Some(design) = &spec.design {
        c.controller = design.clone();
    }
    if let Some(params) = spec.params {
        c.plant.params = params;
    }
    std::borrow::Cow::Owned(c)
}

/// The plant of one run (`cfg` from [`run_config`]): its disturbance,
/// load and bias schedules, its noise, its landed start.
pub fn plant_config(cfg: &RigConfig, spec: &RunSpec) -> amb_plants::one_dof::OneDofConfig {
    let mut plant = cfg.one_dof_config();
    plant.disturbance_current = spec.disturbance_current.clone();
    plant.external_force = spec.external_force.clone();
    plant.bias_schedule = spec.bias.clone();
    if !spec.noise {
        plant.sensor.noise_rms = 0.0;
    }
    if spec.starts_landed {
        // on the stop (validation wants it strictly inside: 0.5 pm)
        plant.initial_displacement = -plant.clearance * (1.0 - 1e-9);
    }
    plant
}

/// Runs every run of `scenario` on the std controller.
pub fn simulate(
    cfg: &RigConfig,
    scenario: &Scenario,
    kind: ControllerKind,
    backend: BackendKind,
) -> Result<(ScenarioReport, Vec<FinishedRun>), RigError> {
    simulate_on(cfg, scenario, kind, backend, Runtime::Std)
}

/// Runs every run of `scenario` with the controller on `runtime`.
pub fn simulate_on(
    cfg: &RigConfig,
    scenario: &Scenario,
    kind: ControllerKind,
    backend: BackendKind,
    runtime: Runtime,
) -> Result<(ScenarioReport, Vec<FinishedRun>), RigError> {
    let mut finished = Vec::new();
    let mut times = Vec::new();
    let (mut sim_time, mut wall_time) = (0.0, 0.0);
    let mut touchdowns = Vec::new();
    let mut divergences = Vec::new();
    for spec in &scenario.runs {
        let k = spec.controller.unwrap_or(kind);
        let own = run_config(cfg, spec);
        let cfg = own.as_ref();
        let mut ctl: Box<dyn amb_core::traits::Control> = if spec.bias_scheduled {
            if k == ControllerKind::Nonlinear {
                return Err(RigError::Unsupported(format!(
                    "run '{}' is a bank of linear designs over the bias: it cannot run the nonlinear controller",
                    spec.label
                )));
            }
            if backend != BackendKind::Fast || runtime != Runtime::Std {
                return Err(RigError::Unsupported(format!(
                    "run '{}' is bias-scheduled: it runs the std active set (drop --backend / --runtime)",
                    spec.label
                )));
            }
            Box::new(controller::bias_scheduled(cfg, k)?)
        } else {
            controller::build_control(cfg, k, backend, runtime)?
        };
        let plant = plant_config(cfg, spec);
        let result = run_scheduled(
            &format!("{}/{}", scenario.name, spec.label),
            &mut ctl,
            plant,
            cfg.controller.ts,
            spec.duration,
            &Drive {
                reference: &spec.reference,
                schedule_on_bias: spec.bias_scheduled,
                starts_landed: spec.starts_landed,
            },
        )?;
        let simulated = result.samples.len() as f64 * cfg.controller.ts;
        sim_time += simulated;
        wall_time += simulated / result.real_time_factor;
        times.extend_from_slice(&result.solve_times_ns);
        if let Some(t) = result.touchdown_at {
            touchdowns.push((spec.label.clone(), t));
        }
        if let Some(t) = result.diverged_at {
            divergences.push((spec.label.clone(), t));
        }
        // a run that diverged has no figure to show; one that touched
        // down has none for the levels it did not finish
        let ended = match (result.diverged_at, result.touchdown_at) {
            (Some(t), _) => Some((f64::NEG_INFINITY, format!("diverged at t = {t:.4} s"))),
            (None, Some(t)) => Some((t, format!("touchdown at t = {t:.4} s"))),
            (None, None) => None,
        };
        let metrics = spec
            .levels
            .iter()
            // a level's reference: where its move goes, else the
            // reference at its start
            .map(|l| {
                let r = l.step.map_or_else(|| spec.reference.at(l.start), |s| s.to);
                let m = evaluate(&result.samples, l, r);
                match &ended {
                    Some((t, why)) if *t < l.end - 1e-12 => m.withdrawn(why.clone()),
                    _ => m,
                }
            })
            .collect();
        finished.push(FinishedRun {
            spec: spec.clone(),
            controller: k,
            result,
            metrics,
        });
    }
    times.sort_by(|a, b| a.total_cmp(b));
    let solve_time_us = SolveTimes {
        median: times.get(times.len() / 2).copied().unwrap_or(0.0) / 1e3,
        max: times.last().copied().unwrap_or(0.0) / 1e3,
    };
    let report = ScenarioReport {
        scenario: scenario.name.into(),
        controller: kind.name().into(),
        backend: backend.name().into(),
        runtime: runtime.name().into(),
        ts_s: cfg.controller.ts,
        levels: finished.iter().flat_map(|f| f.metrics.clone()).collect(),
        solve_time_us,
        real_time_factor: sim_time / wall_time.max(1e-12),
        touchdowns,
        divergences,
    };
    Ok((report, finished))
}
