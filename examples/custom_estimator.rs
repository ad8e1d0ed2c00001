//! A user-written estimator plugged into the OF-MPC loop: a Luenberger
//! observer for the augmented model (eq 10), its gain placed by Ackermann's
//! formula, written against the public API only. It runs the paper's fig3
//! experiment (noisy run) through the library's closed loop next to the
//! Kalman filter and prints both sets of figures.
//!
//! Run: `cargo run --release --example custom_estimator`

use amb::core::controller::Controller;
use amb::plants::one_dof::{OneDofAmb, OneDofConfig};
use amb::plants::Schedule;
use amb::prelude::*;
use nalgebra::{DMatrix, DVector};

/// `z(k+1|k) = A z + B u + L (y - C z)` with `z = [x; d]`, one period delayed
/// like the paper's predictor (eq 13).
struct Luenberger {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    l: DMatrix<f64>,
    z: DVector<f64>,
    next: DVector<f64>,
    innovation: DVector<f64>,
    x: DVector<f64>,
    d: DVector<f64>,
    y_prev: DVector<f64>,
    y_prev_valid: bool,
}

impl Luenberger {
    /// Places the eigenvalues of `A - L C` at `poles` (single output).
    fn new(model: &AugmentedModel, poles: &[f64]) -> Result<Self, Box<dyn std::error::Error>> {
        let (a, c) = (model.a().clone(), model.c().clone());
        let n = a.nrows();
        assert_eq!(poles.len(), n);
        // observability matrix O = [C; C A; ...; C A^(n-1)]
        let mut obs = DMatrix::zeros(n, n);
        let mut row = c.clone();
        for i in 0..n {
            obs.set_row(i, &row.row(0));
            row = &row * &a;
        }
        let obs_inv = obs.try_inverse().ok_or("(C, A) is not observable")?;
        // Ackermann: L = phi(A) O^-1 e_n, phi(s) = prod (s - p_i)
        let mut phi: DMatrix<f64> = DMatrix::identity(n, n);
        for &p in poles {
            phi *= &a - DMatrix::identity(n, n) * p;
        }
        let mut e_n: DVector<f64> = DVector::zeros(n);
        e_n[n - 1] = 1.0;
        let l: DVector<f64> = phi * obs_inv * e_n;
        let dims = model.dims();
        Ok(Self {
            b: model.b().clone(),
            l: DMatrix::from_column_slice(n, 1, l.as_slice()),
            a,
            c,
            z: DVector::zeros(n),
            next: DVector::zeros(n),
            innovation: DVector::zeros(1),
            x: DVector::zeros(dims.nx),
            d: DVector::zeros(dims.nd),
            y_prev: DVector::zeros(1),
            y_prev_valid: false,
        })
    }
}

impl Estimator for Luenberger {
    fn dims(&self) -> Dims {
        Dims {
            nx: self.x.len(),
            nu: self.b.ncols(),
            ny: 1,
            nd: self.d.len(),
        }
    }
    fn update(&mut self, u_prev: &DVector<f64>, y: &DVector<f64>) -> EstimatorStatus {
        self.next.gemv(1.0, &self.a, &self.z, 0.0);
        if u_prev.iter().all(|v| v.is_finite()) {
            self.next.gemv(1.0, &self.b, u_prev, 1.0);
        }
        if self.y_prev_valid {
            self.innovation.copy_from(&self.y_prev);
            self.innovation.gemv(-1.0, &self.c, &self.z, 1.0);
            self.next.gemv(1.0, &self.l, &self.innovation, 1.0);
        }
        self.z.copy_from(&self.next);
        let nx = self.x.len();
        self.x.copy_from(&self.z.rows(0, nx));
        self.d.copy_from(&self.z.rows(nx, self.d.len()));
        self.y_prev_valid = y[0].is_finite();
        if !self.y_prev_valid {
            return EstimatorStatus::PredictedOnly(MeasurementFault::NonFinite);
        }
        self.y_prev.copy_from(y);
        EstimatorStatus::Corrected
    }
    fn x_hat(&self) -> &DVector<f64> {
        &self.x
    }
    fn d_hat(&self) -> &DVector<f64> {
        &self.d
    }
    fn reset(&mut self, x: &DVector<f64>, d: &DVector<f64>) -> Result<(), CoreError> {
        let nx = self.x.len();
        self.z.rows_mut(0, nx).copy_from(x);
        self.z.rows_mut(nx, self.d.len()).copy_from(d);
        self.y_prev_valid = false;
        Ok(())
    }
}

/// What the example reads off a run: the true displacement and the
/// disturbance estimate per period.
#[derive(Default)]
struct Trace {
    t: Vec<f64>,
    q: Vec<f64>,
    d_hat: Vec<f64>,
    touchdown: bool,
}

impl closed_loop::Observer<OneDofAmb> for Trace {
    fn reference(&mut self, _plant: &OneDofAmb, r: &mut DVector<f64>) -> Option<f64> {
        r[0] = 0.0;
        None
    }
    fn period(&mut self, p: &closed_loop::Period<'_, OneDofAmb>) {
        let s = p.plant.state();
        self.t.push(s.t);
        self.q.push(s.q);
        self.d_hat.push(p.d_hat[0]);
    }
    fn stepped(&mut self, _plant: &OneDofAmb, status: PlantStatus) -> bool {
        self.touchdown |= status.touchdown;
        !status.touchdown
    }
}

/// Settling time after the step (the last time `|q|` is outside 5 um),
/// steady offset and disturbance estimate (means over the last 0.2 s).
fn figures(name: &str, tr: &Trace, step_at: f64, force: f64) -> (f64, f64) {
    let last = tr.t.last().copied().unwrap_or(0.0);
    let settled =
        tr.t.iter()
            .zip(&tr.q)
            .filter(|(t, q)| **t >= step_at && q.abs() > 5e-6)
            .map(|(t, _)| *t - step_at)
            .fold(0.0, f64::max);
    let steady: Vec<usize> = (0..tr.t.len()).filter(|&k| tr.t[k] >= last - 0.2).collect();
    let mean = |v: &[f64]| steady.iter().map(|&k| v[k]).sum::<f64>() / steady.len() as f64;
    let (offset, d_hat) = (mean(&tr.q), mean(&tr.d_hat));
    println!(
        "{name:>10}: settling {settled:.3} s, d_hat {d_hat:.3} N (k_i i_d = {force:.3} N), offset {:.3} um",
        offset * 1e6
    );
    (settled, offset)
}

fn run(
    ctl: &mut dyn Control,
    plant: &OneDofConfig,
    ts: f64,
) -> Result<Trace, Box<dyn std::error::Error>> {
    let mut amb = OneDofAmb::new(plant.clone())?;
    let mut trace = Trace::default();
    closed_loop::run(&mut amb, ctl, ts, (1.6 / ts).round() as usize, &mut trace);
    Ok(trace)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // the paper's fig3: a 0.25 A disturbance current stepped in at 0.1 s,
    // with the sensor noise of the rig
    let params = OneDofParams::default();
    let plant = OneDofConfig {
        disturbance_current: Schedule::step_at(0.1, 0.0, 0.25)?,
        ..OneDofConfig::default()
    };
    let spec = OfMpcSpec::default();
    let ts = spec.ts;
    let design = spec.design(
        &params.linear_model()?,
        params.nominal_gap,
        Formulation::OffsetFree,
    )?;

    // the paper's controller, for comparison
    let mut kalman = design.controller()?;
    let k = run(&mut kalman, &plant, ts)?;

    // the same MPC and targets with the user's observer
    let poles: Vec<f64> = [90.0, 110.0, 130.0]
        .iter()
        .map(|w: &f64| (-w * ts).exp())
        .collect();
    let observer = Luenberger::new(&design.model, &poles)?;
    let mut ctl = Controller::new(
        observer,
        design.mpc.target_calculator().clone(),
        design.mpc.active_set_backend()?,
    )?;
    let l = run(&mut ctl, &plant, ts)?;

    println!("fig3 (noisy run), 0.25 A disturbance current at 0.1 s:");
    let force = params.force_current_factor * 0.25;
    let mk = figures("Kalman", &k, 0.1, force);
    let ml = figures("Luenberger", &l, 0.1, force);
    let nulled = |(settled, offset): (f64, f64)| offset.abs() < 0.5e-6 && settled < 0.2;
    if l.touchdown || !nulled(ml) || !nulled(mk) {
        return Err("the custom estimator did not null the offset".into());
    }
    Ok(())
}
