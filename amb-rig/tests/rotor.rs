//! The 4-DOF rotor with both OF-MPC architectures (issue 7): lift-off,
//! offset-free load rejection with disturbance estimates equal to the
//! loads and gravity shares, the run-up, linear stability against speed,
//! the physics step, allocation-free periods and bad measurements.

use amb_analysis::rotor_stability::{self, worst, StabilityPoint};
use amb_core::alloc_count::{allocations, CountingAllocator};
use amb_core::controller::PeriodStatus;
use amb_core::traits::Control;
use amb_plants::rotor::SpinProfile;
use amb_rig::config::RigConfig;
use amb_rig::rotor::control_spec;
use amb_rig::rotor::scenario::run_scenario;

fn spectral_radius_at(
    cfg: &RigConfig,
    arch: Architecture,
    rpm: f64,
) -> Result<f64, amb_analysis::AnalysisError> {
    rotor_stability::spectral_radius_at(&control_spec(cfg), arch, rpm)
}

fn sweep(
    cfg: &RigConfig,
    rpms: &[f64],
) -> Result<Vec<StabilityPoint>, amb_analysis::AnalysisError> {
    rotor_stability::sweep(&control_spec(cfg), rpms)
}
use amb_rig::rotor::{build, rpm_to_rad_s, run_rotor, Architecture, ReferenceRamp};
use nalgebra::DVector;

/// Starts a rotor controller at the centre, at rest, with no disturbance.
fn start(c: &mut dyn Control) {
    let d = c.dims();
    c.reset(&DVector::zeros(d.nx), &DVector::zeros(d.nd))
        .unwrap();
}

/// One period at spin speed `spin` [rad/s] (the scheduling parameter).
fn step(
    c: &mut dyn Control,
    r: &DVector<f64>,
    y: &DVector<f64>,
    spin: f64,
    u: &mut DVector<f64>,
) -> PeriodStatus {
    c.schedule(spin);
    c.step(r, y, u)
}

#[global_allocator]
static ALLOC: CountingAllocator = CountingAllocator;

/// The gravity share of each bearing from the geometry by hand: steel
/// (7850 kg/m^3) shaft 30 x 400 mm and disk 150 x 30 mm, bearings
/// symmetric, g = 9.81 m/s^2.
fn gravity_share_by_hand() -> f64 {
    let pi = core::f64::consts::PI;
    let m = 7850.0 * pi * (0.015f64.powi(2) * 0.4 + 0.075f64.powi(2) * 0.03);
    m * 9.81 / 2.0
}

#[test]
fn both_architectures_lift_off_and_centre_the_rotor() {
    let (report, _) = run_scenario(&RigConfig::default(), "rotor-levitate").unwrap();
    let g = gravity_share_by_hand();
    for run in &report.runs {
        let name = run.architecture;
        let lift = run.liftoff_s.expect("lift-off");
        assert!(lift > 0.0 && lift < 0.1, "{name}: lift-off at {lift} s");
        let centred = run.centred_s.expect("centred");
        assert!(centred < 0.25, "{name}: centred at {centred} s");
        assert!(run.touchdown_s.is_none(), "{name}: touchdown");
        let w = &run.windows[0];
        for k in 2..4 {
            // the estimate of the y disturbance is the weight share (3 %)
            assert!(
                (w.d_hat_mean_n[k] + g).abs() < 0.03 * g,
                "{name}: d_hat {:?} vs -{g} N",
                w.d_hat_mean_n
            );
        }
    }
}

/// A 10 N load at bearing A: both bearings return to the centre (no
/// offset) and the disturbance estimates equal the applied load and the
/// gravity shares within 3 %, with either architecture.
#[test]
fn load_step_is_rejected_without_offset_and_estimated() {
    let cfg = RigConfig::default();
    let f = cfg.rotor.load_force;
    let (report, _) = run_scenario(&cfg, "rotor-load").unwrap();
    let g = gravity_share_by_hand();
    let want = [f, 0.0, -g, -g];
    for run in &report.runs {
        let name = run.architecture;
        assert!(run.touchdown_s.is_none(), "{name}: touchdown");
        let w = run.windows.last().unwrap();
        for k in 0..4 {
            assert!(
                w.mean_offset_m[k].abs() < 0.5e-6,
                "{name}: offset {:?} m",
                w.mean_offset_m
            );
            // 3 % of the load on the axis, or of the step where none is applied
            let tol = 0.03 * if want[k] == 0.0 { f } else { want[k].abs() };
            assert!(
                (w.d_hat_mean_n[k] - want[k]).abs() < tol,
                "{name}: d_hat {:?} N vs {want:?} N",
                w.d_hat_mean_n
            );
        }
        assert_eq!(run.rejected_measurements, 0);
    }
}

/// Offset-free despite plant-model mismatch, on the rotor: the plant's
/// electromagnets run at 1.7 A bias while both controllers are designed at
/// 2 A (k_i 15 % and k_q 28 % lower in the plant). After lift-off and a
/// 10 N load at bearing A, every bearing is back at the centre.
#[test]
fn rotor_is_offset_free_with_a_mismatched_bias() {
    let cfg = RigConfig::default();
    let mut plant = cfg.rotor.plant_config();
    plant.actuator.bias_current = 1.7;
    let c = plant.backup.clearance;
    plant.initial_offset = [0.0, -c];
    plant.external_force[0] = amb_plants::Schedule::step_at(0.3, 0.0, 10.0).unwrap();
    let lift = ReferenceRamp {
        from: [0.0, 0.0, -c, -c],
        ramp_end: 0.1,
    };
    for arch in Architecture::ALL {
        let mut ctl = build(&cfg, arch).unwrap();
        let run = run_rotor(ctl.as_mut(), plant.clone(), cfg.controller.ts, 0.8, lift).unwrap();
        assert!(run.touchdown_at.is_none(), "{}", arch.name());
        let tail: Vec<_> = run.samples.iter().filter(|s| s.t >= 0.6).collect();
        for k in 0..4 {
            let mean = tail.iter().map(|s| s.s[k]).sum::<f64>() / tail.len() as f64;
            assert!(
                mean.abs() < 0.5e-6,
                "{} axis {k}: offset {mean:e} m",
                arch.name()
            );
        }
    }
}

/// The linear analysis (equivalent compensators, coupled rotor, current
/// loops) says the per-axis design loses stability with speed and the
/// coupled, speed-scheduled one does not; the nonlinear run-up agrees: the
/// decentralised rotor trips on its backup bearings above the analytic
/// limit, the centralised one reaches 30,000 rpm with a small orbit.
#[test]
fn runup_decentralised_degrades_and_centralised_holds() {
    let cfg = RigConfig::default();
    assert!(spectral_radius_at(&cfg, Architecture::Decentralised, 0.0).unwrap() < 1.0);
    assert!(spectral_radius_at(&cfg, Architecture::Decentralised, 20_000.0).unwrap() > 1.0);
    let (report, _) = run_scenario(&cfg, "rotor-runup").unwrap();
    let limit = report
        .decentralised_unstable_from_rpm
        .expect("decentralised goes unstable");
    assert!(limit > 1000.0 && limit < 20_000.0, "{limit}");
    assert_eq!(report.centralised_unstable_from_rpm, None);
    let (dec, cen) = (&report.runs[0], &report.runs[1]);
    assert_eq!(
        (dec.architecture, cen.architecture),
        ("decentralised", "centralised")
    );
    let trip = dec.touchdown_rpm.expect("the decentralised rotor trips");
    assert!(trip > limit, "trip at {trip} rpm below the limit {limit}");
    assert!(cen.touchdown_s.is_none());
    let top = cen.speed_bins.iter().rev().find(|b| b.samples > 0).unwrap();
    assert!(top.rpm > 29_000.0, "{}", top.rpm);
    assert!(
        cen.peak_after_settling_m.iter().all(|&p| p < 30e-6),
        "{:?}",
        cen.peak_after_settling_m
    );
    assert!(cen.grid_switches >= 29, "{}", cen.grid_switches);
}

/// The centralised design with the current loops in its model: every
/// oscillatory closed-loop pole damped by at least 5 % at matched speed
/// from 0 to 30,000 rpm (the forward conical whirl is the least damped),
/// and the schedule tolerating a speed-measurement error of 5 % or
/// 1000 rpm, whichever is larger, at every speed. The rigid model with the
/// `[controller]` weights (the design before) misses both: the analysis
/// tells the two apart.
#[test]
fn centralised_schedule_is_damped_and_survives_speed_error() {
    let rpms: Vec<f64> = (0..=60).map(|k| 500.0 * k as f64).collect();
    let cfg = RigConfig::default();
    let points = sweep(&cfg, &rpms).unwrap();
    let w = worst(&points).unwrap();
    eprintln!("{w:?}");
    assert!(w.damping >= 0.05, "{w:?}");
    assert!(w.margin_ratio.unwrap() >= 1.0, "{w:?}");
    for p in &points {
        assert!(p.centralised.spectral_radius < 1.0, "{p:?}");
        assert!(
            p.speed_error_margin_rpm.unwrap() >= p.required_speed_error_rpm,
            "{p:?}"
        );
    }
    // the forward conical whirl at the top speed: above I_p Omega / I_t
    // (the gyroscopic stiffening, 167 Hz at 30,000 rpm for this rotor)
    let top = points.last().unwrap();
    assert!(top.centralised.worst_damping_hz > 150.0, "{top:?}");
    let rigid = RigConfig::from_toml(
        "[rotor.centralised]\ncurrent_loops = false\nq = [5e6, 0.1]\nw = [4e-10, 4e-10, 1.0]\n",
    )
    .unwrap();
    let old = worst(&sweep(&rigid, &rpms).unwrap()).unwrap();
    eprintln!("rigid model: {old:?}");
    assert!(
        old.damping < 0.05 && old.margin_ratio.unwrap() < 1.0,
        "{old:?}"
    );
}

/// The nonlinear run-up agrees with the margin: with the measured speed
/// 5 % high, 5 % low, 1000 rpm high or 1000 rpm low, the centralised rotor
/// reaches 30,000 rpm without touching its backup bearings.
#[test]
fn centralised_runup_survives_speed_measurement_error() {
    for err in [
        "scale = 1.05",
        "scale = 0.95",
        "offset_rpm = 1000.0",
        "offset_rpm = -1000.0",
    ] {
        let cfg = RigConfig::from_toml(&format!("[rotor.speed_measurement]\n{err}\n")).unwrap();
        let (report, _) = run_scenario(&cfg, "rotor-runup").unwrap();
        let cen = &report.runs[1];
        assert!(
            cen.touchdown_s.is_none(),
            "{err}: touchdown at {:?} rpm",
            cen.touchdown_rpm
        );
        let top = cen.speed_bins.iter().rev().find(|b| b.samples > 0).unwrap();
        assert!(top.rpm > 29_000.0, "{err}: {}", top.rpm);
        assert!(
            cen.peak_after_settling_m.iter().all(|&p| p < 30e-6),
            "{err}: {:?}",
            cen.peak_after_settling_m
        );
    }
}

/// The run-up's once-per-revolution response is the unbalance, not noise:
/// far above the rigid-body critical speeds the rotor spins about its
/// centre of mass, so the geometric axis (what the sensors see) orbits at
/// the eccentricity `e` (analytic); the simulated 1× amplitude per speed
/// bin follows the linear loop's forced response within 8 % above
/// 10,000 rpm, and doubling `e` doubles it.
#[test]
fn runup_synchronous_response_is_the_unbalance() {
    for e in [0.8e-6, 1.6e-6] {
        let cfg = RigConfig::from_toml(&format!("[rotor.plant]\nunbalance_eccentricity = {e:e}\n"))
            .unwrap();
        let (report, _) = run_scenario(&cfg, "rotor-runup").unwrap();
        let cen = &report.runs[1];
        let mut compared = 0;
        for bin in cen.speed_bins.iter().filter(|b| b.rpm > 10_000.0) {
            let sim = bin.synchronous_m.expect("a fit in every bin");
            let point = report
                .stability
                .iter()
                .find(|p| p.rpm == bin.rpm)
                .expect("a stability point at the bin centre");
            let linear = point.unbalance_response_m[1].expect("stable");
            for j in 0..2 {
                assert!(
                    (sim[j] - linear[j]).abs() < 0.08 * linear[j],
                    "e {e:e}, {} rpm, bearing {j}: simulated {:e} m, linear {:e} m",
                    bin.rpm,
                    sim[j],
                    linear[j]
                );
            }
            compared += 1;
        }
        assert!(compared >= 19, "{compared} bins");
        let top = cen.speed_bins.last().unwrap().synchronous_m.unwrap();
        for a in top {
            assert!(
                (a - e).abs() < 0.03 * e,
                "e {e:e}: top-speed 1x amplitude {a:e} m"
            );
        }
        let linear_top = report.stability.last().unwrap().unbalance_response_m[1].unwrap();
        assert!(
            linear_top.iter().all(|a| (a - e).abs() < 0.01 * e),
            "{linear_top:?}"
        );
    }
}

/// The physics step: lift-off and a 10 N load step with the default rapier
/// step (100 us in 8 substeps) and with a fine one (50 us in 16 substeps)
/// agree within 1 % of the peak displacement (noise-free, so the traces
/// are comparable).
#[test]
fn default_physics_step_matches_a_fine_one_within_one_percent() {
    let mut cfg = RigConfig::default();
    cfg.rotor.plant.sensor.noise_rms = 0.0;
    let traces: Vec<_> = [(2usize, 8usize), (1, 16)]
        .iter()
        .map(|&(periods, iterations)| {
            let mut plant = cfg.rotor.plant_config();
            let c = plant.backup.clearance;
            plant.physics_step_periods = periods;
            plant.solver_iterations = iterations;
            plant.initial_offset = [0.0, -c];
            plant.external_force[0] = amb_plants::Schedule::step_at(0.25, 0.0, 10.0).unwrap();
            let lift = ReferenceRamp {
                from: [0.0, 0.0, -c, -c],
                ramp_end: 0.1,
            };
            let mut ctrl = build(&cfg, Architecture::Decentralised).unwrap();
            let run = run_rotor(ctrl.as_mut(), plant, cfg.controller.ts, 0.4, lift).unwrap();
            assert!(run.touchdown_at.is_none());
            run.samples
        })
        .collect();
    assert_eq!(traces[0].len(), traces[1].len());
    // the load response (after lift-off) sets the scale
    let peak = traces[1]
        .iter()
        .filter(|s| s.t >= 0.25)
        .flat_map(|s| s.s)
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = traces[0]
        .iter()
        .zip(&traces[1])
        .flat_map(|(a, b)| (0..4).map(move |k| (a.s[k] - b.s[k]).abs()))
        .fold(0.0f64, f64::max);
    eprintln!(
        "50 us vs 12.5 us: {:.3} % of the peak {peak:e} m",
        100.0 * worst / peak
    );
    assert!(worst < 0.01 * peak, "{worst:e} vs peak {peak:e}");
}

/// The run-up with the default physics step (100 us, substeps adapted to
/// the speed) against a fine one (50 us, at least 32 substeps, a tenth of
/// the spin angle per substep): the centralised peak orbit within 10 %, the
/// decentralised trip speed within 5 %.
#[test]
fn runup_is_converged_in_the_physics_step() {
    let cfg = RigConfig::default();
    let mut fine = cfg.clone();
    fine.rotor.plant.physics_step_periods = 1;
    fine.rotor.plant.solver_iterations = 32;
    fine.rotor.plant.max_substep_spin_angle = 0.001;
    let (a, _) = run_scenario(&cfg, "rotor-runup").unwrap();
    let (b, _) = run_scenario(&fine, "rotor-runup").unwrap();
    for j in 0..2 {
        let (pa, pb) = (
            a.runs[1].peak_after_settling_m[j],
            b.runs[1].peak_after_settling_m[j],
        );
        eprintln!("centralised peak at bearing {j}: default {pa:e} m, fine {pb:e} m");
        assert!((pa - pb).abs() < 0.1 * pb, "{pa} vs {pb}");
    }
    let (ta, tb) = (
        a.runs[0].touchdown_rpm.unwrap(),
        b.runs[0].touchdown_rpm.unwrap(),
    );
    eprintln!("decentralised trip: default {ta:.0} rpm, fine {tb:.0} rpm");
    assert!((ta - tb).abs() < 0.05 * tb);
}

/// A period allocates nothing, including the centralised controller's
/// switches between grid designs during a speed ramp.
#[test]
fn rotor_controllers_do_not_allocate() {
    let cfg = RigConfig::default();
    for arch in Architecture::ALL {
        let mut c = build(&cfg, arch).unwrap();
        start(c.as_mut());
        let (r, mut u) = (DVector::zeros(4), DVector::zeros(4));
        let y = DVector::from_column_slice(&[1e-6, -2e-6, 3e-6, 0.5e-6]);
        let _ = step(c.as_mut(), &r, &y, 0.0, &mut u);
        let before = allocations();
        let mut used = [false; 31];
        for k in 0..3000 {
            let spin = rpm_to_rad_s(10.0 * k as f64);
            let _ = step(c.as_mut(), &r, &y, spin, &mut u);
            used[c.schedule_index()] = true;
        }
        assert_eq!(allocations() - before, 0, "{}", arch.name());
        let designs = used.iter().filter(|&&b| b).count();
        let want = if arch == Architecture::Centralised {
            31
        } else {
            1
        };
        assert_eq!(designs, want, "{}", arch.name());
        assert!(u.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn centralised_switches_to_the_nearest_grid_design() {
    let cfg = RigConfig::default();
    let mut c = control_spec(&cfg).centralised().unwrap();
    assert_eq!(c.grid().len(), 31);
    start(&mut c);
    let (r, y, mut u) = (DVector::zeros(4), DVector::zeros(4), DVector::zeros(4));
    let _ = step(&mut c, &r, &y, rpm_to_rad_s(12_400.0), &mut u);
    assert_eq!(c.schedule_index(), 12);
    let _ = step(&mut c, &r, &y, rpm_to_rad_s(12_600.0), &mut u);
    assert_eq!(c.schedule_index(), 13);
    // a non-finite speed keeps the active design
    let _ = step(&mut c, &r, &y, f64::NAN, &mut u);
    assert_eq!(c.schedule_index(), 13);
    assert_eq!(c.switches(), 2);
}

/// NaN and out-of-range readings: the estimators predict only, the
/// commands stay finite and within the bound, for both architectures.
#[test]
fn bad_measurements_keep_the_commands_finite() {
    let cfg = RigConfig::default();
    for arch in Architecture::ALL {
        let mut c = build(&cfg, arch).unwrap();
        start(c.as_mut());
        let (r, mut u) = (DVector::zeros(4), DVector::zeros(4));
        for y in [
            [f64::NAN, 0.0, 0.0, 0.0],
            [0.0, f64::INFINITY, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
        ] {
            let st = step(c.as_mut(), &r, &DVector::from_column_slice(&y), 0.0, &mut u);
            assert!(st.measurement_rejected(), "{} {y:?}", arch.name());
            assert!(
                u.iter()
                    .all(|v| v.is_finite() && v.abs() <= cfg.rotor.u_max + 1e-12),
                "{u:?}"
            );
        }
    }
}

#[test]
fn rotor_config_keys_are_checked_by_name() {
    let e = RigConfig::from_toml("[rotor]\nu_max = -1.0\n").unwrap_err();
    assert!(e.to_string().contains("rotor.u_max"), "{e}");
    let e = RigConfig::from_toml("[rotor]\nspeed_grid_rpm = [0.0, 5000.0, 4000.0]\n").unwrap_err();
    assert!(e.to_string().contains("rotor.speed_grid_rpm"), "{e}");
    let e = RigConfig::from_toml("[rotor.plant.backup]\nclearance = 0.001\n").unwrap_err();
    assert!(e.to_string().contains("backup bearing clearance"), "{e}");
    let e = RigConfig::from_toml("[rotor]\nspin = 3\n").unwrap_err();
    assert!(e.to_string().contains("spin"), "{e}");
    let cfg = RigConfig::from_toml("[rotor]\nload_force = 5.0\nspeed_rpm = 3000.0\n").unwrap();
    assert_eq!(cfg.rotor.load_force, 5.0);
    assert_eq!(
        cfg.rotor.plant_config().spin.command,
        SpinProfile::constant(rpm_to_rad_s(3000.0))
    );
}
