//! The finite-element rotor in closed loop: the rigid designs excite the
//! first bending mode (spillover), the design on the flexible model damps
//! every mode below the Nyquist frequency from 0 to 30,000 rpm, and the
//! nonlinear run-up agrees.

use amb_analysis::flexible_stability::{worst, CONTROLLERS};
use amb_core::alloc_count::{allocations, CountingAllocator};
use amb_core::traits::Control;
use amb_rig::config::RigConfig;
use amb_rig::rotor::control_spec;
use amb_rig::rotor::rpm_to_rad_s;
use amb_rig::rotor::scenario::run_scenario;
use amb_rotor::FlexDesign;
use nalgebra::DVector;

#[global_allocator]
static ALLOC: CountingAllocator = CountingAllocator;

/// Both designs' periods allocate nothing, across the grid switches of a
/// speed ramp, and a NaN measurement is rejected with finite commands.
#[test]
fn flexible_designs_do_not_allocate_and_reject_nan() {
    let cfg = RigConfig::default();
    for d in FlexDesign::ALL {
        let mut c = control_spec(&cfg).flexible_controller(d).unwrap();
        let dims = c.dims();
        c.reset(&DVector::zeros(dims.nx), &DVector::zeros(dims.nd))
            .unwrap();
        let (r, mut u) = (DVector::zeros(4), DVector::zeros(4));
        let y = DVector::from_column_slice(&[1e-6, -2e-6, 3e-6, 0.5e-6]);
        c.schedule(0.0);
        let _ = c.step(&r, &y, &mut u);
        let before = allocations();
        for k in 0..3000 {
            c.schedule(rpm_to_rad_s(10.0 * k as f64));
            let _ = c.step(&r, &y, &mut u);
        }
        assert_eq!(allocations() - before, 0, "{}", d.name());
        let bad = DVector::from_column_slice(&[f64::NAN, 0.0, 0.0, 0.0]);
        let st = c.step(&r, &bad, &mut u);
        assert!(st.measurement_rejected(), "{}", d.name());
        assert!(u
            .iter()
            .all(|v| v.is_finite() && v.abs() <= cfg.rotor.u_max));
    }
}

/// The linear loops every 5000 rpm from 0 to 30,000 rpm:
/// * rigid-model centralised design: the first bending mode (about
///   600 Hz) has negative damping at every speed, the loop is unstable;
/// * the decentralised per-axis designs: unstable too (the same mode, and
///   the rigid whirl at speed);
/// * flexible-model design: stable, every pole below the Nyquist
///   frequency damped by at least 2 % (the bending modes included), and
///   each axis's sensitivity peak in ISO 14839-3 zone A (below 9.5 dB).
#[test]
fn flexible_model_damps_the_bending_modes_the_rigid_designs_destabilise() {
    let cfg = RigConfig::default();
    let rpms: Vec<f64> = (0..=6).map(|k| 5000.0 * k as f64).collect();
    let points = amb_analysis::flexible_stability::analysis(&control_spec(&cfg), &rpms).unwrap();
    for p in &points {
        let r = &p.rigid_model;
        assert!(r.figures.spectral_radius > 1.0, "{p:?}");
        assert!(r.bending_damping < 0.0, "{} rpm: {r:?}", p.rpm);
        assert!(
            (r.bending_damping_hz - 600.0).abs() < 30.0,
            "{} rpm: the spilled-over mode at {} Hz",
            p.rpm,
            r.bending_damping_hz
        );
        assert!(p.decentralised.figures.spectral_radius > 1.0, "{p:?}");
        let f = &p.flexible_model;
        assert!(f.figures.spectral_radius < 1.0, "{} rpm: {f:?}", p.rpm);
        assert!(f.in_band.worst_damping >= 0.02, "{} rpm: {f:?}", p.rpm);
        let s = f
            .peak_sensitivity_db
            .expect("a stable loop has a sensitivity");
        assert!(s.iter().all(|&db| db < 9.5), "{} rpm: {s:?} dB", p.rpm);
        // the modes above the Nyquist frequency keep their material
        // damping (positive, if small): the controller does not destabilise them
        assert!(f.figures.worst_damping > 0.0, "{f:?}");
    }
    let names: Vec<&str> = CONTROLLERS.iter().map(|c| c.0).collect();
    assert_eq!(names, ["decentralised", "rigid-model", "flexible-model"]);
    let w = worst(&points, CONTROLLERS[2].1).unwrap();
    eprintln!("flexible-model worst: {w:?}");
    assert!(w.peak_sensitivity_db.unwrap() < 9.5);
}

/// The nonlinear run-up on the finite-element plant: the flexible-model
/// design lifts off and reaches 30,000 rpm without touching the backup
/// bearings; the rigid-model design loses the rotor within 0.3 s, before
/// the run-up starts (the bending mode grows until the shaft leaves the
/// air gap or hits the backup bearings).
#[test]
fn flexible_runup_holds_with_the_flexible_model_only() {
    let (report, _) = run_scenario(&RigConfig::default(), "rotor-flex-runup").unwrap();
    let (rigid, flex) = (&report.runs[0], &report.runs[1]);
    assert_eq!(
        (rigid.architecture, flex.architecture),
        ("rigid-model", "flexible-model")
    );
    let lost = rigid
        .touchdown_s
        .or(rigid.diverged_s)
        .expect("the rigid-model design fails");
    assert!(lost < 0.3, "{lost}");
    assert!(
        flex.touchdown_s.is_none() && flex.diverged_s.is_none(),
        "{flex:?}"
    );
    let top = flex
        .speed_bins
        .iter()
        .rev()
        .find(|b| b.samples > 0)
        .unwrap();
    assert!(top.rpm > 29_000.0);
    assert!(
        flex.peak_after_settling_m.iter().all(|&p| p < 30e-6),
        "{flex:?}"
    );
    // offset-free at the sensors: the bearings sit below them by the
    // shaft's static bending under its weight, under a micrometre
    let w = &flex.windows[0];
    for k in 2..4 {
        assert!(w.mean_offset_m[k].abs() < 1.5e-6, "{:?}", w.mean_offset_m);
    }
    assert_eq!(report.flexible_stability.len(), 31);
}

/// The flexible-model design with current-free 1x states (the library's
/// `flexible_synchronous_design`): away from 15,000 rpm its closed loop
/// with the finite-element plant (the bending modes below Nyquist) at
/// matched speed is stable and no less damped than without the states
/// (2.7-4.5 %, the first bending mode); near 15,000 rpm the bearing forces'
/// 1x transfer to the outboard sensors all but vanishes and the design is
/// refused by the PBH test, naming the harmonic; force-free is refused.
#[test]
fn flexible_design_with_harmonic_states() {
    use amb_analysis::flexible_stability::synchronous_sweep;
    use amb_rotor::{SynchronousMode, SynchronousSpec};
    let spec = control_spec(&RigConfig::default());
    let free = SynchronousSpec {
        mode: SynchronousMode::CurrentFree,
        ..Default::default()
    };
    let off = SynchronousSpec::default();
    let rpms = [5000.0, 10_000.0, 20_000.0, 30_000.0];
    let with = synchronous_sweep(&spec, FlexDesign::FlexibleModel, &free, &rpms).unwrap();
    let without = synchronous_sweep(&spec, FlexDesign::FlexibleModel, &off, &rpms).unwrap();
    for (a, b) in with.iter().zip(&without) {
        assert!(a.figures.spectral_radius < 1.0, "{} rpm", a.rpm);
        assert!(
            a.figures.worst_damping >= b.figures.worst_damping - 1e-3,
            "{} rpm: {} vs {}",
            a.rpm,
            a.figures.worst_damping,
            b.figures.worst_damping
        );
    }
    let e = spec
        .flexible_synchronous_design(FlexDesign::FlexibleModel, &free, rpm_to_rad_s(15_000.0))
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("harmonic 1x") && e.contains("not detectable"),
        "{e}"
    );
    let force_free = SynchronousSpec {
        mode: SynchronousMode::ForceFree,
        ..Default::default()
    };
    let e = spec
        .flexible_synchronous_design(FlexDesign::FlexibleModel, &force_free, 0.0)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("force-free"), "{e}");
}

/// `rotor-flex-unbalance`: the flexible-model design with current-free 1x
/// states on the finite-element rotor's run-up to 30,000 rpm, bypassed
/// over 13,500-16,500 rpm (the outboard sensors' 1x transmission zero,
/// `FlexibleSpec::synchronous_bypass_rpm`) and its oscillators' noise
/// bounded (`synchronous_w_max`):
/// * both runs reach the top speed without touching the backup bearings;
/// * at every grid speed the matched linear loop with the plant's in-band
///   bending modes is stable and every pole damped by at least 2 %
///   (issue 29; the bypassed designs' 16.7 Hz oscillators are the worst);
/// * the 1x control current at most 10 % of the baseline's in every bin
///   from 6000 rpm outside the band (the issue's -20 dB; the 5000-6000 rpm
///   bin has 10.0 %, where the baseline's own 1x current is 25 mA), and
///   within 5 % of it in the bins inside the band, where the compensation
///   is off.
#[test]
fn flexible_runup_with_current_free_compensation() {
    let (report, _) = run_scenario(&RigConfig::default(), "rotor-flex-unbalance").unwrap();
    let (base, free) = (&report.runs[0], &report.runs[1]);
    assert_eq!(
        (base.architecture, free.architecture),
        ("flexible-model", "current-free")
    );
    for run in [base, free] {
        assert!(
            run.touchdown_s.is_none() && run.diverged_s.is_none(),
            "{run:?}"
        );
        let top = run.speed_bins.iter().rev().find(|b| b.samples > 0).unwrap();
        assert!(top.rpm > 29_000.0);
        assert!(
            run.peak_after_settling_m.iter().all(|&p| p < 30e-6),
            "{run:?}"
        );
    }
    assert_eq!(report.mode_stability.len(), 31);
    for p in &report.mode_stability {
        assert!(p.figures.spectral_radius < 1.0, "{p:?}");
        assert!(p.figures.worst_damping >= 0.02, "{p:?}");
    }
    let mean = |v: [f64; 2]| 0.5 * (v[0] + v[1]);
    let mut compared = 0;
    for (b, b0) in free.speed_bins.iter().zip(&base.speed_bins) {
        let (Some(i), Some(i0)) = (b.synchronous_current_a, b0.synchronous_current_a) else {
            continue;
        };
        let ratio = mean(i) / mean(i0);
        if b.rpm > 14_000.0 && b.rpm < 16_000.0 {
            assert!((ratio - 1.0).abs() < 0.05, "{} rpm: {ratio}", b.rpm);
        } else if b.rpm > 6000.0 && !(13_000.0..17_000.0).contains(&b.rpm) {
            assert!(ratio <= 0.10, "{} rpm: {ratio}", b.rpm);
            compared += 1;
        }
    }
    assert_eq!(compared, 20);
}

/// The current-free flexible controller's periods allocate nothing across
/// a ramp through its bypass band (whose edges reset the harmonic states
/// from buffers made at construction), and its harmonic states are zero
/// on entering the band.
#[test]
fn flexible_current_free_crosses_its_bypass_band_without_allocating() {
    use amb_rotor::{SynchronousMode, SynchronousSpec};
    let cfg = RigConfig::default();
    let spec = control_spec(&cfg);
    let sync = spec.flexible_synchronous_spec(&SynchronousSpec {
        mode: SynchronousMode::CurrentFree,
        ..Default::default()
    });
    let mut c = spec
        .flexible_synchronous(FlexDesign::FlexibleModel, &sync)
        .unwrap();
    let dims = c.dims();
    c.reset(&DVector::zeros(dims.nx), &DVector::zeros(dims.nd))
        .unwrap();
    let (r, mut u) = (DVector::zeros(4), DVector::zeros(4));
    let mut y = DVector::zeros(4);
    c.schedule(rpm_to_rad_s(10_000.0));
    let _ = c.step(&r, &y, &mut u);
    let before = allocations();
    let first_harmonic = dims.nd - sync.harmonic_states(4);
    let mut entered = false;
    for k in 0..2000 {
        let rpm = 10_000.0 + 5.0 * k as f64;
        // a 1x reading, so the harmonic states have something to estimate
        let phase = k as f64 * rpm_to_rad_s(rpm) * cfg.controller.ts;
        y.fill(1e-6 * phase.cos());
        let harmonic = |c: &dyn Control| {
            c.d_hat()
                .rows(first_harmonic, dims.nd - first_harmonic)
                .amax()
        };
        let held = harmonic(&c);
        c.schedule(rpm_to_rad_s(rpm));
        if !entered && c.schedule_index() == 14 {
            entered = true;
            assert!(held > 0.0, "the states had an estimate before the band");
            assert_eq!(harmonic(&c), 0.0);
        }
        let _ = c.step(&r, &y, &mut u);
    }
    assert_eq!(allocations() - before, 0);
    assert!(entered);
    assert!(u.iter().all(|v| v.is_finite()));
}
