//! The flexible AMB rotor: the finite-element rotor, reduced to its
//! rigid-body and first bending modes ([`ModalRotor`]), between the same
//! four electromagnet pairs, coils and PI current loops as the rigid
//! [`RotorAmb`](crate::rotor::RotorAmb), with sensors at the sensor nodes
//! and backup bearings at the backup nodes.

use amb_core::discretise::zoh;
use amb_core::model::{ContinuousLti, StateSpace};
use amb_core::traits::{Plant, PlantStatus};
use amb_core::{CoreError, Result};
use nalgebra::{DMatrix, DVector};

use super::model::{Dof, FeRotor};
use super::reduction::ModalRotor;
use super::shaft::FlexibleShaft;
use crate::rotor::axes::Axes;
use crate::rotor::{bearing_radii, RotorAmbConfig, RotorAmbState};

/// Step of the speed grid of precomputed discretisations \[rad/s\]
/// (about 48 rpm: the gyroscopic matrix is at most 0.16 % off at 30,000
/// rpm).
pub const SPEED_STEP: f64 = 5.0;

/// A backup node this close to the clearance (relative) touches: a rotor
/// started on its backup bearings is in contact despite round-off.
const CONTACT_TOLERANCE: f64 = 1e-9;

/// Substeps of a current-loop period while a backup node is near its
/// bearing: the contact (5e7 N/m on the light shaft end) is stiffer than
/// the period resolves, so it is evaluated every 5 us there.
pub const CONTACT_SUBSTEPS: usize = 10;

/// A backup node within this share of the clearance gets the substeps.
const NEAR_CONTACT: f64 = 0.9;

/// Most memory of the precomputed discretisations \[bytes\].
const MAX_TABLE_BYTES: f64 = 256.0 * 1024.0 * 1024.0;

/// Most precomputed discretisations.
const MAX_TABLE: usize = 20_000;

/// Everything the flexible AMB rotor needs besides the controller.
#[derive(Debug, Clone, PartialEq)]
pub struct FlexibleAmbConfig {
    /// Actuators, current loops, sensors' noise, backup bearings' contact,
    /// the spin command, gravity, unbalance and loads, as for the rigid
    /// rotor (`physics_step_periods`, `solver_iterations` and
    /// `max_substep_spin_angle` are rapier's and unused here; the spin
    /// follows the command exactly).
    pub rigid: RotorAmbConfig,
    /// The shaft: material, mesh, sensor and backup-bearing planes.
    pub shaft: FlexibleShaft,
    /// Bending modes kept per plane (default 4: up to about 5 kHz, twice
    /// the controller's Nyquist frequency).
    pub bending_modes: usize,
}

impl Default for FlexibleAmbConfig {
    fn default() -> Self {
        Self {
            rigid: RotorAmbConfig::default(),
            shaft: FlexibleShaft::default(),
            bending_modes: 4,
        }
    }
}

/// The flexible rotor on four electromagnet pairs (see the module docs).
///
/// The structure is linear and advanced exactly over each current-loop
/// period with the forces held: `x+ = Phi(Omega) x + Gamma(Omega) f` on
/// `x = [eta; eta']`, the discretisations precomputed on a grid of speeds
/// [`SPEED_STEP`] apart over the spin command's range (the nearest used).
/// The forces are the magnets' (eq 2 at the actuator node's displacement,
/// the mean over the period of the coil currents integrated by RK4), the
/// backup bearings' contact at the backup nodes (held over
/// [`CONTACT_SUBSTEPS`] substeps of the period while a backup node is
/// near its bearing), the loads at the actuator nodes, gravity (consistent
/// nodal loads) and the static unbalance `m e Omega^2` rotating at the disk.
/// Input: the four control-current references \[A\]; output: the four
/// sensor readings at the sensor nodes \[m\]. [`Plant::step`] does not
/// allocate and never panics on a non-finite input.
#[derive(Debug, Clone)]
pub struct FlexibleRotorAmb {
    cfg: FlexibleAmbConfig,
    modal: ModalRotor,
    speeds: Vec<f64>,
    phi: Vec<DMatrix<f64>>,
    gamma: Vec<DMatrix<f64>>,
    /// The same over a [`CONTACT_SUBSTEPS`]th of the period.
    phi_sub: Vec<DMatrix<f64>>,
    gamma_sub: Vec<DMatrix<f64>>,
    x: DVector<f64>,
    x_next: DVector<f64>,
    f_modal: DVector<f64>,
    c_actuator: DMatrix<f64>,
    c_backup: DMatrix<f64>,
    b_disk: DMatrix<f64>,
    gravity: DVector<f64>,
    axes: Axes,
    t: f64,
    period: f64,
    angle: f64,
    u_last: [f64; 4],
    force_last: [f64; 4],
    contact: [bool; 2],
    contact_force: [f64; 4],
    diverged: bool,
}

impl FlexibleRotorAmb {
    /// Builds the plant at rest at `rigid.initial_offset` (every node at
    /// that offset), coils at the bias current.
    pub fn new(cfg: FlexibleAmbConfig) -> Result<Self> {
        cfg.rigid.validate()?;
        let fe = FeRotor::new(&cfg.rigid.rotor, &cfg.shaft)?;
        let modal = ModalRotor::new(
            &fe,
            cfg.bending_modes,
            cfg.shaft.mass_damping,
            cfg.shaft.stiffness_damping,
        )?;
        let m = modal.coordinates();
        let period = 1.0 / cfg.rigid.current_loop.rate_hz;
        // the speed range of the command
        let sp = cfg.rigid.spin.command;
        let (lo, hi) = (sp.start.min(sp.end), sp.start.max(sp.end));
        let count = ((hi - lo) / SPEED_STEP).ceil() as usize + 1;
        if count > MAX_TABLE {
            return Err(CoreError::InvalidParameter {
                what: "spin command range [rad/s]",
                value: hi - lo,
                rule: "must be at most 100,000 rad/s (the precomputed discretisations)",
            });
        }
        // two tables of Phi (2m x 2m) and Gamma (2m x m)
        let bytes = (count * 2 * (4 * m * m + 2 * m * m) * 8) as f64;
        if bytes > MAX_TABLE_BYTES {
            return Err(CoreError::InvalidParameter {
                what: "memory of the precomputed discretisations [bytes]",
                value: bytes,
                rule: "must be at most 256 MiB: keep fewer bending modes or a smaller spin range",
            });
        }
        let speeds: Vec<f64> = (0..count).map(|k| lo + SPEED_STEP * k as f64).collect();
        let (mut phi, mut gamma) = (Vec::with_capacity(count), Vec::with_capacity(count));
        let (mut phi_sub, mut gamma_sub) = (Vec::with_capacity(count), Vec::with_capacity(count));
        for &w in &speeds {
            let (p, g) = discretise(&modal, w, period)?;
            phi.push(p);
            gamma.push(g);
            let (p, g) = discretise(&modal, w, period / CONTACT_SUBSTEPS as f64)?;
            phi_sub.push(p);
            gamma_sub.push(g);
        }
        let c_backup = fe.translations(fe.backup_nodes) * &modal.modes;
        let mut disk = DMatrix::zeros(fe.dof_count(), 2);
        disk[(fe.dof(fe.disk_node, Dof::X), 0)] = 1.0;
        disk[(fe.dof(fe.disk_node, Dof::Y), 1)] = 1.0;
        let b_disk = modal.modes.transpose() * disk;
        // gravity: -g on every y translation, through the consistent mass
        let mut ry = DVector::zeros(fe.dof_count());
        let mut q0 = DVector::zeros(fe.dof_count());
        let [ox, oy] = cfg.rigid.initial_offset;
        for k in 0..fe.node_count() {
            ry[fe.dof(k, Dof::Y)] = 1.0;
            q0[fe.dof(k, Dof::X)] = ox;
            q0[fe.dof(k, Dof::Y)] = oy;
        }
        let gravity = modal.modes.transpose() * (&fe.mass * ry) * (-cfg.rigid.gravity);
        let mut x = DVector::zeros(2 * m);
        x.rows_mut(0, m)
            .copy_from(&(modal.modes.transpose() * (&fe.mass * q0)));
        let c_actuator = modal.input.transpose();
        let s_sensor = &modal.sensor * x.rows(0, m);
        let axes = Axes::new(
            &cfg.rigid.actuator,
            &cfg.rigid.current_loop,
            cfg.rigid.tau_i(),
            cfg.rigid.back_emf,
            &cfg.rigid.sensor,
            &core::array::from_fn(|k| s_sensor[k]),
        );
        let s_backup = &c_backup * x.rows(0, m);
        let c = cfg.rigid.backup.clearance;
        let contact = bearing_radii(&core::array::from_fn(|k| s_backup[k]))
            .map(|r| r >= c * (1.0 - CONTACT_TOLERANCE));
        Ok(Self {
            x_next: DVector::zeros(2 * m),
            f_modal: DVector::zeros(m),
            modal,
            speeds,
            phi,
            gamma,
            phi_sub,
            gamma_sub,
            x,
            c_actuator,
            c_backup,
            b_disk,
            gravity,
            axes,
            t: 0.0,
            period,
            angle: 0.0,
            u_last: [0.0; 4],
            force_last: [0.0; 4],
            contact,
            contact_force: [0.0; 4],
            diverged: false,
            cfg,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &FlexibleAmbConfig {
        &self.cfg
    }

    /// The modal model the plant runs.
    pub fn modal(&self) -> &ModalRotor {
        &self.modal
    }

    fn coords(&self, c: &DMatrix<f64>, velocity: bool) -> [f64; 4] {
        let m = self.modal.coordinates();
        let off = if velocity { m } else { 0 };
        core::array::from_fn(|k| (0..m).map(|j| c[(k, j)] * self.x[off + j]).sum())
    }

    /// Displacements at the actuator nodes `[x_A, x_B, y_A, y_B]` \[m\].
    pub fn actuator_displacements(&self) -> [f64; 4] {
        self.coords(&self.c_actuator, false)
    }

    /// Displacements at the sensor nodes (noise-free) \[m\].
    pub fn sensor_displacements(&self) -> [f64; 4] {
        self.coords(&self.modal.sensor, false)
    }

    /// Displacements at the backup-bearing nodes \[m\].
    pub fn backup_displacements(&self) -> [f64; 4] {
        self.coords(&self.c_backup, false)
    }

    /// Signals now, as the rigid rotor reports them: `displacement` and
    /// `velocity` at the actuator nodes, `contact` at the backup nodes.
    pub fn state(&self) -> RotorAmbState {
        RotorAmbState {
            t: self.t,
            displacement: self.actuator_displacements(),
            velocity: self.coords(&self.c_actuator, true),
            coil_current: self.axes.currents(),
            magnetic_force: self.force_last,
            external_force: core::array::from_fn(|k| self.cfg.rigid.external_force[k].at(self.t)),
            control_current: self.u_last,
            spin: self.cfg.rigid.spin.command.at(self.t),
            spin_command: self.cfg.rigid.spin.command.at(self.t),
            contact: self.contact,
            contact_force: self.contact_force,
        }
    }

    /// Whether the state became non-finite or an actuator node left the
    /// air gap.
    pub fn diverged(&self) -> bool {
        self.diverged
    }

    /// Backup-bearing contact forces at the backup nodes now \[N\]; sets
    /// the contact flags.
    fn contact_forces(&mut self) -> [f64; 4] {
        let (sb, vb) = (
            self.backup_displacements(),
            self.coords(&self.c_backup, true),
        );
        let b = self.cfg.rigid.backup;
        let mut fc = [0.0; 4];
        for (j, r) in bearing_radii(&sb).into_iter().enumerate() {
            self.contact[j] = r >= b.clearance * (1.0 - CONTACT_TOLERANCE);
            if r > b.clearance {
                let (nx, ny) = (sb[j] / r, sb[2 + j] / r);
                let vn = vb[j] * nx + vb[2 + j] * ny;
                let f = (b.stiffness * (r - b.clearance) + b.damping * vn).max(0.0);
                fc[j] = -f * nx;
                fc[2 + j] = -f * ny;
            }
        }
        self.contact_force = fc;
        fc
    }

    fn inner_step(&mut self, u: &[f64; 4], h: f64) -> bool {
        if self.diverged {
            self.t += h;
            return false;
        }
        let s = self.actuator_displacements();
        let v = self.coords(&self.c_actuator, true);
        let s_mid: [f64; 4] = core::array::from_fn(|k| s[k] + 0.5 * h * v[k]);
        self.axes
            .set_voltages(self.cfg.rigid.actuator.bias_current, u);
        let f_start = self.axes.forces(&s_mid);
        self.axes.integrate(h, &v);
        let f_end = self.axes.forces(&s_mid);
        let omega = self.cfg.rigid.spin.command.at(self.t);
        let unb =
            self.cfg.rigid.rotor.mass() * self.cfg.rigid.unbalance_eccentricity * omega * omega;
        let (cu, su) = (unb * self.angle.cos(), unb * self.angle.sin());
        for k in 0..4 {
            self.force_last[k] = 0.5 * (f_start[k] + f_end[k]);
        }
        let idx = (((omega - self.speeds[0]) / SPEED_STEP).round().max(0.0) as usize)
            .min(self.speeds.len() - 1);
        let c = self.cfg.rigid.backup.clearance;
        let near = bearing_radii(&self.backup_displacements())
            .iter()
            .any(|&r| r >= NEAR_CONTACT * c);
        let (steps, sub) = if near {
            (CONTACT_SUBSTEPS, true)
        } else {
            (1, false)
        };
        let applied: [f64; 4] = core::array::from_fn(|k| {
            self.force_last[k] + self.cfg.rigid.external_force[k].at(self.t)
        });
        for _ in 0..steps {
            let fc = self.contact_forces();
            let m = self.modal.coordinates();
            for j in 0..m {
                let mut f = self.gravity[j] + self.b_disk[(j, 0)] * cu + self.b_disk[(j, 1)] * su;
                for (k, (fa, fck)) in applied.iter().zip(&fc).enumerate() {
                    f += self.modal.input[(j, k)] * fa + self.c_backup[(k, j)] * fck;
                }
                self.f_modal[j] = f;
            }
            let (phi, gamma) = if sub {
                (&self.phi_sub[idx], &self.gamma_sub[idx])
            } else {
                (&self.phi[idx], &self.gamma[idx])
            };
            self.x_next.gemv(1.0, phi, &self.x, 0.0);
            self.x_next.gemv(1.0, gamma, &self.f_modal, 1.0);
            core::mem::swap(&mut self.x, &mut self.x_next);
        }
        let next = self.cfg.rigid.spin.command.at(self.t + h);
        self.angle = (self.angle + 0.5 * (omega + next) * h) % core::f64::consts::TAU;
        let gap = self.cfg.rigid.actuator.nominal_gap;
        let s_now = self.actuator_displacements();
        self.diverged = !(self.x.iter().all(|x| x.is_finite())
            && s_now.iter().all(|x| x.abs() < gap)
            && self.axes.finite());
        let ys = self.sensor_displacements();
        let runout = crate::rotor::runout::runout_at(&self.cfg.rigid.runout, self.angle);
        self.axes.track(&ys, &runout, h);
        self.t += h;
        self.contact[0] || self.contact[1]
    }
}

/// `(Phi, Gamma)` of the modal rotor at speed `omega` over `h`: modal
/// forces in, held.
fn discretise(modal: &ModalRotor, omega: f64, h: f64) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let m = modal.coordinates();
    let d = &modal.damping + &modal.gyroscopic * omega;
    let mut a = DMatrix::zeros(2 * m, 2 * m);
    a.view_mut((0, m), (m, m)).fill_with_identity();
    a.view_mut((m, 0), (m, m)).copy_from(&(-&modal.stiffness));
    a.view_mut((m, m), (m, m)).copy_from(&(-d));
    let mut b = DMatrix::zeros(2 * m, m);
    b.view_mut((m, 0), (m, m)).fill_with_identity();
    let ss = StateSpace::without_disturbance(a, b, DMatrix::zeros(1, 2 * m))?;
    let dt = zoh(&ContinuousLti::new(ss), h)?;
    Ok((dt.a().clone(), dt.b().clone()))
}

impl Plant for FlexibleRotorAmb {
    fn nu(&self) -> usize {
        4
    }
    fn ny(&self) -> usize {
        4
    }
    fn time(&self) -> f64 {
        self.t
    }

    fn step(&mut self, u: &DVector<f64>, dt: f64) -> PlantStatus {
        let (uc, input_rejected) = crate::rotor::four_inputs(u);
        let mut status = PlantStatus {
            input_rejected,
            ..PlantStatus::default()
        };
        self.u_last = uc;
        let Some(periods) = crate::rotor::whole_periods(dt, self.period) else {
            return status;
        };
        for _ in 0..periods {
            status.touchdown |= self.inner_step(&uc, self.period);
        }
        status.diverged = self.diverged;
        status
    }

    fn measure(&mut self, y: &mut DVector<f64>) {
        self.axes.measure(y);
    }

    /// The reduced flexible model at the commanded speed now
    /// ([`ModalRotor::lti`] with the actuator's `k_i`, `k_q`).
    fn nominal_model(&self) -> Result<ContinuousLti> {
        let p = &self.cfg.rigid.actuator;
        self.modal.lti(
            self.cfg.rigid.spin.command.at(self.t),
            p.force_current_factor,
            p.negative_stiffness,
        )
    }
}
