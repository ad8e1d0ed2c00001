//! Simulated time against wall time for the 4-DOF rotor: one second of the
//! rotor-load experiment (lift-off from the backup bearings, a 10 N load at
//! bearing A at 0.4 s) with the decentralised controllers, plus the pieces
//! of one 200 us period: the plant (rapier body, 8 coils and PI loops, 4
//! sensors) and each controller architecture.
//!
//! Run: `cargo bench -p amb-rig --bench rotor_load`

use std::hint::black_box;
use std::time::Duration;

use amb_core::traits::Control;
use amb_core::traits::Plant;
use amb_plants::rotor::RotorAmb;
use amb_plants::Schedule;
use amb_rig::config::RigConfig;
use amb_rig::rotor::{build, rpm_to_rad_s, run_rotor, Architecture, ReferenceRamp};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::DVector;

fn bench(c: &mut Criterion) {
    let cfg = RigConfig::default();
    let ts = cfg.controller.ts;
    let mut plant_cfg = cfg.rotor.plant_config();
    let clearance = plant_cfg.backup.clearance;
    plant_cfg.initial_offset = [0.0, -clearance];
    plant_cfg.external_force[0] = Schedule::step_at(0.4, 0.0, cfg.rotor.load_force).unwrap();
    let lift = ReferenceRamp {
        from: [0.0, 0.0, -clearance, -clearance],
        ramp_end: 0.1,
    };
    let mut g = c.benchmark_group("rotor_load");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("decentralised_1s_simulated", |b| {
        b.iter(|| {
            let mut ctl = build(&cfg, Architecture::Decentralised).unwrap();
            let run = run_rotor(ctl.as_mut(), plant_cfg.clone(), ts, 1.0, lift).unwrap();
            black_box(run.samples.len())
        })
    });
    g.finish();

    let mut plant = RotorAmb::new(cfg.rotor.plant_config()).unwrap();
    let u = DVector::from_column_slice(&[0.0, 0.0, 0.57, 0.57]);
    c.bench_function("rotor_amb/step_200us", |b| {
        b.iter(|| black_box(plant.step(black_box(&u), ts)))
    });

    // at the centre (no bound active), and held off it (the estimate winds
    // up until input bounds are active): 50 um on every axis, and a mixed
    // offset (1, -2, 3, 0.5 um) that activates bounds of opposite signs
    let mixed = [1e-6, -2e-6, 3e-6, 0.5e-6];
    for (case, y) in [
        ("centred", [0.0; 4]),
        ("saturated", [50e-6; 4]),
        ("mixed_bounds", mixed),
    ] {
        for arch in Architecture::ALL {
            let mut ctl = build(&cfg, arch).unwrap();
            ctl.reset(&DVector::zeros(8), &DVector::zeros(4)).unwrap();
            let (r, mut out) = (DVector::zeros(4), DVector::zeros(4));
            let y = DVector::from_column_slice(&y);
            let spin = rpm_to_rad_s(10_000.0);
            c.bench_function(&format!("rotor_controller/{}_{case}", arch.name()), |b| {
                b.iter(|| {
                    ctl.schedule(black_box(spin));
                    black_box(ctl.step(black_box(&r), black_box(&y), &mut out))
                })
            });
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
