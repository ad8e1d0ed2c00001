//! One 50 us step of the nonlinear 1-DOF plant: mechanics, both coils and
//! both PI current loops (one current-loop period, RK4).
//!
//! And one controller period of the flexible rotor.
//!
//! Run: `cargo bench -p amb-plants --bench plant_step`

use std::hint::black_box;

use amb_core::traits::Plant;
use amb_plants::one_dof::{OneDofAmb, OneDofConfig};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::DVector;

fn bench(c: &mut Criterion) {
    let mut plant = OneDofAmb::new(OneDofConfig::default()).unwrap();
    let u = DVector::from_element(1, 0.0);
    c.bench_function("one_dof_amb/step_50us", |b| {
        b.iter(|| black_box(plant.step(black_box(&u), 50e-6)))
    });
    let mut y = DVector::zeros(1);
    c.bench_function("one_dof_amb/measure", |b| {
        b.iter(|| {
            plant.measure(&mut y);
            black_box(y[0])
        })
    });
}

/// One 200 us controller period (four 50 us current-loop periods) of the
/// flexible rotor (rigid-body and 4 bending modes per plane): levitated
/// and free (gravity off, the state at rest: the same arithmetic as any
/// levitated period), and at rest on the backup bearings (the contact
/// substeps, the slowest path).
fn bench_flexible(c: &mut Criterion) {
    use amb_plants::flexible::{FlexibleAmbConfig, FlexibleRotorAmb};
    let u = DVector::zeros(4);
    let mut free = FlexibleAmbConfig::default();
    free.rigid.gravity = 0.0;
    let mut plant = FlexibleRotorAmb::new(free).unwrap();
    c.bench_function("flexible_rotor/period_200us_free", |b| {
        b.iter(|| black_box(plant.step(black_box(&u), 200e-6)))
    });
    let mut contact = FlexibleAmbConfig::default();
    contact.rigid.initial_offset = [0.0, -contact.rigid.backup.clearance];
    let mut plant = FlexibleRotorAmb::new(contact).unwrap();
    c.bench_function("flexible_rotor/period_200us_on_backup_bearings", |b| {
        b.iter(|| black_box(plant.step(black_box(&u), 200e-6)))
    });
}

criterion_group!(benches, bench, bench_flexible);
criterion_main!(benches);
