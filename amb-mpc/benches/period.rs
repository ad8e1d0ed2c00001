//! One full control period (estimator update + target + MPC solve) on the
//! paper's 1-DOF configuration (5 kHz, N = 12, Table 3), per backend, for an
//! unconstrained and a constrained state, and the same two periods on the
//! `no_std` run time (`period/embedded/*`; with a 1x harmonic state
//! `period/active_set_harmonic/*` and `period/embedded_harmonic/*`); then the distribution of the
//! solve time alone over 10,000 seeded random states (median, p99, max).
//!
//! Last: one whole period (estimator, targets, QP) over 10,000 seeded
//! states for the std controller and for the same design exported to the
//! `no_std` run time of `amb-embedded`, at |u| <= 5 A and <= 1 A.
//!
//! Run: `cargo bench -p amb-mpc --bench period`
//! With OSQP as a peer (needs cmake): `cargo bench -p amb-mpc --bench period --features osqp-peer`

use std::hint::black_box;
use std::time::Instant;

use amb_core::prelude::*;
use amb_estimators::{KalmanSettings, SteadyStateKalman};
use amb_mpc::{MpcDesign, MpcSettings, TargetCalculator};
use criterion::Criterion;
use nalgebra::{dmatrix, dvector, DMatrix, DVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Eq (7) with Table 1's mass, `k_i` and `k_q`.
fn plant() -> ContinuousLti {
    let (m, ki, kq) = (3.41, 13.65, 11400.0);
    let ss = StateSpace::new(
        dmatrix![0.0, 1.0; kq / m, 0.0],
        dmatrix![0.0; ki / m],
        dmatrix![0.0; 1.0 / m],
        dmatrix![1.0, 0.0],
        dmatrix![0.0],
    )
    .unwrap();
    ContinuousLti::new(ss)
}

fn model() -> AugmentedModel {
    AugmentedModel::new(zoh(&plant(), 200e-6).unwrap()).unwrap()
}

fn settings() -> MpcSettings {
    MpcSettings::new(
        12,
        DMatrix::from_diagonal(&dvector![5e6, 0.1]),
        dmatrix![1.0],
        5.0,
    )
}

fn kalman(m: &AugmentedModel) -> SteadyStateKalman {
    let w = DMatrix::from_diagonal(&dvector![4e-10, 4e-10, 1.0]);
    SteadyStateKalman::new(m, KalmanSettings::new(w, dmatrix![4e-10])).unwrap()
}

/// Benchmarks one period from the estimate `x0` (reset before each period).
fn period<B: MpcBackend>(
    c: &mut Criterion,
    name: &str,
    design: &MpcDesign,
    backend: B,
    x0: [f64; 2],
) {
    let m = model();
    time_period(c, name, design.controller(kalman(&m), backend).unwrap(), x0);
}

/// Benchmarks one period of `ctl` from the estimate `x0` and no
/// disturbance (reset before each period).
fn time_period<B: MpcBackend>(
    c: &mut Criterion,
    name: &str,
    mut ctl: amb_mpc::OffsetFreeMpc<SteadyStateKalman, B>,
    x0: [f64; 2],
) {
    let (x0, d0) = (dvector![x0[0], x0[1]], DVector::zeros(ctl.dims().nd));
    let (r, y) = (dvector![0.0], dvector![x0[0]]);
    let mut u = DVector::zeros(1);
    ctl.estimator_mut().reset(&x0, &d0).unwrap();
    let st = ctl.step(&r, &y, &mut u);
    println!(
        "{name}: solve outcome {:?}, {} iterations",
        st.solve.outcome, st.solve.iterations
    );
    c.bench_function(name, |b| {
        b.iter(|| {
            ctl.estimator_mut().reset(&x0, &d0).unwrap();
            black_box(ctl.step(black_box(&r), black_box(&y), &mut u))
        })
    });
}

/// One period of the OF-MPC with a 1x harmonic disturbance state at 120 Hz
/// (input side, centring) beside the constant one, from the estimate `x0`.
fn harmonic_period(c: &mut Criterion, name: &str, x0: [f64; 2]) {
    let spec = amb_mpc::OfMpcSpec {
        harmonic: Some(amb_mpc::HarmonicSpec::single(
            120.0,
            1,
            amb_core::harmonic::HarmonicSide::Input,
            1.0,
        )),
        ..amb_mpc::OfMpcSpec::default()
    };
    let design = spec
        .design(&plant(), 6e-4, amb_mpc::Formulation::OffsetFree)
        .unwrap();
    time_period(c, name, design.controller().unwrap(), x0);
}

/// Solve-time distribution of `solve` over seeded random states.
fn distribution(
    name: &str,
    design: &MpcDesign,
    mut solve: impl FnMut(&DVector<f64>, &DVector<f64>, &Target, &mut DVector<f64>),
) {
    let mut tc: TargetCalculator = design.target_calculator().clone();
    let mut rng = StdRng::seed_from_u64(42);
    let (mut t, mut u) = (Target::zeros(2, 1), DVector::zeros(1));
    // first: one timing per state (includes the machine's interruptions);
    // second: the fastest of 5 repeats per state (the computation's own cost)
    let mut times = Vec::with_capacity(10_000);
    let mut best = Vec::with_capacity(10_000);
    for _ in 0..10_000 {
        let x = dvector![rng.random_range(-6e-4..6e-4), rng.random_range(-0.1..0.1)];
        let d = dvector![rng.random_range(-20.0..20.0)];
        let _ = tc.solve(&dvector![0.0], &d, &mut t);
        let mut fastest = f64::INFINITY;
        for rep in 0..5 {
            let start = Instant::now();
            solve(&x, &d, &t, &mut u);
            let ns = start.elapsed().as_nanos() as f64;
            if rep == 0 {
                times.push(ns);
            }
            fastest = fastest.min(ns);
            black_box(&u);
        }
        best.push(fastest);
    }
    for v in [&mut times, &mut best] {
        v.sort_by(|a, b| a.total_cmp(b));
    }
    let pct = |v: &[f64], p: f64| v[((v.len() - 1) as f64 * p) as usize];
    println!(
        "| {name} | {:.0} ns | {:.0} ns | {:.0} ns | {:.0} ns |",
        pct(&times, 0.5),
        pct(&times, 0.99),
        times[times.len() - 1],
        best[best.len() - 1]
    );
}

/// The whole-period distribution over 10,000 seeded states: the
/// controller is reset to the state, stepped once untimed (so that the
/// predictor holds a pending measurement) and the next period timed, once
/// and as the fastest of 5 repeats.
fn whole_period(label: &str, mut step: impl FnMut([f64; 2], f64, f64, f64) -> f64) {
    let mut rng = StdRng::seed_from_u64(7);
    let mut times = Vec::with_capacity(10_000);
    let mut best = Vec::with_capacity(10_000);
    for _ in 0..10_000 {
        let x = [rng.random_range(-6e-4..6e-4), rng.random_range(-0.1..0.1)];
        let d = rng.random_range(-20.0..20.0);
        let u_prev = rng.random_range(-1.0..1.0);
        let mut fastest = f64::INFINITY;
        for rep in 0..5 {
            let ns = step(x, d, u_prev, x[0]);
            if rep == 0 {
                times.push(ns);
            }
            fastest = fastest.min(ns);
        }
        best.push(fastest);
    }
    for v in [&mut times, &mut best] {
        v.sort_by(|a, b| a.total_cmp(b));
    }
    let pct = |v: &[f64], p: f64| v[((v.len() - 1) as f64 * p) as usize];
    println!(
        "| {label} | {:.0} ns | {:.0} ns | {:.0} ns | {:.0} ns | {:.0} ns |",
        pct(&times, 0.5),
        pct(&times, 0.99),
        times[times.len() - 1],
        pct(&best, 0.5),
        best[best.len() - 1]
    );
}

/// The paper's rig (Table 1) designed by `OfMpcSpec` with `|u| <= u_max`,
/// and the same design exported to bytes and loaded by the run time.
fn paper_design(u_max: f64) -> (amb_mpc::OfMpcDesign, Box<amb_embedded::PaperDesign>) {
    use amb_mpc::{DesignArtefact, Formulation, OfMpcSpec};
    let spec = OfMpcSpec {
        u_max,
        ..OfMpcSpec::default()
    };
    let ss = StateSpace::new(
        dmatrix![0.0, 1.0; 11400.0 / 3.41, 0.0],
        dmatrix![0.0; 13.65 / 3.41],
        dmatrix![0.0; 1.0 / 3.41],
        dmatrix![1.0, 0.0],
        dmatrix![0.0],
    )
    .unwrap();
    let d = spec
        .design(&ContinuousLti::new(ss), 6e-4, Formulation::OffsetFree)
        .unwrap();
    let artefact =
        DesignArtefact::new(&d, spec.ts, Some(spec.clone()), Default::default()).unwrap();
    let bytes = artefact.to_bytes();
    (
        d,
        Box::new(amb_embedded::PaperDesign::from_bytes(&bytes).unwrap()),
    )
}

fn periods_side_by_side() {
    use amb_embedded::PaperController;
    println!("\nOne whole period (estimator + targets + QP) over 10,000 seeded states (|q| < 0.6 mm, |v| < 0.1 m/s, |d| < 20 N), std and embedded measured in this one run:\n");
    println!("| run time, bound | median | p99 | max | median of best of 5 | max of best of 5 |\n|---|---|---|---|---|---|");
    // the clock itself: a timed region with nothing in it
    whole_period("nothing (the timer's own cost)", |x, _, _, _| {
        let start = Instant::now();
        black_box(x);
        start.elapsed().as_nanos() as f64
    });
    for u_max in [5.0, 1.0] {
        let (d, design) = paper_design(u_max);
        let mut std_ctl = d.controller().unwrap();
        let (mut r, mut y, mut u) = (dvector![0.0], dvector![0.0], DVector::zeros(1));
        whole_period(
            &format!("std (amb-mpc), |u| <= {u_max} A"),
            |x, dh, up, meas| {
                std_ctl.reset(&dvector![x[0], x[1]], &dvector![dh]).unwrap();
                std_ctl.set_last_input(&dvector![up]).unwrap();
                y[0] = meas;
                r[0] = 0.0;
                let _ = std_ctl.step(&r, &y, &mut u);
                let start = Instant::now();
                let _ = black_box(std_ctl.step(black_box(&r), black_box(&y), &mut u));
                start.elapsed().as_nanos() as f64
            },
        );
        let mut emb = PaperController::new(&design).unwrap();
        whole_period(
            &format!("embedded (amb-embedded), |u| <= {u_max} A"),
            |x, dh, up, meas| {
                emb.reset(&x, &[dh]);
                emb.set_last_input(&[up]);
                let _ = emb.step(&[0.0], &[meas]);
                let start = Instant::now();
                let _ = black_box(emb.step(black_box(&[0.0]), black_box(&[meas])));
                start.elapsed().as_nanos() as f64
            },
        );
    }
}

/// The same two periods on the `no_std` run time (the paper's design at
/// |u| <= 5 A, exported to bytes and loaded back).
fn embedded_periods(c: &mut Criterion) {
    use amb_embedded::PaperController;
    let (_, design) = paper_design(5.0);
    let mut emb = PaperController::new(&design).unwrap();
    for (label, x0) in [
        ("unconstrained", [50e-6, 0.0]),
        ("constrained", [0.5e-3, 0.1]),
    ] {
        emb.reset(&x0, &[0.0]);
        let (_, st) = emb.step(&[0.0], &[x0[0]]);
        println!(
            "period/embedded/{label}: solve outcome {:?}, {} iterations",
            st.solve.outcome, st.solve.iterations
        );
        c.bench_function(&format!("period/embedded/{label}"), |b| {
            b.iter(|| {
                emb.reset(&x0, &[0.0]);
                black_box(emb.step(black_box(&[0.0]), black_box(&[x0[0]])))
            })
        });
    }
}

/// The harmonic design of [`harmonic_period`] on the `no_std` run time
/// (`Design<2, 3, 5, 1, 1, 12>`), its oscillators following 121 Hz (one
/// `follow` a period, as a speed-following firmware calls it).
fn embedded_harmonic_periods(c: &mut Criterion) {
    use amb_mpc::{DesignArtefact, OfMpcSpec};
    type Harmonic = amb_embedded::Design<2, 3, 5, 1, 1, 12>;
    let spec = OfMpcSpec {
        harmonic: Some(amb_mpc::HarmonicSpec::single(
            120.0,
            1,
            amb_core::harmonic::HarmonicSide::Input,
            1.0,
        )),
        ..OfMpcSpec::default()
    };
    let d = spec
        .design(&plant(), 6e-4, amb_mpc::Formulation::OffsetFree)
        .unwrap();
    let bytes = DesignArtefact::new(&d, spec.ts, Some(spec.clone()), Default::default())
        .unwrap()
        .to_bytes();
    let design = Box::new(Harmonic::from_bytes(&bytes).unwrap());
    let mut emb = amb_embedded::Controller::<_, 2, 3, 5, 1, 1, 12>::new(&*design).unwrap();
    for (label, x0) in [
        ("unconstrained", [50e-6, 0.0]),
        ("constrained", [0.5e-3, 0.1]),
    ] {
        emb.reset(&x0, &[0.0; 3]);
        let (_, st) = emb.step(&[0.0], &[x0[0]]);
        println!(
            "period/embedded_harmonic/{label}: solve outcome {:?}, {} iterations",
            st.solve.outcome, st.solve.iterations
        );
        c.bench_function(&format!("period/embedded_harmonic/{label}"), |b| {
            b.iter(|| {
                emb.reset(&x0, &[0.0; 3]);
                emb.follow(black_box(121.0));
                black_box(emb.step(black_box(&[0.0]), black_box(&[x0[0]])))
            })
        });
    }
}

fn main() {
    if std::env::args().any(|a| a == "--periods-only") {
        periods_side_by_side();
        return;
    }
    let design = MpcDesign::new(&model(), settings()).unwrap();
    let mut c = Criterion::default().configure_from_args();
    // 50 um at rest: the LQ law is well inside 5 A; 0.5 mm moving at 0.1 m/s
    // (a touchdown recovery): the bounds are active
    for (label, x0) in [
        ("unconstrained", [50e-6, 0.0]),
        ("constrained", [0.5e-3, 0.1]),
    ] {
        period(
            &mut c,
            &format!("period/active_set/{label}"),
            &design,
            design.active_set_backend().unwrap(),
            x0,
        );
        harmonic_period(&mut c, &format!("period/active_set_harmonic/{label}"), x0);
        period(
            &mut c,
            &format!("period/clarabel/{label}"),
            &design,
            design.clarabel_backend().unwrap(),
            x0,
        );
        period(
            &mut c,
            &format!("period/lq/{label}"),
            &design,
            design.lq_backend(),
            x0,
        );
        #[cfg(feature = "osqp-peer")]
        period(
            &mut c,
            &format!("period/osqp/{label}"),
            &design,
            osqp_peer::OsqpBackend::new(&design),
            x0,
        );
    }
    embedded_periods(&mut c);
    embedded_harmonic_periods(&mut c);
    c.final_summary();

    println!("\nSolve time over 10,000 random states (|q| < 0.6 mm, |v| < 0.1 m/s, |d| < 20 N):\n");
    println!(
        "| backend | median | p99 | max | max of per-state best of 5 |\n|---|---|---|---|---|"
    );
    let mut fast = design.active_set_backend().unwrap();
    distribution("active set", &design, |x, d, t, u| {
        let _ = fast.solve(x, d, t, u);
    });
    let mut cl = design.clarabel_backend().unwrap();
    distribution("clarabel", &design, |x, d, t, u| {
        let _ = cl.solve(x, d, t, u);
    });
    let mut lq = design.lq_backend();
    distribution("LQ (clipped)", &design, |x, d, t, u| {
        let _ = lq.solve(x, d, t, u);
    });
    #[cfg(feature = "osqp-peer")]
    {
        let mut os = osqp_peer::OsqpBackend::new(&design);
        distribution("OSQP 0.6 (peer)", &design, |x, d, t, u| {
            os.solve(x, d, t, u);
        });
    }
    periods_side_by_side();
}

#[cfg(feature = "osqp-peer")]
mod osqp_peer {
    //! The identical condensed QP through OSQP, warm-started, data updated in place.
    use amb_core::prelude::*;
    use amb_mpc::MpcDesign;
    use nalgebra::DVector;
    use osqp::{CscMatrix, Problem, Settings};

    pub struct OsqpBackend {
        prob: Problem,
        dims: Dims,
        f: nalgebra::DMatrix<f64>,
        f_c: nalgebra::DMatrix<f64>,
        a: nalgebra::DMatrix<f64>,
        b: nalgebra::DMatrix<f64>,
        bd: nalgebra::DMatrix<f64>,
        u_min: f64,
        u_max: f64,
        q: Vec<f64>,
        l: Vec<f64>,
        up: Vec<f64>,
    }

    impl OsqpBackend {
        pub fn new(design: &MpcDesign) -> Self {
            let p = design.problem();
            let h = p.hessian();
            let m = h.nrows();
            let rows: Vec<Vec<f64>> = (0..m)
                .map(|i| (0..m).map(|j| h[(i, j)]).collect())
                .collect();
            let pm = CscMatrix::from(&rows).into_upper_tri();
            let eye: Vec<Vec<f64>> = (0..m)
                .map(|i| (0..m).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
                .collect();
            let am = CscMatrix::from(&eye);
            let settings = Settings::default()
                .verbose(false)
                .eps_abs(1e-9)
                .eps_rel(1e-9)
                .polish(true)
                .warm_start(true);
            let zeros = vec![0.0; m];
            let l = vec![-5.0; m];
            let u = vec![5.0; m];
            let prob = Problem::new(pm, &zeros, am, &l, &u, &settings).unwrap();
            let s = p.settings();
            Self {
                prob,
                dims: p.dims(),
                f: p.f().clone(),
                f_c: p.f_c().clone(),
                a: design_model_a(design),
                b: design_model_b(design),
                bd: design_model_bd(design),
                u_min: s.u_min[0],
                u_max: s.u_max[0],
                q: zeros.clone(),
                l,
                up: u,
            }
        }
    }

    fn design_model_a(d: &MpcDesign) -> nalgebra::DMatrix<f64> {
        d.problem().model_a().clone()
    }
    fn design_model_b(d: &MpcDesign) -> nalgebra::DMatrix<f64> {
        d.problem().model_b().clone()
    }
    fn design_model_bd(d: &MpcDesign) -> nalgebra::DMatrix<f64> {
        d.problem().model_bd().clone()
    }

    impl MpcBackend for OsqpBackend {
        fn dims(&self) -> Dims {
            self.dims
        }
        fn solve(
            &mut self,
            x: &DVector<f64>,
            d: &DVector<f64>,
            t: &Target,
            u: &mut DVector<f64>,
        ) -> SolveStatus {
            let dx0 = x - &t.x;
            let c = &self.a * &t.x + &self.b * &t.u + &self.bd * d - &t.x;
            let q = &self.f * dx0 + &self.f_c * c;
            self.q.copy_from_slice(q.as_slice());
            for i in 0..self.l.len() {
                self.l[i] = self.u_min - t.u[0];
                self.up[i] = self.u_max - t.u[0];
            }
            self.prob.update_lin_cost(&self.q);
            self.prob.update_bounds(&self.l, &self.up);
            let st = self.prob.solve();
            match st.x() {
                Some(z) => {
                    u[0] = t.u[0] + z[0];
                    SolveStatus {
                        outcome: SolveOutcome::Optimal,
                        iterations: st.iter(),
                    }
                }
                None => SolveStatus {
                    outcome: SolveOutcome::Failed,
                    iterations: 0,
                },
            }
        }
    }
}
