//! One 50 us step of the nonlinear 1-DOF plant: mechanics, both coils and
//! both PI current loops (one current-loop period, RK4).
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

criterion_group!(benches, bench);
criterion_main!(benches);
