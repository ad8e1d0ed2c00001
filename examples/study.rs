//! A 100-run Monte Carlo study of the paper's loop through the library's
//! study engine (`amb::study`), without the `amb-rig` shell: the design
//! model's `k_i` drawn around Table 1's with a 5 % standard deviation (an
//! identification error), the moving mass uniform within +-10 % (plant and
//! design), a fresh sensor-noise seed per run; each run is the fig3
//! experiment (a 0.25 A disturbance current stepped in at 0.1 s) on the
//! nonlinear rig, evaluated by the library's level metrics
//! (`amb::analysis::levels`). Prints the percentiles; the result is the
//! same for a seed whatever the number of threads.
//!
//! Run: `cargo run --release --example study`

use amb::analysis::levels::{evaluate, LevelMetrics, LevelSpec, Sample};
use amb::mpc::{Formulation, OfMpcSpec};
use amb::plants::one_dof::{OneDofAmb, OneDofConfig};
use amb::plants::Schedule;
use amb::prelude::*;
use amb::study::{Draw, Metrics, Parameter, Spread, Study};
use nalgebra::DVector;

/// The figures of one run: the level after the step.
struct StepFigures(LevelMetrics);

impl Metrics for StepFigures {
    fn figures(&self) -> Vec<(String, Option<f64>)> {
        let m = &self.0;
        vec![
            ("settling_time_s".into(), m.settling_time_s),
            ("steady_offset_m".into(), m.steady_offset_m),
            ("estimation_ratio".into(), m.estimation_ratio),
            ("max_abs_u_a".into(), m.max_abs_u_a),
        ]
    }
}

const TS: f64 = 200e-6;
const STEP_AT: f64 = 0.1;
const I_D: f64 = 0.25;

/// One run on the drawn `[k_i of the design model, mass]`.
fn fig3(draw: &Draw) -> Result<StepFigures, Box<dyn std::error::Error>> {
    let nominal = OneDofParams::default();
    let (ki_model, mass) = (draw.values[0], draw.values[1]);
    let mut config = OneDofConfig {
        disturbance_current: Schedule::step_at(STEP_AT, 0.0, I_D)?,
        ..OneDofConfig::default()
    };
    config.params.mass = mass;
    config.sensor.seed = draw.noise_seed;
    let model_params = OneDofParams {
        force_current_factor: ki_model,
        mass,
        ..nominal
    };
    let design = OfMpcSpec::default().design(
        &model_params.linear_model()?,
        nominal.nominal_gap,
        Formulation::OffsetFree,
    )?;
    let mut ctl = design.controller()?;
    let mut plant = OneDofAmb::new(config)?;
    let (r, mut y, mut u) = (DVector::zeros(1), DVector::zeros(1), DVector::zeros(1));
    let mut samples = Vec::with_capacity(3000);
    for k in 0..3000 {
        let t = k as f64 * TS;
        plant.measure(&mut y);
        let _ = ctl.step(&r, &y, &mut u);
        let s = plant.state();
        let (x, d) = (ctl.estimator().x_hat(), ctl.estimator().d_hat());
        samples.push(Sample {
            t,
            q: s.q,
            y: y[0],
            q_hat: x[0],
            v_hat: x[1],
            d_hat: d[0],
            u: u[0],
            i1: s.i1,
            i2: s.i2,
            f_ext: s.external_force,
            i_d: s.disturbance_current,
            i0: s.bias_current,
        });
        if plant.step(&u, TS).touchdown {
            return Err(format!("touchdown at {t:.3} s").into());
        }
    }
    let level = LevelSpec {
        label: "i_d = 0.25 A".into(),
        start: STEP_AT,
        end: 0.6,
        // the disturbance force of the nominal plant, k_i i_d
        d_applied: Some(nominal.force_current_factor * I_D),
        rms_window: None,
        tone: None,
        step: None,
    };
    Ok(StepFigures(evaluate(&samples, &level, 0.0)))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let p = OneDofParams::default();
    let study = Study::new(
        vec![
            Parameter {
                key: "design k_i [N/A]".into(),
                nominal: p.force_current_factor,
                spread: Spread::normal_percent(5.0),
            },
            Parameter {
                key: "mass [kg]".into(),
                nominal: p.mass,
                spread: Spread::uniform_percent(10.0),
            },
        ],
        100,
        7,
    )?;
    let experiment = |d: &Draw| fig3(d).map_err(|e| e.to_string());
    let report = study.run(&experiment, 0)?;
    println!(
        "{} runs (seed {}): {} invalid",
        report.runs, report.seed, report.invalid
    );
    println!(
        "{:<20} {:>12} {:>12} {:>12} {:>12}",
        "figure", "p5", "median", "p95", "max"
    );
    for s in &report.metrics {
        println!(
            "{:<20} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e}",
            s.name, s.p5, s.p50, s.p95, s.max
        );
    }
    // offset-free despite the model error: every run nulls the offset
    let offset = report
        .metrics
        .iter()
        .find(|s| s.name == "steady_offset_m")
        .ok_or("no offset figure")?;
    if report.invalid > 0 || offset.max.abs().max(offset.min.abs()) > 0.5e-6 {
        return Err("a run kept an offset or failed".into());
    }
    Ok(())
}
