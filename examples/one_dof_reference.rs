//! The paper's 1-DOF OF-MPC loop composed by hand from the crates: the
//! nonlinear rig of amb-plants, the Kalman predictor of amb-estimators, the
//! eq (17) targets and the active-set MPC of amb-mpc. Runs the fig3
//! experiment (a 0.25 A disturbance current stepped in at 0.1 s) and prints
//! its figures. Run: `cargo run --release --example one_dof_reference`
use amb::estimators::{KalmanSettings, SteadyStateKalman};
use amb::mpc::{MpcDesign, MpcSettings};
use amb::plants::one_dof::{OneDofAmb, OneDofConfig};
use amb::plants::Schedule;
use amb::prelude::*;
use nalgebra::{dmatrix, dvector, DMatrix, DVector};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let ts = 200e-6; // the MPC runs at 5 kHz
                     // Design on the nominal model of eq (7) (Table 1), input-disturbance model.
    let params = OneDofParams::default();
    let model = AugmentedModel::new(zoh(&params.linear_model()?, ts)?)?;
    let kalman_settings =
        KalmanSettings::builder() // Table 2
            .process_noise(DMatrix::from_diagonal(&dvector![4e-10, 4e-10, 1.0]))
            .measurement_noise(dmatrix![4e-10])
            .build()?;
    let kalman = SteadyStateKalman::new(&model, kalman_settings)?;
    let mpc_settings = MpcSettings::builder() // Table 3
        .horizon(12)
        .state_weight(DMatrix::from_diagonal(&dvector![5e6, 0.1]))
        .input_weight(dmatrix![1.0])
        .input_bound(5.0) // |u| <= 5 A
        .build()?;
    let design = MpcDesign::new(&model, mpc_settings)?;
    let mut ctl = design.controller(kalman, design.active_set_backend()?)?;

    // The simulated rig: eq (2) actuator, coils, PI loops at 20 kHz, 1.12 um noise.
    let mut plant = OneDofAmb::new(OneDofConfig {
        disturbance_current: Schedule::step_at(0.1, 0.0, 0.25)?,
        ..OneDofConfig::default()
    })?;

    let (r, mut y, mut u) = (dvector![0.0], DVector::zeros(1), DVector::zeros(1));
    let (mut settled_at, mut ys, mut q_hats, mut d_hats) = (0.1, vec![], vec![], vec![]);
    for k in 0..8000 {
        let t = k as f64 * ts;
        plant.measure(&mut y);
        let _ = ctl.step(&r, &y, &mut u); // estimate, targets, MPC: Section 4.1
        let q_true = plant.state().q;
        if t > 0.1 && t < 0.6 && q_true.abs() > 5e-6 {
            settled_at = t + ts; // last time outside the 5 um band
        }
        if t >= 0.6 {
            ys.push(y[0]);
            q_hats.push(ctl.estimator().x_hat()[0]);
            d_hats.push(ctl.estimator().d_hat()[0]);
        }
        if plant.step(&u, ts).touchdown {
            return Err("touchdown: the rotor dropped".into());
        }
    }
    let rms = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
    };
    let d_hat = d_hats.iter().sum::<f64>() / d_hats.len() as f64; // mean over 0.6-1.6 s
    println!(
        "offset nulled {:.3} s after the step (paper: about 0.06 s)",
        settled_at - 0.1
    );
    println!("d_hat = {d_hat:.3} N vs k_i i_d = {:.3} N", 13.65 * 0.25);
    println!(
        "position RMS: sensor {:.2} um, Kalman {:.2} um (paper: 1.12, 0.79)",
        rms(&ys) * 1e6,
        rms(&q_hats) * 1e6
    );
    if (d_hat - 13.65 * 0.25).abs() > 0.01 * 13.65 * 0.25 || settled_at - 0.1 > 0.1 {
        return Err("the offset-free figures are off".into());
    }
    Ok(())
}
