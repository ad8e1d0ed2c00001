//! The design exported as Rust source compiles into a `static` and equals
//! the same design read from bytes; the run time survives hostile inputs
//! (non-finite and saturated measurements and references) with a status,
//! and its footprint is what the crate docs say.

// tests may panic: the run-time lints of the crate do not apply here
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

#[allow(clippy::all)]
mod paper {
    include!("data/paper_design.rs");
}

use amb_embedded::{
    Controller, DesignError, EstimatorStatus, LoadError, PaperController, PaperDesign, QpOutcome,
    TargetStatus,
};

const BYTES: &[u8] = include_bytes!("data/paper_design.bin");

#[test]
fn the_rust_source_and_the_bytes_are_the_same_design() {
    let from_bytes = PaperDesign::from_bytes(BYTES).unwrap();
    assert_eq!(from_bytes, paper::DESIGN);
    assert_eq!(paper::DESIGN.horizon(), 12);
    assert_eq!(paper::DESIGN.ts, 200e-6);
    // eq (18) on Table 1 at 5 kHz: K = [3184.08, 39.804] (the figures,
    // an independent DARE in amb-rig's design_cli test)
    assert!((paper::DESIGN.lq_gain[0][0] - 3184.08).abs() < 0.01);
    assert!((paper::DESIGN.lq_gain[0][1] - 39.804).abs() < 0.001);
}

#[test]
fn bad_bytes_are_typed_errors() {
    assert_eq!(
        PaperDesign::from_bytes(b"ABCD").unwrap_err(),
        LoadError::Magic
    );
    // cut or lengthened: the CRC-32 no longer matches
    assert_eq!(
        PaperDesign::from_bytes(&BYTES[..100]).unwrap_err(),
        LoadError::Checksum
    );
    let mut longer = BYTES.to_vec();
    longer.push(0);
    assert_eq!(
        PaperDesign::from_bytes(&longer).unwrap_err(),
        LoadError::Checksum
    );
    // cut and closed by a matching CRC: too short for the layout
    let mut cut = BYTES[..100].to_vec();
    cut.extend_from_slice(&amb_embedded::crc32(&cut).to_le_bytes());
    assert_eq!(
        PaperDesign::from_bytes(&cut).unwrap_err(),
        LoadError::Length
    );
    assert_eq!(
        PaperDesign::from_bytes(&BYTES[..6]).unwrap_err(),
        LoadError::Length
    );
    let mut other = BYTES.to_vec();
    other[4] = 9;
    assert_eq!(
        PaperDesign::from_bytes(&other).unwrap_err(),
        LoadError::Version(9)
    );
    // the paper's design is not a rotor design
    assert_eq!(
        amb_embedded::Design::<8, 4, 12, 4, 4, 48>::from_bytes(BYTES).unwrap_err(),
        LoadError::Sizes
    );
}

#[test]
fn hostile_inputs_give_a_status_not_a_panic() {
    let mut c: PaperController<'static> = Controller::new(&paper::DESIGN).unwrap();
    let r0 = [0.0];
    // levitate at rest
    for _ in 0..100 {
        let (u, st) = c.step(&r0, &[0.0]);
        assert!(u[0].is_finite() && st.estimator == EstimatorStatus::Corrected);
    }
    for y in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (u, st) = c.step(&r0, &[y]);
        assert_eq!(st.estimator, EstimatorStatus::NonFinite);
        assert!(u[0].is_finite() && u[0].abs() <= 5.0);
    }
    let (_, st) = c.step(&r0, &[1e-3]); // beyond the 0.6 mm air gap
    assert_eq!(st.estimator, EstimatorStatus::OutOfRange);
    let (u, st) = c.step(&[f64::NAN], &[0.0]);
    assert_eq!(st.target, TargetStatus::Rejected);
    assert!(u[0].is_finite());
    // a measurement at the stop: the input saturates at the bound
    for _ in 0..50 {
        let (u, st) = c.step(&r0, &[5e-4]);
        assert!(u[0].abs() <= 5.0 + 1e-12, "{u:?}");
        assert_ne!(st.solve.outcome, QpOutcome::Failed);
    }
    assert!(!c.reset(&[f64::NAN, 0.0], &[0.0]));
    assert!(!c.set_last_input(&[f64::INFINITY]));
}

#[test]
fn a_predictor_design_with_an_innovation_block_is_refused() {
    // the predictor form's period skips the innovation blocks, so a design
    // that has one is not run
    assert!(!paper::DESIGN.filter);
    let mut bad = paper::DESIGN;
    bad.corrected.ze[1][0] = 1e-3;
    assert_eq!(
        Controller::new(&bad).map(|_| ()).unwrap_err(),
        DesignError::PredictorInnovation
    );
    let mut bad = paper::DESIGN;
    bad.open_loop.ee[0][0] = 0.5;
    assert_eq!(
        Controller::new(&bad).map(|_| ()).unwrap_err(),
        DesignError::PredictorInnovation
    );
    // the same numbers in the filter form are its own business
    let mut filter = paper::DESIGN;
    filter.filter = true;
    filter.corrected.ze[1][0] = 1e-3;
    assert!(Controller::new(&filter).is_ok());
}

/// Bytes of `f64` data the crate docs count for a design and its state
/// (`(design, state)`), from the sizes alone.
fn counted(nx: usize, nd: usize, nu: usize, ny: usize, nz: usize) -> (usize, usize) {
    let na = nx + nd;
    let design = 2 * (na + ny) * (na + nu + 2 * ny)
        + (nx + nu) * (ny + nd)
        + nx * (nx + nu + nd)
        + 2 * nz * nx
        + 2 * nz * nz
        + nu * nx
        + 2 * nu
        + nu * (2 * nu + ny)
        + ny * nd
        + nx * (nu + nd)
        + 2
        // the harmonic states' block (held, as an Option, by every design)
        + 1
        + 2 * nd
        + (nx + nu + nz + ny + na) * nd;
    // each active-set scratch of n variables: the block n^2, its prefix
    // factors 2 n^2 + 4 n, and six vectors
    let scratch = |n: usize| 3 * n * n + 10 * n;
    // with the oscillators' rotation and the followed frequency
    let state =
        (na + nu + 2 * ny) + (nx + nu) + 4 * nz + nu + scratch(nz) + scratch(nu) + 2 * nd + 2;
    // the orders are u32
    (8 * design + 4 * nd, 8 * state + 16 * (nz + nu))
}

#[test]
fn footprint_of_the_paper_and_rotor_designs() {
    use core::mem::size_of;
    type Rotor = amb_embedded::Design<8, 4, 12, 4, 4, 48>;
    type RotorController = Controller<&'static Rotor, 8, 4, 12, 4, 4, 48>;
    let measured = [
        (
            size_of::<PaperDesign>(),
            size_of::<PaperController<'static>>(),
        ),
        (size_of::<Rotor>(), size_of::<RotorController>()),
    ];
    let counts = [counted(2, 1, 1, 1, 12), counted(8, 4, 4, 4, 48)];
    for ((d, s), (cd, cs)) in measured.into_iter().zip(counts) {
        eprintln!("design {d} B (counted {cd}), controller {s} B (counted {cs} + flags)");
        // the counted numbers plus flags, counts, two Option tags, the
        // design reference and padding
        assert!(d >= cd && d <= cd + 48, "design {d} vs {cd}");
        assert!(s >= cs && s <= cs + 128, "state {s} vs {cs}");
    }
}
