//! Seeded property test: the OF-MPC on random stabilisable and detectable
//! plants (up to 4 states, open-loop unstable ones included) stays bounded
//! and removes the offset of a constant input disturbance.

use amb_core::prelude::*;
use amb_estimators::{KalmanSettings, SteadyStateKalman};
use amb_mpc::{MpcDesign, MpcSettings};
use nalgebra::{dmatrix, DMatrix, DVector};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn config() -> Config {
    Config {
        cases: 64,
        rng_seed: RngSeed::Fixed(0x0bad_5eed),
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn bounded_and_offset_free(
        nx in 2usize..=4,
        rho in 0.5f64..1.3,
        a in prop::collection::vec(-1.0f64..1.0, 16),
        b in prop::collection::vec(-1.0f64..1.0, 4),
        c in prop::collection::vec(-1.0f64..1.0, 4),
        d_true in -1.0f64..1.0,
        r in -1.0f64..1.0,
    ) {
        let a = DMatrix::from_iterator(nx, nx, a.into_iter().take(nx * nx));
        let sr = amb_core::structure::spectral_radius(&a).unwrap().max(1e-3);
        let a = a * (rho / sr);
        let b = DMatrix::from_iterator(nx, 1, b.into_iter().take(nx));
        let c = DMatrix::from_iterator(1, nx, c.into_iter().take(nx));
        // input disturbance: B_d = B
        let ss = StateSpace::new(a, b.clone(), b, c, dmatrix![0.0]).unwrap();
        let plant = DiscreteLti::new(ss, 1e-3).unwrap();
        // skip structurally unusable draws (not stabilisable, a zero at z = 1, ...)
        let Ok(model) = AugmentedModel::new(plant.clone()) else { return Ok(()); };
        let mut w = DMatrix::identity(nx + 1, nx + 1) * 1e-4;
        w[(nx, nx)] = 1.0;
        let Ok(kf) = SteadyStateKalman::new(&model, KalmanSettings::new(w, dmatrix![1e-4])) else { return Ok(()); };
        let settings = MpcSettings::new(10, DMatrix::identity(nx, nx), dmatrix![1.0], 1e3);
        let Ok(design) = MpcDesign::new(&model, settings) else { return Ok(()); };
        let mut ctl = design.controller(kf, design.active_set_backend().unwrap()).unwrap();
        let (rv, mut y, mut u) = (DVector::from_element(1, r), DVector::zeros(1), DVector::zeros(1));
        let mut x = DVector::zeros(nx);
        let mut peak = 0.0f64;
        for _ in 0..4000 {
            y.copy_from(&(plant.c() * &x));
            let _ = ctl.step(&rv, &y, &mut u);
            x = plant.a() * &x + plant.b() * &u + plant.bd() * DVector::from_element(1, d_true);
            peak = peak.max(x.amax());
        }
        prop_assert!(peak.is_finite() && peak < 1e6, "unbounded: {peak:e}");
        let err = ((plant.c() * &x)[0] - r).abs();
        prop_assert!(err <= 1e-6, "offset {err:e}");
    }
}
