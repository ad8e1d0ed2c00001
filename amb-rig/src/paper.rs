//! The paper's experiments as simulation scenarios (Figs 3, 4, 5, 7): what
//! each runs, how its plots are laid out, and what the report compares with
//! the paper. Their registry entries ([`ENTRIES`]) are part of the one
//! scenario registry ([`crate::registry`]); adding a 1-DOF scenario is one
//! spec function and one entry in this file.

use std::fmt::Write;

use amb_plants::Schedule;

use crate::config::RigConfig;
use crate::controller::ControllerKind;
use crate::entry::{Entry, Kind, PaperEntry};
use crate::error::RigError;
use crate::metrics::{LevelMetrics, LevelSpec};
use crate::scenario::{Overlay, PlotLayout, RunSpec, Scenario};
use crate::simulate::ScenarioReport;

/// A run of `duration` \[s\] with the reference at 0, no schedules, the sensor
/// noise on and no levels.
pub(crate) fn base(label: &str, duration: f64) -> RunSpec {
    RunSpec {
        label: label.into(),
        controller: None,
        duration,
        reference: Schedule::constant(0.0),
        starts_landed: false,
        disturbance_current: Schedule::default(),
        external_force: Schedule::default(),
        bias: None,
        noise: true,
        levels: Vec::new(),
        bias_scheduled: false,
        design: None,
        params: None,
    }
}

/// Fig 3's run: a disturbance-current step of `i_d` \[A\] at 0.1 s, levels
/// before and after (labelled with `label`).
pub(crate) fn disturbance_current_run(
    label: &str,
    cfg: &RigConfig,
    i_d: f64,
    duration: f64,
    noise: bool,
) -> Result<RunSpec, RigError> {
    let k_i = cfg.plant.params.force_current_factor;
    let mut run = base(label, duration);
    run.noise = noise;
    run.disturbance_current = Schedule::step_at(0.1, 0.0, i_d)?;
    run.levels = vec![
        LevelSpec {
            label: "before the step".into(),
            start: 0.0,
            end: 0.1,
            d_applied: None,
            rms_window: None,
            tone: None,
            step: None,
        },
        LevelSpec {
            label: format!("i_d = {i_d} A ({label})"),
            start: 0.1,
            end: duration,
            // the nominal force k_i i_d (Fig. 3a, dotted)
            d_applied: Some(k_i * i_d),
            rms_window: (noise && duration >= 1.6).then_some((0.6, 1.6)),
            tone: None,
            step: None,
        },
    ];
    Ok(run)
}

/// Builds the paper scenario `name` for `cfg`.
pub fn build(name: &str, cfg: &RigConfig) -> Result<Scenario, RigError> {
    match ENTRIES.iter().find(|e| e.name == name) {
        Some(Entry {
            kind: Kind::Paper(p),
            ..
        }) => (p.build)(cfg),
        _ => Err(RigError::Unsupported(format!(
            "'{name}' is not a paper scenario (known: {})",
            ENTRIES.map(|e| e.name).join(", ")
        ))),
    }
}

fn scenario(
    name: &'static str,
    runs: Vec<RunSpec>,
    plot: PlotLayout,
) -> Result<Scenario, RigError> {
    let description = ENTRIES
        .iter()
        .find(|e| e.name == name)
        .map_or("", |e| e.description);
    Ok(Scenario {
        name,
        description,
        runs,
        plot,
        overlay: None,
    })
}

fn fig3(cfg: &RigConfig) -> Result<Scenario, RigError> {
    scenario(
        "fig3",
        vec![
            disturbance_current_run("noise-free", cfg, 0.25, 0.6, false)?,
            disturbance_current_run("noisy", cfg, 0.25, 1.6, true)?,
        ],
        PlotLayout::Disturbance,
    )
}

fn fig4(cfg: &RigConfig) -> Result<Scenario, RigError> {
    let runs = [0.3, 0.35, 0.4]
        .iter()
        .map(|&i| disturbance_current_run(&format!("{i} A"), cfg, i, 0.6, true))
        .collect::<Result<_, _>>()?;
    let mut sc = scenario("fig4", runs, PlotLayout::Disturbance)?;
    sc.overlay = Some(Overlay::Runs);
    Ok(sc)
}

/// The bias staircase of Fig. 5: 0.3 to 0.7 A in steps of 0.1 A every
/// 0.5 s, the constant `scenarios.fig5_external_force`, one level per bias.
pub(crate) fn bias_staircase_run(
    cfg: &RigConfig,
    label: &str,
    kind: ControllerKind,
    bias_scheduled: bool,
) -> Result<RunSpec, RigError> {
    let biases = crate::controller::BIAS_GRID;
    let steps: Vec<(f64, f64)> = biases
        .iter()
        .enumerate()
        .skip(1)
        .map(|(k, &b)| (0.5 * k as f64, b))
        .collect();
    let mut run = base(label, 2.5);
    run.controller = Some(kind);
    run.bias = Some(Schedule::steps(biases[0], steps)?);
    run.external_force = Schedule::constant(cfg.scenarios.fig5_external_force);
    run.bias_scheduled = bias_scheduled;
    run.levels = biases
        .iter()
        .enumerate()
        .map(|(k, &b)| LevelSpec {
            label: format!("{label}: i0 = {b} A"),
            start: 0.5 * k as f64,
            end: 0.5 * (k + 1) as f64,
            d_applied: None,
            rms_window: None,
            tone: None,
            step: None,
        })
        .collect();
    Ok(run)
}

fn fig5(cfg: &RigConfig) -> Result<Scenario, RigError> {
    let mut sc = scenario(
        "fig5",
        vec![
            bias_staircase_run(cfg, "of-mpc", ControllerKind::OfMpc, false)?,
            bias_staircase_run(cfg, "mpc", ControllerKind::Mpc, false)?,
        ],
        PlotLayout::BiasSweep,
    )?;
    sc.overlay = Some(Overlay::Controllers);
    Ok(sc)
}

/// Fig. 5's staircase with a third run: the plain MPC scheduled on the bias
/// (designs at 0.3-0.7 A, [`crate::controller::bias_scheduled`]).
fn bias_schedule(cfg: &RigConfig) -> Result<Scenario, RigError> {
    scenario(
        "bias-schedule",
        vec![
            bias_staircase_run(cfg, "of-mpc", ControllerKind::OfMpc, false)?,
            bias_staircase_run(cfg, "mpc", ControllerKind::Mpc, false)?,
            bias_staircase_run(cfg, "scheduled mpc", ControllerKind::Mpc, true)?,
        ],
        PlotLayout::BiasSweep,
    )
}

/// The offset of each run at each bias: scheduling the plain MPC on the
/// bias does not remove its offset, which the unmodelled load causes; only
/// the disturbance model (OF-MPC) does.
fn bias_schedule_claims(_cfg: &RigConfig, r: &ScenarioReport) -> String {
    let offset = |run: &str, b: f64| {
        r.levels
            .iter()
            .find(|l| l.label == format!("{run}: i0 = {b} A"))
            .and_then(|l| l.steady_offset_m)
            .unwrap_or(f64::NAN)
    };
    let mut s = String::new();
    for b in crate::controller::BIAS_GRID {
        let (of, plain, sched) = (
            offset("of-mpc", b),
            offset("mpc", b),
            offset("scheduled mpc", b),
        );
        let _ = writeln!(
            s,
            "| bias-schedule, i0 = {b} A: offset of the plain / bias-scheduled plain MPC / OF-MPC | (not in the paper) | {:.1} / {:.1} / {:.3} um |",
            plain * 1e6,
            sched * 1e6,
            of * 1e6,
        );
    }
    s
}

/// Fig 7's load staircase: 2 N steps to 20 N, 0.5 s a level after 0.25 s
/// at 0 N; each level's label is `F = f N`, after `prefix: ` when given.
pub(crate) fn load_staircase(label: &str, prefix: Option<&str>) -> Result<RunSpec, RigError> {
    let loads: Vec<f64> = (1..=10).map(|k| 2.0 * k as f64).collect();
    let steps: Vec<(f64, f64)> = loads
        .iter()
        .enumerate()
        .map(|(k, &f)| (0.25 + 0.5 * k as f64, f))
        .collect();
    let name = |f: f64| match prefix {
        Some(p) => format!("{p}: F = {f} N"),
        None => format!("F = {f} N"),
    };
    let mut run = base(label, 0.25 + 0.5 * loads.len() as f64);
    run.external_force = Schedule::steps(0.0, steps)?;
    run.levels.push(LevelSpec {
        label: name(0.0),
        start: 0.0,
        end: 0.25,
        d_applied: None,
        rms_window: None,
        tone: None,
        step: None,
    });
    for (k, &f) in loads.iter().enumerate() {
        run.levels.push(LevelSpec {
            label: name(f),
            start: 0.25 + 0.5 * k as f64,
            end: 0.75 + 0.5 * k as f64,
            d_applied: Some(f),
            rms_window: None,
            tone: None,
            step: None,
        });
    }
    Ok(run)
}

fn fig7(_cfg: &RigConfig) -> Result<Scenario, RigError> {
    let run = load_staircase("load staircase", None)?;
    scenario("fig7", vec![run], PlotLayout::LoadStaircase)
}

fn level<'a>(r: &'a ScenarioReport, label: &str) -> Option<&'a LevelMetrics> {
    r.levels.iter().find(|l| l.label == label)
}

fn um(v: Option<f64>) -> String {
    v.map_or("-".into(), |x| format!("{:.2} um", x * 1e6))
}

fn fig3_claims(_cfg: &RigConfig, r: &ScenarioReport) -> String {
    let mut s = String::new();
    let nf = level(r, "i_d = 0.25 A (noise-free)");
    let noisy = level(r, "i_d = 0.25 A (noisy)");
    let _ = writeln!(
        s,
        "| fig3: null offset after a 0.25 A disturbance-current step | about 0.06 s | {} s (within 5 um) |",
        nf.and_then(|l| l.settling_time_s).map_or("-".into(), |v| format!("{v:.3}"))
    );
    let _ = writeln!(
        s,
        "| fig3: position RMS, sensor vs Kalman estimate (1 s window) | 1.12 um vs 0.79 um | {} vs {} |",
        um(noisy.and_then(|l| l.rms_measured_m)),
        um(noisy.and_then(|l| l.rms_estimated_m))
    );
    let _ = writeln!(
        s,
        "| fig3: force estimate vs nominal k_i i_d | consistent | ratio {} |",
        nf.and_then(|l| l.estimation_ratio)
            .map_or("-".into(), |v| format!("{v:.4}"))
    );
    s
}

fn fig4_claims(_cfg: &RigConfig, r: &ScenarioReport) -> String {
    let ratios: Vec<String> = r
        .levels
        .iter()
        .filter_map(|l| l.estimation_ratio.map(|x| format!("{x:.3}")))
        .collect();
    format!(
        "| fig4: steady force estimate at i_d = 0.3, 0.35, 0.4 A | consistent with the current disturbance | ratios {} |\n",
        ratios.join(", ")
    )
}

/// The largest absolute steady offset \[m\] over the levels of `r` whose
/// label starts with `prefix` (0 if none has one).
pub(crate) fn worst_offset(r: &ScenarioReport, prefix: &str) -> f64 {
    r.levels
        .iter()
        .filter(|l| l.label.starts_with(prefix))
        .filter_map(|l| l.steady_offset_m.map(f64::abs))
        .fold(0.0, f64::max)
}

fn fig5_claims(cfg: &RigConfig, r: &ScenarioReport) -> String {
    let worst = |prefix: &str| worst_offset(r, prefix);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| fig5: OF-MPC offset at bias 0.3-0.7 A (designed at 0.5 A) | compensated | max abs offset {:.3} um |",
        worst("of-mpc") * 1e6
    );
    let _ = writeln!(
        s,
        "| fig5: plain MPC offset | always present, even at 0.5 A | max abs offset {:.1} um (with a {} N force) |",
        worst("mpc") * 1e6,
        cfg.scenarios.fig5_external_force
    );
    s
}

fn fig5_notes(cfg: &RigConfig) -> String {
    format!(
        "A symmetric plant shows no offset without a force, yet the paper's plain MPC has one even at \
         the design bias: this scenario applies a constant external force of {} N \
         (`scenarios.fig5_external_force`) so that the plain MPC's missing disturbance model shows.\n\n",
        cfg.scenarios.fig5_external_force
    )
}

fn fig7_claims(cfg: &RigConfig, r: &ScenarioReport) -> String {
    let i0 = cfg.plant.params.bias_current;
    let ratios = |both_on: bool| -> Vec<f64> {
        r.levels
            .iter()
            .filter(|l| {
                l.steady_control_current_a
                    .is_some_and(|u| (u.abs() < i0) == both_on)
            })
            .filter_map(|l| l.estimation_ratio)
            .collect()
    };
    let range = |v: &[f64]| {
        if v.is_empty() {
            "-".to_string()
        } else {
            format!(
                "{:.1}-{:.1} %",
                100.0 * v.iter().copied().fold(f64::MAX, f64::min),
                100.0 * v.iter().copied().fold(f64::MIN, f64::max)
            )
        }
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| fig7: load estimate while both magnets are on (steady abs i_c < i0) | about 97 % | {} |",
        range(&ratios(true))
    );
    let _ = writeln!(
        s,
        "| fig7: load estimate with one magnet off | down to about 90 % | {} |",
        range(&ratios(false))
    );
    if let Some((run, t)) = r.touchdowns.first() {
        let _ = writeln!(
            s,
            "| fig7: touchdown | none reported | run '{run}' touched down at {t:.3} s |"
        );
    }
    s
}

/// The registry entries of the paper's experiments, in report order.
pub const ENTRIES: [Entry; 5] = [
    Entry {
        name: "fig3",
        description: "Fig. 3: disturbance current i_d = 0.25 A stepped in at 0.1 s",
        kind: Kind::Paper(PaperEntry {
            build: fig3,
            claims: fig3_claims,
            notes: None,
        }),
    },
    Entry {
        name: "fig4",
        description: "Fig. 4: disturbance currents 0.3, 0.35, 0.4 A",
        kind: Kind::Paper(PaperEntry {
            build: fig4,
            claims: fig4_claims,
            notes: None,
        }),
    },
    Entry {
        name: "fig5",
        description:
            "Fig. 5: plant bias 0.3-0.7 A, controller designed at 0.5 A, OF-MPC vs plain MPC",
        kind: Kind::Paper(PaperEntry {
            build: fig5,
            claims: fig5_claims,
            notes: Some(fig5_notes),
        }),
    },
    Entry {
        name: "bias-schedule",
        description: "Fig. 5's bias staircase with a third run: the plain MPC scheduled on the bias (designs at 0.3-0.7 A)",
        kind: Kind::Paper(PaperEntry {
            build: bias_schedule,
            claims: bias_schedule_claims,
            notes: Some(fig5_notes),
        }),
    },
    Entry {
        name: "fig7",
        description: "Fig. 7: external load staircase 0-20 N, load estimation",
        kind: Kind::Paper(PaperEntry {
            build: fig7,
            claims: fig7_claims,
            notes: None,
        }),
    },
];
