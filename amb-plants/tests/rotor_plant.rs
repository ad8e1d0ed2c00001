//! The 4-DOF AMB rotor plant: sizing and signs, backup bearings, spin
//! drive, bad inputs, no allocation.

use amb_core::alloc_count::{allocations, CountingAllocator};
use amb_core::traits::Plant;
use amb_plants::rotor::{RotorAmb, RotorAmbConfig, SpinProfile};
use nalgebra::DVector;

#[global_allocator]
static ALLOC: CountingAllocator = CountingAllocator;

fn quiet() -> RotorAmbConfig {
    let mut cfg = RotorAmbConfig::default();
    cfg.sensor.noise_rms = 0.0;
    cfg.unbalance_eccentricity = 0.0;
    cfg
}

/// At the centre, the feed-forward current `m g b / ((a + b) k_i)` on the y
/// axes holds the weight: eq (2) at `q = 0` is exactly `k_i u` in
/// differential mode, so the magnetic forces equal the gravity shares once
/// the current loops have settled, and the rotor hardly moves in 2 ms.
#[test]
fn feed_forward_current_carries_the_weight_share() {
    let cfg = quiet();
    let shares = cfg.gravity_shares();
    let ki = cfg.actuator.force_current_factor;
    // sizing of the default (rotor_actuator docs): k_i = 54.8 N/A, 0.57 A
    assert!((ki - 54.8).abs() < 0.1, "k_i = {ki}");
    let u_y = -shares[0] / ki;
    assert!((u_y - 0.571).abs() < 0.005, "u = {u_y}");
    assert!(u_y < 0.3 * cfg.actuator.bias_current);
    let mut plant = RotorAmb::new(cfg).unwrap();
    let u = DVector::from_column_slice(&[0.0, 0.0, u_y, u_y]);
    for _ in 0..10 {
        assert!(!plant.step(&u, 200e-6).touchdown);
    }
    let s = plant.state();
    for k in 0..4 {
        assert!(s.displacement[k].abs() < 2e-6, "{:?}", s.displacement);
    }
    let kq = plant.config().actuator.negative_stiffness;
    for (j, share) in shares.iter().enumerate() {
        // eq (3) at the small displacement reached: k_i u + k_q q
        let f = s.magnetic_force[2 + j] - kq * s.displacement[2 + j];
        assert!(
            (f + share).abs() < 0.005 * share.abs(),
            "bearing {j}: {f} N vs weight share {} N",
            -share
        );
    }
}

/// Without control current the rotor falls onto its backup bearings and
/// rests there: touchdown reported, displacement at the clearance (minus
/// the contact's static deflection), nothing non-finite.
#[test]
fn rotor_without_control_rests_on_the_backup_bearings() {
    let cfg = quiet();
    let c = cfg.backup.clearance;
    let mut plant = RotorAmb::new(cfg).unwrap();
    let u = DVector::zeros(4);
    let mut touched = false;
    for _ in 0..500 {
        touched |= plant.step(&u, 200e-6).touchdown;
    }
    assert!(touched);
    let s = plant.state();
    assert!(s.contact[0] && s.contact[1]);
    for j in 0..2 {
        let y = s.displacement[2 + j];
        assert!(y < -c && y > -c - 20e-6, "y = {y}");
        assert!(s.displacement[j].abs() < 1e-6);
        assert!(s.velocity[2 + j].abs() < 1e-3, "{:?}", s.velocity);
    }
}

/// The speed loop drives the spin to the command (torque-limited ramp,
/// then the first-order loop).
#[test]
fn spin_drive_reaches_the_commanded_speed() {
    let mut cfg = quiet();
    cfg.gravity = 0.0;
    cfg.spin.command = SpinProfile::constant(200.0);
    // the body starts at the command; step the command instead
    cfg.spin.command = SpinProfile {
        start: 0.0,
        end: 200.0,
        ramp_start: 0.0,
        ramp_end: 1e-3,
    };
    let mut plant = RotorAmb::new(cfg).unwrap();
    let u = DVector::zeros(4);
    for _ in 0..1500 {
        let _ = plant.step(&u, 200e-6);
    }
    let s = plant.state();
    assert!((s.spin - 200.0).abs() < 2.0, "spin {}", s.spin);
}

#[test]
fn non_finite_input_is_rejected_per_axis() {
    let mut plant = RotorAmb::new(quiet()).unwrap();
    let u = DVector::from_column_slice(&[f64::NAN, 0.1, f64::INFINITY, 0.0]);
    let st = plant.step(&u, 200e-6);
    assert!(st.input_rejected);
    let s = plant.state();
    assert_eq!(s.control_current, [0.0, 0.1, 0.0, 0.0]);
    assert!(s.displacement.iter().all(|v| v.is_finite()));
    // a short input vector is rejected, not a panic
    assert!(plant.step(&DVector::zeros(2), 200e-6).input_rejected);
    // a bad dt does nothing
    let t = plant.time();
    let _ = plant.step(&DVector::zeros(4), f64::NAN);
    assert_eq!(plant.time(), t);
}

/// The plant's own code allocates nothing; rapier's step allocates a small
/// vector per physics step (`RigidBodySet::take_modified` replaces its list
/// of modified bodies), so the count is bounded by the number of physics
/// steps and does not grow with time.
#[test]
fn allocations_per_step_are_bounded_by_rapier_steps() {
    let cfg = RotorAmbConfig::default();
    let per_period =
        (200e-6 * cfg.current_loop.rate_hz).round() as usize / cfg.physics_step_periods;
    let mut plant = RotorAmb::new(cfg).unwrap();
    let u = DVector::from_column_slice(&[0.0, 0.0, 0.57, 0.57]);
    let mut y = DVector::zeros(4);
    let _ = plant.step(&u, 200e-6);
    let mut counts = Vec::with_capacity(100);
    for _ in 0..100 {
        let before = allocations();
        let _ = plant.step(&u, 200e-6);
        plant.measure(&mut y);
        counts.push(allocations() - before);
    }
    let max = *counts.iter().max().unwrap();
    eprintln!("allocations per 200 us period: {max} for {per_period} rapier steps");
    assert!(max <= 2 * per_period, "{counts:?}");
    assert_eq!(counts.first(), counts.last());
}

#[test]
fn invalid_settings_are_named() {
    let mut cfg = RotorAmbConfig::default();
    cfg.backup.clearance = 0.7e-3;
    let e = RotorAmb::new(cfg).unwrap_err().to_string();
    assert!(e.contains("backup bearing clearance"), "{e}");
    let cfg = RotorAmbConfig {
        physics_step_periods: 0,
        ..RotorAmbConfig::default()
    };
    let e = RotorAmb::new(cfg).unwrap_err().to_string();
    assert!(e.contains("periods per physics step"), "{e}");
    let cfg = RotorAmbConfig {
        unbalance_eccentricity: f64::NAN,
        ..RotorAmbConfig::default()
    };
    let e = RotorAmb::new(cfg).unwrap_err().to_string();
    assert!(e.contains("unbalance"), "{e}");
    let cfg = RotorAmbConfig {
        initial_offset: [0.0, -1e-3],
        ..RotorAmbConfig::default()
    };
    let e = RotorAmb::new(cfg).unwrap_err().to_string();
    assert!(e.contains("initial offset"), "{e}");
}

/// The AMB plant linearises to its nominal model: with gravity, unbalance
/// and back-EMF off, a small open-loop motion (unstable, 6 ms) under
/// constant control currents follows the 4-DOF linear model with `k_i`,
/// `k_q` of eq (3) and first-order current loops (`tau = L0 / K_p`),
/// discretised exactly, within 2 % of the peak.
#[test]
fn small_motion_follows_the_linear_model_with_current_loops() {
    use amb_core::discretise::zoh;
    use amb_core::model::{ContinuousLti, StateSpace};
    use nalgebra::DMatrix;
    let mut cfg = quiet();
    cfg.gravity = 0.0;
    cfg.back_emf = false;
    cfg.initial_offset = [1e-6, -0.5e-6];
    let a = cfg.actuator;
    let tau = a.coil_inductance / cfg.current_loop.kp;
    let model = amb_plants::rotor::rotor_model(
        &cfg.rotor,
        0.0,
        a.force_current_factor,
        a.negative_stiffness,
    )
    .unwrap();
    // [s; ds/dt; i_c] with i_c' = (u - i_c) / tau
    let mut ac = DMatrix::zeros(12, 12);
    ac.view_mut((0, 0), (8, 8)).copy_from(model.lti.a());
    ac.view_mut((0, 8), (8, 4)).copy_from(model.lti.b());
    for k in 0..4 {
        ac[(8 + k, 8 + k)] = -1.0 / tau;
    }
    let mut bc = DMatrix::zeros(12, 4);
    for k in 0..4 {
        bc[(8 + k, k)] = 1.0 / tau;
    }
    let ss = StateSpace::new(
        ac,
        bc,
        DMatrix::zeros(12, 4),
        DMatrix::identity(4, 12),
        DMatrix::zeros(4, 4),
    )
    .unwrap();
    let ts = 200e-6;
    let d = zoh(&ContinuousLti::new(ss), ts).unwrap();
    let u = DVector::from_column_slice(&[0.002, -0.001, 0.0015, 0.0]);
    let mut plant = RotorAmb::new(cfg).unwrap();
    let mut x = DVector::zeros(12);
    x.rows_mut(0, 4)
        .copy_from_slice(&plant.state().displacement);
    let (mut worst, mut peak) = (0.0f64, 0.0f64);
    for _ in 0..30 {
        let _ = plant.step(&u, ts);
        x = d.a() * &x + d.b() * &u;
        let s = plant.state().displacement;
        for k in 0..4 {
            worst = worst.max((s[k] - x[k]).abs());
            peak = peak.max(x[k].abs());
        }
    }
    eprintln!(
        "plant vs linear model: {:.2} % of the peak {peak:e} m",
        100.0 * worst / peak
    );
    assert!(peak > 5e-6, "the motion must grow: {peak:e}");
    assert!(worst < 0.02 * peak, "{worst:e} vs {peak:e}");
}

/// Sensor runout turns with the rotor: a rotor held at the centre (no
/// gravity, no unbalance, no current) spinning at 15,000 rpm reads exactly
/// the runout of a 5 um 1x and a 2 um 2x track at its angle `Omega t`,
/// and the true displacement stays zero; the flexible plant's sensors read
/// the same runout.
#[test]
fn sensors_read_the_runout_at_the_rotor_angle() {
    use amb_plants::rotor::runout::runout_at;
    use amb_plants::rotor::RunoutHarmonic;
    let omega = 15_000.0 * std::f64::consts::TAU / 60.0;
    let runout = vec![
        RunoutHarmonic::track(1, [5e-6, 5e-6], [0.0, 1.0]),
        RunoutHarmonic::track(2, [2e-6, 2e-6], [0.5, -0.5]),
    ];
    let mut cfg = quiet();
    cfg.gravity = 0.0;
    cfg.spin.command = SpinProfile::constant(omega);
    cfg.runout = runout.clone();
    let flex_cfg = amb_plants::flexible::FlexibleAmbConfig {
        rigid: cfg.clone(),
        ..Default::default()
    };
    let mut rigid = RotorAmb::new(cfg).unwrap();
    let mut flex = amb_plants::flexible::FlexibleRotorAmb::new(flex_cfg).unwrap();
    let u = DVector::zeros(4);
    let mut y = DVector::zeros(4);
    let mut worst = [0.0f64; 2];
    for _ in 0..500 {
        assert!(!rigid.step(&u, 200e-6).diverged);
        rigid.measure(&mut y);
        let st = rigid.state();
        let expected = runout_at(&runout, omega * st.t);
        for k in 0..4 {
            worst[0] = worst[0].max((y[k] - st.displacement[k] - expected[k]).abs());
        }
        assert!(!flex.step(&u, 200e-6).diverged);
        flex.measure(&mut y);
        let s = flex.sensor_displacements();
        let expected = runout_at(&runout, omega * flex.state().t);
        for k in 0..4 {
            worst[1] = worst[1].max((y[k] - s[k] - expected[k]).abs());
        }
    }
    // 0.1 s is 157 rad of spin; rapier's rotation falls behind Omega t by
    // 1.3e-5 of it (its quaternion step), 1.3e-3 rad, which the runout
    // (9 um of h a) turns into 1.1e-8 m; the flexible plant integrates the
    // angle exactly
    assert!(worst[0] < 1.5e-8, "rigid: {:e} m", worst[0]);
    assert!(worst[1] < 1e-12, "flexible: {:e} m", worst[1]);
}
