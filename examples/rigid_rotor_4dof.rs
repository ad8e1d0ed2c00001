//! The same offset-free MPC on a 4-DOF machine: a horizontal rigid rotor
//! (rapier3d-f64 body, gravity, gyroscopics) on two radial AMBs, x and y at
//! bearings A and B, with one paper-style OF-MPC per axis composed by hand
//! from the crates. The rotor lifts off its backup bearings, then a 10 N
//! load is stepped in at bearing A; the program prints the offsets and
//! the disturbance estimates against the load and the gravity shares.
//! Run: `cargo run --release --example rigid_rotor_4dof`
use amb::estimators::{KalmanSettings, SteadyStateKalman};
use amb::mpc::{MpcDesign, MpcSettings};
use amb::plants::rotor::{RotorAmb, RotorAmbConfig, AXES};
use amb::plants::Schedule;
use amb::prelude::*;
use nalgebra::{dmatrix, dvector, DMatrix, DVector};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let ts = 200e-6; // every controller at 5 kHz
    let mut cfg = RotorAmbConfig::default(); // rotor, actuators and sizing: see its docs
    let clearance = cfg.backup.clearance;
    cfg.initial_offset = [0.0, -clearance]; // at rest on the backup bearings
    cfg.external_force[0] = Schedule::step_at(0.4, 0.0, 10.0)?; // 10 N at bearing A, x
    let rotor = cfg.rotor;
    let shares = [rotor.b, rotor.a].map(|l| rotor.mass() * l / (rotor.a + rotor.b));

    // One 1-DOF design per axis (eq 7 on the axis's mass share, the rotor's
    // k_i and k_q, Tables 2-3 weights), nothing rotor-specific inside.
    let mut axes = Vec::new();
    for k in 0..4 {
        let params = OneDofParams {
            mass: shares[k % 2],
            ..cfg.actuator
        };
        let model = AugmentedModel::new(zoh(&params.linear_model()?, ts)?)?;
        let w = DMatrix::from_diagonal(&dvector![4e-10, 4e-10, 1.0]);
        let kalman = SteadyStateKalman::new(&model, KalmanSettings::new(w, dmatrix![4e-10]))?;
        let q = DMatrix::from_diagonal(&dvector![5e6, 0.1]);
        let design = MpcDesign::new(&model, MpcSettings::new(12, q, dmatrix![1.0], 4.0))?;
        axes.push(design.controller(kalman, design.active_set_backend()?)?);
    }

    let mut plant = RotorAmb::new(cfg)?;
    let (mut y, mut u) = (DVector::zeros(4), DVector::zeros(4));
    let (mut r1, mut y1, mut u1) = (dvector![0.0], dvector![0.0], dvector![0.0]);
    plant.measure(&mut y);
    for (c, &y0) in axes.iter_mut().zip(y.iter()) {
        c.estimator_mut()
            .reset(&dvector![y0, 0.0], &dvector![0.0])?;
    }
    let (mut offset, mut d_hat, mut n) = ([0.0; 4], [0.0; 4], 0.0);
    for k in 0..5000 {
        let t = k as f64 * ts;
        plant.measure(&mut y);
        for (i, c) in axes.iter_mut().enumerate() {
            // lift-off: the y references ramp from the backup bearing to the centre
            r1[0] = if i >= 2 {
                -clearance * (1.0 - t / 0.1).max(0.0)
            } else {
                0.0
            };
            y1[0] = y[i];
            let _ = c.step(&r1, &y1, &mut u1);
            u[i] = u1[0];
        }
        if t >= 0.7 {
            let s = plant.state();
            for i in 0..4 {
                offset[i] += s.displacement[i];
                d_hat[i] += axes[i].estimator().d_hat()[0];
            }
            n += 1.0;
        }
        let touched = plant.step(&u, ts).touchdown;
        if touched && t > 0.2 {
            return Err("touchdown after lift-off".into());
        }
    }
    let g = plant.config().gravity_shares();
    let applied = [10.0, 0.0, g[0], g[1]];
    println!("axis  offset [um]  d_hat [N]  applied [N] (load + gravity share)");
    let mut ok = true;
    for i in 0..4 {
        let (o, d) = (offset[i] / n, d_hat[i] / n);
        println!(
            "{:>4}  {:>11.3}  {:>9.3}  {:>11.3}",
            AXES[i],
            o * 1e6,
            d,
            applied[i]
        );
        ok &= o.abs() < 0.5e-6 && (d - applied[i]).abs() < 0.03 * applied[i].abs().max(10.0);
    }
    if !ok {
        return Err("the offset-free figures are off".into());
    }
    Ok(())
}
