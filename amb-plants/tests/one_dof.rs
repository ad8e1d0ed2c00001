//! The 1-DOF plant against analysis (eq 2, the current loop, eq 7).

use amb_core::alloc_count::{allocations, CountingAllocator};
use amb_core::discretise::zoh;
use amb_core::traits::Plant;
use amb_core::CoreError;
use amb_plants::one_dof::{
    rk4, Coil, ElectromagnetPair, LinearOneDof, OneDofAmb, OneDofConfig, OneDofParams,
    PiCurrentController, SensorParams,
};
use amb_plants::Schedule;
use nalgebra::{dvector, DVector};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn quiet() -> OneDofConfig {
    OneDofConfig {
        sensor: SensorParams {
            noise_rms: 0.0,
            ..SensorParams::default()
        },
        ..OneDofConfig::default()
    }
}

#[test]
fn numerical_linearisation_matches_table_1() {
    let p = OneDofParams::default();
    let pair = ElectromagnetPair::new(&p);
    let i0 = 0.5;
    let (di, dq) = (1e-6, 1e-9);
    let f = |ic: f64, q: f64| {
        let (i1, i2) = ElectromagnetPair::differential(i0, ic);
        pair.force(i1, i2, q)
    };
    let ki = (f(di, 0.0) - f(-di, 0.0)) / (2.0 * di);
    let kq = (f(0.0, dq) - f(0.0, -dq)) / (2.0 * dq);
    // DESIGN.md: with Gamma = mu0 n^2 S / 4, k_i = 13.69 N/A, k_q = 11410 N/m
    assert!((ki - 13.69).abs() <= 0.05, "k_i = {ki}");
    assert!((kq - 11410.0).abs() <= 50.0, "k_q = {kq}");
}

#[test]
fn switch_off_follows_the_one_magnet_law_continuously() {
    let p = OneDofParams::default();
    let pair = ElectromagnetPair::new(&p);
    let (i0, q) = (0.5, 20e-6);
    let f = |ic: f64| {
        let (i1, i2) = ElectromagnetPair::differential(i0, ic);
        pair.force(i1, i2, q)
    };
    for ic in [0.6, 0.8, 1.5] {
        let one = p.gamma() * p.pole_angle.cos() * (i0 + ic).powi(2) / (p.nominal_gap - q).powi(2);
        assert!((f(ic) - one).abs() <= 1e-12 * one, "i_c = {ic}");
    }
    // continuity at i_c = i0: the switched-off magnet's force vanishes quadratically
    let eps = 1e-7;
    assert!((f(i0 + eps) - f(i0 - eps)).abs() < 1e-4);
}

/// Simulates one coil with its PI loop at `rate` [Hz] (no back-EMF) from 0 A
/// to `i_ref` and returns samples `(t, i, v)` every loop period.
fn current_step(i_ref: f64, rate: f64, t_end: f64) -> Vec<(f64, f64, f64)> {
    let p = OneDofParams::default();
    let coil = Coil {
        resistance: p.coil_resistance,
        inductance: p.coil_inductance,
    };
    let ts = 1.0 / rate;
    let mut pi = PiCurrentController::new(55.0, p.coil_inductance / p.coil_resistance, ts, 24.0);
    let mut x = [0.0f64];
    let mut out = vec![(0.0, 0.0, 0.0)];
    let mut t = 0.0;
    while t < t_end {
        let v = pi.update(i_ref, x[0]);
        rk4(&mut x, ts, |s| {
            [coil.di_dt(v, s[0], 0.0, 1.0 / coil.inductance)]
        });
        t += ts;
        out.push((t, x[0], v));
    }
    out
}

#[test]
fn current_loop_is_first_order_with_tau_l0_over_kp() {
    // PI zero cancels the coil pole: closed loop 1 / (1 + s L0/K_p), tau = 0.105 ms.
    // Run the PI fast (2 MHz) to see the continuous-time design.
    let tau = 5.8e-3 / 55.0;
    let i_ref = 0.2; // K_p * 0.2 A = 11 V: no saturation
    let worst = current_step(i_ref, 2e6, 1e-3)
        .iter()
        .map(|&(t, i, _)| (i - i_ref * (1.0 - (-t / tau).exp())).abs())
        .fold(0.0, f64::max);
    assert!(worst <= 0.02 * i_ref, "max deviation {worst:e} A");
}

#[test]
fn current_loop_at_20khz_matches_its_exact_discrete_recursion() {
    // Exact ZOH of the coil at T = 50 us with the discrete PI, written out here.
    let (r, l, kp, ts): (f64, f64, f64, f64) = (0.35, 5.8e-3, 55.0, 50e-6);
    let a = (-r * ts / l).exp();
    let b = (1.0 - a) / r;
    let ki_ts = kp * ts / (l / r);
    let (mut i, mut integ) = (0.0, 0.0);
    let i_ref = 0.2;
    let sim = current_step(i_ref, 20e3, 2e-3);
    for (k, &(_, i_sim, _)) in sim.iter().enumerate().skip(1) {
        let e = i_ref - i;
        let v = kp * e + integ;
        integ += ki_ts * e;
        i = a * i + b * v;
        assert!((i_sim - i).abs() <= 1e-9, "step {k}: {i_sim} vs {i}");
    }
}

#[test]
fn voltage_saturation_limits_a_large_step() {
    let tau = 5.8e-3 / 55.0;
    let i_ref = 3.0; // K_p * 3 A = 165 V >> 24 V
    let sim = current_step(i_ref, 2e6, 2e-3);
    assert!(
        sim.iter().any(|&(_, _, v)| v == 24.0),
        "voltage never saturated"
    );
    // at t = tau the unsaturated loop would be at 63 %; the limited one is far below
    let at_tau = sim.iter().find(|&&(t, _, _)| t >= tau).unwrap().1;
    assert!(at_tau < 0.5 * 0.632 * i_ref, "i(tau) = {at_tau}");
    // initial slope = V_max / L0
    let (t1, i1, _) = sim[20];
    assert!(((i1 / t1) - 24.0 / 5.8e-3).abs() < 0.02 * 24.0 / 5.8e-3);
    // anti-windup: it still settles without a large overshoot
    let peak = sim.iter().map(|s| s.1).fold(0.0, f64::max);
    assert!(peak < 1.05 * i_ref, "overshoot to {peak}");
}

#[test]
fn open_loop_diverges_at_sqrt_kq_over_m_then_touches_down() {
    let mut plant = OneDofAmb::new(OneDofConfig {
        initial_displacement: 0.1e-6,
        ..quiet()
    })
    .unwrap();
    let u = DVector::zeros(1);
    let mut trace = Vec::new();
    let mut touchdown = None;
    for k in 0..2000 {
        let st = plant.step(&u, 200e-6);
        trace.push((plant.time(), plant.state().q));
        if st.touchdown {
            touchdown = Some(k);
            break;
        }
    }
    let q_at = |t: f64| trace.iter().find(|s| s.0 >= t - 1e-9).unwrap().1;
    // q = q0 cosh(lambda t): after 60 ms the growth is exponential to 0.1 %
    let rate = (q_at(0.08) / q_at(0.06)).ln() / 0.02;
    let expect = (11410.0f64 / 3.41).sqrt(); // the plant's own k_q (eq 2)
    assert!(
        (rate - expect).abs() <= 0.01 * expect,
        "rate {rate} vs {expect}"
    );
    assert!((rate - 57.8).abs() <= 0.01 * 57.8);
    let k = touchdown.expect("the unstable plant must end on a stop");
    assert!(k > 400, "touchdown too early");
    assert!(plant.state().q.abs() <= plant.config().clearance + 1e-15);
    assert!(plant.state().q.is_finite() && plant.state().v.is_finite());
}

#[test]
fn linear_plant_matches_the_exact_zoh_of_eq_7() {
    let cfg = OneDofConfig {
        initial_displacement: 5e-6,
        ..quiet()
    };
    let mut plant = LinearOneDof::new(cfg.clone()).unwrap();
    let disc = zoh(&cfg.params.linear_model().unwrap(), 200e-6).unwrap();
    let mut x = dvector![5e-6, 0.0];
    for k in 0..50 {
        let u = DVector::from_element(1, 0.05 * (k as f64 * 0.3).sin());
        let _ = plant.step(&u, 200e-6);
        x = disc.a() * &x + disc.b() * &u;
        let (q, v) = plant.position_velocity();
        assert!(
            (q - x[0]).abs() <= 1e-9 * x[0].abs().max(1e-6),
            "step {k}: {q} vs {}",
            x[0]
        );
        assert!((v - x[1]).abs() <= 1e-8 * x[1].abs().max(1e-4));
    }
}

#[test]
fn disturbance_current_and_bias_schedule_are_applied() {
    let mut plant = OneDofAmb::new(OneDofConfig {
        disturbance_current: Schedule::step_at(1e-3, 0.0, 0.25).unwrap(),
        bias_schedule: Some(Schedule::step_at(2e-3, 0.5, 0.3).unwrap()),
        ..quiet()
    })
    .unwrap();
    let u = DVector::zeros(1);
    let _ = plant.step(&u, 0.9e-3);
    assert_eq!(plant.state().disturbance_current, 0.0);
    for _ in 0..5 {
        let _ = plant.step(&u, 200e-6);
    }
    let s = plant.state();
    assert_eq!(s.disturbance_current, 0.25);
    // coil currents follow i0 +- i_d within the loop's time constant
    assert!(
        (s.i1 - 0.75).abs() < 0.01 && (s.i2 - 0.25).abs() < 0.01,
        "{s:?}"
    );
    let _ = plant.step(&u, 1e-3);
    assert_eq!(plant.state().bias_current, 0.3);
}

#[test]
fn invalid_parameters_are_typed_errors() {
    let bad: Vec<(&str, OneDofConfig)> = vec![
        (
            "mass",
            OneDofConfig {
                params: OneDofParams {
                    mass: 0.0,
                    ..OneDofParams::default()
                },
                ..OneDofConfig::default()
            },
        ),
        (
            "gap",
            OneDofConfig {
                params: OneDofParams {
                    nominal_gap: -1e-3,
                    ..OneDofParams::default()
                },
                ..OneDofConfig::default()
            },
        ),
        (
            "resistance",
            OneDofConfig {
                params: OneDofParams {
                    coil_resistance: 0.0,
                    ..OneDofParams::default()
                },
                ..OneDofConfig::default()
            },
        ),
        (
            "inductance",
            OneDofConfig {
                params: OneDofParams {
                    coil_inductance: f64::NAN,
                    ..OneDofParams::default()
                },
                ..OneDofConfig::default()
            },
        ),
        (
            "clearance",
            OneDofConfig {
                clearance: 0.7e-3,
                ..OneDofConfig::default()
            },
        ),
        (
            "clearance",
            OneDofConfig {
                clearance: 0.0,
                ..OneDofConfig::default()
            },
        ),
        (
            "substeps",
            OneDofConfig {
                substeps: 0,
                ..OneDofConfig::default()
            },
        ),
        (
            "noise",
            OneDofConfig {
                sensor: SensorParams {
                    noise_rms: -1.0,
                    ..SensorParams::default()
                },
                ..OneDofConfig::default()
            },
        ),
    ];
    for (name, cfg) in bad {
        match OneDofAmb::new(cfg.clone()) {
            Err(CoreError::InvalidParameter { what, .. }) => {
                assert!(
                    what.contains(name)
                        || what.contains(&name.to_uppercase())
                        || (name == "gap" && what.contains("q0")),
                    "{name}: {what}"
                );
            }
            other => panic!("{name}: {other:?}"),
        }
        assert!(LinearOneDof::new(cfg).is_err());
    }
}

#[test]
fn step_never_allocates_and_survives_nan_input() {
    let mut plant = OneDofAmb::new(OneDofConfig::default()).unwrap();
    let mut u = DVector::zeros(1);
    let mut y = DVector::zeros(1);
    let _ = plant.step(&u, 200e-6);
    let before = allocations();
    for k in 0..2000 {
        u[0] = if k % 10 == 3 { f64::NAN } else { 0.0 };
        let st = plant.step(&u, 200e-6);
        assert_eq!(st.input_rejected, k % 10 == 3);
        plant.measure(&mut y);
    }
    assert_eq!(allocations() - before, 0);
    assert!(y[0].is_finite());
}

/// Issue 36: `Plant::step` on an empty input and `measure` into an empty
/// vector panicked on an index; a missing input is rejected like a
/// non-finite one (zero current, `input_rejected`), and an empty `y`
/// receives nothing. The rotor plants take missing entries the same way.
#[test]
fn an_empty_input_or_output_is_no_panic() {
    let empty = DVector::<f64>::zeros(0);
    let mut y = DVector::<f64>::zeros(0);
    let mut nl = OneDofAmb::new(OneDofConfig::default()).unwrap();
    assert!(nl.step(&empty, 2e-4).input_rejected);
    nl.measure(&mut y);
    let mut lin = LinearOneDof::new(OneDofConfig::default()).unwrap();
    assert!(lin.step(&empty, 2e-4).input_rejected);
    lin.measure(&mut y);
    assert!(nl.time() > 0.0 && lin.time() > 0.0);
}

/// Issue 36: `closed_loop::try_run` with a controller of other
/// dimensions than the plant's is a typed error, not the assertion of
/// `run`.
#[test]
fn try_run_refuses_a_controller_of_other_dimensions() {
    struct TwoInputs(DVector<f64>, DVector<f64>, DVector<f64>);
    impl amb_core::traits::Control for TwoInputs {
        fn dims(&self) -> amb_core::Dims {
            amb_core::Dims {
                nx: 2,
                nu: 2,
                ny: 1,
                nd: 1,
            }
        }
        fn step(
            &mut self,
            _r: &DVector<f64>,
            _y: &DVector<f64>,
            _u: &mut DVector<f64>,
        ) -> amb_core::controller::PeriodStatus {
            unreachable!("refused before the first period")
        }
        fn x_hat(&self) -> &DVector<f64> {
            &self.0
        }
        fn d_hat(&self) -> &DVector<f64> {
            &self.1
        }
        fn last_input(&self) -> &DVector<f64> {
            &self.2
        }
        fn reset(&mut self, _x: &DVector<f64>, _d: &DVector<f64>) -> amb_core::Result<()> {
            Ok(())
        }
        fn set_last_input(&mut self, _u: &DVector<f64>) -> amb_core::Result<()> {
            Ok(())
        }
    }
    struct Nothing;
    impl<P: Plant + ?Sized> amb_core::closed_loop::Observer<P> for Nothing {
        fn reference(&mut self, _p: &P, _r: &mut DVector<f64>) -> Option<f64> {
            None
        }
        fn period(&mut self, _p: &amb_core::closed_loop::Period<'_, P>) {}
        fn stepped(&mut self, _p: &P, _s: amb_core::traits::PlantStatus) -> bool {
            true
        }
    }
    let mut plant = OneDofAmb::new(OneDofConfig::default()).unwrap();
    let mut c = TwoInputs(DVector::zeros(2), DVector::zeros(1), DVector::zeros(2));
    let e = amb_core::closed_loop::try_run(&mut plant, &mut c, 2e-4, 10, &mut Nothing).unwrap_err();
    assert!(matches!(e, CoreError::InvalidParameter { .. }), "{e}");
}
