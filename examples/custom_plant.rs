//! A user-written plant fed through the same design path: a steel ball
//! levitated under one electromagnet against gravity (not the paper's rig).
//! The plant implements `Plant` in user code; its nominal model goes through
//! discretisation, the Kalman design, eq (17) targets and the MPC; the loop
//! lifts the ball from 0.5 mm off its set point, rejects a 0.1 N load step
//! without offset, and checks that it stays levitated. The loop is the
//! library's generic runner, `closed_loop::try_run`, which drives any
//! `Plant` with any `Control` (and refuses a period the design was not
//! made for).
//!
//! Run: `cargo run --release --example custom_plant`

use amb::estimators::{KalmanSettings, SteadyStateKalman};
use amb::mpc::{MpcDesign, MpcSettings};
use amb::plants::one_dof::rk4;
use amb::prelude::*;
use nalgebra::{dmatrix, dvector, DMatrix, DVector};

const G: f64 = 9.81;

/// Ball of mass `m` [kg] at gap `z` [m] below a magnet pulling `k (i/z)^2`
/// [N]; coil current `i0 + u` [A] (an ideal current drive, clamped to
/// `[0, i_max]`); stops at `z_min`, `z_max`; `x = z - z0` is measured.
struct MaglevBall {
    m: f64,
    k: f64,
    z0: f64,
    i0: f64,
    i_max: f64,
    z_min: f64,
    z_max: f64,
    state: [f64; 2],       // [z, dz/dt]
    load_step: (f64, f64), // an extra downward force [N] from a time [s] on
    t: f64,
}

impl MaglevBall {
    fn new(z0: f64, i0: f64) -> Self {
        let m = 0.05;
        Self {
            m,
            k: m * G * z0 * z0 / (i0 * i0),
            z0,
            i0,
            i_max: 3.0,
            z_min: 1e-3,
            z_max: 10e-3,
            state: [z0 + 0.5e-3, 0.0],
            load_step: (1.5, 0.1), // a 0.1 N load step at 1.5 s
            t: 0.0,
        }
    }
}

impl Plant for MaglevBall {
    fn nu(&self) -> usize {
        1
    }
    fn ny(&self) -> usize {
        1
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn step(&mut self, u: &DVector<f64>, dt: f64) -> PlantStatus {
        let rejected = !u[0].is_finite();
        let i = (self.i0 + if rejected { 0.0 } else { u[0] }).clamp(0.0, self.i_max);
        let (at, force) = self.load_step;
        let load = if self.t >= at { force } else { 0.0 };
        let (m, k) = (self.m, self.k);
        let mut touchdown = false;
        for _ in 0..10 {
            rk4(&mut self.state, dt / 10.0, |s| {
                [s[1], G + load / m - k * i * i / (s[0] * s[0] * m)]
            });
            if self.state[0] <= self.z_min || self.state[0] >= self.z_max {
                self.state[0] = self.state[0].clamp(self.z_min, self.z_max);
                self.state[1] = 0.0;
                touchdown = true;
            }
        }
        self.t += dt;
        PlantStatus {
            touchdown,
            input_rejected: rejected,
            ..PlantStatus::default()
        }
    }
    fn measure(&mut self, y: &mut DVector<f64>) {
        y[0] = self.state[0] - self.z0;
    }
    fn nominal_model(&self) -> Result<ContinuousLti, CoreError> {
        // linearised at (z0, i0): m x'' = k_z x - k_i u + d
        let k_i = 2.0 * self.k * self.i0 / (self.z0 * self.z0);
        let k_z = 2.0 * self.k * self.i0 * self.i0 / self.z0.powi(3);
        let ss = StateSpace::new(
            dmatrix![0.0, 1.0; k_z / self.m, 0.0],
            dmatrix![0.0; -k_i / self.m],
            dmatrix![0.0; 1.0 / self.m],
            dmatrix![1.0, 0.0],
            dmatrix![0.0],
        )?;
        Ok(ContinuousLti::new(ss))
    }
}

/// What the run shows: the last and the largest measurement after 1 s
/// [m], and a touchdown, which ends it.
struct Watch {
    worst: f64,
    last: f64,
    touchdown: Option<f64>,
}

impl closed_loop::Observer<MaglevBall> for Watch {
    fn reference(&mut self, _: &MaglevBall, r: &mut DVector<f64>) -> Option<f64> {
        r[0] = 0.0; // the set point
        None
    }
    fn period(&mut self, p: &closed_loop::Period<'_, MaglevBall>) {
        self.last = p.y[0];
        if p.plant.time() > 1.0 {
            self.worst = self.worst.max(p.y[0].abs());
        }
    }
    fn stepped(&mut self, plant: &MaglevBall, status: PlantStatus) -> bool {
        if status.touchdown {
            self.touchdown = Some(plant.time());
        }
        !status.touchdown
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let ts = 1e-3;
    let mut ball = MaglevBall::new(5e-3, 1.0);
    let model = AugmentedModel::new(zoh(&ball.nominal_model()?, ts)?)?;
    let w = DMatrix::from_diagonal(&dvector![1e-10, 1e-8, 1e-4]);
    let kalman = SteadyStateKalman::new(&model, KalmanSettings::new(w, dmatrix![1e-10]))?;
    let q = DMatrix::from_diagonal(&dvector![1e6, 10.0]);
    let design = MpcDesign::new(&model, MpcSettings::new(15, q, dmatrix![1.0], 1.0))?;
    let mut ctl = design.controller(kalman, design.active_set_backend()?)?;

    let mut watch = Watch {
        worst: 0.0,
        last: 0.0,
        touchdown: None,
    };
    closed_loop::try_run(&mut ball, &mut ctl, ts, 3000, &mut watch)?;
    if let Some(t) = watch.touchdown {
        return Err(format!("the ball hit a stop at t = {t:.3} s").into());
    }
    let d_hat = ctl.estimator().d_hat()[0];
    println!(
        "levitated 3 s: final offset {:.3} um, largest excursion after 1 s {:.1} um, d_hat {d_hat:.4} N (load 0.1 N)",
        watch.last * 1e6,
        watch.worst * 1e6
    );
    if watch.last.abs() > 1e-6 || watch.worst > 1e-3 {
        return Err("the ball is not held at its set point".into());
    }
    Ok(())
}
