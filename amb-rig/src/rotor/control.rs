//! The two OF-MPC architectures for the 4-DOF rotor, composed from the same
//! crates as the 1-DOF rig (amb-estimators' Kalman predictor, amb-mpc's
//! target calculation and active-set backend, amb-core's `Controller`):
//!
//! * [`Decentralised`]: four independent 1-DOF OF-MPCs, one per bearing
//!   axis, each designed on its axis's static share of the rotor mass
//!   (`m b / (a + b)` at A, `m a / (a + b)` at B) and blind to the coupling.
//! * [`Centralised`]: one OF-MPC on the coupled model (8 states, 4 inputs,
//!   4 input disturbances = bearing forces), gyroscopic terms included, one
//!   design per speed of a grid precomputed at design time; at run time the
//!   design nearest to the measured speed is active, switched with the
//!   estimate and the last input carried over, without allocating.
//!
//! Both use the `[controller]` weights of the 1-DOF rig per axis (Q on
//! displacement and velocity, R, W, V), so they differ only in the model.

use amb_core::augment::AugmentedModel;
use amb_core::controller::PeriodStatus;
use amb_core::discretise::zoh;
use amb_core::traits::{Estimator, EstimatorStatus};
use amb_estimators::{KalmanSettings, SteadyStateKalman};
use amb_mpc::backend::ActiveSetBackend;
use amb_mpc::{MpcDesign, MpcSettings, OffsetFreeMpc};
use amb_plants::one_dof::OneDofParams;
use amb_plants::rotor::rotor_model;
use nalgebra::{DMatrix, DVector};

use super::config::rpm_to_rad_s;
use crate::config::RigConfig;
use crate::controller::{design_for, ControllerKind};
use crate::error::RigError;

/// The OF-MPC used for one axis and for the coupled rotor: Kalman predictor,
/// eq (17) targets, active-set backend, LQ fallback.
pub type RotorMpc = OffsetFreeMpc<SteadyStateKalman, ActiveSetBackend>;

/// Which architecture.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Architecture {
    /// Four per-axis controllers.
    Decentralised,
    /// One coupled controller with a speed grid.
    Centralised,
}

impl Architecture {
    /// Both, in report order.
    pub const ALL: [Architecture; 2] = [Architecture::Decentralised, Architecture::Centralised];

    /// The name used in JSON, CSV file names and plots.
    pub fn name(self) -> &'static str {
        match self {
            Self::Decentralised => "decentralised",
            Self::Centralised => "centralised",
        }
    }
}

/// What happened in one period of a rotor controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RotorStatus {
    /// A measurement channel was rejected (non-finite or out of range).
    pub measurement_rejected: bool,
    /// The LQ fallback supplied an input (backend failure).
    pub fallback_used: bool,
    /// Index of the active design in the speed grid (0 when decentralised).
    pub grid_index: usize,
}

fn merge(status: &mut RotorStatus, p: &PeriodStatus) {
    status.measurement_rejected |= matches!(p.estimator, EstimatorStatus::PredictedOnly(_));
    status.fallback_used |= p.fallback_used || p.held_previous_input;
}

/// A controller of the 4-DOF rotor: bearing coordinates `[x_A, x_B, y_A,
/// y_B]` in and out.
pub trait RotorControl {
    /// One control period: references `r` \[m\] and measurements `y` \[m\]
    /// (length 4), the measured spin speed `spin` \[rad/s\]; writes the four
    /// control currents \[A\] into `u`. Allocation-free.
    fn step(
        &mut self,
        r: &DVector<f64>,
        y: &DVector<f64>,
        spin: f64,
        u: &mut DVector<f64>,
    ) -> RotorStatus;
    /// Estimated bearing displacements \[m\].
    fn displacement_estimate(&self) -> [f64; 4];
    /// Estimated disturbance forces at the bearings \[N\].
    fn disturbance_estimate(&self) -> [f64; 4];
    /// Starts the estimators at the measured displacements `y0` \[m\], at
    /// rest, with zero disturbance.
    fn start_at(&mut self, y0: &[f64; 4]) -> Result<(), RigError>;
}

/// The 1-DOF model of each axis `[x_A, x_B, y_A, y_B]`: the rotor's
/// electromagnet (`k_i`, `k_q` at its bias) on the axis's static mass share,
/// `m b / (a + b)` at A and `m a / (a + b)` at B.
pub fn axis_params(cfg: &RigConfig) -> [OneDofParams; 4] {
    let rc = cfg.rotor_config();
    let p = &rc.rotor;
    let shares = [p.mass() * p.b / (p.a + p.b), p.mass() * p.a / (p.a + p.b)];
    core::array::from_fn(|k| OneDofParams {
        mass: shares[k % 2],
        ..rc.actuator
    })
}

/// Four independent per-axis OF-MPCs.
pub struct Decentralised {
    axes: Vec<RotorMpc>,
    r1: DVector<f64>,
    y1: DVector<f64>,
    u1: DVector<f64>,
}

impl Decentralised {
    /// Designs the four axes: the 1-DOF design (eq 7, eq 13, eq 15-18) on
    /// each axis's static mass share, with the rotor's `k_i`, `k_q` and the
    /// input bound `rotor.u_max`.
    pub fn new(cfg: &RigConfig) -> Result<Self, RigError> {
        let rc = cfg.rotor_config();
        let p = &rc.rotor;
        let shares = [p.mass() * p.b / (p.a + p.b), p.mass() * p.a / (p.a + p.b)];
        let mut axes = Vec::with_capacity(4);
        for k in 0..4 {
            let mut params = rc.actuator;
            params.mass = shares[k % 2];
            let (_, kalman, design) =
                design_for(&params, cfg, ControllerKind::OfMpc, cfg.rotor.u_max)?;
            let c = design
                .controller(kalman, design.active_set_backend()?)?
                .with_fallback(design.lq_backend())?;
            axes.push(c);
        }
        Ok(Self {
            axes,
            r1: DVector::zeros(1),
            y1: DVector::zeros(1),
            u1: DVector::zeros(1),
        })
    }

    /// The controller of axis `k` (`0..4` = `x_A, x_B, y_A, y_B`).
    pub fn axis(&self, k: usize) -> &RotorMpc {
        &self.axes[k]
    }
}

impl RotorControl for Decentralised {
    fn step(
        &mut self,
        r: &DVector<f64>,
        y: &DVector<f64>,
        _spin: f64,
        u: &mut DVector<f64>,
    ) -> RotorStatus {
        let mut status = RotorStatus::default();
        for (k, c) in self.axes.iter_mut().enumerate() {
            self.r1[0] = r[k];
            self.y1[0] = y[k];
            let p = c.step(&self.r1, &self.y1, &mut self.u1);
            merge(&mut status, &p);
            u[k] = self.u1[0];
        }
        status
    }

    fn displacement_estimate(&self) -> [f64; 4] {
        core::array::from_fn(|k| self.axes[k].estimator().x_hat()[0])
    }

    fn disturbance_estimate(&self) -> [f64; 4] {
        core::array::from_fn(|k| self.axes[k].estimator().d_hat()[0])
    }

    fn start_at(&mut self, y0: &[f64; 4]) -> Result<(), RigError> {
        for (c, &y) in self.axes.iter_mut().zip(y0) {
            c.estimator_mut()
                .reset(&DVector::from_column_slice(&[y, 0.0]), &DVector::zeros(1))?;
        }
        Ok(())
    }
}

/// The coupled design at one speed: the augmented model, Kalman predictor
/// and MPC design on the 8-state rotor model in bearing coordinates at
/// `omega` \[rad/s\] (block-diagonal extensions of the `[controller]`
/// weights).
pub fn centralised_design(
    cfg: &RigConfig,
    omega: f64,
) -> Result<(AugmentedModel, SteadyStateKalman, MpcDesign), RigError> {
    let rc = cfg.rotor_config();
    let a = &rc.actuator;
    let model = rotor_model(
        &rc.rotor,
        omega,
        a.force_current_factor,
        a.negative_stiffness,
    )?;
    let aug = AugmentedModel::new(zoh(&model.lti, cfg.controller.ts)?)?;
    let c = &cfg.controller;
    let rep = |v: &[f64]| DMatrix::from_diagonal(&DVector::from_fn(4 * v.len(), |i, _| v[i / 4]));
    let mut ks = KalmanSettings::new(rep(&c.w), DMatrix::identity(4, 4) * c.v);
    ks.form = cfg.kalman_settings().form;
    ks.max_abs_measurement = a.nominal_gap;
    let kalman = SteadyStateKalman::new(&aug, ks)?;
    let settings = MpcSettings::new(
        c.horizon,
        rep(&c.q),
        DMatrix::identity(4, 4) * c.r,
        cfg.rotor.u_max,
    );
    let mpc = MpcDesign::new(&aug, settings)?;
    Ok((aug, kalman, mpc))
}

/// One coupled OF-MPC per speed of `rotor.speed_grid_rpm`.
pub struct Centralised {
    designs: Vec<RotorMpc>,
    speeds: Vec<f64>,
    active: usize,
    switches: u64,
}

impl Centralised {
    /// Designs the controller at every grid speed (design time).
    pub fn new(cfg: &RigConfig) -> Result<Self, RigError> {
        let speeds: Vec<f64> = cfg
            .rotor
            .speed_grid_rpm
            .iter()
            .map(|&s| rpm_to_rad_s(s))
            .collect();
        let mut designs = Vec::with_capacity(speeds.len());
        for &w in &speeds {
            let (_, kalman, design) = centralised_design(cfg, w)?;
            designs.push(
                design
                    .controller(kalman, design.active_set_backend()?)?
                    .with_fallback(design.lq_backend())?,
            );
        }
        Ok(Self {
            designs,
            speeds,
            active: 0,
            switches: 0,
        })
    }

    /// The grid speeds \[rad/s\].
    pub fn speeds(&self) -> &[f64] {
        &self.speeds
    }

    /// The active design.
    pub fn active(&self) -> &RotorMpc {
        &self.designs[self.active]
    }

    /// How many times the active design changed.
    pub fn switches(&self) -> u64 {
        self.switches
    }

    fn nearest(&self, spin: f64) -> usize {
        if !spin.is_finite() {
            return self.active;
        }
        let mut best = self.active;
        let mut dist = (self.speeds[best] - spin).abs();
        for (i, &s) in self.speeds.iter().enumerate() {
            if (s - spin).abs() < dist {
                (best, dist) = (i, (s - spin).abs());
            }
        }
        best
    }

    /// Makes design `next` active with the estimate and last input of the
    /// active one (no allocation: copies into the new design's buffers).
    fn switch_to(&mut self, next: usize) {
        let (lo, hi) = self.designs.split_at_mut(next.max(self.active));
        let (from, to) = if next > self.active {
            (&lo[self.active], &mut hi[0])
        } else {
            (&hi[0], &mut lo[next])
        };
        let est = from.estimator();
        let moved = to
            .estimator_mut()
            .reset(est.x_hat(), est.d_hat())
            .and_then(|_| to.set_last_input(from.last_input()));
        if moved.is_ok() {
            self.active = next;
            self.switches += 1;
        }
    }
}

impl RotorControl for Centralised {
    fn step(
        &mut self,
        r: &DVector<f64>,
        y: &DVector<f64>,
        spin: f64,
        u: &mut DVector<f64>,
    ) -> RotorStatus {
        let next = self.nearest(spin);
        if next != self.active {
            self.switch_to(next);
        }
        let p = self.designs[self.active].step(r, y, u);
        let mut status = RotorStatus {
            grid_index: self.active,
            ..RotorStatus::default()
        };
        merge(&mut status, &p);
        status
    }

    fn displacement_estimate(&self) -> [f64; 4] {
        let x = self.active().estimator().x_hat();
        core::array::from_fn(|k| x[k])
    }

    fn disturbance_estimate(&self) -> [f64; 4] {
        let d = self.active().estimator().d_hat();
        core::array::from_fn(|k| d[k])
    }

    fn start_at(&mut self, y0: &[f64; 4]) -> Result<(), RigError> {
        let mut x = DVector::zeros(8);
        x.rows_mut(0, 4).copy_from_slice(y0);
        for c in &mut self.designs {
            c.estimator_mut().reset(&x, &DVector::zeros(4))?;
        }
        Ok(())
    }
}

/// Builds the controller of `arch`, boxed.
pub fn build(cfg: &RigConfig, arch: Architecture) -> Result<Box<dyn RotorControl>, RigError> {
    Ok(match arch {
        Architecture::Decentralised => Box::new(Decentralised::new(cfg)?),
        Architecture::Centralised => Box::new(Centralised::new(cfg)?),
    })
}
