//! A user-written estimator plugged into the OF-MPC loop: a Luenberger
//! observer for the augmented model (eq 10), its gain placed by Ackermann's
//! formula, written against the public API only. It runs the paper's fig3
//! experiment next to the Kalman filter and prints both sets of figures.
//!
//! Run: `cargo run --release --example custom_estimator`

use amb::core::controller::Controller;
use amb::prelude::*;
use amb::rig::config::RigConfig;
use amb::rig::controller::{build, BackendKind, ControllerKind};
use amb::rig::{metrics, runner, scenario};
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

fn report(
    name: &str,
    samples: &[runner::Sample],
    sc: &scenario::Scenario,
) -> metrics::LevelMetrics {
    let run = &sc.runs[1]; // the noisy run
    let m = metrics::evaluate(samples, &run.levels[1], run.reference);
    println!(
        "{name:>10}: settling {:.3} s, d_hat {:.3} N (k_i i_d = {:.3} N), offset {:.3} um, RMS y {:.2} um, RMS q_hat {:.2} um",
        m.settling_time_s.unwrap_or(f64::NAN),
        m.d_hat_n.unwrap_or(f64::NAN),
        m.d_applied_n.unwrap_or(f64::NAN),
        m.steady_offset_m.unwrap_or(f64::NAN) * 1e6,
        m.rms_measured_m.unwrap_or(f64::NAN) * 1e6,
        m.rms_estimated_m.unwrap_or(f64::NAN) * 1e6,
    );
    m
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cfg = RigConfig::default();
    let sc = scenario::build("fig3", &cfg)?;
    let spec = &sc.runs[1];
    let mut plant = cfg.one_dof_config();
    plant.disturbance_current = spec.disturbance_current.clone();

    // the paper's controller, for comparison
    let mut kalman = build(&cfg, ControllerKind::OfMpc, BackendKind::Fast)?;
    let k = runner::run(
        &mut kalman,
        plant.clone(),
        cfg.controller.ts,
        spec.duration,
        0.0,
    )?;

    // the same MPC and targets with the user's observer
    let ts = cfg.controller.ts;
    let model = AugmentedModel::new(zoh(&cfg.params().linear_model()?, ts)?)?;
    let poles: Vec<f64> = [90.0, 110.0, 130.0]
        .iter()
        .map(|w: &f64| (-w * ts).exp())
        .collect();
    let observer = Luenberger::new(&model, &poles)?;
    let design = amb::mpc::MpcDesign::new(&model, cfg.mpc_settings())?;
    let mut ctl = Controller::new(
        observer,
        design.target_calculator(),
        design.active_set_backend()?,
    )?;
    let l = runner::run(&mut ctl, plant, ts, spec.duration, 0.0)?;

    println!("fig3 (noisy run), 0.25 A disturbance current at 0.1 s:");
    let mk = report("Kalman", &k.samples, &sc);
    let ml = report("Luenberger", &l.samples, &sc);
    let nulled = |m: &metrics::LevelMetrics| {
        m.steady_offset_m.is_some_and(|o| o.abs() < 0.5e-6)
            && m.settling_time_s.is_some_and(|t| t < 0.2)
    };
    if l.touchdown_at.is_some() || !nulled(&ml) || !nulled(&mk) {
        return Err("the custom estimator did not null the offset".into());
    }
    Ok(())
}
