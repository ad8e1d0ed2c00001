//! The paper's experiments as simulation scenarios (Figs 3, 4, 5, 7), in
//! one registry shared by the command line, the report and the tests.

use amb_plants::Schedule;

use crate::config::RigConfig;
use crate::controller::ControllerKind;
use crate::error::RigError;
use crate::metrics::LevelSpec;

/// One closed-loop run of a scenario.
#[derive(Debug, Clone)]
pub struct RunSpec {
    /// Label of the run, e.g. `"noise-free"`.
    pub label: String,
    /// Controller of this run (`None`: the one chosen on the command line).
    pub controller: Option<ControllerKind>,
    /// Duration \[s\].
    pub duration: f64,
    /// Reference \[m\].
    pub reference: f64,
    /// Disturbance current schedule \[A\].
    pub disturbance_current: Schedule,
    /// External force schedule \[N\].
    pub external_force: Schedule,
    /// Plant bias schedule \[A\] (`None`: the design bias).
    pub bias: Option<Schedule>,
    /// Sensor noise on.
    pub noise: bool,
    /// Levels to evaluate.
    pub levels: Vec<LevelSpec>,
}

/// A scenario: a name, what it reproduces, and its runs.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Name for `amb-rig run NAME`.
    pub name: &'static str,
    /// What it reproduces.
    pub description: &'static str,
    /// The runs.
    pub runs: Vec<RunSpec>,
}

/// The registry: `(name, description)` of every simulation scenario.
pub const SCENARIOS: [(&str, &str); 4] = [
    (
        "fig3",
        "Fig. 3: disturbance current i_d = 0.25 A stepped in at 0.1 s",
    ),
    ("fig4", "Fig. 4: disturbance currents 0.3, 0.35, 0.4 A"),
    (
        "fig5",
        "Fig. 5: plant bias 0.3-0.7 A, controller designed at 0.5 A, OF-MPC vs plain MPC",
    ),
    (
        "fig7",
        "Fig. 7: external load staircase 0-20 N, load estimation",
    ),
];

/// Names of all scenarios (including `tables`, which is not a simulation).
pub fn names() -> String {
    let mut v: Vec<&str> = SCENARIOS.iter().map(|s| s.0).collect();
    v.push("tables");
    v.push("faults");
    v.extend(crate::rotor::scenario::names());
    v.join(", ")
}

fn base(label: &str, duration: f64) -> RunSpec {
    RunSpec {
        label: label.into(),
        controller: None,
        duration,
        reference: 0.0,
        disturbance_current: Schedule::default(),
        external_force: Schedule::default(),
        bias: None,
        noise: true,
        levels: Vec::new(),
    }
}

fn disturbance_current_run(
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
        },
        LevelSpec {
            label: format!("i_d = {i_d} A ({label})"),
            start: 0.1,
            end: duration,
            // the nominal force k_i i_d (Fig. 3a, dotted)
            d_applied: Some(k_i * i_d),
            rms_window: (noise && duration >= 1.6).then_some((0.6, 1.6)),
        },
    ];
    Ok(run)
}

/// Builds scenario `name` for `cfg`.
pub fn build(name: &str, cfg: &RigConfig) -> Result<Scenario, RigError> {
    let description = SCENARIOS
        .iter()
        .find(|s| s.0 == name)
        .map(|s| s.1)
        .ok_or_else(|| RigError::UnknownScenario(name.into(), names()))?;
    let runs = match name {
        "fig3" => vec![
            disturbance_current_run("noise-free", cfg, 0.25, 0.6, false)?,
            disturbance_current_run("noisy", cfg, 0.25, 1.6, true)?,
        ],
        "fig4" => [0.3, 0.35, 0.4]
            .iter()
            .map(|&i| disturbance_current_run(&format!("{i} A"), cfg, i, 0.6, true))
            .collect::<Result<_, _>>()?,
        "fig5" => {
            let biases = [0.3, 0.4, 0.5, 0.6, 0.7];
            let steps: Vec<(f64, f64)> = biases
                .iter()
                .enumerate()
                .skip(1)
                .map(|(k, &b)| (0.5 * k as f64, b))
                .collect();
            let f = cfg.scenarios.fig5_external_force;
            let mk = |label: &str, kind: ControllerKind| -> Result<RunSpec, RigError> {
                let mut run = base(label, 2.5);
                run.controller = Some(kind);
                run.bias = Some(Schedule::steps(biases[0], steps.clone())?);
                run.external_force = Schedule::constant(f);
                run.levels = biases
                    .iter()
                    .enumerate()
                    .map(|(k, &b)| LevelSpec {
                        label: format!("{label}: i0 = {b} A"),
                        start: 0.5 * k as f64,
                        end: 0.5 * (k + 1) as f64,
                        d_applied: None,
                        rms_window: None,
                    })
                    .collect();
                Ok(run)
            };
            vec![
                mk("of-mpc", ControllerKind::OfMpc)?,
                mk("mpc", ControllerKind::Mpc)?,
            ]
        }
        "fig7" => {
            let loads: Vec<f64> = (1..=10).map(|k| 2.0 * k as f64).collect();
            let steps: Vec<(f64, f64)> = loads
                .iter()
                .enumerate()
                .map(|(k, &f)| (0.25 + 0.5 * k as f64, f))
                .collect();
            let mut run = base("load staircase", 0.25 + 0.5 * loads.len() as f64);
            run.external_force = Schedule::steps(0.0, steps)?;
            run.levels.push(LevelSpec {
                label: "F = 0 N".into(),
                start: 0.0,
                end: 0.25,
                d_applied: None,
                rms_window: None,
            });
            for (k, &f) in loads.iter().enumerate() {
                run.levels.push(LevelSpec {
                    label: format!("F = {f} N"),
                    start: 0.25 + 0.5 * k as f64,
                    end: 0.75 + 0.5 * k as f64,
                    d_applied: Some(f),
                    rms_window: None,
                });
            }
            vec![run]
        }
        _ => unreachable!("checked against the registry"),
    };
    Ok(Scenario {
        name: SCENARIOS
            .iter()
            .find(|s| s.0 == name)
            .map(|s| s.0)
            .unwrap_or("?"),
        description,
        runs,
    })
}
