//! Soak: one hour of simulated operation of the 1-DOF rig with random load
//! steps within the linear range. d_hat tracks the applied load at every
//! level, the state stays bounded, and nothing allocates after warm-up.

use std::time::Instant;

use amb_core::alloc_count::{allocations, CountingAllocator};
use amb_core::traits::{Estimator, Plant};
use amb_plants::one_dof::OneDofAmb;
use amb_plants::Schedule;
use amb_rig::config::RigConfig;
use amb_rig::controller::{build, BackendKind, ControllerKind};
use nalgebra::DVector;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn one_hour_with_random_load_steps() {
    let cfg = RigConfig::default();
    let ts = cfg.controller.ts;
    let level = 0.5; // [s] per load level
    let hours = 1.0;
    let levels = (hours * 3600.0 / level) as usize;
    let per_level = (level / ts).round() as usize;
    let mut rng = StdRng::seed_from_u64(2026);
    // loads within +-3 N: both magnets stay on (|i_c| < i0)
    let loads: Vec<f64> = (0..levels).map(|_| rng.random_range(-3.0..3.0)).collect();
    let steps: Vec<(f64, f64)> = loads
        .iter()
        .enumerate()
        .skip(1)
        .map(|(k, &f)| (k as f64 * level, f))
        .collect();
    let mut plant_cfg = cfg.one_dof_config();
    plant_cfg.external_force = Schedule::steps(loads[0], steps).unwrap();
    let mut plant = OneDofAmb::new(plant_cfg).unwrap();
    let mut ctl = build(&cfg, ControllerKind::OfMpc, BackendKind::Fast).unwrap();
    let (r, mut y, mut u) = (DVector::zeros(1), DVector::zeros(1), DVector::zeros(1));
    let wall = Instant::now();
    let mut before = 0;
    let (mut worst_q, mut worst_d_err) = (0.0f64, 0.0f64);
    for (k, &f) in loads.iter().enumerate() {
        let (mut d_sum, mut n) = (0.0, 0usize);
        for j in 0..per_level {
            plant.measure(&mut y);
            let _ = ctl.step(&r, &y, &mut u);
            assert!(!plant.step(&u, ts).touchdown, "touchdown in level {k}");
            if k > 0 {
                worst_q = worst_q.max(plant.state().q.abs());
            }
            if j >= per_level - (0.2 / ts) as usize {
                d_sum += ctl.estimator().d_hat()[0];
                n += 1;
            }
        }
        if k == 0 {
            before = allocations(); // warm-up done
        } else {
            let d_mean = d_sum / n as f64;
            let err = (d_mean - f).abs() - 0.01 * f.abs();
            worst_d_err = worst_d_err.max(err);
            assert!(
                err <= 0.03,
                "level {k}: d_hat {d_mean:.4} N for a load of {f:.4} N"
            );
        }
    }
    assert_eq!(allocations() - before, 0, "allocations after warm-up");
    assert!(
        worst_q < cfg.plant.clearance,
        "peak displacement {worst_q:e} m"
    );
    assert!(u.iter().all(|v| v.is_finite()));
    eprintln!(
        "soak: {hours} h simulated ({levels} load levels) in {:.1} s wall; peak |q| {:.1} um; worst d_hat error beyond 1 % {:.4} N",
        wall.elapsed().as_secs_f64(),
        worst_q * 1e6,
        worst_d_err
    );
}
