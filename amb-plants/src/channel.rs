//! The actuator channel shared by every AMB axis of every plant here: an
//! electromagnet pair in differential driving mode (eq 2), its two coils
//! and their PI current loops behind H-bridges (Section 2 and 4.1).

use crate::one_dof::{
    Coil, CurrentLoopParams, ElectromagnetPair, OneDofParams, PiCurrentController,
};

/// One actuator channel. The plant owns the coil currents `i = [i_+, i_-]`
/// \[A\] (the `+q` side magnet first) and integrates them with whatever else
/// it integrates; the channel supplies, once per current-loop period, the
/// H-bridge voltages ([`voltages`](Self::voltages)) and, inside the
/// integrator, the coil equations
/// `L di/dt = V - R i -+ k_m v / 2` ([`di_dt`](Self::di_dt)) and the force
/// of eq (2) ([`force`](Self::force)).
///
/// Differential driving: the coil references are `max(i0 +- i_c, 0)`, so
/// beyond `|i_c| = i0` one magnet is off. Currents cannot reverse (the
/// drive's diodes clamp them at zero: [`clamp`](Self::clamp)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorChannel {
    /// The force law of the pair.
    pub pair: ElectromagnetPair,
    /// The coils' electrical equation.
    pub coil: Coil,
    pi: [PiCurrentController; 2],
    /// Back-EMF factor in use \[V s/m\] (0 with the back-EMF off).
    km: f64,
}

impl ActuatorChannel {
    /// The channel of the electromagnet `params` with PI loops `current_loop`
    /// (integral time `tau_i` \[s\]), back-EMF on or off, integrators preset to
    /// the bias voltage `R i0` for the starting bias `i0` \[A\].
    pub fn new(
        params: &OneDofParams,
        current_loop: &CurrentLoopParams,
        tau_i: f64,
        back_emf: bool,
        i0: f64,
    ) -> Self {
        let period = 1.0 / current_loop.rate_hz;
        let mut pi = PiCurrentController::new(current_loop.kp, tau_i, period, current_loop.v_max);
        pi.preset(params.coil_resistance * i0);
        Self {
            pair: ElectromagnetPair::new(params),
            coil: Coil {
                resistance: params.coil_resistance,
                inductance: params.coil_inductance,
            },
            pi: [pi; 2],
            km: if back_emf {
                params.back_emf_factor
            } else {
                0.0
            },
        }
    }

    /// One current-loop period: the references of differential driving for
    /// bias `i0` and control current `i_c` \[A\], tracked by the two PI loops
    /// from the coil currents `i` \[A\]; returns the H-bridge voltages \[V\].
    #[inline]
    pub fn voltages(&mut self, i0: f64, i_c: f64, i: [f64; 2]) -> [f64; 2] {
        let (r1, r2) = ElectromagnetPair::differential(i0, i_c);
        [self.pi[0].update(r1, i[0]), self.pi[1].update(r2, i[1])]
    }

    /// `di/dt` of both coils \[A/s\] for the held voltages `v` \[V\], currents
    /// `i` \[A\], the axis velocity `velocity` \[m/s\] (back-EMF `+-k_m v/2`)
    /// and the coils' inverse inductances `inv_l` \[1/H\].
    #[inline]
    pub fn di_dt(&self, v: [f64; 2], i: [f64; 2], velocity: f64, inv_l: [f64; 2]) -> [f64; 2] {
        let emf = 0.5 * self.km * velocity;
        [
            self.coil.di_dt(v[0], i[0], emf, inv_l[0]),
            self.coil.di_dt(v[1], i[1], -emf, inv_l[1]),
        ]
    }

    /// Magnetic force \[N\] of eq (2) for coil currents `i` \[A\] at
    /// displacement `q` \[m\], positive towards `+q`.
    #[inline]
    pub fn force(&self, i: [f64; 2], q: f64) -> f64 {
        self.pair.force(i[0], i[1], q)
    }

    /// Currents after an integration step, clamped at zero.
    #[inline]
    pub fn clamp(i: [f64; 2]) -> [f64; 2] {
        [i[0].max(0.0), i[1].max(0.0)]
    }

    /// The two PI loops (`+q` side first).
    pub fn current_loops(&self) -> &[PiCurrentController; 2] {
        &self.pi
    }
}
