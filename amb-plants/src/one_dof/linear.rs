//! The linear 1-DOF plant of eq (7), with the same stops, sensor and
//! disturbance schedules as the nonlinear one.

use amb_core::model::ContinuousLti;
use amb_core::traits::{Plant, PlantStatus};
use amb_core::Result;
use nalgebra::DVector;

use super::config::OneDofConfig;
use super::mechanics::{apply_stops, for_each_period, held_input, rk4};
use super::sensor::DisplacementSensor;

/// `m dv/dt = k_i (i_c + i_d) + k_q q + f_d` (eq 1 with eq 3): the nominal
/// model itself, with ideal current control. Coils and bias schedule are not
/// modelled; `k_i`, `k_q` are the parameters' Table 1 values.
#[derive(Debug, Clone)]
pub struct LinearOneDof {
    cfg: OneDofConfig,
    sensor: DisplacementSensor,
    x: [f64; 2],
    t: f64,
    period: f64,
    /// The state became non-finite once (sticky).
    diverged: bool,
}

impl LinearOneDof {
    /// Builds the plant at rest at `initial_displacement`.
    pub fn new(cfg: OneDofConfig) -> Result<Self> {
        cfg.validate()?;
        let mut sensor = DisplacementSensor::new(cfg.sensor);
        sensor.reset(cfg.initial_displacement);
        Ok(Self {
            sensor,
            x: [cfg.initial_displacement, 0.0],
            t: 0.0,
            period: 1.0 / cfg.current_loop.rate_hz,
            diverged: false,
            cfg,
        })
    }

    /// `(q [m], v [m/s])`.
    pub fn position_velocity(&self) -> (f64, f64) {
        (self.x[0], self.x[1])
    }
}

impl Plant for LinearOneDof {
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
        // a missing entry is rejected like a non-finite one (zero current)
        let (ic, mut status) = held_input(u.get(0).copied().unwrap_or(f64::NAN));
        let p = self.cfg.params;
        status.touchdown = for_each_period(dt, self.period, |h| {
            let mut touched = false;
            let before = self.x;
            let i = ic + self.cfg.disturbance_current.at(self.t);
            let f_d = self.cfg.external_force.at(self.t);
            let hs = h / self.cfg.substeps as f64;
            for _ in 0..self.cfg.substeps {
                rk4(&mut self.x, hs, |s| {
                    [
                        s[1],
                        (p.force_current_factor * i + p.negative_stiffness * s[0] + f_d) / p.mass,
                    ]
                });
                let (mut q, mut v) = (self.x[0], self.x[1]);
                touched |= apply_stops(&mut q, &mut v, self.cfg.clearance);
                self.x = [q, v];
            }
            if !self.x.iter().all(|v| v.is_finite()) {
                self.x = before;
                self.diverged = true;
            }
            self.sensor.track(self.x[0], h);
            self.t += h;
            touched
        });
        status.diverged = self.diverged;
        status
    }

    fn measure(&mut self, y: &mut DVector<f64>) {
        let v = self.sensor.sample();
        // an empty `y` receives nothing (no panic in the public API)
        if let Some(out) = y.get_mut(0) {
            *out = v;
        }
    }

    fn nominal_model(&self) -> Result<ContinuousLti> {
        self.cfg.params.linear_model()
    }
}
