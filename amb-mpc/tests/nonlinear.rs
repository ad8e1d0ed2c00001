//! The nonlinear OF-MPC on the rig's eq (2) model:
//! * the real-time iteration after three iterations on a fixed state gives
//!   the input of the converged nonlinear MPC (Gauss-Newton SQP iterated to
//!   a step below 1e-12 A) within 1 % of the input range, and its cost
//!   within 1 %, over 1000 seeded states;
//! * in closed loop with the nonlinear rig (coils, PI loops, sensor noise),
//!   Fig 7's loads at 14 N and 20 N, where a coil is off, are estimated
//!   to within 1 % with no offset, where the linear OF-MPC's estimate falls
//!   short (printed beside);
//! * a period allocates nothing, and a NaN measurement keeps the inputs
//!   finite;
//! * a landing step to 50 um above the backup bearing needs a longer
//!   horizon than the paper's, a landing ramp does not.

use amb_core::alloc_count::{allocations, CountingAllocator};
use amb_core::nonlinear::{DiscreteModel, Rk4};
use amb_core::traits::{Control, Plant};
use amb_mpc::nonlinear::{NonlinearMpcSpec, NonlinearOfMpc, NonlinearTarget, Rti};
use amb_mpc::{Formulation, OfMpcSpec};
use amb_plants::one_dof::{OneDofAmb, OneDofConfig, OneDofParams, OneDofPrediction};
use amb_plants::Schedule;
use nalgebra::DVector;

#[global_allocator]
static ALLOC: CountingAllocator = CountingAllocator;

fn model(p: &OneDofParams) -> Rk4<OneDofPrediction> {
    Rk4::new(
        OneDofPrediction::new(p, p.bias_current, None).unwrap(),
        OfMpcSpec::default().ts,
        1,
    )
    .unwrap()
}

/// The paper's weights and bounds (Table 2, N = 12, |u| <= 5 A).
fn paper_spec() -> NonlinearMpcSpec {
    let p = OneDofParams::default();
    NonlinearMpcSpec::from_spec(&OfMpcSpec::default(), model(&p).dims()).unwrap()
}

/// The nonlinear OF-MPC of the paper's design beside its OF-MPC.
fn nonlinear(p: &OneDofParams) -> NonlinearOfMpc<Rk4<OneDofPrediction>> {
    NonlinearOfMpc::from_spec(model(p), &OfMpcSpec::default(), p.nominal_gap, linear(p)).unwrap()
}

fn linear(p: &OneDofParams) -> Box<dyn Control + Send> {
    let design = OfMpcSpec::default()
        .design(
            &p.linear_model().unwrap(),
            p.nominal_gap,
            Formulation::OffsetFree,
        )
        .unwrap();
    Box::new(design.controller().unwrap())
}

/// States along a closed-loop run of the nonlinear OF-MPC on the rig:
/// Fig 7's load staircase (2 N steps to 20 N, here 0.2 s a level) with
/// reference steps of +-50 um at the 6 N and the 16 N levels, one state every
/// 10 periods: `(x_hat, d_hat, r)`.
fn closed_loop_states(p: &OneDofParams) -> Vec<(DVector<f64>, DVector<f64>, DVector<f64>)> {
    let cfg = OneDofConfig {
        external_force: Schedule::steps(
            0.0,
            (1..10)
                .map(|k| (0.2 * k as f64, 2.0 * k as f64 + 2.0))
                .collect(),
        )
        .unwrap(),
        ..Default::default()
    };
    let refs = [
        (0.0, 0.0),
        (0.5, 50e-6),
        (0.55, 0.0),
        (1.5, -50e-6),
        (1.55, 0.0),
    ];
    let ts = OfMpcSpec::default().ts;
    let mut plant = OneDofAmb::new(cfg).unwrap();
    let mut nl = nonlinear(p);
    nl.reset(&DVector::zeros(2), &DVector::zeros(1)).unwrap();
    let (mut r, mut y, mut u) = (DVector::zeros(1), DVector::zeros(1), DVector::zeros(1));
    let mut out = Vec::new();
    for k in 0..10_000 {
        let t = k as f64 * ts;
        r[0] = refs
            .iter()
            .rev()
            .find(|(t0, _)| t >= *t0)
            .map_or(0.0, |x| x.1);
        plant.measure(&mut y);
        let _ = nl.step(&r, &y, &mut u);
        let _ = plant.step(&u, ts);
        assert!(
            plant.state().q.abs() < 0.4e-3,
            "the run stays off the stops"
        );
        if k % 10 == 0 {
            out.push((nl.x_hat().clone(), nl.d_hat().clone(), r.clone()));
        }
    }
    out
}

#[test]
fn rti_after_three_iterations_is_the_converged_mpc() {
    let p = OneDofParams::default();
    let spec = paper_spec();
    let mut target = NonlinearTarget::new(model(&p), 20, &DVector::zeros(2), &DVector::zeros(1));
    let mut worst = (0.0_f64, 0.0_f64);
    let mut first = 0.0_f64;
    let mut inside = 0;
    let mut far = 0;
    let states = closed_loop_states(&p);
    assert_eq!(states.len(), 1000);
    for (x0, d, r) in &states {
        let (x0, d, r) = (x0.clone(), d.clone(), r.clone());
        let _ = target.solve(&r, &d, &spec.u_min, &spec.u_max);
        let (x_t, u_t) = (target.x().clone(), target.u().clone());
        let mut p0 = model(&p);
        let lin = p0.linearise(&x_t, &u_t, &d).unwrap();
        let pt = amb_core::riccati::solve_dare(
            lin.state_space().a(),
            lin.state_space().b(),
            &spec.q,
            &spec.r,
        )
        .unwrap()
        .p;
        let mut rti = Rti::new(
            model(&p),
            NonlinearMpcSpec {
                riccati_iterations: 1,
                ..spec.clone()
            },
            &pt,
            &u_t,
        )
        .unwrap();
        let mut full = rti.clone();
        let usable = |st: amb_core::traits::SolveStatus| assert!(st.is_usable(), "{st:?}");
        usable(rti.iterate(&x0, &d, &x_t, &u_t));
        let u_first = rti.inputs()[0];
        for _ in 0..2 {
            usable(rti.iterate(&x0, &d, &x_t, &u_t));
        }
        // the converged MPC: Gauss-Newton SQP with a backtracking line
        // search on the nonlinear cost, to a step below 1e-12 A
        let mut cost = full.cost(&x0, &d, &x_t, &u_t);
        let mut step = DVector::zeros(full.inputs().len());
        for _ in 0..200 {
            let before = full.inputs().clone();
            usable(full.iterate(&x0, &d, &x_t, &u_t));
            step.copy_from(&(full.inputs() - &before));
            let mut alpha = 1.0;
            let mut trial = full.cost(&x0, &d, &x_t, &u_t);
            while trial > cost && alpha > 1e-6 {
                alpha *= 0.5;
                full.set_inputs(&(&before + &step * alpha));
                trial = full.cost(&x0, &d, &x_t, &u_t);
            }
            cost = trial;
            if (step.amax() * alpha) < 1e-12 {
                break;
            }
        }
        let range = spec.u_max[0] - spec.u_min[0];
        let du = (rti.inputs()[0] - full.inputs()[0]).abs() / range;
        let (c3, cf) = (
            rti.cost(&x0, &d, &x_t, &u_t),
            full.cost(&x0, &d, &x_t, &u_t),
        );
        let dc = (c3 - cf) / cf.max(1e-300);
        worst = (worst.0.max(du), worst.1.max(dc));
        far += usize::from(du > 0.01 || dc > 0.01);
        first = first.max((u_first - full.inputs()[0]).abs() / range);
        inside += usize::from(full.inputs()[0].abs() < spec.u_max[0] - 1e-9);
    }
    eprintln!(
        "{inside} of 1000 states with u_0 inside the bounds, {far} off by more than 1 %; worst |u_0 - u_0*| / range {:.2e} (after one iteration {first:.2e}), worst cost excess {:.2e}",
        worst.0, worst.1
    );
    assert!(inside > 500, "{inside}");
    assert!(worst.0 <= 0.01, "{worst:?}");
    assert!(worst.1 <= 0.01, "{worst:?}");
}

/// Fig 7's staircase at 0, 14 and 20 N (0.5 s a level) on the nonlinear
/// rig: the mean load estimate of each level's last 0.2 s over the load,
/// and the mean offset there.
fn staircase(controller: &mut dyn Control) -> (Vec<(f64, f64, f64)>, usize) {
    let levels = [0.0, 14.0, 20.0];
    let cfg = OneDofConfig {
        external_force: Schedule::steps(
            0.0,
            levels
                .iter()
                .enumerate()
                .skip(1)
                .map(|(k, &f)| (0.5 * k as f64, f))
                .collect(),
        )
        .unwrap(),
        ..Default::default()
    };
    let ts = OfMpcSpec::default().ts;
    let mut plant = OneDofAmb::new(cfg).unwrap();
    let (r, mut y, mut u) = (DVector::zeros(1), DVector::zeros(1), DVector::zeros(1));
    controller
        .reset(&DVector::zeros(2), &DVector::zeros(1))
        .unwrap();
    let mut out = Vec::new();
    let mut fallbacks = 0;
    for &f in &levels {
        let (mut d_sum, mut q_sum, mut n) = (0.0, 0.0, 0);
        for step in 0..2500 {
            plant.measure(&mut y);
            fallbacks += usize::from(controller.step(&r, &y, &mut u).fallback_used);
            let _ = plant.step(&u, ts);
            if step >= 1500 {
                d_sum += controller.d_hat()[0];
                q_sum += plant.state().q;
                n += 1;
            }
        }
        out.push((f, d_sum / n as f64, q_sum / n as f64));
    }
    (out, fallbacks)
}

#[test]
fn fig7_loads_with_a_coil_off_are_estimated_without_offset() {
    let p = OneDofParams::default();
    let mut nl = nonlinear(&p);
    let mut lin = linear(&p);
    let (nl_levels, fallbacks) = staircase(&mut nl);
    assert_eq!(fallbacks, 0, "the real-time iteration ran every period");
    let (lin_levels, _) = staircase(lin.as_mut());
    for ((f, d, q), (_, dl, ql)) in nl_levels.iter().zip(&lin_levels) {
        let pct = |v: f64| {
            if *f > 0.0 {
                format!("{:.1} %", 100.0 * v / f)
            } else {
                "-".to_string()
            }
        };
        eprintln!(
            "F = {f} N: nonlinear d_hat {d:.3} N ({}), offset {:.3} um; linear d_hat {dl:.3} N ({}), offset {:.3} um",
            pct(*d),
            q * 1e6,
            pct(*dl),
            ql * 1e6
        );
        assert!(q.abs() < 0.1e-6, "F = {f}: offset {q}");
        if *f > 0.0 {
            assert!(d / f >= 0.99 && d / f <= 1.01, "F = {f}: {d}");
        }
    }
}

#[test]
fn a_period_allocates_nothing_and_survives_nan() {
    let p = OneDofParams::default();
    let mut nl = nonlinear(&p);
    nl.reset(&DVector::zeros(2), &DVector::zeros(1)).unwrap();
    let (r, mut u) = (DVector::from_element(1, 50e-6), DVector::zeros(1));
    let mut y = DVector::from_element(1, 20e-6);
    let _ = nl.step(&r, &y, &mut u);
    let before = allocations();
    for k in 0..500 {
        y[0] = 1e-6 * (k as f64 * 0.1).sin();
        let _ = nl.step(&r, &y, &mut u);
    }
    assert_eq!(allocations() - before, 0);
    let st = nl.step(&r, &DVector::from_element(1, f64::NAN), &mut u);
    assert!(st.measurement_rejected());
    assert!(u.iter().all(|v| v.is_finite() && v.abs() <= 5.0));
}

/// The deepest excursion \[m\] of the state-feedback nonlinear MPC (exact
/// state, no load, `iterations` RTI iterations a period, horizon
/// `horizon`) on the rig's eq (2) (RK4 in 20 substeps a period) when the
/// reference goes from 0 to `to` \[m\] at `speed` \[m/s\] (`None`: a step),
/// over 0.2 s; stops at the backup bearing (`-clearance`).
fn excursion(horizon: usize, iterations: usize, to: f64, speed: Option<f64>) -> f64 {
    let p = OneDofParams::default();
    let clearance = OneDofConfig::default().clearance;
    let s = OfMpcSpec {
        horizon,
        ..OfMpcSpec::default()
    };
    let mut m = model(&p);
    let mut plant = Rk4::new(
        OneDofPrediction::new(&p, p.bias_current, None).unwrap(),
        s.ts,
        20,
    )
    .unwrap();
    let spec = NonlinearMpcSpec::from_spec(&s, m.dims()).unwrap();
    let (z2, z1) = (DVector::zeros(2), DVector::zeros(1));
    let lin = m.linearise(&z2, &z1, &z1).unwrap();
    let ss = lin.state_space();
    let p0 = amb_core::riccati::solve_dare(ss.a(), ss.b(), &spec.q, &spec.r)
        .unwrap()
        .p;
    let (lo, hi) = (spec.u_min.clone(), spec.u_max.clone());
    let mut rti = Rti::new(m.clone(), spec, &p0, &z1).unwrap();
    let mut target = NonlinearTarget::new(m, 2, &z2, &z1);
    let (mut x, mut next, d) = (DVector::zeros(2), DVector::zeros(2), DVector::zeros(1));
    let mut deepest: f64 = 0.0;
    for k in 0..1000 {
        let t = k as f64 * s.ts;
        let r = match speed {
            Some(v) => (-v * t).max(to),
            None => to,
        };
        let _ = target.solve(&DVector::from_element(1, r), &d, &lo, &hi);
        rti.shift();
        for _ in 0..iterations {
            let _ = rti.iterate(&x, &d, target.x(), target.u());
        }
        let u = DVector::from_element(1, rti.inputs()[0]);
        plant.step(&x, &u, &d, &mut next, None);
        x.copy_from(&next);
        deepest = deepest.min(x[0]);
        if x[0] <= -clearance {
            break;
        }
    }
    deepest
}

/// Why `large-stroke` lands along a ramp: a reference *step* to 50 um
/// above the backup bearing overshoots into the bearing with the paper's
/// N = 12 (2.4 ms), even with the RTI iterated to convergence, because
/// braking beyond the bias turns the near coil off and loses most of the
/// gain (at q = -450 um about 86 %, from eq (2)), which neither the short
/// horizon nor the terminal cost of the target's linearisation sees; a
/// horizon of N = 50 (10 ms) sees it and lands; with N = 12 a 5 mm/s ramp
/// lands with less than 5 um overshoot.
#[test]
fn a_landing_step_needs_the_long_horizon_a_ramp_does_not() {
    let (to, clearance) = (-450e-6, OneDofConfig::default().clearance);
    for iterations in [1, 5] {
        let deepest = excursion(12, iterations, to, None);
        assert!(deepest <= -clearance, "N = 12, {iterations} it: {deepest}");
    }
    let long = excursion(50, 1, to, None);
    assert!(
        long > -clearance && long > to - 0.1 * to.abs(),
        "N = 50: {long}"
    );
    let ramp = excursion(12, 1, to, Some(5e-3));
    assert!(ramp > to - 5e-6, "N = 12, ramp: {ramp}");
}
