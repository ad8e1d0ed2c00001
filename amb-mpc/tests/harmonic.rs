//! Harmonic disturbance states in the design pipeline: by the internal-model
//! principle the loop rejects a sinusoidal force at the modelled frequency
//! as eq (10)'s constant state rejects a constant one, also with the plant's
//! gains 20 % off the model's; each objective keeps its own signal free of
//! the harmonic; the design refuses what cannot be estimated; a period does
//! not allocate.

mod common;

use amb_core::alloc_count::{allocations, CountingAllocator};
use amb_core::harmonic::{Harmonic, HarmonicSide};
use amb_core::prelude::*;
use amb_mpc::{Formulation, HarmonicObjective, HarmonicSpec, OfMpcSpec};
use nalgebra::{dmatrix, dvector, DVector};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

const TS: f64 = 200e-6;
const F_HZ: f64 = 120.0;

fn continuous(ki: f64, kq: f64) -> ContinuousLti {
    ContinuousLti::new(
        StateSpace::new(
            dmatrix![0.0, 1.0; kq / common::M, 0.0],
            dmatrix![0.0; ki / common::M],
            dmatrix![0.0; 1.0 / common::M],
            dmatrix![1.0, 0.0],
            dmatrix![0.0],
        )
        .unwrap(),
    )
}

fn spec(harmonic: Option<HarmonicSpec>) -> OfMpcSpec {
    OfMpcSpec {
        harmonic,
        ..OfMpcSpec::default()
    }
}

fn harmonic(objective: HarmonicObjective) -> Option<HarmonicSpec> {
    Some(HarmonicSpec {
        objective,
        ..HarmonicSpec::single(F_HZ, 1, HarmonicSide::Input, 1.0)
    })
}

/// Amplitude of the `f` \[Hz\] component of `x` sampled every `TS` from
/// `t0` (least squares on cos, sin and a constant).
fn tone(x: &[f64], t0: f64, f: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI * f;
    let mut n = nalgebra::Matrix3::<f64>::zeros();
    let mut rhs = nalgebra::Vector3::<f64>::zeros();
    for (k, &v) in x.iter().enumerate() {
        let t = t0 + k as f64 * TS;
        let b = nalgebra::Vector3::new((w * t).cos(), (w * t).sin(), 1.0);
        n += b * b.transpose();
        rhs += b * v;
    }
    let c = n.lu().solve(&rhs).unwrap();
    c[0].hypot(c[1])
}

struct Run {
    q: Vec<f64>,
    u: Vec<f64>,
    force: Vec<f64>,
}

/// The noise-free closed loop on the true plant (`k_i`, `k_q` scaled) under
/// `1 N + 2 N sin(2 pi 120 t)` for 1 s; the last 0.4 s are returned.
fn run(spec: &OfMpcSpec, ki_scale: f64, kq_scale: f64) -> Run {
    let design = spec
        .design(
            &continuous(common::KI, common::KQ),
            6e-4,
            Formulation::OffsetFree,
        )
        .unwrap();
    let (ki, kq) = (common::KI * ki_scale, common::KQ * kq_scale);
    let truth = common::plant_with(ki, kq, TS);
    let mut ctl = design.controller().unwrap();
    let r = dvector![0.0];
    let mut x = dvector![0.0, 0.0];
    let (mut y, mut u) = (DVector::zeros(1), DVector::zeros(1));
    let steps = (1.0 / TS) as usize;
    let keep = (0.4 / TS) as usize;
    let mut out = Run {
        q: Vec::new(),
        u: Vec::new(),
        force: Vec::new(),
    };
    for k in 0..steps {
        let t = k as f64 * TS;
        y[0] = x[0];
        let _ = ctl.step(&r, &y, &mut u);
        if k >= steps - keep {
            out.q.push(x[0]);
            out.u.push(u[0]);
            out.force.push(ki * u[0] + kq * x[0]);
        }
        // the force held over the period at its value at the period's start
        let f = 1.0 + 2.0 * (2.0 * std::f64::consts::PI * F_HZ * t).sin();
        x = truth.a() * &x + truth.b() * &u + truth.bd() * dvector![f];
    }
    out
}

fn t0() -> f64 {
    1.0 - 0.4
}

#[test]
fn centring_rejects_the_harmonic_force_despite_mismatch() {
    for (ki, kq) in [(1.0, 1.0), (1.2, 0.8), (0.8, 1.2)] {
        let base = run(&spec(None), ki, kq);
        let harm = run(&spec(harmonic(HarmonicObjective::Centring)), ki, kq);
        let (a0, a1) = (tone(&base.q, t0(), F_HZ), tone(&harm.q, t0(), F_HZ));
        // the constant-only loop follows the force by micrometres
        assert!(
            a0 > 1e-7,
            "k_i x{ki}, k_q x{kq}: baseline 120 Hz orbit {a0:e} m"
        );
        assert!(
            a1 < 1e-3 * a0,
            "k_i x{ki}, k_q x{kq}: 120 Hz orbit {a1:e} m vs baseline {a0:e} m"
        );
        // and the constant part stays offset-free
        let mean = harm.q.iter().sum::<f64>() / harm.q.len() as f64;
        assert!(mean.abs() < 1e-9, "mean {mean:e} m");
    }
}

/// Current-free: no 120 Hz in the control current; the rotor then moves
/// freely under the force: `2 N |C (e^{j w Ts} I - A)^-1 B_d|` of the
/// discrete model (the force held over each period, as the test applies
/// it), within 2 % of the continuous mass on its negative spring, `2 N /
/// |k_q - m w^2|`.
#[test]
fn current_free_leaves_the_force_to_the_mass() {
    let base = run(&spec(None), 1.0, 1.0);
    let harm = run(&spec(harmonic(HarmonicObjective::InputFree)), 1.0, 1.0);
    let (i0, i1) = (tone(&base.u, t0(), F_HZ), tone(&harm.u, t0(), F_HZ));
    assert!(
        i1 < 1e-3 * i0,
        "120 Hz current {i1:e} A vs baseline {i0:e} A"
    );
    let theta = 2.0 * std::f64::consts::PI * F_HZ * TS;
    let p = common::plant_with(common::KI, common::KQ, TS);
    let c = |m: &nalgebra::DMatrix<f64>| m.map(|v| nalgebra::Complex::new(v, 0.0));
    let z = nalgebra::Complex::new(theta.cos(), theta.sin());
    let resolvent = nalgebra::DMatrix::<nalgebra::Complex<f64>>::identity(2, 2) * z - c(p.a());
    let g = resolvent.lu().solve(&c(p.bd())).unwrap();
    let discrete = 2.0 * g[(0, 0)].norm();
    let w = 2.0 * std::f64::consts::PI * F_HZ;
    let continuous = 2.0 / (common::KQ - common::M * w * w).abs();
    assert!((discrete - continuous).abs() < 0.02 * continuous);
    let q = tone(&harm.q, t0(), F_HZ);
    assert!(
        (q - discrete).abs() < 1e-3 * discrete,
        "orbit {q:e} m vs free {discrete:e} m"
    );
}

/// Force-free: no 120 Hz in the bearing force `k_i i + k_q q`, with the
/// regulated output given as `C_z = [k_q, 0]`, `D_z = [k_i]`.
#[test]
fn force_free_keeps_the_bearing_force_free_of_the_harmonic() {
    let objective = HarmonicObjective::Output {
        c_z: dmatrix![common::KQ, 0.0],
        d_z: dmatrix![common::KI],
    };
    let base = run(&spec(None), 1.0, 1.0);
    let harm = run(&spec(harmonic(objective)), 1.0, 1.0);
    let (f0, f1) = (tone(&base.force, t0(), F_HZ), tone(&harm.force, t0(), F_HZ));
    assert!(
        f1 < 1e-3 * f0,
        "120 Hz bearing force {f1:e} N vs baseline {f0:e} N"
    );
}

/// An output-side (runout) harmonic: a 5 um, 120 Hz signal on the sensor is
/// estimated and not followed: the true position keeps no 120 Hz part,
/// where the constant-only loop moves the rotor to follow it.
#[test]
fn runout_is_estimated_and_not_followed() {
    let design_of = |h: Option<HarmonicSpec>| {
        spec(h)
            .design(
                &continuous(common::KI, common::KQ),
                6e-4,
                Formulation::OffsetFree,
            )
            .unwrap()
    };
    let truth = common::plant_with(common::KI, common::KQ, TS);
    let amp = |design: amb_mpc::OfMpcDesign| {
        let mut ctl = design.controller().unwrap();
        let (r, mut x) = (dvector![0.0], dvector![0.0, 0.0]);
        let (mut y, mut u) = (DVector::zeros(1), DVector::zeros(1));
        let mut q = Vec::new();
        for k in 0..5000 {
            let t = k as f64 * TS;
            y[0] = x[0] + 5e-6 * (2.0 * std::f64::consts::PI * F_HZ * t).cos();
            let _ = ctl.step(&r, &y, &mut u);
            if k >= 3000 {
                q.push(x[0]);
            }
            x = truth.a() * &x + truth.b() * &u;
        }
        tone(&q, 3000.0 * TS, F_HZ)
    };
    let base = amp(design_of(None));
    let reject = amp(design_of(Some(HarmonicSpec::single(
        F_HZ,
        1,
        HarmonicSide::Output,
        1e-10,
    ))));
    assert!(base > 2e-7, "the baseline follows the runout: {base:e} m");
    assert!(
        reject < 1e-3 * base,
        "true orbit {reject:e} m vs baseline {base:e} m"
    );
}

#[test]
fn the_design_refuses_what_it_cannot_estimate() {
    let plant = continuous(common::KI, common::KQ);
    let design = |h: HarmonicSpec| {
        spec(Some(h))
            .design(&plant, 6e-4, Formulation::OffsetFree)
            .unwrap_err()
            .to_string()
    };
    // at or beyond Nyquist (2500 Hz at Ts = 200 us)
    let e = design(HarmonicSpec::single(2500.0, 1, HarmonicSide::Input, 1.0));
    assert!(e.contains("Nyquist"), "{e}");
    // 0 Hz is the constant state
    let e = design(HarmonicSpec::single(0.0, 1, HarmonicSide::Input, 1.0));
    assert!(e.contains("0 Hz"), "{e}");
    // one output cannot tell a 1x force from a 1x runout
    let mut both = HarmonicSpec::single(F_HZ, 1, HarmonicSide::Input, 1.0);
    both.harmonics.push(Harmonic {
        order: 1,
        side: HarmonicSide::Output,
    });
    both.w.push(1e-10);
    let e = design(both);
    assert!(e.contains("not detectable"), "{e}");
    // the w list must match the harmonics
    let mut short = HarmonicSpec::single(F_HZ, 1, HarmonicSide::Input, 1.0);
    short.w.clear();
    let e = design(short);
    assert!(e.contains("one entry per harmonic"), "{e}");
    // a harmonic on a lightly damped plant mode: an undamped 120 Hz oscillator
    let w = 2.0 * std::f64::consts::PI * F_HZ;
    let resonant = ContinuousLti::new(
        StateSpace::new(
            dmatrix![0.0, 1.0; -w * w, 0.0],
            dmatrix![0.0; 1.0],
            dmatrix![0.0; 1.0],
            dmatrix![1.0, 0.0],
            dmatrix![0.0],
        )
        .unwrap(),
    );
    let e = spec(Some(HarmonicSpec::single(
        F_HZ,
        1,
        HarmonicSide::Input,
        1.0,
    )))
    .design(&resonant, 6e-4, Formulation::OffsetFree)
    .unwrap_err()
    .to_string();
    assert!(e.contains("pole of the plant"), "{e}");
}

#[test]
fn a_harmonic_period_does_not_allocate() {
    let design = spec(harmonic(HarmonicObjective::Centring))
        .design(
            &continuous(common::KI, common::KQ),
            6e-4,
            Formulation::OffsetFree,
        )
        .unwrap();
    let mut ctl = design.controller().unwrap();
    let r = dvector![0.0];
    let (mut y, mut u) = (DVector::zeros(1), DVector::zeros(1));
    let _ = ctl.step(&r, &y, &mut u);
    let before = allocations();
    let mut constrained = 0;
    for k in 0..5000 {
        // the measured frequency drifts around the design's
        assert!(Control::follow(&mut ctl, F_HZ + (k % 7) as f64));
        y[0] = match k % 17 {
            4 => f64::NAN,
            0..=3 => 4e-4,
            _ => 1e-5 * (k as f64 * 0.1).sin(),
        };
        let st = ctl.step(&r, &y, &mut u);
        if st.solve.outcome == SolveOutcome::Optimal {
            constrained += 1;
        }
        assert!(u[0].is_finite() && u[0].abs() <= 5.0);
    }
    assert_eq!(allocations() - before, 0);
    assert!(
        constrained > 0,
        "the test must exercise the active-set path"
    );
}

/// The closed loop of [`run`] under `2 N sin(phi(t))` with the frequency
/// `f(t)` \[Hz\]; with `follow` the controller is told `f(t)` every period
/// (a measured spin speed). The true `q` over the last 0.2 s.
fn run_following(spec: &OfMpcSpec, f: impl Fn(f64) -> f64, follow: bool) -> Vec<f64> {
    let design = spec
        .design(
            &continuous(common::KI, common::KQ),
            6e-4,
            Formulation::OffsetFree,
        )
        .unwrap();
    let truth = common::plant_with(common::KI, common::KQ, TS);
    let mut ctl = design.controller().unwrap();
    let (r, mut x) = (dvector![0.0], dvector![0.0, 0.0]);
    let (mut y, mut u) = (DVector::zeros(1), DVector::zeros(1));
    let (steps, keep) = ((1.2 / TS) as usize, (0.2 / TS) as usize);
    let mut phase = 0.0f64;
    let mut q = Vec::new();
    for k in 0..steps {
        let t = k as f64 * TS;
        if follow {
            assert!(Control::follow(&mut ctl, f(t)));
        }
        y[0] = x[0];
        let _ = ctl.step(&r, &y, &mut u);
        if k >= steps - keep {
            q.push(x[0]);
        }
        x = truth.a() * &x + truth.b() * &u + truth.bd() * dvector![2.0 * phase.sin()];
        phase += 2.0 * std::f64::consts::PI * f(t) * TS;
    }
    q
}

fn peak(q: &[f64]) -> f64 {
    q.iter().fold(0.0, |m: f64, v| m.max(v.abs()))
}

/// A design made at 110 Hz under a 120 Hz load: without the measured
/// frequency its oscillator turns at the wrong rate and rejects little;
/// told 120 Hz it rejects the load as the 120 Hz design does, in both
/// estimator forms.
#[test]
fn following_the_measured_frequency_restores_the_internal_model() {
    for form in [
        amb_estimators::EstimatorForm::Predictor,
        amb_estimators::EstimatorForm::Filter,
    ] {
        let mut off = spec(Some(HarmonicSpec::single(
            110.0,
            1,
            HarmonicSide::Input,
            1.0,
        )));
        off.form = form;
        let base = peak(&run_following(&spec(None), |_| F_HZ, false));
        let stale = peak(&run_following(&off, |_| F_HZ, false));
        let followed = peak(&run_following(&off, |_| F_HZ, true));
        assert!(
            stale > 0.05 * base,
            "{form:?}: 10 Hz off rejects {stale:e} vs {base:e} m"
        );
        assert!(
            followed < 1e-3 * base,
            "{form:?}: followed {followed:e} vs {base:e} m"
        );
    }
}

/// A sweep of the load from 100 to 140 Hz over 1.2 s (33 Hz/s, a rotor's
/// run-up at 2000 rpm/s), followed every period by a design at 120 Hz:
/// the orbit stays within 2 % of the constant-only loop's (measured: 0.3 %).
#[test]
fn a_followed_sweep_stays_rejected() {
    let sweep = |t: f64| 100.0 + 40.0 * t / 1.2;
    let at_120 = spec(Some(HarmonicSpec::single(
        F_HZ,
        1,
        HarmonicSide::Input,
        1.0,
    )));
    let base = peak(&run_following(&spec(None), sweep, false));
    let stale = peak(&run_following(&at_120, sweep, false));
    let followed = peak(&run_following(&at_120, sweep, true));
    // at the end of the sweep the load is at 140 Hz: the unfollowed design
    // is no better than the constant-only one
    assert!(
        stale > 0.5 * base,
        "unfollowed sweep {stale:e} vs {base:e} m"
    );
    assert!(
        followed < 0.02 * base,
        "followed sweep {followed:e} vs {base:e} m"
    );
}

#[test]
fn follow_refuses_what_it_cannot_turn_at() {
    let design = spec(harmonic(HarmonicObjective::Centring))
        .design(
            &continuous(common::KI, common::KQ),
            6e-4,
            Formulation::OffsetFree,
        )
        .unwrap();
    let mut ctl = design.controller().unwrap();
    for f in [f64::NAN, 0.0, -5.0, 2500.0, f64::INFINITY] {
        assert!(!Control::follow(&mut ctl, f), "{f}");
    }
    assert!(Control::follow(&mut ctl, 2499.0));
    assert_eq!(ctl.estimator().followed_hz(), Some(2499.0));
    // a design without harmonic states follows nothing
    let plain = spec(None)
        .design(
            &continuous(common::KI, common::KQ),
            6e-4,
            Formulation::OffsetFree,
        )
        .unwrap();
    assert!(!Control::follow(&mut plain.controller().unwrap(), 120.0));
}
