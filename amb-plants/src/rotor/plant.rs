//! The 4-DOF AMB plant: the rapier rotor between four electromagnet pairs.

use amb_core::model::ContinuousLti;
use amb_core::traits::{Plant, PlantStatus};
use amb_core::Result;
use nalgebra::DVector;

use super::axes::Axes;
use super::config::RotorAmbConfig;
use super::linear::RotorModel;
use super::rapier_body::RapierRotor;

/// Most rapier substeps per physics step (bounds the work per step).
pub(crate) const MAX_SUBSTEPS: usize = 256;

/// The four control currents of `u` \[A\], a non-finite or missing entry
/// replaced by 0, and whether any was (the input is then rejected).
pub(crate) fn four_inputs(u: &DVector<f64>) -> ([f64; 4], bool) {
    let mut rejected = false;
    let uc = core::array::from_fn(|k| {
        let v = u.get(k).copied().unwrap_or(f64::NAN);
        if v.is_finite() {
            v
        } else {
            rejected = true;
            0.0
        }
    });
    (uc, rejected)
}

/// How many whole periods of length `period` \[s\] a step of `dt` \[s\]
/// advances (at least one), `None` for a non-finite or non-positive `dt`.
pub(crate) fn whole_periods(dt: f64, period: f64) -> Option<u64> {
    (dt.is_finite() && dt > 0.0).then(|| ((dt / period).round() as u64).max(1))
}

/// Radial displacements at bearings A and B \[m\] from the bearing
/// displacements `[x_A, x_B, y_A, y_B]` \[m\].
#[inline]
pub fn bearing_radii(s: &[f64; 4]) -> [f64; 2] {
    [s[0].hypot(s[2]), s[1].hypot(s[3])]
}

/// A snapshot of the rotor plant's signals (for traces), SI units; arrays
/// over the axes are in the order `[x_A, x_B, y_A, y_B]`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RotorAmbState {
    /// Time \[s\].
    pub t: f64,
    /// Bearing displacements \[m\].
    pub displacement: [f64; 4],
    /// Bearing velocities \[m/s\].
    pub velocity: [f64; 4],
    /// Coil currents: `[axis][0]` the `+` side magnet, `[axis][1]` the `-`
    /// side \[A\].
    pub coil_current: [[f64; 2]; 4],
    /// Magnetic forces \[N\].
    pub magnetic_force: [f64; 4],
    /// External loads applied \[N\].
    pub external_force: [f64; 4],
    /// Control currents last applied \[A\].
    pub control_current: [f64; 4],
    /// Spin speed \[rad/s\].
    pub spin: f64,
    /// Commanded spin speed \[rad/s\].
    pub spin_command: f64,
    /// Whether bearing A, B is on its backup bearing.
    pub contact: [bool; 2],
    /// Backup-bearing contact forces \[N\].
    pub contact_force: [f64; 4],
}

/// A horizontal rigid rotor (rapier3d-f64 body, gravity along `-y`) levitated
/// by four electromagnet pairs, x and y at bearings A and B, each the
/// paper's actuator model: eq (2) force in differential mode with
/// switch-off, coils `L0 di/dt = V - R i -+ k_m v / 2` with currents that
/// cannot reverse, discrete PI current loops at `current_loop.rate_hz`
/// through H-bridges limited to `+-v_max`, displacement sensors in the
/// bearing planes. The spin is driven by a torque-limited speed loop; the
/// backup bearings are a radial clearance with a stiff damped contact.
///
/// The coil currents are integrated by RK4 over each current-loop period
/// with the voltages held and the bearing motion of the physics step under
/// way (the displacement predicted at its midpoint, `s + v dt/2`, which
/// makes the held force second-order accurate). A physics step spans
/// `physics_step_periods` current-loop periods (default 2: 100 us) and
/// applies the mean of the periods' eq (2) forces at the bearing points;
/// rapier splits it into at least `solver_iterations` substeps (default 8:
/// 12.5 us), more at speed so that `Omega h_sub <= max_substep_spin_angle`.
///
/// [`Plant::step`] advances whole current-loop periods (`dt` is rounded to
/// a multiple of `1 / rate_hz`, at least one). [`Plant::nominal_model`] is
/// the model at the commanded speed now.
///
/// The input is the four control-current references `[x_A, x_B, y_A, y_B]`
/// \[A\]; the output the four sensor readings \[m\]. [`Plant::step`] never
/// panics on a non-finite input (it applies zero control current on that
/// axis and reports it), and its own code allocates nothing; rapier's step
/// allocates one small vector (its list of modified bodies), which the
/// tests bound by the number of rapier steps. A touchdown is reported in
/// the status; the backup bearings hold the rotor.
pub struct RotorAmb {
    cfg: RotorAmbConfig,
    body: RapierRotor,
    axes: Axes,
    t: f64,
    period: f64,
    u_last: [f64; 4],
    force_last: [f64; 4],
    contact: [bool; 2],
    contact_force: [f64; 4],
    /// Current-loop periods done in the physics step under way.
    pending: usize,
    /// Bearing displacements predicted at its midpoint, velocities at its
    /// start.
    block_s: [f64; 4],
    block_v: [f64; 4],
    /// Sum of the periods' magnetic forces in it \[N\].
    force_sum: [f64; 4],
    /// The body or a coil current became non-finite (sticky: the plant
    /// stops advancing its dynamics).
    diverged: bool,
}

impl core::fmt::Debug for RotorAmb {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("RotorAmb")
            .field("t", &self.t)
            .field("body", &self.body)
            .finish_non_exhaustive()
    }
}

impl RotorAmb {
    /// Builds the plant at `initial_offset`, spinning at the commanded
    /// speed at `t = 0`, coils at the bias current, integrators preset to the
    /// bias voltage `R i0`.
    pub fn new(cfg: RotorAmbConfig) -> Result<Self> {
        cfg.validate()?;
        let period = 1.0 / cfg.current_loop.rate_hz;
        let dt = period * cfg.physics_step_periods as f64;
        let body = RapierRotor::new(
            &cfg.rotor,
            cfg.spin.command.at(0.0),
            dt,
            cfg.gravity,
            cfg.initial_offset,
            [0.0, 0.0],
            cfg.unbalance_eccentricity,
        )?
        .with_solver_iterations(cfg.solver_iterations);
        let s = body.displacements();
        let c = cfg.backup.clearance;
        let contact = bearing_radii(&s).map(|r| r >= c);
        let axes = Axes::new(
            &cfg.actuator,
            &cfg.current_loop,
            cfg.tau_i(),
            cfg.back_emf,
            &cfg.sensor,
            &s,
        );
        Ok(Self {
            body,
            axes,
            t: 0.0,
            period,
            u_last: [0.0; 4],
            force_last: [0.0; 4],
            contact,
            contact_force: [0.0; 4],
            pending: 0,
            block_s: s,
            block_v: [0.0; 4],
            force_sum: [0.0; 4],
            diverged: false,
            cfg,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &RotorAmbConfig {
        &self.cfg
    }

    /// Whether the body or a coil current became non-finite, or a bearing
    /// moved beyond the magnetic air gap (the backup bearings failed to
    /// hold it): see [`PlantStatus::diverged`].
    pub fn diverged(&self) -> bool {
        self.diverged
    }

    /// The rapier body.
    pub fn body(&self) -> &RapierRotor {
        &self.body
    }

    /// The nominal linear model at spin speed `omega` \[rad/s\]: the 4-DOF
    /// rigid-rotor equations in bearing coordinates with every axis's
    /// linearised actuator (`k_i`, `k_q` of [`RotorAmbConfig::actuator`]).
    pub fn model_at(&self, omega: f64) -> Result<RotorModel> {
        self.cfg.model_at(omega)
    }

    /// Signals now.
    pub fn state(&self) -> RotorAmbState {
        RotorAmbState {
            t: self.t,
            displacement: self.body.displacements(),
            velocity: self.body.velocities(),
            coil_current: self.axes.currents(),
            magnetic_force: self.force_last,
            external_force: core::array::from_fn(|k| self.cfg.external_force[k].at(self.t)),
            control_current: self.u_last,
            spin: self.body.spin(),
            spin_command: self.cfg.spin.command.at(self.t),
            contact: self.contact,
            contact_force: self.contact_force,
        }
    }

    /// Contact forces of the backup bearings at displacements `s` and
    /// velocities `v` \[N\]; sets `self.contact`.
    fn contact_forces(&mut self, s: &[f64; 4], v: &[f64; 4]) -> [f64; 4] {
        let b = self.cfg.backup;
        let mut f = [0.0; 4];
        for (j, r) in bearing_radii(s).into_iter().enumerate() {
            // bearing j: x at index j, y at index 2 + j
            let (x, y) = (s[j], s[2 + j]);
            self.contact[j] = r >= b.clearance;
            if r > b.clearance {
                let (nx, ny) = (x / r, y / r);
                let vn = v[j] * nx + v[2 + j] * ny;
                // compressive only: the backup bearing pushes, never pulls
                let fn_ = (b.stiffness * (r - b.clearance) + b.damping * vn).max(0.0);
                f[j] = -fn_ * nx;
                f[2 + j] = -fn_ * ny;
            }
        }
        f
    }

    /// One current-loop period of length `h` with control currents `u`:
    /// the PI loops and coils advance against the bearing motion held at
    /// the start of the current physics step; every `physics_step_periods`
    /// periods rapier advances the body by one physics step under the mean
    /// magnetic force of those periods, the contact forces, the loads and
    /// the drive torque.
    fn inner_step(&mut self, u: &[f64; 4], h: f64) -> bool {
        if self.diverged {
            self.t += h;
            return false;
        }
        if self.pending == 0 {
            // forces of the step are evaluated at its predicted midpoint
            let half = 0.5 * h * self.cfg.physics_step_periods as f64;
            let (s0, v0) = (self.body.displacements(), self.body.velocities());
            self.block_s = core::array::from_fn(|k| s0[k] + half * v0[k]);
            self.block_v = v0;
            self.force_sum = [0.0; 4];
        }
        let (s, vel) = (self.block_s, self.block_v);
        self.axes.set_voltages(self.cfg.actuator.bias_current, u);
        let f_start = self.axes.forces(&s);
        self.axes.integrate(h, &vel);
        let f_end = self.axes.forces(&s);
        for k in 0..4 {
            self.force_last[k] = 0.5 * (f_start[k] + f_end[k]);
            self.force_sum[k] += self.force_last[k];
        }
        self.pending += 1;
        let periods = self.cfg.physics_step_periods;
        let mut touched = false;
        if self.pending == periods {
            // the step's loads, contact and drive torque at its start
            let t0 = self.t + h - periods as f64 * h;
            let fc = self.contact_forces(&s, &vel);
            self.contact_force = fc;
            touched = self.contact[0] || self.contact[1];
            let f: [f64; 4] = core::array::from_fn(|k| {
                self.force_sum[k] / periods as f64 + fc[k] + self.cfg.external_force[k].at(t0)
            });
            let drive = &self.cfg.spin;
            let ip = self.cfg.rotor.polar_inertia();
            let spin = self.body.spin();
            let torque = (ip * drive.bandwidth * (drive.command.at(t0) - spin))
                .clamp(-drive.max_torque, drive.max_torque);
            // substeps for the spin: Omega h_sub <= max_substep_spin_angle
            let angle = spin.abs() * self.body.dt() / self.cfg.max_substep_spin_angle;
            let substeps = if angle.is_finite() {
                (angle.ceil() as usize).clamp(self.cfg.solver_iterations, MAX_SUBSTEPS)
            } else {
                MAX_SUBSTEPS
            };
            self.body.set_solver_iterations(substeps);
            self.body.step_with_torque(f, torque);
            self.pending = 0;
        }
        let s_now = self.body.displacements();
        let v_now = self.body.velocities();
        // beyond the magnetic air gap the rotor would be inside the
        // magnets: the contact model has failed, and so has the run
        let gap = self.cfg.actuator.nominal_gap;
        self.diverged = !(s_now.iter().chain(&v_now).all(|x| x.is_finite())
            && s_now.iter().all(|x| x.abs() < gap)
            && self.axes.finite());
        // the body turns by its spin over the periods since its last step
        let theta = self.body.spin_angle() + self.body.spin() * (self.pending as f64 * h);
        let runout = super::runout::runout_at(&self.cfg.runout, theta);
        self.axes.track(&s_now, &runout, h);
        self.t += h;
        touched
    }
}

impl Plant for RotorAmb {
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
        let (uc, input_rejected) = four_inputs(u);
        let mut status = PlantStatus {
            input_rejected,
            ..PlantStatus::default()
        };
        self.u_last = uc;
        // whole current-loop periods (rapier's step is fixed)
        let Some(periods) = whole_periods(dt, self.period) else {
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

    fn nominal_model(&self) -> Result<ContinuousLti> {
        Ok(self.model_at(self.cfg.spin.command.at(self.t))?.lti)
    }
}
