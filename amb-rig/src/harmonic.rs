//! The 1-DOF rig under a rotating-type load: a sinusoidal force at a fixed
//! frequency (a 2 N, 120 Hz load on the paper's rig), the constant-only
//! OF-MPC of the paper against the same design with a harmonic disturbance
//! state at that frequency (centring: the displacement's 120 Hz part goes
//! to zero by the internal-model principle).

use std::fmt::Write;

use amb_core::harmonic::HarmonicSide;
use amb_mpc::{HarmonicSpec, OfMpcSpec};
use amb_plants::{Schedule, Tone};

use crate::config::RigConfig;
use crate::controller::ControllerKind;
use crate::entry::{Entry, Kind, PaperEntry};
use crate::error::RigError;
use crate::metrics::{LevelSpec, ToneSpec};
use crate::scenario::{Overlay, PlotLayout, RunSpec, Scenario};
use crate::simulate::ScenarioReport;

/// Frequency of the load \[Hz\].
pub const LOAD_HZ: f64 = 120.0;
/// Amplitude of the load \[N\].
pub const LOAD_N: f64 = 2.0;
/// The load starts here \[s\].
const START: f64 = 0.1;
/// Length of each run \[s\].
const DURATION: f64 = 2.1;
/// The fit of the 120 Hz amplitude starts here \[s\] (0.5 s after the
/// load: 1.5 s of 180 periods, where the sensor noise at 120 Hz is about
/// 0.02 um).
const FIT_FROM: f64 = 0.6;
/// Process noise of the oscillator states \[N^2\] (the constant state's of
/// Table 2).
const W_HARMONIC: f64 = 1.0;

fn run(label: &str, design: OfMpcSpec) -> Result<RunSpec, RigError> {
    Ok(RunSpec {
        label: label.into(),
        // the comparison is of the OF-MPC's disturbance models: both runs
        // are the linear OF-MPC, whatever `[controller] kind` says
        controller: Some(ControllerKind::OfMpc),
        duration: DURATION,
        reference: Schedule::constant(0.0),
        starts_landed: false,
        disturbance_current: Schedule::default(),
        external_force: Schedule::constant(0.0).with_tones(vec![Tone {
            start: START,
            end: DURATION + 1.0,
            f_hz: LOAD_HZ,
            amplitude: LOAD_N,
        }])?,
        bias: None,
        noise: true,
        levels: vec![LevelSpec {
            label: format!("{label}: {LOAD_N} N at {LOAD_HZ} Hz"),
            start: START,
            end: DURATION,
            d_applied: None,
            rms_window: None,
            tone: Some(ToneSpec {
                f_hz: LOAD_HZ,
                window: (FIT_FROM, DURATION),
            }),
            step: None,
        }],
        bias_scheduled: false,
        design: Some(design),
        params: None,
    })
}

fn scenario(cfg: &RigConfig) -> Result<Scenario, RigError> {
    let constant = OfMpcSpec {
        harmonic: None,
        ..cfg.controller.clone()
    };
    let harmonic = OfMpcSpec {
        harmonic: Some(HarmonicSpec::single(
            LOAD_HZ,
            1,
            HarmonicSide::Input,
            W_HARMONIC,
        )),
        ..cfg.controller.clone()
    };
    Ok(Scenario {
        name: "harmonic",
        description: ENTRIES[0].description,
        runs: vec![run("constant", constant)?, run("harmonic", harmonic)?],
        plot: PlotLayout::Disturbance,
        overlay: Some(Overlay::PeriodicLoad),
    })
}

/// The 120 Hz displacement amplitude \[m\] of run `run` over the steady window.
pub fn tone_amplitude(r: &ScenarioReport, run: &str) -> Option<f64> {
    r.levels
        .iter()
        .find(|l| l.label.starts_with(&format!("{run}:")))
        .and_then(|l| l.tone_displacement_m)
}

fn claims(_cfg: &RigConfig, r: &ScenarioReport) -> String {
    let (c, h) = (tone_amplitude(r, "constant"), tone_amplitude(r, "harmonic"));
    let mut s = String::new();
    if let (Some(c), Some(h)) = (c, h) {
        let _ = writeln!(
            s,
            "| harmonic: {LOAD_HZ} Hz displacement, harmonic model / constant-only OF-MPC | at most 5 % (not in the paper) | {:.3} / {:.3} um ({:.1} %) |",
            h * 1e6,
            c * 1e6,
            100.0 * h / c
        );
    }
    s
}

/// The rotating-disturbance scenarios of the 1-DOF rig.
pub const ENTRIES: [Entry; 1] = [Entry {
    name: "harmonic",
    description: "A 2 N, 120 Hz load on the paper's rig: the constant-only OF-MPC against a harmonic disturbance state at 120 Hz",
    kind: Kind::Paper(PaperEntry {
        build: scenario,
        claims,
        notes: None,
    }),
}];
