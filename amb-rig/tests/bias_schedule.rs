//! The bias-scheduled plain MPC on Fig. 5's staircase: it switches design
//! at each bias step, and its offset is what the load leaves with the
//! design's state feedback `u = -K_1 q` at rest: the root of eq (2)'s force
//! balance `F(i0 + u, i0 - u, q) + F_load = 0`, solved here by bisection
//! (to first order `q = F / (k_i K_1 - k_q)`). So scheduling on the bias
//! does not remove the plain MPC's offset, which the unmodelled load
//! causes; the disturbance model of OF-MPC does.

use amb_plants::one_dof::ElectromagnetPair;
use amb_rig::config::RigConfig;
use amb_rig::controller::{BackendKind, ControllerKind, BIAS_GRID};
use amb_rig::registry::Outcome;

#[test]
fn the_scheduled_plain_mpc_keeps_the_load_offset_of_its_designs() {
    let cfg = RigConfig::default();
    let entry = amb_rig::registry::find("bias-schedule").unwrap();
    let Outcome::Paper { report, runs, .. } = entry
        .run(&cfg, ControllerKind::OfMpc, BackendKind::Fast)
        .unwrap()
    else {
        panic!("not a 1-DOF outcome")
    };
    assert!(report.touchdowns.is_empty());
    let offset = |run: &str, b: f64| {
        report
            .levels
            .iter()
            .find(|l| l.label == format!("{run}: i0 = {b} A"))
            .and_then(|l| l.steady_offset_m)
            .unwrap()
    };
    let p = cfg.plant.params;
    let force = cfg.scenarios.fig5_external_force;
    for b in BIAS_GRID {
        // the design of the scheduled bank at this bias
        let mut c = cfg.clone();
        let scale = b / p.bias_current;
        c.plant.params.force_current_factor *= scale;
        c.plant.params.negative_stiffness *= scale * scale;
        let k1 = amb_rig::design::compute(&c, cfg.controller.ts).unwrap().k[0][0];
        let pair = ElectromagnetPair::new(&p);
        let balance = |q: f64| {
            let u = -k1 * q;
            pair.force((b + u).max(0.0), (b - u).max(0.0), q) + force
        };
        let (mut lo, mut hi) = (0.0, 0.5 * p.nominal_gap);
        assert!(balance(lo) > 0.0 && balance(hi) < 0.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if balance(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let predicted = 0.5 * (lo + hi);
        let got = offset("scheduled mpc", b);
        assert!(
            (got / predicted - 1.0).abs() < 0.01,
            "i0 = {b} A: offset {got} m, predicted {predicted} m"
        );
        // OF-MPC has none at any bias
        assert!(offset("of-mpc", b).abs() < 0.1e-6);
    }
    // at the design bias the schedule runs the plain MPC's own design
    assert!((offset("scheduled mpc", 0.5) - offset("mpc", 0.5)).abs() < 1e-9);
    // the switches at the bias steps are bumpless: the current moves no
    // more there than it does from period to period just before
    let scheduled = runs
        .iter()
        .find(|r| r.spec.label == "scheduled mpc")
        .unwrap();
    assert!(scheduled.spec.bias_scheduled);
    let u: Vec<f64> = scheduled.result.samples.iter().map(|s| s.u).collect();
    let step = |a: usize, b: usize| (a..b).map(|k| (u[k] - u[k - 1]).abs()).fold(0.0, f64::max);
    let per_step = (0.5 / cfg.controller.ts).round() as usize;
    for k0 in (1..BIAS_GRID.len()).map(|k| k * per_step) {
        let (at, before) = (step(k0 - 2, k0 + 5), step(k0 - 200, k0 - 10));
        assert!(
            at <= 1.5 * before,
            "a bump at sample {k0}: {at} A vs {before} A"
        );
    }
}
