//! The flexible AMB rotor plant: no allocation in a step, bad inputs
//! refused, a rotor at rest on its backup bearings stays there.

use amb_core::alloc_count::{allocations, CountingAllocator};
use amb_core::traits::Plant;
use amb_plants::flexible::{FlexibleAmbConfig, FlexibleRotorAmb};
use nalgebra::DVector;

#[global_allocator]
static ALLOC: CountingAllocator = CountingAllocator;

fn at_rest() -> FlexibleRotorAmb {
    let mut cfg = FlexibleAmbConfig::default();
    cfg.rigid.initial_offset = [0.0, -cfg.rigid.backup.clearance];
    FlexibleRotorAmb::new(cfg).unwrap()
}

/// With no control current the magnets' negative stiffness and gravity
/// press the rotor onto its backup bearings: it settles there (the
/// contact substeps keep the stiff contact stable), in contact at both,
/// the contact forces carrying the weight, and no step allocates.
#[test]
fn rests_on_the_backup_bearings_without_allocating() {
    let mut p = at_rest();
    let u = DVector::zeros(4);
    let mut y = DVector::zeros(4);
    assert!(!p.step(&u, 2e-4).diverged);
    let before = allocations();
    for _ in 0..2500 {
        let st = p.step(&u, 2e-4);
        assert!(!st.diverged && !st.input_rejected);
        p.measure(&mut y);
    }
    assert_eq!(allocations(), before);
    let s = p.state();
    assert_eq!(s.contact, [true, true]);
    let m = 7850.0 * std::f64::consts::PI * (0.015f64.powi(2) * 0.4 + 0.075f64.powi(2) * 0.03);
    // the contact carries the weight and the magnets' pull, upwards
    let up = s.contact_force[2] + s.contact_force[3];
    assert!(up > m * 9.81, "{:?}", s.contact_force);
    let c = p.config().rigid.backup.clearance;
    for b in p.backup_displacements()[2..].iter() {
        assert!((b + c).abs() < 0.05 * c, "{b}");
    }
}

#[test]
fn non_finite_inputs_are_rejected() {
    let mut p = at_rest();
    let st = p.step(&DVector::from_element(4, f64::NAN), 2e-4);
    assert!(st.input_rejected && !st.diverged);
    let st = p.step(
        &DVector::from_column_slice(&[0.0, f64::INFINITY, 0.0, 0.0]),
        2e-4,
    );
    assert!(st.input_rejected);
    assert!(p.actuator_displacements().iter().all(|x| x.is_finite()));
    // a short input vector is treated as missing entries
    assert!(p.step(&DVector::zeros(2), 2e-4).input_rejected);
}
