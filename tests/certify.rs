//! The certificate of the embedded box QP's iteration count (issue 31):
//! the paper's design (N = 12, |u| <= 5 A and <= 1 A) over a region of its
//! parameters, checked against the embedded run time's own `BoxQp` at
//! seeded random parameters: no count above the certificate, each equal to
//! that of the pieces containing it, the worst parameter's the worst.

use amb::analysis::certify::{certify, Certificate, CertifyOptions, Region};
use amb::embedded::BoxQp;
use amb::mpc::{Formulation, OfMpcSpec};
use amb_plants::one_dof::OneDofParams;
use nalgebra::DVector;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn design(u_max: f64) -> amb::mpc::OfMpcDesign {
    let spec = OfMpcSpec {
        u_max,
        ..OfMpcSpec::default()
    };
    let params = OneDofParams::default();
    let model = params.linear_model().unwrap();
    spec.design(&model, params.nominal_gap, Formulation::OffsetFree)
        .unwrap()
}

fn region(q: f64, v: f64, d: f64, r: f64) -> Region {
    Region {
        names: vec![],
        lower: vec![-q, -v, -d, -r],
        upper: vec![q, v, d, r],
    }
}

fn a12(m: &nalgebra::DMatrix<f64>) -> [[f64; 12]; 12] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

fn v12(v: &DVector<f64>) -> [f64; 12] {
    std::array::from_fn(|i| v[i])
}

/// The run time's count at `theta`.
fn run_time(cert: &Certificate, qp: &mut BoxQp<12>, theta: &DVector<f64>) -> u32 {
    let (zu, lb, ub) = cert.qp_at(theta);
    let mut z = [0.0; 12];
    qp.solve(
        &a12(&cert.qp.h),
        &a12(&cert.qp.w),
        &v12(&zu),
        &v12(&lb),
        &v12(&ub),
        cert.qp.max_iterations,
        &mut z,
    )
    .iterations
}

fn check(u_max: f64, reg: Region, samples: usize) -> Certificate {
    let d = design(u_max);
    let cert = certify(
        &d,
        &reg,
        &CertifyOptions {
            time_limit_s: 600.0,
            max_iterations: 48,
        },
    )
    .unwrap();
    let mut qp = BoxQp::<12>::new();
    let mut rng = StdRng::seed_from_u64(31);
    let (mut worst, mut n) = (0, 0);
    while n < samples {
        let theta = DVector::from_iterator(
            4,
            (0..4).map(|k| rng.random_range(reg.lower[k]..reg.upper[k])),
        );
        if !cert.in_region(&theta) {
            continue;
        }
        n += 1;
        let it = run_time(&cert, &mut qp, &theta);
        worst = worst.max(it);
        let pieces = cert.pieces_at(&theta);
        assert!(!pieces.is_empty(), "{theta} in no piece");
        let bound = pieces.iter().map(|p| p.iterations).max().unwrap();
        assert!(
            it <= bound,
            "{theta}: {it} iterations above the certificate's {bound}"
        );
        if pieces.len() == 1 {
            assert_eq!(
                it, bound,
                "{theta}: the one piece containing it says {bound}"
            );
        }
    }
    // the worst parameter reproduces the worst count, and sampling finds
    // it: no gap between the bound and the method here
    let w = DVector::from_column_slice(&cert.worst_parameter);
    assert_eq!(run_time(&cert, &mut qp, &w), cert.max_iterations);
    assert_eq!(worst, cert.max_iterations, "sampled worst {worst}");
    assert!(cert.seconds < 600.0);
    cert
}

#[test]
fn the_papers_design_at_5_a_is_certified_and_the_run_time_agrees() {
    // the default region of amb-rig certify: 90 % of the clearance,
    // 0.2 m/s, k_i u_max, half the clearance
    let cert = check(5.0, region(4.5e-4, 0.2, 68.25, 2.5e-4), 50_000);
    assert!(
        cert.max_iterations >= 1,
        "some bound is reached in this region"
    );
}

#[test]
fn the_papers_design_at_1_a_is_certified_and_the_run_time_agrees() {
    let cert = check(1.0, region(4.5e-4, 0.2, 13.65, 2.5e-4), 50_000);
    assert!(cert.max_iterations >= 1);
}

#[test]
fn a_region_where_no_bound_is_reached_is_one_exact_unconstrained_piece() {
    let cert = check(5.0, region(1e-4, 0.02, 10.0, 1e-4), 2_000);
    assert_eq!(cert.max_iterations, 0);
    assert!(cert.exact);
    assert_eq!(cert.pieces.len(), 1);
}

#[test]
fn a_bad_region_is_refused_naming_it() {
    let d = design(5.0);
    let e = certify(
        &d,
        &Region {
            names: vec![],
            lower: vec![0.0, 0.0, 0.0],
            upper: vec![1.0, 1.0, 1.0],
        },
        &CertifyOptions {
            time_limit_s: 10.0,
            max_iterations: 48,
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("region"), "{e}");
    let e = certify(
        &d,
        &region(1e-4, -0.02, 10.0, 1e-4),
        &CertifyOptions {
            time_limit_s: 10.0,
            max_iterations: 48,
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("lower < upper"), "{e}");
}

/// The QP the certificate describes is the controller's: the std active
/// set (amb-mpc, from the design's own target calculator) and the
/// embedded BoxQp on the certificate's affine data give the same input.
#[test]
fn the_certified_qp_is_the_controllers() {
    use amb_core::traits::{MpcBackend, Target, TargetSolver};
    for u_max in [5.0, 1.0] {
        let d = design(u_max);
        let reg = region(4.5e-4, 0.2, 13.65 * u_max, 2.5e-4);
        let cert = certify(
            &d,
            &reg,
            &CertifyOptions {
                time_limit_s: 600.0,
                max_iterations: 48,
            },
        )
        .unwrap();
        let mut backend = d.mpc.active_set_backend().unwrap();
        let mut targets = d.mpc.target_calculator().clone();
        let mut qp = BoxQp::<12>::new();
        let mut rng = StdRng::seed_from_u64(7);
        let (mut n, mut constrained) = (0, 0);
        while n < 2000 {
            let theta = DVector::from_iterator(
                4,
                (0..4).map(|k| rng.random_range(reg.lower[k]..reg.upper[k])),
            );
            if !cert.in_region(&theta) {
                continue;
            }
            n += 1;
            let x_hat = theta.rows(0, 2).into_owned();
            let d_hat = theta.rows(2, 1).into_owned();
            let r = theta.rows(3, 1).into_owned();
            let mut t = Target::zeros(2, 1);
            let _ = targets.solve(&r, &d_hat, &mut t);
            let mut u = DVector::zeros(1);
            let _ = backend.solve(&x_hat, &d_hat, &t, &mut u);
            let (zu, lb, ub) = cert.qp_at(&theta);
            let mut z = [0.0; 12];
            let st = qp.solve(
                &a12(&cert.qp.h),
                &a12(&cert.qp.w),
                &v12(&zu),
                &v12(&lb),
                &v12(&ub),
                48,
                &mut z,
            );
            constrained += usize::from(st.iterations > 0);
            let u_cert = cert.qp.u_target.at(&theta)[0] + z[0];
            assert!(
                (u[0] - u_cert).abs() < 1e-9,
                "{theta}: {} vs {u_cert}",
                u[0]
            );
        }
        assert!(constrained > 100, "{constrained} constrained");
    }
}
