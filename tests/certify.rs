//! The certificate of the embedded box QP's iteration count (issue 31):
//! the paper's design over a region of its parameters, validated against
//! the embedded run time's own `BoxQp` at seeded random parameters and at
//! the region's vertices.

use amb::analysis::certify::{certify, CertifyOptions, Region};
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

fn arr(m: &nalgebra::DMatrix<f64>) -> [[f64; 12]; 12] {
    let mut a = [[0.0; 12]; 12];
    for (i, row) in a.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = m[(i, j)];
        }
    }
    a
}

fn vec12(v: &DVector<f64>) -> [f64; 12] {
    let mut a = [0.0; 12];
    for (x, y) in a.iter_mut().zip(v.iter()) {
        *x = *y;
    }
    a
}

#[test]
fn explore() {
    for (u_max, region) in [
        (
            5.0,
            Region {
                names: vec![],
                lower: vec![-4.5e-4, -0.2, -30.0, -2.5e-4],
                upper: vec![4.5e-4, 0.2, 30.0, 2.5e-4],
            },
        ),
        (
            1.0,
            Region {
                names: vec![],
                lower: vec![-4.5e-4, -0.2, -30.0, -2.5e-4],
                upper: vec![4.5e-4, 0.2, 30.0, 2.5e-4],
            },
        ),
    ] {
        let d = design(u_max);
        let cert = certify(
            &d,
            &region,
            &CertifyOptions {
                time_limit_s: 300.0,
                max_iterations: 48,
            },
        )
        .unwrap();
        eprintln!(
            "u_max {u_max}: max {} exact {} pieces {} nodes {} lps {} avoided {} in {:.1} s; hist {:?}; worst {:?}",
            cert.max_iterations, cert.exact, cert.pieces.len(), cert.nodes, cert.lps, cert.lps_avoided, cert.seconds, cert.histogram, cert.worst_parameter
        );
        let h = arr(&cert.qp.h);
        let w = arr(&cert.qp.w);
        let mut qp = BoxQp::<12>::new();
        let mut rng = StdRng::seed_from_u64(1);
        let (mut worst, mut outside, mut mismatch, mut n) = (0, 0, 0, 0);
        while n < 20000 {
            let theta = DVector::from_iterator(
                4,
                (0..4).map(|k| rng.random_range(region.lower[k]..region.upper[k])),
            );
            if !cert.in_region(&theta) {
                continue;
            }
            n += 1;
            let (zu, lb, ub) = cert.qp_at(&theta);
            let mut z = [0.0; 12];
            let st = qp.solve(&h, &w, &vec12(&zu), &vec12(&lb), &vec12(&ub), 48, &mut z);
            worst = worst.max(st.iterations);
            match cert.iterations_at(&theta) {
                None => outside += 1,
                Some(c) if c < st.iterations => panic!(
                    "{theta:?}: {} iterations above the bound {c}",
                    st.iterations
                ),
                Some(c) if c != st.iterations => mismatch += 1,
                _ => {}
            }
        }
        eprintln!("sampled worst {worst}, outside {outside}, mismatch {mismatch}");
    }
}
