//! ZOH of eq (7) against its closed form.
//!
//! With `w = sqrt(k_q / m)` the state matrix `[0 1; w^2 0]` has
//! `exp(A T) = [cosh(wT), sinh(wT)/w; w sinh(wT), cosh(wT)]`, and for an input
//! entering the velocity with gain `g`,
//! `int_0^T exp(A s) ds [0; g] = g [(cosh(wT) - 1)/w^2; sinh(wT)/w]`,
//! where `cosh(wT) - 1 = 2 sinh^2(wT/2)` avoids cancellation.

mod paper_model;

use amb_core::discretise::zoh;
use amb_core::CoreError;
use nalgebra::{dmatrix, DMatrix};
use paper_model::{eq7, max_rel_dev, KI, KQ, M};

fn closed_form(ts: f64) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let w = (KQ / M).sqrt();
    let (c, s) = ((w * ts).cosh(), (w * ts).sinh());
    let cm1 = 2.0 * (w * ts / 2.0).sinh().powi(2);
    let a = dmatrix![c, s / w; w * s, c];
    let col = |g: f64| dmatrix![g * cm1 / (w * w); g * s / w];
    (a, col(KI / M), col(1.0 / M))
}

#[test]
fn zoh_matches_the_closed_form_to_1e_12() {
    for ts in [1e-3, 200e-6, 50e-6, 5e-3] {
        let d = zoh(&eq7(), ts).unwrap();
        let (a, b, bd) = closed_form(ts);
        assert!(max_rel_dev(d.a(), &a) < 1e-12, "A at {ts}: {}", d.a());
        assert!(max_rel_dev(d.b(), &b) < 1e-12, "B at {ts}: {}", d.b());
        assert!(max_rel_dev(d.bd(), &bd) < 1e-12, "B_d at {ts}: {}", d.bd());
        assert_eq!(d.c(), eq7().c());
        assert_eq!(d.ts(), ts);
    }
}

#[test]
fn zoh_rejects_bad_sample_times() {
    for ts in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            zoh(&eq7(), ts),
            Err(CoreError::InvalidParameter { .. })
        ));
    }
}
