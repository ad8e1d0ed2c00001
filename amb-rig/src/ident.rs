//! The `ident` scenario: closed-loop data from the nonlinear plant for
//! `amb-rig identify` ([`amb_ident::identify()`]), which identifies the
//! bearing's force-current factor `k_i` and negative stiffness `k_q` (and
//! the moving mass, where a known force acts).

use amb_plants::schedule::Tone;
use amb_plants::Schedule;

use crate::config::RigConfig;
use crate::entry::{Entry, Kind, PaperEntry};
use crate::error::RigError;
use crate::metrics::LevelSpec;
use crate::scenario::{PlotLayout, RunSpec, Scenario};
use crate::simulate::ScenarioReport;

/// The excitation of the `ident` scenario: tones \[Hz\], one second each.
pub const TONES_HZ: [f64; 7] = [5.0, 8.0, 13.0, 20.0, 32.0, 50.0, 80.0];
/// Amplitude of the tones added to the control current \[A\]: the
/// displacement peaks at about 10 % of the air gap, where eq (2) departs
/// from its linearisation by about 1 % (the bias this leaves in `k_q`;
/// smaller tones widen the confidence intervals instead).
pub const TONE_AMPLITUDE: f64 = 0.06;
/// The known force of the `ident` scenario: +-0.5 N, switched every 0.5 s \[N\].
pub const KNOWN_FORCE: f64 = 0.5;
/// Time before the first tone (lift and settle) \[s\].
const SETTLE: f64 = 0.3;

/// The `ident` scenario: the OF-MPC loop with a stepped sine (7 tones of
/// 30 mA, 5-80 Hz) added to the control current and a known +-0.5 N square
/// wave on the mass, with the paper's sensor noise; its trace is the input
/// of `amb-rig identify`.
pub fn scenario(cfg: &RigConfig) -> Result<Scenario, RigError> {
    let _ = cfg;
    let tones: Vec<Tone> = TONES_HZ
        .iter()
        .enumerate()
        .map(|(k, &f)| Tone {
            start: SETTLE + k as f64,
            end: SETTLE + (k + 1) as f64,
            f_hz: f,
            amplitude: TONE_AMPLITUDE,
        })
        .collect();
    let duration = SETTLE + TONES_HZ.len() as f64;
    let switches: Vec<(f64, f64)> = (0..(2 * TONES_HZ.len()))
        .map(|k| {
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            (SETTLE + 0.5 * k as f64, sign * KNOWN_FORCE)
        })
        .collect();
    let run = RunSpec {
        label: "stepped sine".into(),
        controller: None,
        duration,
        reference: Schedule::constant(0.0),
        starts_landed: false,
        disturbance_current: Schedule::constant(0.0).with_tones(tones)?,
        external_force: Schedule::steps(0.0, switches)?,
        bias: None,
        noise: true,
        levels: TONES_HZ
            .iter()
            .enumerate()
            .map(|(k, f)| LevelSpec {
                label: format!("{f} Hz tone"),
                start: SETTLE + k as f64,
                end: SETTLE + (k + 1) as f64,
                d_applied: None,
                rms_window: None,
                tone: None,
                step: None,
            })
            .collect(),
        bias_scheduled: false,
        design: None,
        params: None,
    };
    Ok(Scenario {
        name: "ident",
        description: ENTRIES[0].description,
        runs: vec![run],
        plot: PlotLayout::Disturbance,
        overlay: None,
    })
}

fn no_claims(_: &RigConfig, _: &ScenarioReport) -> String {
    String::new()
}

/// The commissioning scenarios of the registry.
pub const ENTRIES: [Entry; 1] = [Entry {
    name: "ident",
    description: "Identification data: a 5-80 Hz stepped sine on the control current and a known +-0.5 N force (input of `amb-rig identify`)",
    kind: Kind::Paper(PaperEntry {
        build: scenario,
        claims: no_claims,
        notes: None,
    }),
}];
