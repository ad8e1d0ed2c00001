//! The four bearing axes `[x_A, x_B, y_A, y_B]` of a rotor plant, each an
//! actuator channel (electromagnet pair, coils, PI current loops) with its
//! coil currents and displacement sensor: what the rigid and the flexible
//! rotor plants share.

use nalgebra::DVector;

use crate::channel::ActuatorChannel;
use crate::one_dof::{CurrentLoopParams, DisplacementSensor, OneDofParams, SensorParams};

/// Smallest air gap used in eq (2), as a fraction of `q0`.
const GAP_FLOOR: f64 = 0.25;

#[derive(Debug, Clone)]
struct Axis {
    channel: ActuatorChannel,
    /// Coil currents `[+, -]` \[A\].
    i: [f64; 2],
    /// Voltages held over the current-loop period \[V\].
    v: [f64; 2],
    sensor: DisplacementSensor,
}

/// The four axes.
#[derive(Debug, Clone)]
pub(crate) struct Axes([Axis; 4]);

impl Axes {
    /// Coils at the bias current, integrators preset to the bias voltage
    /// `R i0`; axis `k`'s sensor seeded `sensor.seed + k`, reading `s0[k]`
    /// \[m\].
    pub(crate) fn new(
        p: &OneDofParams,
        current_loop: &CurrentLoopParams,
        tau_i: f64,
        back_emf: bool,
        sensor: &SensorParams,
        s0: &[f64; 4],
    ) -> Self {
        let i0 = p.bias_current;
        let channel = ActuatorChannel::new(p, current_loop, tau_i, back_emf, i0);
        Self(core::array::from_fn(|k| {
            let mut s = DisplacementSensor::new(SensorParams {
                seed: sensor.seed.wrapping_add(k as u64),
                ..*sensor
            });
            s.reset(s0[k]);
            Axis {
                channel,
                i: [i0; 2],
                v: [p.coil_resistance * i0; 2],
                sensor: s,
            }
        }))
    }

    /// Coil currents \[A\].
    pub(crate) fn currents(&self) -> [[f64; 2]; 4] {
        core::array::from_fn(|k| self.0[k].i)
    }

    /// The PI loops' voltages for control currents `u` \[A\] about the
    /// bias `i0` \[A\], held over the next period.
    pub(crate) fn set_voltages(&mut self, i0: f64, u: &[f64; 4]) {
        for (ax, &uk) in self.0.iter_mut().zip(u) {
            ax.v = ax.channel.voltages(i0, uk, ax.i);
        }
    }

    /// Magnetic forces at displacements `s` \[m\] \[N\]. The displacement in
    /// eq (2) is limited to `q0 - GAP_FLOOR q0`: the backup bearings keep
    /// the rotor well inside that, and the limit keeps the force finite if
    /// a contact is overrun.
    pub(crate) fn forces(&self, s: &[f64; 4]) -> [f64; 4] {
        core::array::from_fn(|k| {
            let ax = &self.0[k];
            let limit = ax.channel.pair.gap * (1.0 - GAP_FLOOR);
            ax.channel.force(ax.i, s[k].clamp(-limit, limit))
        })
    }

    /// The coil currents over one period `h` \[s\] (RK4, the voltages held,
    /// the axes moving at `velocity` \[m/s\], back-EMF).
    pub(crate) fn integrate(&mut self, h: f64, velocity: &[f64; 4]) {
        for (ax, &vk) in self.0.iter_mut().zip(velocity) {
            let inv_l = 1.0 / ax.channel.coil.inductance;
            let (channel, volts) = (ax.channel, ax.v);
            let mut x = ax.i;
            crate::one_dof::rk4(&mut x, h, |c| channel.di_dt(volts, *c, vk, [inv_l; 2]));
            ax.i = ActuatorChannel::clamp(x);
        }
    }

    /// Whether every coil current is finite.
    pub(crate) fn finite(&self) -> bool {
        self.0.iter().all(|ax| ax.i.iter().all(|i| i.is_finite()))
    }

    /// The sensors follow the displacements `s` plus the runout `runout`
    /// under them \[m\] over `h` \[s\] (a non-finite displacement is
    /// skipped).
    pub(crate) fn track(&mut self, s: &[f64; 4], runout: &[f64; 4], h: f64) {
        for ((ax, &sk), &rk) in self.0.iter_mut().zip(s).zip(runout) {
            if sk.is_finite() {
                ax.sensor.track(sk + rk, h);
            }
        }
    }

    /// The sensor readings into `y` (as many as it holds) \[m\].
    pub(crate) fn measure(&mut self, y: &mut DVector<f64>) {
        for (k, ax) in self.0.iter_mut().enumerate() {
            if let Some(slot) = y.get_mut(k) {
                *slot = ax.sensor.sample();
            }
        }
    }
}
