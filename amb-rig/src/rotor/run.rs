//! The rotor's multi-rate closed loop: the plant (rapier, coils, PI loops)
//! at the current-loop rate, a [`RotorControl`] at `controller.ts`, as in
//! the 1-DOF runner.

use std::time::Instant;

use amb_core::traits::Plant;
use amb_plants::rotor::{RotorAmb, RotorAmbConfig};
use nalgebra::DVector;
use serde::Serialize;

use super::control::RotorControl;
use crate::error::RigError;

/// One controller period of a rotor trace (SI units; arrays in the order
/// `[x_A, x_B, y_A, y_B]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RotorSample {
    /// Time \[s\].
    pub t: f64,
    /// True bearing displacements \[m\].
    pub s: [f64; 4],
    /// Estimated bearing displacements \[m\].
    pub s_hat: [f64; 4],
    /// Estimated disturbance forces \[N\].
    pub d_hat: [f64; 4],
    /// Control currents \[A\].
    pub u: [f64; 4],
    /// External loads applied \[N\].
    pub f_ext: [f64; 4],
    /// Spin speed \[rad/s\].
    pub spin: f64,
    /// On the backup bearing at A, B.
    pub contact: [bool; 2],
    /// Index of the active design in the speed grid.
    pub grid_index: usize,
}

/// A reference that moves from `from` to zero, linearly, by `ramp_end`
/// \[s\] (a lift-off trajectory), then stays at zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceRamp {
    /// Reference at `t = 0` \[m\].
    pub from: [f64; 4],
    /// End of the ramp \[s\] (0: the reference is zero throughout).
    pub ramp_end: f64,
}

impl ReferenceRamp {
    /// The centre throughout.
    pub const CENTRE: ReferenceRamp = ReferenceRamp {
        from: [0.0; 4],
        ramp_end: 0.0,
    };

    fn write(&self, t: f64, r: &mut DVector<f64>) {
        let s = if t >= self.ramp_end {
            0.0
        } else {
            1.0 - t / self.ramp_end
        };
        for k in 0..4 {
            r[k] = s * self.from[k];
        }
    }
}

/// What one rotor run produced.
#[derive(Debug, Clone)]
pub struct RotorRunResult {
    /// One sample per controller period.
    pub samples: Vec<RotorSample>,
    /// Wall time of each controller period \[ns\].
    pub solve_times_ns: Vec<f64>,
    /// First time both bearings were off their backup bearings \[s\].
    pub liftoff_at: Option<f64>,
    /// First contact with a backup bearing after lift-off \[s\], which
    /// ends the run.
    pub touchdown_at: Option<f64>,
    /// Periods in which a measurement was rejected.
    pub rejected_measurements: usize,
    /// Periods in which the fallback law acted.
    pub fallback_periods: usize,
    /// Simulated time / wall time.
    pub real_time_factor: f64,
}

/// Runs `controller` on the rotor plant `plant_cfg` for `duration` \[s\] at
/// sample time `ts` \[s\] with reference `reference`. The estimators start
/// at the first measurement, at rest. A run that starts on the backup
/// bearings is "lifted off" once neither bearing touches; the first
/// touchdown after that ends the run (a trip).
pub fn run_rotor(
    controller: &mut dyn RotorControl,
    plant_cfg: RotorAmbConfig,
    ts: f64,
    duration: f64,
    reference: ReferenceRamp,
) -> Result<RotorRunResult, RigError> {
    let mut plant = RotorAmb::new(plant_cfg)?;
    let steps = (duration / ts).round() as usize;
    let mut samples = Vec::with_capacity(steps);
    let mut solve_times_ns = Vec::with_capacity(steps);
    let (mut y, mut u, mut r) = (DVector::zeros(4), DVector::zeros(4), DVector::zeros(4));
    plant.measure(&mut y);
    controller.start_at(&[y[0], y[1], y[2], y[3]])?;
    let mut in_contact = plant.state().contact.iter().any(|&c| c);
    let mut liftoff_at = (!in_contact).then_some(0.0);
    let (mut touchdown_at, mut rejected, mut fallback) = (None, 0, 0);
    let wall = Instant::now();
    for _ in 0..steps {
        plant.measure(&mut y);
        let st = plant.state();
        reference.write(st.t, &mut r);
        let start = Instant::now();
        let status = controller.step(&r, &y, st.spin, &mut u);
        solve_times_ns.push(start.elapsed().as_nanos() as f64);
        rejected += usize::from(status.measurement_rejected);
        fallback += usize::from(status.fallback_used);
        samples.push(RotorSample {
            t: st.t,
            s: st.displacement,
            s_hat: controller.displacement_estimate(),
            d_hat: controller.disturbance_estimate(),
            u: [u[0], u[1], u[2], u[3]],
            f_ext: st.external_force,
            spin: st.spin,
            contact: st.contact,
            grid_index: status.grid_index,
        });
        plant.step(&u, ts);
        let contact = plant.state().contact.iter().any(|&c| c);
        if liftoff_at.is_none() && !contact {
            liftoff_at = Some(plant.time());
        } else if liftoff_at.is_some() && contact && !in_contact {
            // a touchdown trips the machine: the run ends, as on the 1-DOF rig
            touchdown_at = Some(plant.time());
            break;
        }
        in_contact = contact;
    }
    let elapsed = wall.elapsed().as_secs_f64().max(1e-9);
    Ok(RotorRunResult {
        real_time_factor: plant.time() / elapsed,
        samples,
        solve_times_ns,
        liftoff_at,
        touchdown_at,
        rejected_measurements: rejected,
        fallback_periods: fallback,
    })
}
