//! `large-stroke`: reference steps far beyond the linearisation, run by
//! the paper's OF-MPC and by the nonlinear OF-MPC side by side (issue 30):
//! +-150 um and +-250 um steps (a quarter and half of the 0.5 mm backup
//! clearance), a landing from the centre to 50 um above the backup
//! bearing and a lift-off from resting on it to the centre, both along a
//! reference ramp at [`LANDING_SPEED`] as a bearing's landing sequence
//! runs them. Each move is a level with its overshoot and its settling
//! into 2 % of the move.

use std::fmt::Write;

use amb_plants::Schedule;

use crate::config::RigConfig;
use crate::controller::ControllerKind;
use crate::entry::{Entry, Kind, PaperEntry};
use crate::error::RigError;
use crate::metrics::{LevelMetrics, LevelSpec, ReferenceStep};
use crate::nonlinear::RUNS;
use crate::paper::base;
use crate::scenario::{PlotLayout, RunSpec, Scenario};
use crate::simulate::ScenarioReport;

/// The reference of the step sequence \[m\]: from 0, to each in turn.
pub const STEPS_M: [f64; 8] = [150e-6, 0.0, -150e-6, 0.0, 250e-6, 0.0, -250e-6, 0.0];
/// When the first step comes \[s\].
pub const FIRST_STEP_S: f64 = 0.05;
/// How long each step is held (its level) \[s\].
pub const HOLD_S: f64 = 0.3;
/// The landing ends this far above the backup bearing \[m\] (a tenth of
/// the clearance where that is less).
pub const LANDING_MARGIN_M: f64 = 50e-6;
/// The speed of the landing and lift-off ramps \[m/s\].
pub const LANDING_SPEED: f64 = 5e-3;
/// How long the landing and lift-off hold their end point \[s\].
pub const LANDED_HOLD_S: f64 = 0.3;
/// The bound on the overshoot of the 250 um steps \[-\].
pub const MAX_OVERSHOOT: f64 = 0.10;

/// The three runs of each controller, by suffix.
pub const PARTS: [&str; 3] = ["steps", "landing", "lift-off"];

/// The label of `controller`'s run `part`.
pub fn label(controller: &str, part: &str) -> String {
    format!("{controller} {part}")
}

fn step_level(run: &str, start: f64, end: f64, from: f64, to: f64) -> LevelSpec {
    LevelSpec {
        label: format!("{run}: {:+.0} -> {:+.0} um", from * 1e6, to * 1e6),
        start,
        end,
        d_applied: None,
        rms_window: None,
        tone: None,
        step: Some(ReferenceStep { from, to }),
    }
}

fn steps_run(name: &str, kind: ControllerKind) -> Result<RunSpec, RigError> {
    let label = label(name, PARTS[0]);
    let times = (0..STEPS_M.len()).map(|k| FIRST_STEP_S + HOLD_S * k as f64);
    let mut run = base(&label, FIRST_STEP_S + HOLD_S * STEPS_M.len() as f64);
    run.controller = Some(kind);
    run.reference = Schedule::steps(0.0, times.clone().zip(STEPS_M).collect())?;
    let mut from = 0.0;
    for (t, to) in times.zip(STEPS_M) {
        run.levels.push(step_level(&label, t, t + HOLD_S, from, to));
        from = to;
    }
    Ok(run)
}

/// The reference from `from` to `to` \[m\] at [`LANDING_SPEED`] from
/// `start` \[s\], one step a controller period `ts` \[s\], and when it
/// arrives \[s\].
fn ramp(from: f64, to: f64, start: f64, ts: f64) -> Result<(Schedule, f64), RigError> {
    let duration = (to - from).abs() / LANDING_SPEED;
    let n = (duration / ts).ceil().max(1.0) as usize;
    let steps = (1..=n)
        .map(|k| {
            (
                start + k as f64 * ts,
                from + (to - from) * k as f64 / n as f64,
            )
        })
        .collect();
    Ok((Schedule::steps(from, steps)?, start + n as f64 * ts))
}

fn landing_run(cfg: &RigConfig, name: &str, kind: ControllerKind) -> Result<RunSpec, RigError> {
    let label = label(name, PARTS[1]);
    let c = cfg.plant.clearance;
    let to = -(c - LANDING_MARGIN_M.min(0.1 * c));
    let (reference, arrives) = ramp(0.0, to, FIRST_STEP_S, cfg.controller.ts)?;
    let end = arrives + LANDED_HOLD_S;
    let mut run = base(&label, end);
    run.controller = Some(kind);
    run.reference = reference;
    run.levels
        .push(step_level(&label, FIRST_STEP_S, end, 0.0, to));
    Ok(run)
}

fn lift_off_run(cfg: &RigConfig, name: &str, kind: ControllerKind) -> Result<RunSpec, RigError> {
    let label = label(name, PARTS[2]);
    let from = -cfg.plant.clearance;
    let (reference, arrives) = ramp(from, 0.0, 0.0, cfg.controller.ts)?;
    let end = arrives + LANDED_HOLD_S;
    let mut run = base(&label, end);
    run.controller = Some(kind);
    run.starts_landed = true;
    run.reference = reference;
    run.levels.push(step_level(&label, 0.0, end, from, 0.0));
    Ok(run)
}

fn large_stroke(cfg: &RigConfig) -> Result<Scenario, RigError> {
    let mut runs = Vec::new();
    for &(name, kind) in &RUNS {
        runs.push(steps_run(name, kind)?);
        runs.push(landing_run(cfg, name, kind)?);
        runs.push(lift_off_run(cfg, name, kind)?);
    }
    Ok(Scenario {
        name: "large-stroke",
        description: ENTRIES[0].description,
        runs,
        plot: PlotLayout::Disturbance,
        overlay: None,
    })
}

/// The step levels of run `run` of a `large-stroke` report, in order.
pub fn step_levels<'a>(r: &'a ScenarioReport, run: &str) -> Vec<&'a LevelMetrics> {
    let prefix = format!("{run}:");
    r.levels
        .iter()
        .filter(|l| l.label.starts_with(&prefix))
        .collect()
}

fn claims(_cfg: &RigConfig, r: &ScenarioReport) -> String {
    let ms = |v: Option<f64>| v.map_or("not settled".into(), |v| format!("{:.1} ms", v * 1e3));
    let pct = |v: Option<f64>| v.map_or("-".into(), |v| format!("{:.1} %", 100.0 * v));
    let touchdown = |run: &str| {
        r.touchdowns
            .iter()
            .find(|t| t.0 == run)
            .map_or("none".to_string(), |t| format!("at {:.3} s", t.1))
    };
    let mut s = String::new();
    for part in PARTS {
        let (lin, nl) = (label(RUNS[0].0, part), label(RUNS[1].0, part));
        for (a, b) in step_levels(r, &nl).iter().zip(step_levels(r, &lin)) {
            let step = a.label.split_once(": ").map_or("", |x| x.1);
            let _ = writeln!(
                s,
                "| large-stroke: {part} {step}: 2 % settling, overshoot; nonlinear / linear OF-MPC | overshoot <= 10 % (issue 30; not in the paper) | {}, {} / {}, {} |",
                ms(a.step_settling_time_s.flatten()),
                pct(a.overshoot),
                ms(b.step_settling_time_s.flatten()),
                pct(b.overshoot)
            );
        }
        let _ = writeln!(
            s,
            "| large-stroke: {part}: touchdown, nonlinear / linear OF-MPC | none | {} / {} |",
            touchdown(&nl),
            touchdown(&lin)
        );
    }
    s
}

/// The large-stroke scenario of the nonlinear controller.
pub const ENTRIES: [Entry; 1] = [Entry {
    name: "large-stroke",
    description: "Reference steps of +-150 and +-250 um, a landing to 50 um above the backup bearing and a lift-off from it (5 mm/s ramps), run by the paper's OF-MPC and by the nonlinear OF-MPC: 2 % settling, overshoot, touchdowns",
    kind: Kind::Paper(PaperEntry {
        build: large_stroke,
        claims,
        notes: None,
    }),
}];
