//! The nonlinear 1-DOF AMB plant: eq (2) force, coils, PI current loops,
//! touchdown stops, sensor, disturbance schedules.

use amb_core::model::ContinuousLti;
use amb_core::traits::{Plant, PlantStatus};
use amb_core::Result;
use nalgebra::DVector;

use super::actuator::ElectromagnetPair;
use super::config::{OneDofConfig, SensorFaultKind};
use super::mechanics::{apply_stops, for_each_period, held_input, rk4};
use super::sensor::DisplacementSensor;
use crate::channel::ActuatorChannel;

/// A snapshot of the plant's internal signals (for traces), SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OneDofState {
    /// Time \[s\].
    pub t: f64,
    /// Displacement `q` \[m\].
    pub q: f64,
    /// Velocity `v` \[m/s\].
    pub v: f64,
    /// Current of the `+q` electromagnet \[A\].
    pub i1: f64,
    /// Current of the `-q` electromagnet \[A\].
    pub i2: f64,
    /// Magnetic force \[N\].
    pub magnetic_force: f64,
    /// External force applied \[N\].
    pub external_force: f64,
    /// Disturbance current applied \[A\].
    pub disturbance_current: f64,
    /// Plant bias current \[A\].
    pub bias_current: f64,
    /// Control current reference last applied \[A\].
    pub control_current: f64,
}

/// The paper's rig in simulation (Section 2, Fig. 2): a mass between two
/// electromagnets in differential driving mode. The controller's input is
/// the control-current reference `i_c` \[A\]; each coil's reference is
/// `max(i0 +- (i_c + i_d), 0)`, tracked by a PI loop at `rate_hz` through an
/// H-bridge limited to `+-v_max`; the coils obey `L di/dt = V - R i -+ k_m v/2`
/// with currents that cannot reverse; the mass obeys `m dv/dt = f_m + f_d`
/// (eq 1) with `f_m` from eq (2), between stops at `+-clearance`. Integration
/// is RK4 with the voltages held over each current-loop period.
///
/// [`Plant::step`] allocates nothing and never panics on a non-finite input
/// (it applies `i_c = 0` and reports it).
#[derive(Debug, Clone)]
pub struct OneDofAmb {
    cfg: OneDofConfig,
    channel: ActuatorChannel,
    sensor: DisplacementSensor,
    /// `[q, v, i1, i2]`.
    x: [f64; 4],
    t: f64,
    period: f64,
    u_last: f64,
    /// Last sample delivered outside a fault window \[m\].
    last_good: f64,
    /// The state became non-finite once (sticky; the state is the last
    /// finite one).
    diverged: bool,
}

impl OneDofAmb {
    /// Builds the plant at rest at `initial_displacement`, coils at the bias
    /// current, integrators preset to the bias voltage `R i0`.
    pub fn new(cfg: OneDofConfig) -> Result<Self> {
        cfg.validate()?;
        let period = 1.0 / cfg.current_loop.rate_hz;
        let i0 = cfg.bias_at(0.0).max(0.0);
        let channel = ActuatorChannel::new(
            &cfg.params,
            &cfg.current_loop,
            cfg.tau_i(),
            cfg.back_emf,
            i0,
        );
        let mut sensor = DisplacementSensor::new(cfg.sensor);
        sensor.reset(cfg.initial_displacement);
        Ok(Self {
            channel,
            sensor,
            x: [cfg.initial_displacement, 0.0, i0, i0],
            t: 0.0,
            period,
            u_last: 0.0,
            last_good: cfg.initial_displacement,
            diverged: false,
            cfg,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &OneDofConfig {
        &self.cfg
    }

    /// The electromagnet pair's force law.
    pub fn actuator(&self) -> &ElectromagnetPair {
        &self.channel.pair
    }

    /// Internal signals now.
    pub fn state(&self) -> OneDofState {
        let [q, v, i1, i2] = self.x;
        OneDofState {
            t: self.t,
            q,
            v,
            i1,
            i2,
            magnetic_force: self.channel.force([i1, i2], q),
            external_force: self.cfg.external_force.at(self.t),
            disturbance_current: self.cfg.disturbance_current.at(self.t),
            bias_current: self.cfg.bias_at(self.t),
            control_current: self.u_last,
        }
    }

    /// Whether the state became non-finite (and was held at its last finite
    /// value): see [`PlantStatus::diverged`].
    pub fn diverged(&self) -> bool {
        self.diverged
    }

    /// One current-loop period of length `h` \[s\] with control current `u` \[A\].
    fn inner_step(&mut self, u: f64, h: f64) -> bool {
        if self.diverged {
            self.t += h;
            return false;
        }
        let before = self.x;
        let t = self.t;
        let cfg = &self.cfg;
        let i0 = cfg.bias_at(t).max(0.0);
        let i_c = u + cfg.disturbance_current.at(t);
        let volts = self.channel.voltages(i0, i_c, [self.x[2], self.x[3]]);
        let f_d = cfg.external_force.at(t);
        let inv_m = 1.0 / cfg.params.mass;
        let (channel, l0, q0) = (
            self.channel,
            cfg.params.coil_inductance,
            cfg.params.nominal_gap,
        );
        let gap_dep = cfg.gap_dependent_inductance;
        let inv_l0 = 1.0 / l0;
        let inv_l0_q0 = 1.0 / (l0 * q0);
        let clearance = cfg.clearance;
        let open_coil = cfg.open_coil;
        let hs = h / cfg.substeps as f64;
        let mut touched = false;
        for _ in 0..cfg.substeps {
            rk4(&mut self.x, hs, |s| {
                let [q, v, i1, i2] = *s;
                // 1/L = gap / (L0 q0) with L = L0 q0 / gap
                let (il1, il2) = if gap_dep {
                    ((q0 - q) * inv_l0_q0, (q0 + q) * inv_l0_q0)
                } else {
                    (inv_l0, inv_l0)
                };
                let [di1, di2] = channel.di_dt(volts, [i1, i2], v, [il1, il2]);
                [v, (channel.force([i1, i2], q) + f_d) * inv_m, di1, di2]
            });
            [self.x[2], self.x[3]] = ActuatorChannel::clamp([self.x[2], self.x[3]]);
            if let Some((coil, from)) = open_coil {
                if t >= from {
                    self.x[2 + coil] = 0.0;
                }
            }
            let (mut q, mut v) = (self.x[0], self.x[1]);
            touched |= apply_stops(&mut q, &mut v, clearance);
            self.x[0] = q;
            self.x[1] = v;
        }
        if !self.x.iter().all(|v| v.is_finite()) {
            self.x = before;
            self.diverged = true;
        }
        self.sensor.track(self.x[0], h);
        self.t += h;
        touched
    }
}

impl Plant for OneDofAmb {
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
        self.u_last = ic;
        status.touchdown = for_each_period(dt, self.period, |h| self.inner_step(ic, h));
        status.diverged = self.diverged;
        status
    }

    fn measure(&mut self, y: &mut DVector<f64>) {
        let sample = self.sensor.sample();
        let t = self.t;
        let fault = self
            .cfg
            .sensor_faults
            .iter()
            .find(|f| t >= f.start && t < f.end)
            .map(|f| f.kind);
        let value = match fault {
            None => {
                self.last_good = sample;
                sample
            }
            Some(SensorFaultKind::NonFinite) => f64::NAN,
            Some(SensorFaultKind::Stuck) => self.last_good,
            Some(SensorFaultKind::Spike(v)) => v,
        };
        // an empty `y` receives nothing (no panic in the public API)
        if let Some(out) = y.get_mut(0) {
            *out = value;
        }
    }

    fn nominal_model(&self) -> Result<ContinuousLti> {
        self.cfg.params.linear_model()
    }
}
