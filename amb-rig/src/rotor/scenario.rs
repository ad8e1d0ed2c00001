//! One rotor scenario run with both architectures (or, on the
//! finite-element rotor, both of its designs), its figures of merit and
//! its report section; the setups are in [`super::scenarios`].

use amb_plants::rotor::bearing_radii;
use serde::Serialize;

use amb_analysis::flexible_stability::{self as flexible, FlexPoint};
use amb_analysis::rotor_stability::{first_unstable, sweep, worst, StabilityPoint, Worst};
use amb_analysis::rotor_stability::{synchronous_sweep, SynchronousPoint};
use amb_analysis::synchronous;
use amb_rotor::{Architecture, FlexDesign};
use amb_rotor::{SynchronousMode, SynchronousSpec};

use super::control::{build, control_spec};
use super::margins::{mode_margins, ModeMargin};
use super::run::{ReferenceRamp, RotorRunResult, RotorSample, SignalView};
use super::runout::{runout_figures, OrderAmplitudes, RunStretches, RunoutFigure, REJECT};
use super::scenarios::ENTRIES;
use super::setup::{LIFT_RAMP, SETTLED};
use crate::config::RigConfig;
use crate::entry::Kind;
use crate::error::RigError;

/// Band around the centre for the settling time \[m\].
const CENTRE_BAND: f64 = 5e-6;
/// Width of the speed bins of the run-up \[rpm\].
const SPEED_BIN_RPM: f64 = 1000.0;
/// The constant-speed runout scenario's 1x and 2x are fitted over its last
/// this many seconds \[s\].
pub const RUNOUT_WINDOW: f64 = 0.3;

/// Mean values over a time window, against what they should be.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindowMetrics {
    /// What the window shows.
    pub label: String,
    /// Window start \[s\].
    pub start_s: f64,
    /// Window end \[s\].
    pub end_s: f64,
    /// Mean true displacement per axis `[x_A, x_B, y_A, y_B]` \[m\].
    pub mean_offset_m: [f64; 4],
    /// Mean disturbance estimate per axis \[N\].
    pub d_hat_mean_n: [f64; 4],
    /// The applied bearing loads: external load plus gravity share \[N\].
    pub d_applied_n: [f64; 4],
    /// `d_hat_mean - d_applied` \[N\].
    pub d_error_n: [f64; 4],
}

/// Peak displacement at both bearings over one speed bin of the run-up.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedBin {
    /// Bin centre \[rpm\].
    pub rpm: f64,
    /// Peak radial displacement at bearing A \[m\].
    pub peak_a_m: f64,
    /// Peak radial displacement at bearing B \[m\].
    pub peak_b_m: f64,
    /// Controller periods in the bin (0: the run ended before this speed).
    pub samples: usize,
    /// Once-per-revolution (1×) amplitude at bearings `[A, B]` \[m\]: the
    /// unbalance response without the sensor noise
    /// ([`amb_analysis::synchronous`]); `None` over fewer than three revolutions.
    pub synchronous_m: Option<[f64; 2]>,
    /// 1x amplitude of the control currents at bearings `[A, B]` (the RMS
    /// of the x and y axes) \[A\] (unbalance-compensation scenarios only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub synchronous_current_a: Option<[f64; 2]>,
    /// 1x amplitude of the bearing forces `[A, B]` \[N\] (the same).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub synchronous_force_n: Option<[f64; 2]>,
    /// 1x amplitude of the measurements `[A, B]` \[m\] (the same): the orbit
    /// at the sensors, with the sensor noise that falls at 1x.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub synchronous_measured_m: Option<[f64; 2]>,
    /// The 1x and 2x parts of the currents, the orbit and the measurements
    /// (runout scenarios only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub orders: Option<OrderAmplitudes>,
}

/// The figures of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RotorRunReport {
    /// Architecture.
    pub architecture: &'static str,
    /// Simulated duration \[s\].
    pub duration_s: f64,
    /// Lift-off time \[s\] (0: started levitated).
    pub liftoff_s: Option<f64>,
    /// Time after which every bearing stays within 5 um of the centre \[s\].
    pub centred_s: Option<f64>,
    /// First touchdown after lift-off \[s\] (ends the run).
    pub touchdown_s: Option<f64>,
    /// Spin speed at that touchdown \[rpm\].
    pub touchdown_rpm: Option<f64>,
    /// Time the plant state became non-finite \[s\] (ends the run).
    pub diverged_s: Option<f64>,
    /// Peak radial displacement after `SETTLED` = 0.4 s at A, B \[m\].
    pub peak_after_settling_m: [f64; 2],
    /// Window means.
    pub windows: Vec<WindowMetrics>,
    /// Run-up: peak displacement per speed bin.
    pub speed_bins: Vec<SpeedBin>,
    /// Constant-speed runout scenario: the 1x and 2x parts over the last
    /// [`RUNOUT_WINDOW`] s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub window_orders: Option<OrderAmplitudes>,
    /// Grid switches of the centralised controller.
    pub grid_switches: usize,
    /// Periods with a rejected measurement.
    pub rejected_measurements: usize,
    /// Periods where the LQ fallback acted.
    pub fallback_periods: usize,
    /// Median wall time of a controller period \[ns\].
    pub controller_period_median_ns: f64,
    /// Simulated time / wall time.
    pub real_time_factor: f64,
}

/// A rotor scenario's report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RotorReport {
    /// Scenario name.
    pub scenario: &'static str,
    /// What it shows.
    pub description: &'static str,
    /// Radial clearance of the backup bearings \[m\] (the orbit plots'
    /// circle).
    pub backup_clearance_m: f64,
    /// One report per architecture.
    pub runs: Vec<RotorRunReport>,
    /// Run-up: linear closed loop of both architectures against speed
    /// (every 500 rpm; see [`amb_analysis::rotor_stability`]).
    pub stability: Vec<StabilityPoint>,
    /// Run-up: the centralised loop's worst damping ratio and speed-error
    /// margin over that sweep.
    pub stability_worst: Option<Worst>,
    /// Flexible run-up: the three controllers' linear loops with the
    /// finite-element plant model every 1000 rpm
    /// ([`amb_analysis::flexible_stability::analysis`]).
    pub flexible_stability: Vec<FlexPoint>,
    /// Run-up: lowest speed of that sweep with an unstable decentralised
    /// loop \[rpm\].
    pub decentralised_unstable_from_rpm: Option<f64>,
    /// Run-up: the same for the centralised loop \[rpm\].
    pub centralised_unstable_from_rpm: Option<f64>,
    /// Unbalance compensation: each mode against the centralised design
    /// ([`mode_figures`]; empty for the other scenarios).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub modes: Vec<ModeFigure>,
    /// Unbalance compensation: its closed loop at matched speed every
    /// 1000 rpm ([`amb_analysis::rotor_stability::synchronous_sweep`]; the
    /// same poles for every mode).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub mode_stability: Vec<SynchronousPoint>,
    /// Run-ups with harmonic designs: each one's speed-error margin
    /// ([`super::margins`]; empty for the other scenarios).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub mode_margins: Vec<ModeMargin>,
    /// Runout rejection against the centralised design
    /// ([`runout_figures`]; empty for the other scenarios).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub runout: Vec<RunoutFigure>,
}

/// A finished run: its architecture and its trace.
#[derive(Debug, Clone)]
pub struct FinishedRotorRun {
    /// Architecture (or flexible-rotor design) name.
    pub architecture: &'static str,
    /// The raw result.
    pub result: RotorRunResult,
}

fn window(
    samples: &[RotorSample],
    label: &str,
    start: f64,
    end: f64,
    gravity: [f64; 2],
) -> WindowMetrics {
    let mut n = 0.0;
    let (mut s, mut d, mut f) = ([0.0; 4], [0.0; 4], [0.0; 4]);
    for x in samples.iter().filter(|x| x.t >= start && x.t < end) {
        n += 1.0;
        for k in 0..4 {
            s[k] += x.s[k];
            d[k] += x.d_hat[k];
            f[k] += x.f_ext[k];
        }
    }
    let n = f64::max(n, 1.0);
    let mean_offset_m = s.map(|v| v / n);
    let d_hat_mean_n = d.map(|v| v / n);
    let mut d_applied_n = f.map(|v| v / n);
    d_applied_n[2] += gravity[0];
    d_applied_n[3] += gravity[1];
    let d_error_n = core::array::from_fn(|k| d_hat_mean_n[k] - d_applied_n[k]);
    WindowMetrics {
        label: label.into(),
        start_s: start,
        end_s: end,
        mean_offset_m,
        d_hat_mean_n,
        d_applied_n,
        d_error_n,
    }
}

fn evaluate(
    arch: &'static str,
    r: &RotorRunResult,
    duration: f64,
    windows: Vec<WindowMetrics>,
    runup: Option<(f64, f64)>,
    signals_1x: bool,
    orders: bool,
) -> RotorRunReport {
    let s = &r.samples;
    let lift = r.liftoff_at.unwrap_or(f64::INFINITY);
    let centred_s = match s
        .iter()
        .rposition(|x| x.s.iter().any(|v| v.abs() > CENTRE_BAND))
    {
        None => Some(0.0),
        Some(i) if i + 1 < s.len() => Some(s[i + 1].t),
        Some(_) => None,
    }
    .filter(|&t| t >= lift || lift == 0.0);
    let mut peak = [0.0f64; 2];
    for x in s.iter().filter(|x| x.t >= SETTLED) {
        let rr = bearing_radii(&x.s);
        peak = [peak[0].max(rr[0]), peak[1].max(rr[1])];
    }
    let mut speed_bins = Vec::new();
    if let Some((start, top_rpm)) = runup {
        let n = (top_rpm / SPEED_BIN_RPM).ceil().max(1.0) as usize;
        speed_bins = (0..n)
            .map(|k| SpeedBin {
                rpm: (k as f64 + 0.5) * SPEED_BIN_RPM,
                peak_a_m: 0.0,
                peak_b_m: 0.0,
                samples: 0,
                synchronous_m: None,
                synchronous_current_a: None,
                synchronous_force_n: None,
                synchronous_measured_m: None,
                orders: None,
            })
            .collect();
        let bin_of = |x: &RotorSample| {
            let rpm = x.spin * 30.0 / core::f64::consts::PI;
            ((rpm / SPEED_BIN_RPM).floor().max(0.0) as usize).min(n - 1)
        };
        let ramp: Vec<RotorSample> = s.iter().filter(|x| x.t >= start).copied().collect();
        for x in &ramp {
            let k = bin_of(x);
            let rr = bearing_radii(&x.s);
            speed_bins[k].peak_a_m = speed_bins[k].peak_a_m.max(rr[0]);
            speed_bins[k].peak_b_m = speed_bins[k].peak_b_m.max(rr[1]);
            speed_bins[k].samples += 1;
        }
        // the speed rises through the bins: each one's samples are a stretch
        for stretch in ramp.chunk_by(|a, b| bin_of(a) == bin_of(b)) {
            let bin = &mut speed_bins[bin_of(&stretch[0])];
            if bin.synchronous_m.is_none() {
                bin.synchronous_m = synchronous::amplitudes(stretch).map(synchronous::per_bearing);
                if signals_1x {
                    let of = |pick: fn(&RotorSample) -> [f64; 4]| {
                        let view: Vec<SignalView> =
                            stretch.iter().map(|x| SignalView(x, pick)).collect();
                        synchronous::amplitudes(&view).map(synchronous::per_bearing)
                    };
                    bin.synchronous_current_a = of(|x| x.u);
                    bin.synchronous_force_n = of(|x| x.force);
                    bin.synchronous_measured_m = of(|x| x.y);
                }
                if orders {
                    bin.orders = super::runout::amplitudes(stretch);
                }
            }
        }
    }
    let window_orders = match runup {
        None if orders => {
            let from = duration - RUNOUT_WINDOW;
            let stretch: Vec<RotorSample> = s.iter().filter(|x| x.t >= from).copied().collect();
            super::runout::amplitudes(&stretch)
        }
        _ => None,
    };
    let mut times = r.solve_times_ns.clone();
    times.sort_by(f64::total_cmp);
    let grid_switches = s
        .windows(2)
        .filter(|w| w[0].grid_index != w[1].grid_index)
        .count();
    RotorRunReport {
        architecture: arch,
        duration_s: duration,
        liftoff_s: r.liftoff_at,
        centred_s,
        touchdown_s: r.touchdown_at,
        diverged_s: r.diverged_at,
        touchdown_rpm: r
            .touchdown_at
            .and_then(|_| s.last())
            .map(|x| x.spin * 30.0 / core::f64::consts::PI),
        peak_after_settling_m: peak,
        windows,
        speed_bins,
        window_orders,
        grid_switches,
        rejected_measurements: r.rejected_measurements,
        fallback_periods: r.fallback_periods,
        controller_period_median_ns: times.get(times.len() / 2).copied().unwrap_or(0.0),
        real_time_factor: r.real_time_factor,
    }
}

/// The introduction of the rotor part of the reproduction report.
pub const REPORT_INTRO: &str = "## 4-DOF rotor (not in the paper)\n\nThe same OF-MPC on a horizontal rigid rotor on two radial AMBs (rapier3d-f64 body, gyroscopics, unbalance, backup bearings), decentralised (four 1-DOF designs) and centralised (coupled design with the current loops, 12 states, on a 1000 rpm speed grid).\n\n";

/// The report section of one rotor scenario; its plots are referenced
/// under `dir` (relative to the report).
pub fn section(r: &RotorReport, dir: &str) -> String {
    let mut out = format!(
        "### {}\n\n{}\n\n```text\n{}```\n\n",
        r.scenario,
        r.description,
        summary(r)
    );
    for run in &r.runs {
        out.push_str(&format!(
            "![{0} {1}]({2}/{0}_{1}.png) ![{0} {1} orbit]({2}/{0}_{1}_orbit.png)\n\n",
            r.scenario, run.architecture, dir
        ));
    }
    if r.runs.iter().any(|run| !run.speed_bins.is_empty()) {
        out.push_str(&format!("![run-up]({dir}/{}_peak.png)\n\n", r.scenario));
    }
    out
}

/// Runs rotor scenario `name` ([`ENTRIES`]) with both architectures
/// (a flexible setup: on the finite-element rotor with both of its designs).
pub fn run_scenario(
    cfg: &RigConfig,
    name: &str,
) -> Result<(RotorReport, Vec<FinishedRotorRun>), RigError> {
    let Some(entry) = ENTRIES.iter().find(|e| e.name == name) else {
        return Err(RigError::Unsupported(format!(
            "'{name}' is not a rotor scenario (known: {})",
            ENTRIES.map(|e| e.name).join(", ")
        )));
    };
    let Kind::Rotor(setup) = entry.kind else {
        return Err(RigError::Unsupported(format!(
            "'{name}' is not a rotor scenario"
        )));
    };
    let setup = setup(cfg)?;
    let c = setup.plant.backup.clearance;
    let lift = ReferenceRamp {
        from: [0.0, 0.0, -c, -c],
        ramp_end: LIFT_RAMP,
    };
    let gravity = setup.plant.gravity_shares();
    let duration = setup.duration;
    let mut reports = Vec::new();
    let mut runs = Vec::new();
    let spec = control_spec(cfg);
    // the flexible design's current-free compensation (rotor-flex-unbalance)
    let flex_sync = spec.flexible_synchronous_spec(&SynchronousSpec {
        mode: SynchronousMode::CurrentFree,
        ..cfg.rotor.synchronous.clone()
    });
    // the harmonic designs among the runs, for their speed-error margins
    // (the rigid designs': the flexible design has none)
    let harmonic: Vec<(&'static str, SynchronousSpec)> = if setup.flexible {
        Vec::new()
    } else if setup.synchronous {
        SynchronousMode::ACTIVE
            .iter()
            .map(|&mode| {
                let sync = SynchronousSpec {
                    mode,
                    ..cfg.rotor.synchronous.clone()
                };
                (mode.name(), sync)
            })
            .collect()
    } else if setup.runout {
        vec![(REJECT, super::runout::reject_spec(cfg))]
    } else {
        Vec::new()
    };
    let runs_of: Vec<(&'static str, Box<dyn amb_core::traits::Control>)> = if setup.flexible
        && setup.synchronous
    {
        let d = FlexDesign::FlexibleModel;
        vec![
            (d.name(), Box::new(spec.flexible_controller(d)?)),
            (
                SynchronousMode::CurrentFree.name(),
                Box::new(spec.flexible_synchronous(d, &flex_sync)?),
            ),
        ]
    } else if setup.flexible {
        FlexDesign::ALL
            .iter()
            .map(|&d| -> Result<_, RigError> {
                Ok((
                    d.name(),
                    Box::new(spec.flexible_controller(d)?) as Box<dyn amb_core::traits::Control>,
                ))
            })
            .collect::<Result<_, _>>()?
    } else if setup.synchronous || setup.runout {
        let mut runs: Vec<(&'static str, Box<dyn amb_core::traits::Control>)> =
            vec![("centralised", build(cfg, Architecture::Centralised)?)];
        for (name, sync) in &harmonic {
            runs.push((name, Box::new(spec.synchronous(sync)?)));
        }
        runs
    } else {
        Architecture::ALL
            .iter()
            .map(|&a| Ok((a.name(), build(cfg, a)?)))
            .collect::<Result<_, RigError>>()?
    };
    for (arch, mut controller) in runs_of {
        let label = format!("{name}/{arch}");
        let result = if setup.flexible {
            crate::rotor::run::run_rotor_on(
                &label,
                controller.as_mut(),
                amb_plants::flexible::FlexibleRotorAmb::new(
                    spec.flexible_plant(setup.plant.clone()),
                )?,
                cfg.controller.ts,
                duration,
                lift,
                cfg.rotor.speed_measurement,
            )?
        } else {
            crate::rotor::run::run_rotor_named(
                &label,
                controller.as_mut(),
                setup.plant.clone(),
                cfg.controller.ts,
                duration,
                lift,
                cfg.rotor.speed_measurement,
            )?
        };
        let mut windows = vec![window(
            &result.samples,
            "levitated, before the load",
            SETTLED - 0.1,
            SETTLED,
            gravity,
        )];
        if let Some(label) = &setup.load_window {
            windows.push(window(
                &result.samples,
                label,
                SETTLED + 0.3,
                duration,
                gravity,
            ));
        }
        reports.push(evaluate(
            arch,
            &result,
            duration,
            windows,
            setup.runup,
            setup.synchronous,
            setup.runout,
        ));
        runs.push(FinishedRotorRun {
            architecture: arch,
            result,
        });
    }
    let stability = match setup.runup {
        Some(_) if setup.flexible => Vec::new(),
        Some((_, top)) => {
            let n = (top / 500.0).ceil().max(0.0) as usize;
            sweep(
                &spec,
                &(0..=n).map(|k| 500.0 * k as f64).collect::<Vec<_>>(),
            )?
        }
        None => Vec::new(),
    };
    let mut report = RotorReport {
        scenario: entry.name,
        description: entry.description,
        backup_clearance_m: c,
        runs: reports,
        decentralised_unstable_from_rpm: first_unstable(&stability, Architecture::Decentralised),
        centralised_unstable_from_rpm: first_unstable(&stability, Architecture::Centralised),
        stability_worst: worst(&stability),
        stability,
        flexible_stability: match setup.runup {
            Some((_, top)) if setup.flexible && !setup.synchronous => {
                let n = (top / 1000.0).ceil().max(0.0) as usize;
                flexible::analysis(
                    &spec,
                    &(0..=n).map(|k| 1000.0 * k as f64).collect::<Vec<_>>(),
                )?
            }
            _ => Vec::new(),
        },
        modes: Vec::new(),
        mode_margins: match setup.runup {
            Some((_, top)) => mode_margins(&spec, &harmonic, top)?,
            None => Vec::new(),
        },
        runout: Vec::new(),
        mode_stability: match setup.runup {
            Some((_, top)) if setup.synchronous || setup.runout => {
                let n = (top / 1000.0).ceil().max(0.0) as usize;
                let rpms: Vec<f64> = (0..=n).map(|k| 1000.0 * k as f64).collect();
                if setup.flexible {
                    flexible::synchronous_sweep(
                        &spec,
                        FlexDesign::FlexibleModel,
                        &flex_sync,
                        &rpms,
                    )?
                } else {
                    let sync = if setup.runout {
                        super::runout::reject_spec(cfg)
                    } else {
                        SynchronousSpec {
                            mode: SynchronousMode::CurrentFree,
                            ..cfg.rotor.synchronous.clone()
                        }
                    };
                    synchronous_sweep(&spec, &sync, &rpms)?
                }
            }
            _ => Vec::new(),
        },
    };
    let bypass = if setup.flexible {
        flex_sync.bypass_rpm.clone()
    } else {
        Vec::new()
    };
    report.modes = mode_figures(&report, &bypass);
    report.runout = match (arch_run(&report, "centralised"), arch_run(&report, REJECT)) {
        (Some(base), Some(rej)) => runout_figures(&base, &rej),
        _ => Vec::new(),
    };
    Ok((report, runs))
}

/// The runout figures' view of the run named `name`, if the report has it.
fn arch_run(r: &RotorReport, name: &str) -> Option<RunStretches> {
    let run = r.runs.iter().find(|x| x.architecture == name)?;
    Some(RunStretches {
        window: run.window_orders,
        bins: run.speed_bins.iter().map(|b| (b.rpm, b.orders)).collect(),
    })
}

/// Index of an architecture's name in [`Architecture::ALL`] (`None` for a
/// run of another controller, e.g. an unbalance-compensation mode).
fn arch_index(name: &str) -> Option<usize> {
    Architecture::ALL.iter().position(|a| a.name() == name)
}

/// One unbalance-compensation mode against the centralised design, over
/// the speed bins from `from_rpm` up: the largest ratio of the 1x of the
/// mode's own signal to the centralised run's in the same bin.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeFigure {
    /// The mode's name.
    pub mode: &'static str,
    /// Which 1x it removes: `control current`, `bearing force` or
    /// `orbit at the sensors`.
    pub signal: &'static str,
    /// The bins compared start here \[rpm\] (below: the fade-in band).
    pub from_rpm: f64,
    /// Largest ratio over those bins (mean of bearings A and B).
    pub worst_ratio: f64,
    /// Centre of that bin \[rpm\].
    pub worst_rpm: f64,
    /// Largest ratio of the true 1x orbit at the bearings over the same bins.
    pub orbit_ratio: f64,
}

/// One 1x signal of a speed bin.
type BinSignal = fn(&SpeedBin) -> Option<[f64; 2]>;

/// The figures of each mode of an unbalance-compensation report
/// (`rotor-unbalance`, `rotor-flex-unbalance`) against its baseline (the
/// centralised design, or the flexible-model one); empty for other
/// reports. The bins compared start at 5000 rpm for current-free and
/// force-free, 3000 rpm for centring (issue 29's acceptance), and leave
/// out every bin that reaches into a `bypass` band \[rpm\], where the
/// compensation is off by design.
pub fn mode_figures(r: &RotorReport, bypass: &[[f64; 2]]) -> Vec<ModeFigure> {
    let Some(base) = r
        .runs
        .iter()
        .find(|x| x.architecture == "centralised" || x.architecture == "flexible-model")
    else {
        return Vec::new();
    };
    let mean = |v: [f64; 2]| 0.5 * (v[0] + v[1]);
    let mut out = Vec::new();
    for run in &r.runs {
        let (signal, from_rpm, pick): (&'static str, f64, BinSignal) = match run.architecture {
            "current-free" => ("control current", 5000.0, |b| b.synchronous_current_a),
            "force-free" => ("bearing force", 5000.0, |b| b.synchronous_force_n),
            "centring" => ("orbit at the sensors", 3000.0, |b| b.synchronous_measured_m),
            _ => continue,
        };
        let mut fig = ModeFigure {
            mode: run.architecture,
            signal,
            from_rpm,
            worst_ratio: 0.0,
            worst_rpm: f64::NAN,
            orbit_ratio: 0.0,
        };
        for (b, b0) in run.speed_bins.iter().zip(&base.speed_bins) {
            let bypassed = bypass.iter().any(|&[low, high]| {
                b.rpm + 0.5 * SPEED_BIN_RPM > low && b.rpm - 0.5 * SPEED_BIN_RPM < high
            });
            if b.rpm < from_rpm || bypassed {
                continue;
            }
            // a bin the run never reached (a trip) counts as a failure
            let ratio = match (pick(b), pick(b0)) {
                (Some(v), Some(v0)) => mean(v) / mean(v0),
                _ => f64::INFINITY,
            };
            // NaN (0 / 0) counts as the worst too
            if ratio.is_nan() || ratio > fig.worst_ratio {
                (fig.worst_ratio, fig.worst_rpm) = (ratio, b.rpm);
            }
            if let (Some(o), Some(o0)) = (b.synchronous_m, b0.synchronous_m) {
                fig.orbit_ratio = fig.orbit_ratio.max(mean(o) / mean(o0));
            }
        }
        out.push(fig);
    }
    out
}

/// A plain-text summary of a rotor report.
pub fn summary(r: &RotorReport) -> String {
    let um = |v: f64| format!("{:.2}", v * 1e6);
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |t| format!("{t:.4}"));
    let mut out = format!("{}: {}\n", r.scenario, r.description);
    if let (Some(first), Some(last)) = (r.stability.first(), r.stability.last()) {
        let radius = |f: fn(&StabilityPoint) -> f64| r.stability.iter().map(f).fold(0.0, f64::max);
        let from = |v: Option<f64>| {
            v.map_or("stable throughout".to_string(), |x| {
                format!("unstable from {x:.0} rpm")
            })
        };
        out.push_str(&format!(
            "  linear closed loop {:.0}-{:.0} rpm: decentralised {} (max spectral radius {:.5}), centralised {} (max {:.5})\n",
            first.rpm,
            last.rpm,
            from(r.decentralised_unstable_from_rpm),
            radius(|p| p.decentralised.spectral_radius),
            from(r.centralised_unstable_from_rpm),
            radius(|p| p.centralised.spectral_radius),
        ));
        if let Some(w) = &r.stability_worst {
            out.push_str(&format!(
                "  centralised: worst closed-loop damping ratio {:.3} ({:.0} Hz at {:.0} rpm); speed-error margin {}\n",
                w.damping,
                w.damping_at.1,
                w.damping_at.0,
                match (w.margin_ratio, w.margin_ratio_rpm) {
                    (Some(m), Some(at)) => format!(
                        "{m:.2} x the required max(5 %, 1000 rpm) at worst ({at:.0} rpm)"
                    ),
                    _ => "unbounded (every grid design stable at every speed)".into(),
                }
            ));
        }
    }
    for (name, pick) in flexible::CONTROLLERS {
        let Some(w) = flexible::worst(&r.flexible_stability, pick) else {
            break;
        };
        out.push_str(&format!(
            "  linear loop with the FE rotor, {name}: max spectral radius {:.5}; worst in-band damping {:.3} ({:.0} Hz at {:.0} rpm), bending modes {:.3} (at {:.0} rpm); peak sensitivity {}\n",
            w.spectral_radius,
            w.in_band_damping.0,
            w.in_band_damping.2,
            w.in_band_damping.1,
            w.bending_damping.0,
            w.bending_damping.1,
            w.peak_sensitivity_db
                .map_or("- (unstable)".to_string(), |s| format!("{s:.1} dB")),
        ));
    }
    for run in &r.runs {
        out.push_str(&format!(
            "  {}: lift-off {} s, centred (5 um) {} s, touchdown after lift-off {} s{}, peak after 0.4 s A {} um / B {} um, {:.1}x real time, controller period median {:.0} ns\n",
            run.architecture,
            opt(run.liftoff_s),
            opt(run.centred_s),
            opt(run.touchdown_s),
            match (run.touchdown_rpm, run.diverged_s) {
                (_, Some(t)) => format!(", DIVERGED at {t:.4} s (the plant state became non-finite; run ended)"),
                (Some(r), None) => format!(" at {r:.0} rpm (run ended)"),
                (None, None) => String::new(),
            },
            um(run.peak_after_settling_m[0]),
            um(run.peak_after_settling_m[1]),
            run.real_time_factor,
            run.controller_period_median_ns,
        ));
        for w in &run.windows {
            out.push_str(&format!(
                "    {} [{:.2}-{:.2} s]: offset [xA xB yA yB] = [{} {} {} {}] um; d_hat = [{:.3} {:.3} {:.3} {:.3}] N vs applied [{:.3} {:.3} {:.3} {:.3}] N\n",
                w.label,
                w.start_s,
                w.end_s,
                um(w.mean_offset_m[0]),
                um(w.mean_offset_m[1]),
                um(w.mean_offset_m[2]),
                um(w.mean_offset_m[3]),
                w.d_hat_mean_n[0],
                w.d_hat_mean_n[1],
                w.d_hat_mean_n[2],
                w.d_hat_mean_n[3],
                w.d_applied_n[0],
                w.d_applied_n[1],
                w.d_applied_n[2],
                w.d_applied_n[3],
            ));
        }
        if let Some(worst) = run.speed_bins.iter().max_by(|a, b| {
            a.peak_a_m
                .max(a.peak_b_m)
                .total_cmp(&b.peak_a_m.max(b.peak_b_m))
        }) {
            out.push_str(&format!(
                "    run-up: largest peak {} um (A) / {} um (B) in the {:.0} rpm bin\n",
                um(worst.peak_a_m),
                um(worst.peak_b_m),
                worst.rpm
            ));
        }
        let top = run
            .speed_bins
            .iter()
            .rev()
            .find_map(|b| Some((b.rpm, b.synchronous_m?)));
        if let Some((rpm, sync)) = top {
            let linear = r
                .stability
                .iter()
                .find(|p| p.rpm == rpm)
                .zip(arch_index(run.architecture))
                .and_then(|(p, k)| p.unbalance_response_m[k]);
            out.push_str(&format!(
                "    run-up: 1x (unbalance) amplitude in the {rpm:.0} rpm bin {} um (A) / {} um (B){}\n",
                um(sync[0]),
                um(sync[1]),
                linear.map_or(String::new(), |l| format!(
                    "; linear model {} / {} um",
                    um(l[0]),
                    um(l[1])
                ))
            ));
        }
    }
    if let Some(w) = r
        .mode_stability
        .iter()
        .min_by(|a, b| a.figures.worst_damping.total_cmp(&b.figures.worst_damping))
    {
        let radius = r
            .mode_stability
            .iter()
            .map(|p| p.figures.spectral_radius)
            .fold(0.0, f64::max);
        out.push_str(&format!(
            "  unbalance compensation at matched speed 0-{:.0} rpm: worst closed-loop damping {:.3} ({:.0} Hz at {:.0} rpm), max spectral radius {:.5}\n",
            r.mode_stability.last().map_or(0.0, |p| p.rpm),
            w.figures.worst_damping,
            w.figures.worst_damping_hz,
            w.rpm,
            radius
        ));
    }
    for m in &r.mode_margins {
        out.push_str(&format!(
            "  {}: speed-error margin at least {:.2} x the required max(5 %, 1000 rpm) from 0 rpm (worst at {:.0} rpm; the search ends at 2)\n",
            m.mode, m.worst_ratio, m.worst_rpm
        ));
    }
    out.push_str(&super::runout::summary(&r.runout));
    // the baseline runs first: the centralised design or the flexible-model one
    let baseline = r.runs.first().map_or("baseline", |x| x.architecture);
    for f in &r.modes {
        out.push_str(&format!(
            "  {}: 1x {} at most {:.1} % of the {baseline} design's (worst bin {:.0} rpm, from {:.0} rpm, bins in a bypass band left out); true 1x orbit at most {:.2} x\n",
            f.mode,
            f.signal,
            100.0 * f.worst_ratio,
            f.worst_rpm,
            f.from_rpm,
            f.orbit_ratio
        ));
    }
    out
}
