//! Frequency-domain analysis: a hand-checkable PD loop, the paper's design
//! and the injection measurement.

use std::f64::consts::PI;

use amb_analysis::one_dof::{analyse, zone, ZONE_LIMITS};
use amb_core::discretise::zoh;
use amb_core::frequency::siso_response;
use amb_mpc::{Formulation, OfMpcSpec};
use amb_plants::one_dof::{OneDofConfig, OneDofParams};
use nalgebra::{dmatrix, Complex};

#[test]
fn pd_loop_on_the_linear_plant_matches_the_closed_form_sensitivity() {
    // Plant eq (7) with ZOH at Ts: with w = sqrt(k_q/m), c = cosh(w Ts),
    // s = sinh(w Ts), B = (k_i/m) [(c - 1)/w^2; s/w]:
    // G(z) = ((z - c) B1 + (s/w) B2) / (z^2 - 2 c z + 1).
    // PD: C(z) = kp + kd (1 - 1/z) / Ts, S = 1 / (1 + G C).
    let p = OneDofParams::default();
    let ts = 200e-6;
    let (m, ki, kq) = (p.mass, p.force_current_factor, p.negative_stiffness);
    let w = (kq / m).sqrt();
    let (c, s) = ((w * ts).cosh(), (w * ts).sinh());
    let (b1, b2) = (ki / m * (c - 1.0) / (w * w), ki / m * s / w);
    let (kp, kd) = (2500.0, 8.0); // [A/m], [A s/m]
    let disc = zoh(&p.linear_model().unwrap(), ts).unwrap();
    for f in [1.0, 10.0, 50.0, 200.0, 1000.0, 2400.0] {
        let z = Complex::from_polar(1.0, 2.0 * PI * f * ts);
        let g = ((z - c) * b1 + b2 * s / w) / (z * z - z * (2.0 * c) + 1.0);
        let cz = Complex::new(kp, 0.0) + (Complex::new(1.0, 0.0) - z.inv()) * (kd / ts);
        let s_closed = (Complex::new(1.0, 0.0) + g * cz).inv();
        // the library: plant response and a state-space PD (x+ = y, u = -kd/Ts x + (kp + kd/Ts) y)
        let g_lib = siso_response(disc.a(), disc.b(), disc.c(), 0.0, ts, 2.0 * PI * f);
        let c_lib = siso_response(
            &dmatrix![0.0],
            &dmatrix![1.0],
            &dmatrix![-kd / ts],
            kp + kd / ts,
            ts,
            2.0 * PI * f,
        );
        let s_lib = (Complex::new(1.0, 0.0) + g_lib * c_lib).inv();
        assert!(
            (s_lib - s_closed).norm() <= 1e-9 * s_closed.norm(),
            "{f} Hz: {s_lib} vs {s_closed}"
        );
    }
}

#[test]
fn zones_follow_the_limits() {
    assert_eq!(zone(2.9, ZONE_LIMITS), "A");
    assert_eq!(zone(3.5, ZONE_LIMITS), "B");
    assert_eq!(zone(4.5, ZONE_LIMITS), "C");
    assert_eq!(zone(5.5, ZONE_LIMITS), "D");
}

#[test]
fn the_papers_design_is_stable_and_the_injection_agrees_within_1_db() {
    let plant = OneDofConfig::default();
    let design = OfMpcSpec::default()
        .design(
            &plant.params.linear_model().unwrap(),
            plant.params.nominal_gap,
            Formulation::OffsetFree,
        )
        .unwrap();
    let a = analyse(&plant, &design).unwrap();
    assert!(a.closed_loop_radius < 1.0);
    assert!(a.peak_sensitivity > 1.0 && a.peak_sensitivity.is_finite());
    assert_eq!(a.zone, zone(a.peak_sensitivity, ZONE_LIMITS));
    assert!((a.peak_sensitivity_db - 20.0 * a.peak_sensitivity.log10()).abs() < 1e-12);
    assert!(a.phase_margin_deg.unwrap() > 0.0);
    assert!(a.injection.len() >= 10);
    assert!(
        a.injection_max_deviation_db <= 1.0,
        "deviation {} dB",
        a.injection_max_deviation_db
    );
    // below Nyquist |S| -> 1 at high frequency (the loop gain vanishes)
    assert!(a.frequency_response.last().unwrap().sensitivity_db.abs() < 0.5);
}

/// The internal model in the frequency domain: with a 1x harmonic state at
/// 120 Hz the equivalent compensator has its poles at `e^{+-j 2 pi 120 Ts}`,
/// so the sensitivity `S = 1 / (1 + L)` of the loop (with the current loop
/// the design does not model) vanishes there, and the loop stays stable;
/// the paper's constant-only design has `|S| ~ 1` at 120 Hz.
#[test]
fn a_harmonic_state_puts_a_zero_of_the_sensitivity_at_its_frequency() {
    use amb_analysis::one_dof::Loop;
    use amb_core::harmonic::HarmonicSide;
    use amb_mpc::HarmonicSpec;
    let cfg = OneDofConfig::default();
    let p = &cfg.params;
    let design = |harmonic| {
        OfMpcSpec {
            harmonic,
            ..OfMpcSpec::default()
        }
        .design(
            &p.linear_model().unwrap(),
            p.nominal_gap,
            Formulation::OffsetFree,
        )
        .unwrap()
    };
    let constant = Loop::new(&cfg, &design(None)).unwrap();
    let harmonic = Loop::new(
        &cfg,
        &design(Some(HarmonicSpec::single(
            120.0,
            1,
            HarmonicSide::Input,
            1.0,
        ))),
    )
    .unwrap();
    let s = |l: &Loop, f: f64| (Complex::new(1.0, 0.0) + l.loop_at(f)).inv().norm();
    assert!(s(&constant, 120.0) > 0.3, "{}", s(&constant, 120.0));
    assert!(s(&harmonic, 120.0) < 1e-6, "{}", s(&harmonic, 120.0));
    // a notch, not a shift of the whole loop: at 60 Hz it is of the constant design's order
    assert!(s(&harmonic, 60.0) > 0.1 * s(&constant, 60.0));
    assert!(harmonic.closed_loop_radius().unwrap() < 1.0);
}
