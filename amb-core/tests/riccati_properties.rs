//! Seeded property tests of the DARE solver on random systems up to
//! nx = 12, nu = 4.

use amb_core::riccati::solve_dare;
use amb_core::structure::spectral_radius;
use amb_core::CoreError;
use nalgebra::DMatrix;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn config() -> Config {
    Config {
        cases: 96,
        rng_seed: RngSeed::Fixed(0x05ee_da3b),
        failure_persistence: None,
        ..Config::default()
    }
}

/// A random system: `A` scaled to spectral radius `rho` (so it is open-loop
/// unstable for rho > 1), `B` random, `Q = G G' + eps I`, `R = H H' + I`.
fn system() -> impl Strategy<Value = (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)> {
    (1usize..=12, 1usize..=4, 0.3f64..2.0).prop_flat_map(|(nx, nu, rho)| {
        (
            prop::collection::vec(-1.0f64..1.0, nx * nx),
            prop::collection::vec(-1.0f64..1.0, nx * nu),
            prop::collection::vec(-1.0f64..1.0, nx * nx),
            prop::collection::vec(-1.0f64..1.0, nu * nu),
        )
            .prop_map(move |(a, b, g, h)| {
                let a = DMatrix::from_vec(nx, nx, a);
                let sr = spectral_radius(&a).unwrap().max(1e-3);
                let a = a * (rho / sr);
                let b = DMatrix::from_vec(nx, nu, b);
                let g = DMatrix::from_vec(nx, nx, g);
                let q = &g * g.transpose() + DMatrix::identity(nx, nx) * 1e-3;
                let h = DMatrix::from_vec(nu, nu, h);
                let r = &h * h.transpose() + DMatrix::identity(nu, nu);
                (a, b, q, r)
            })
    })
}

fn independent_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> f64 {
    let s = r + b.transpose() * p * b;
    let x = s.lu().solve(&(b.transpose() * p * a)).unwrap();
    let ric = a.transpose() * p * a - a.transpose() * p * b * x + q;
    (p - ric).norm() / p.norm()
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn stabilising_solution_on_random_systems((a, b, q, r) in system()) {
        let s = solve_dare(&a, &b, &q, &r).unwrap();
        let res = independent_residual(&a, &b, &q, &r, &s.p);
        prop_assert!(res <= 1e-10, "residual {res:e}");
        prop_assert!(spectral_radius(&(&a - &b * &s.k)).unwrap() < 1.0);
        // P symmetric positive semidefinite
        prop_assert!((&s.p - s.p.transpose()).norm() <= 1e-12 * s.p.norm());
        prop_assert!(s.p.clone().symmetric_eigenvalues().min() >= -1e-9 * s.p.norm());
    }

    #[test]
    fn uncontrollable_unstable_mode_is_an_error(
        (a, b, q, r) in system(),
        lambda in prop_oneof![1.05f64..2.0, -2.0f64..-1.05],
        t in prop::collection::vec(-1.0f64..1.0, 169),
    ) {
        // Append an unstable mode that B does not reach, then mix the
        // coordinates with a well-conditioned T = I + 0.3 * random.
        let (nx, nu) = (a.nrows(), b.ncols());
        let n = nx + 1;
        let mut a2 = DMatrix::zeros(n, n);
        a2.view_mut((0, 0), (nx, nx)).copy_from(&a);
        a2[(nx, nx)] = lambda;
        let mut b2 = DMatrix::zeros(n, nu);
        b2.view_mut((0, 0), (nx, nu)).copy_from(&b);
        let t = DMatrix::identity(n, n) + DMatrix::from_iterator(n, n, t.into_iter().take(n * n)) * 0.3 / (n as f64).sqrt();
        let t_inv = t.clone().try_inverse().unwrap();
        let a3 = &t * a2 * &t_inv;
        let b3 = &t * b2;
        let mut q2 = DMatrix::identity(n, n);
        q2.view_mut((0, 0), (nx, nx)).copy_from(&q);
        let q3 = t_inv.transpose() * q2 * &t_inv;
        let q3 = (&q3 + q3.transpose()) * 0.5;
        let err = solve_dare(&a3, &b3, &q3, &r).unwrap_err();
        prop_assert!(matches!(err, CoreError::NotStabilisable { re, .. } if (re - lambda).abs() < 1e-6), "{err:?}");
    }
}
