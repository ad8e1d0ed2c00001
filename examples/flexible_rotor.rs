//! The flexible-model OF-MPC on the finite-element rotor, composed from the
//! library crates without the `amb-rig` shell: the rotor's designs come from
//! `amb::rotor::RotorControlSpec` (rigid-body modes plus the first two
//! bending modes of each plane, current loops in the model, one design per
//! 1000 rpm up to 30,000 rpm), the plant is `FlexibleRotorAmb` (rigid-body
//! modes and four bending modes per plane between the same actuators, coils
//! and PI loops), the loop is the library's `closed_loop::run`. The rotor
//! starts at rest on its backup bearings and is lifted to the centre along
//! a 0.1 s reference ramp; the run checks that it stays clear of the backup
//! bearings and ends centred within 5 um.
//!
//! Run: `cargo run --release --example flexible_rotor`

use amb::core::closed_loop::{self, Observer, Period};
use amb::core::traits::{Control, Plant, PlantStatus};
use amb::plants::flexible::FlexibleRotorAmb;
use amb::plants::rotor::RotorAmbConfig;
use amb::rotor::{FlexDesign, RotorControlSpec};
use nalgebra::DVector;

/// Lift-off ramp \[s\] and run length \[s\].
const RAMP: f64 = 0.1;
const DURATION: f64 = 0.25;

/// The lift-off reference, the measured speed (at rest), and what the run
/// shows: the largest bearing displacement after the ramp and any contact.
struct LiftOff {
    from: [f64; 4],
    last: [f64; 4],
    contact_after_ramp: bool,
}

impl Observer<FlexibleRotorAmb> for LiftOff {
    fn reference(&mut self, plant: &FlexibleRotorAmb, r: &mut DVector<f64>) -> Option<f64> {
        let t = plant.time();
        let scale = (1.0 - t / RAMP).max(0.0);
        for k in 0..4 {
            r[k] = scale * self.from[k];
        }
        Some(plant.state().spin)
    }

    fn period(&mut self, _p: &Period<'_, FlexibleRotorAmb>) {}

    fn stepped(&mut self, plant: &FlexibleRotorAmb, status: PlantStatus) -> bool {
        let st = plant.state();
        self.last = st.displacement;
        if st.t > 1.5 * RAMP && st.contact.iter().any(|&c| c) {
            self.contact_after_ramp = true;
        }
        !status.diverged
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let spec = RotorControlSpec::default();
    let mut controller = spec.flexible_controller(FlexDesign::FlexibleModel)?;
    println!(
        "flexible-model OF-MPC: {} states per design, {} designs",
        controller.dims().nx,
        spec.speed_grid_rpm.len()
    );

    let mut rigid = RotorAmbConfig::default();
    let c = rigid.backup.clearance;
    rigid.initial_offset = [0.0, -c]; // resting on the backup bearings
    let mut plant = FlexibleRotorAmb::new(spec.flexible_plant(rigid))?;

    // start the estimate at the measured position
    let mut y = DVector::zeros(4);
    plant.measure(&mut y);
    let mut x0 = DVector::zeros(controller.dims().nx);
    x0.rows_mut(0, 4).copy_from(&y);
    controller.reset(&x0, &DVector::zeros(controller.dims().nd))?;

    let mut obs = LiftOff {
        from: [0.0, 0.0, -c, -c],
        last: [f64::NAN; 4],
        contact_after_ramp: false,
    };
    let ts = spec.ts();
    closed_loop::try_run(
        &mut plant,
        &mut controller,
        ts,
        (DURATION / ts).round() as usize,
        &mut obs,
    )?;
    let off = obs.last.iter().fold(0.0f64, |m, s| m.max(s.abs()));
    println!(
        "after {DURATION} s: largest bearing displacement {:.3} um (clearance {:.0} um)",
        off * 1e6,
        c * 1e6
    );
    if obs.contact_after_ramp || off.is_nan() || off >= 5e-6 {
        return Err("the flexible rotor did not levitate centred".into());
    }
    Ok(())
}
