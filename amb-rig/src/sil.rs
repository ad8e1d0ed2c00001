//! Software in the loop: `amb-rig plant-server`, `amb-rig rt` and
//! `amb-rig sil` wire [`amb_rt`] (the plant server, the real-time loop,
//! the UDP link) and [`amb_embedded::safety`] to a 1-DOF scenario's run and
//! an exported design, and compare a SIL run with the in-process
//! simulation of the same run.

use std::net::{SocketAddr, UdpSocket};

use amb_core::traits::Control;
use amb_embedded::safety::{SafetyConfig, Supervisor};
use amb_plants::one_dof::{OneDofAmb, OneDofConfig};
use amb_rt::clock::{realtime_restore, realtime_setup, RealtimeSetup, WaitMode};
use amb_rt::plant_server::{self, ServerOptions, ServerReport};
use amb_rt::stats::TimingStats;
use amb_rt::{control_loop, Clock, LoopOptions, LoopReport, Start, UdpLink};
use serde::Serialize;

use crate::config::RigConfig;
use crate::controller::{ControllerKind, Runtime};
use crate::entry::Kind;
use crate::error::RigError;
use crate::metrics::{evaluate, LevelMetrics};
use crate::runner::Sample;
use crate::scenario::{RunSpec, Scenario};

/// Longest SIL or real-time run \[s\]: the loop keeps every period's
/// record (about 270 bytes; 600 s at 5 kHz is about 820 MB).
pub const MAX_DURATION_S: f64 = 600.0;

/// `d` \[s\] when it is a run's duration: > 0 and at most
/// [`MAX_DURATION_S`].
pub fn check_duration(d: f64) -> Result<f64, RigError> {
    if d.is_finite() && d > 0.0 && d <= MAX_DURATION_S {
        Ok(d)
    } else {
        Err(RigError::Usage(format!(
            "--duration must be > 0 s and at most {MAX_DURATION_S} s (the loop keeps every period's record, about 270 bytes each), got {d}"
        )))
    }
}

/// `SCHED_FIFO` and `mlockall` for the calling thread when `wanted`
/// (undo with [`realtime_restore`]); nothing otherwise.
fn realtime_if(wanted: bool) -> RealtimeSetup {
    if wanted {
        realtime_setup(80)
    } else {
        RealtimeSetup::default()
    }
}

/// Periods of the pre-fault buffer: 0.5 s at the paper's 5 kHz.
pub const PRE_FAULT_PERIODS: usize = 2500;

/// The supervisor of the 1-DOF rig: 0.5 s of pre-fault buffer at 5 kHz,
/// 256 events.
pub type RigSupervisor = Supervisor<1, 1, PRE_FAULT_PERIODS, 256>;

/// One run of a 1-DOF scenario, ready for the loop.
#[derive(Debug, Clone)]
pub struct SilRun {
    /// The scenario (all its runs).
    pub scenario: Scenario,
    /// The run (its duration set to the SIL run's).
    pub spec: RunSpec,
    /// The configuration of the run (its own design and parameters).
    pub cfg: RigConfig,
    /// The plant.
    pub plant: OneDofConfig,
}

/// Picks run `label` (the first when `None`) of the 1-DOF scenario `name`
/// and sets its duration \[s\] (the scenario's when `None`; schedules hold
/// their last value beyond it).
pub fn select(
    cfg: &RigConfig,
    name: &str,
    label: Option<&str>,
    duration: Option<f64>,
) -> Result<SilRun, RigError> {
    let entry = crate::registry::find(name)?;
    let Kind::Paper(p) = &entry.kind else {
        return Err(RigError::Unsupported(format!(
            "scenario '{name}' is not a run of the 1-DOF rig: SIL runs fig3, fig4, fig7 and the other 1-DOF scenarios"
        )));
    };
    let scenario: Scenario = (p.build)(cfg)?;
    let labels: Vec<&str> = scenario.runs.iter().map(|r| r.label.as_str()).collect();
    let spec = match label {
        None => scenario.runs.first(),
        Some(l) => scenario.runs.iter().find(|r| r.label == l),
    }
    .ok_or_else(|| {
        RigError::Usage(format!(
            "scenario '{name}' has no run '{}': its runs are {}",
            label.unwrap_or(""),
            labels.join(", ")
        ))
    })?;
    if spec.bias_scheduled || spec.controller == Some(ControllerKind::Nonlinear) {
        return Err(RigError::Unsupported(format!(
            "run '{}' of '{name}' needs a controller the exported design is not (a bias-scheduled bank or the nonlinear OF-MPC)",
            spec.label
        )));
    }
    let mut spec = spec.clone();
    if let Some(d) = duration {
        spec.duration = check_duration(d)?;
    }
    let run_cfg = crate::simulate::run_config(cfg, &spec).into_owned();
    let plant = crate::simulate::plant_config(&run_cfg, &spec);
    Ok(SilRun {
        scenario,
        spec,
        cfg: run_cfg,
        plant,
    })
}

/// How the loops run.
#[derive(Debug, Clone, Copy)]
pub struct LoopSettings {
    /// How each loop waits for its deadline.
    pub wait: WaitMode,
    /// Deadline after the sample's time \[s\].
    pub phase_s: f64,
    /// How long a period waits for its sample after its deadline \[s\].
    pub sample_wait_s: f64,
    /// Ask for `SCHED_FIFO` and `mlockall` (a warning where refused).
    pub realtime: bool,
    /// The rotor starts levitated (a scenario's start) or lifts off from
    /// its backup bearing.
    pub start: Start,
    /// Land over the run's last periods.
    pub land_at_end: bool,
    /// Periods of silence after which the plant server takes the
    /// controller as lost.
    pub controller_timeout_periods: u32,
    /// The plant starts at rest on its backup bearing (instead of the
    /// run's start).
    pub plant_starts_landed: bool,
    /// Faults the plant server injects into its measurements.
    pub faults: amb_rt::plant_server::LinkFaults,
}

impl Default for LoopSettings {
    fn default() -> Self {
        Self {
            wait: WaitMode::Sleep,
            phase_s: 10e-6,
            sample_wait_s: 100e-6,
            realtime: true,
            start: Start::Levitated,
            land_at_end: false,
            controller_timeout_periods: 25,
            plant_starts_landed: false,
            faults: amb_rt::plant_server::LinkFaults::default(),
        }
    }
}

/// What the plant server recorded.
#[derive(Debug, Clone)]
pub struct ServerOutcome {
    /// Its counters.
    pub report: ServerReport,
    /// One sample per period (the plant's state, the controller's
    /// estimate from the commands' diagnostics).
    pub samples: Vec<Sample>,
    /// What the real-time set-up obtained.
    pub realtime: RealtimeSetup,
}

/// Runs the plant of `run` behind `socket` for the run's duration.
pub fn serve(
    run: &SilRun,
    socket: &UdpSocket,
    settings: &LoopSettings,
) -> Result<ServerOutcome, RigError> {
    let realtime = realtime_if(settings.realtime);
    let ts = run.cfg.controller.ts;
    let periods = (run.spec.duration / ts).round() as u64;
    let mut plant_cfg = run.plant.clone();
    if settings.plant_starts_landed {
        // on the stop (validation wants it strictly inside)
        plant_cfg.initial_displacement = -plant_cfg.clearance * (1.0 - 1e-9);
    }
    let mut plant = OneDofAmb::new(plant_cfg)?;
    let mut samples = Vec::with_capacity(periods as usize + 1);
    let reference = run.spec.reference.clone();
    let report = plant_server::serve(
        socket,
        &mut plant,
        |t, r| r.fill(reference.at(t)),
        |_| f64::NAN,
        &ServerOptions {
            ts,
            periods,
            wait: settings.wait,
            start_timeout_s: 30.0,
            controller_timeout_periods: settings.controller_timeout_periods,
            linger_s: 0.2,
            faults: settings.faults,
        },
        |p, plant: &OneDofAmb| {
            let s = plant.state();
            let d = |i: usize| p.diagnostics.get(i).copied().unwrap_or(f64::NAN);
            samples.push(Sample {
                t: s.t,
                q: s.q,
                y: p.y.first().copied().unwrap_or(f64::NAN),
                q_hat: d(0),
                v_hat: d(1),
                d_hat: d(2),
                u: p.u.first().copied().unwrap_or(f64::NAN),
                i1: s.i1,
                i2: s.i2,
                f_ext: s.external_force,
                i_d: s.disturbance_current,
                i0: s.bias_current,
            });
        },
    );
    realtime_restore(&realtime);
    let report = report.map_err(|e| RigError::Unsupported(format!("plant server: {e}")))?;
    Ok(ServerOutcome {
        report,
        samples,
        realtime,
    })
}

/// What the real-time loop did.
#[derive(Debug, Clone)]
pub struct RtOutcome {
    /// The loop's report (records, counters, safety).
    pub report: LoopReport,
    /// Its timing statistics.
    pub stats: TimingStats,
    /// What the real-time set-up obtained.
    pub realtime: RealtimeSetup,
}

/// The supervisor of a rig with `plant`'s clearance, the design's current
/// bound `u_max` \[A\] and period `ts` \[s\].
pub fn supervisor(
    plant: &OneDofConfig,
    u_max: f64,
    ts: f64,
) -> Result<Box<RigSupervisor>, RigError> {
    let cfg = SafetyConfig::for_rig(plant.clearance, u_max, ts);
    RigSupervisor::new(cfg)
        .map(Box::new)
        .map_err(|e| RigError::Unsupported(e.to_string()))
}

/// Runs `controller` against the plant server at `peer` for `duration`
/// \[s\] at period `ts` \[s\] under `supervisor`.
pub fn rt(
    controller: &mut dyn Control,
    peer: SocketAddr,
    ts: f64,
    duration: f64,
    supervisor: &mut RigSupervisor,
    settings: &LoopSettings,
    allocation_counter: Option<fn() -> usize>,
) -> Result<RtOutcome, RigError> {
    let realtime = realtime_if(settings.realtime);
    let mut link = match UdpLink::connect(peer, 1, 1) {
        Ok(l) => l,
        Err(e) => {
            realtime_restore(&realtime);
            return Err(RigError::Unsupported(format!("controller link: {e}")));
        }
    };
    let options = LoopOptions {
        ts,
        periods: (duration / ts).round() as u64,
        clock: Clock::Monotonic(settings.wait),
        phase_s: settings.phase_s,
        sample_wait_s: settings.sample_wait_s,
        start: settings.start,
        start_timeout_s: 30.0,
        land_at_end: settings.land_at_end,
        schedule_on_speed: false,
        allocation_counter,
    };
    let report = control_loop::run(controller, &mut link, supervisor, &options);
    realtime_restore(&realtime);
    let report = report.map_err(|e| RigError::Unsupported(format!("real-time loop: {e}")))?;
    let stats = TimingStats::of(&report.records, ts);
    Ok(RtOutcome {
        report,
        stats,
        realtime,
    })
}

/// One level's figures over SIL and in the simulation.
#[derive(Debug, Clone, Serialize)]
pub struct LevelComparison {
    /// The level.
    pub label: String,
    /// Over SIL.
    pub sil: LevelMetrics,
    /// In the in-process simulation of the same run (the embedded run
    /// time, the same plant and noise).
    pub simulation: LevelMetrics,
    /// Largest relative difference over the level's settling time, load
    /// estimate, estimation ratio, peak displacement and largest current
    /// (offsets compared against 0.1 um instead) \[-\].
    pub max_relative_difference: f64,
}

/// What `amb-rig sil` measured.
#[derive(Debug, Clone)]
pub struct SilOutcome {
    /// The run.
    pub run: SilRun,
    /// The plant server's side.
    pub server: ServerOutcome,
    /// The controller's side.
    pub rt: RtOutcome,
    /// The scenario's levels over SIL against the simulation.
    pub levels: Vec<LevelComparison>,
    /// The simulation's samples.
    pub simulation: Vec<Sample>,
}

fn relative(a: Option<f64>, b: Option<f64>, floor: f64) -> f64 {
    match (a, b) {
        (Some(a), Some(b)) => (a - b).abs() / a.abs().max(b.abs()).max(floor),
        (None, None) => 0.0,
        _ => f64::INFINITY,
    }
}

fn compare(label: &str, sil: LevelMetrics, sim: LevelMetrics) -> LevelComparison {
    let d = [
        relative(sil.settling_time_s, sim.settling_time_s, 1e-3),
        relative(sil.d_hat_n, sim.d_hat_n, 1e-3),
        relative(sil.estimation_ratio, sim.estimation_ratio, 1e-3),
        relative(sil.peak_displacement_m, sim.peak_displacement_m, 1e-7),
        relative(sil.max_abs_u_a, sim.max_abs_u_a, 1e-3),
        relative(sil.steady_offset_m, sim.steady_offset_m, 2e-6),
    ];
    LevelComparison {
        label: label.into(),
        sil,
        simulation: sim,
        max_relative_difference: d.into_iter().fold(0.0, f64::max),
    }
}

/// Runs `run` over SIL on loopback (the plant server and the real-time
/// loop in two threads, each with its socket, as the two commands run
/// them) and the same run in process; compares the scenario's levels.
pub fn sil(run: SilRun, settings: &LoopSettings) -> Result<SilOutcome, RigError> {
    let a = crate::controller::artefact(&run.cfg, ControllerKind::OfMpc)?;
    let mut ctl = crate::controller::embedded(&a, Runtime::Embedded)?;
    let ts = run.cfg.controller.ts;
    let socket = plant_server::bind(
        "127.0.0.1:0"
            .parse()
            .map_err(|_| RigError::Unsupported("loopback address".into()))?,
    )
    .map_err(|e| RigError::Unsupported(format!("plant server: {e}")))?;
    let peer = socket
        .local_addr()
        .map_err(|e| RigError::Unsupported(format!("plant server: {e}")))?;
    let server_run = run.clone();
    let mut server_settings = *settings;
    server_settings.plant_starts_landed |= settings.start == Start::LiftOff;
    let server = std::thread::Builder::new()
        .name("amb-plant-server".into())
        .spawn(move || serve(&server_run, &socket, &server_settings))
        .map_err(|e| RigError::Unsupported(format!("plant server thread: {e}")))?;
    let mut sup = supervisor(&run.plant, run.cfg.controller.u_max, ts)?;
    let rt_out = rt(
        &mut *ctl,
        peer,
        ts,
        run.spec.duration,
        &mut sup,
        settings,
        None,
    );
    let server = server
        .join()
        .map_err(|_| RigError::Unsupported("the plant server thread panicked".into()))??;
    let rt_out = rt_out?;
    // the same run in process, on the same run time
    let one = Scenario {
        runs: vec![run.spec.clone()],
        ..run.scenario.clone()
    };
    let (_, finished) = crate::simulate::simulate_on(
        &run.cfg,
        &one,
        ControllerKind::OfMpc,
        crate::controller::BackendKind::Fast,
        Runtime::Embedded,
    )?;
    let sim = finished
        .into_iter()
        .next()
        .ok_or_else(|| RigError::Unsupported("the simulation ran no run".into()))?;
    let levels = run
        .spec
        .levels
        .iter()
        .zip(sim.metrics.clone())
        .map(|(l, m)| {
            let r = l
                .step
                .map_or_else(|| run.spec.reference.at(l.start), |s| s.to);
            compare(&l.label, evaluate(&server.samples, l, r), m)
        })
        .collect();
    Ok(SilOutcome {
        run,
        server,
        rt: rt_out,
        levels,
        simulation: sim.result.samples,
    })
}

/// The measured plant period's counters and the loop's, as one JSON
/// object (what `amb-rig sil --json` prints and `timing.json` holds).
pub fn json(out: &SilOutcome) -> Result<serde_json::Value, RigError> {
    let r = &out.rt.report;
    Ok(serde_json::json!({
        "scenario": out.run.scenario.name,
        "run": out.run.spec.label,
        "duration_s": out.run.spec.duration,
        "ts_s": out.run.cfg.controller.ts,
        "timing": serde_json::to_value(&out.rt.stats)?,
        "link": serde_json::to_value(r.link)?,
        "server": serde_json::to_value(out.server.report)?,
        "realtime": {
            "controller": serde_json::to_value(&out.rt.realtime)?,
            "plant": serde_json::to_value(&out.server.realtime)?,
        },
        "safety": safety_json(r),
        "log_dropped": r.log_dropped,
        "levels": serde_json::to_value(&out.levels)?,
        "max_relative_difference": out.levels.iter().map(|l| l.max_relative_difference).fold(0.0, f64::max),
    }))
}

/// The safety layer's end state, drops and events as JSON.
pub fn safety_json(r: &LoopReport) -> serde_json::Value {
    serde_json::json!({
        "final_state": r.final_state.name(),
        "fault": r.fault.map(|f| f.name()),
        "drops": r.drops,
        "pre_fault_frozen_at_s": r.frozen_at,
        "events": r.events.iter().map(|(t, e)| serde_json::json!({"t_s": t, "event": e})).collect::<Vec<_>>(),
    })
}
