//! The run time in `f32` (a single-precision FPU): the exported `f32`
//! source is the `f64` design rounded once, the same as reading the bytes
//! into `f32` or casting; hostile inputs give a status, not a panic; the
//! footprint halves; and the input stays within 1e-4 A of the `f64` run
//! time's over 20,000 seeded periods.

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

#[allow(clippy::all, clippy::excessive_precision)]
mod paper32 {
    include!("data/paper_design_f32.rs");
}

use amb_embedded::{
    Controller, EstimatorStatus, PaperController, PaperControllerF32 as Controller32, PaperDesign,
    PaperDesignF32 as Design32, QpOutcome,
};

const BYTES: &[u8] = include_bytes!("data/paper_design.bin");

#[test]
fn the_f32_source_is_the_f64_design_rounded_once() {
    let from_bytes = Design32::from_bytes(BYTES).unwrap();
    assert_eq!(from_bytes, paper32::DESIGN);
    assert_eq!(paper::DESIGN.cast::<f32>(), paper32::DESIGN);
    // one entry by hand: the Kalman gain's disturbance row (Table 3 at
    // 5 kHz, 30374.9 N/m), to the nearest f32
    assert_eq!(
        paper32::DESIGN.corrected.zy[2][0],
        paper::DESIGN.corrected.zy[2][0] as f32
    );
    // and back: every f32 number is within half an f32 ulp of the f64 one
    let back = paper32::DESIGN.cast::<f64>();
    for (a, b) in back
        .h
        .iter()
        .flatten()
        .zip(paper::DESIGN.h.iter().flatten())
    {
        assert!((a - b).abs() <= b.abs() * f64::from(f32::EPSILON) / 2.0);
    }
}

#[test]
fn hostile_inputs_give_a_status_not_a_panic_in_f32() {
    let mut c: Controller32<'static> = Controller::new(&paper32::DESIGN).unwrap();
    for _ in 0..100 {
        let (u, st) = c.step(&[0.0], &[0.0]);
        assert!(u[0].is_finite() && st.estimator == EstimatorStatus::Corrected);
    }
    for y in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let (u, st) = c.step(&[0.0], &[y]);
        assert_eq!(st.estimator, EstimatorStatus::NonFinite);
        assert!(u[0].is_finite() && u[0].abs() <= 5.0);
    }
    let (_, st) = c.step(&[0.0], &[1e-3]);
    assert_eq!(st.estimator, EstimatorStatus::OutOfRange);
    for _ in 0..50 {
        let (u, st) = c.step(&[0.0], &[5e-4]);
        assert!(u[0].abs() <= 5.0, "{u:?}");
        assert_ne!(st.solve.outcome, QpOutcome::Failed);
    }
    assert!(!c.reset(&[f32::NAN, 0.0], &[0.0]));
}

#[test]
fn the_f32_footprint_is_about_half() {
    use core::mem::size_of;
    let (d64, d32) = (size_of::<PaperDesign>(), size_of::<Design32>());
    let (s64, s32) = (
        size_of::<PaperController<'static>>(),
        size_of::<Controller32<'static>>(),
    );
    eprintln!("design {d64} -> {d32} B, controller {s64} -> {s32} B");
    // the numbers halve; the flags, counts, indices and references do not
    assert!(d32 < d64 / 2 + 64 && d32 > d64 / 2 - 64, "{d32} vs {d64}");
    assert!(s32 < s64 * 3 / 5, "{s32} vs {s64}");
}

/// A seeded xorshift: the measurement noise of the replay.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

/// 20,000 periods of the f64 controller in closed loop with the design's
/// own prediction model (the plant its targets are made for) under a load
/// staircase, reference steps, noise and a hammer blow every second (a
/// 0.05 m/s velocity kick); the f32 controller is fed the same
/// measurements. Then 5,000 periods from seeded states across the region,
/// where the input bounds are active. The largest input difference is the
/// issue's 1e-4 A target.
#[test]
fn f32_inputs_within_1e4_a_of_f64_over_20000_seeded_periods() {
    let d = &paper::DESIGN;
    let mut c64: PaperController<'static> = Controller::new(d).unwrap();
    let mut c32: Controller32<'static> = Controller::new(&paper32::DESIGN).unwrap();
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    // the design's model A, B, B_d (eq 9) with a 10 % stiffer magnet (k_q):
    // a plant-model mismatch the disturbance state takes up
    let (mut q, mut v) = (0.0f64, 0.0f64);
    let mut worst = 0.0f64;
    for k in 0..20_000 {
        let t = k as f64 * d.ts;
        let r = match (t / 0.5) as u32 % 4 {
            1 => 100e-6,
            3 => -100e-6,
            _ => 0.0,
        };
        let load = 5.0 * ((t / 0.8) as u32 % 5) as f64;
        let y = q + 1e-6 * rng.uniform();
        let (u, _) = c64.step(&[r], &[y]);
        let (u32_, _) = c32.step(&[r as f32], &[y as f32]);
        worst = worst.max((f64::from(u32_[0]) - u[0]).abs());
        let (a, b, bd) = (d.a, d.b, d.bd);
        let dq = 0.1 * a[1][0] * q; // 10 % more negative stiffness
        let (qn, vn) = (
            a[0][0] * q + a[0][1] * v + b[0][0] * u[0] + bd[0][0] * load,
            a[1][0] * q + a[1][1] * v + b[1][0] * u[0] + bd[1][0] * load + dq,
        );
        (q, v) = (qn, vn);
        if k % 5000 == 2500 {
            v += 0.05;
        }
        assert!(q.abs() < 5e-4, "left the clearance at t = {t} s");
    }
    // the loop's bandwidth keeps its input inside the bounds; 5,000 seeded
    // periods from states across the operating region (within 90 % of the
    // clearance, 0.1 m/s, 30 N) reach them
    let (mut region_worst, mut saturated) = (0.0f64, 0usize);
    for _ in 0..5_000 {
        let (q, v, dh, r) = (
            0.9e-3 * rng.uniform(),
            0.2 * rng.uniform(),
            60.0 * rng.uniform(),
            0.5e-3 * rng.uniform(),
        );
        assert!(c64.reset(&[q, v], &[dh]) && c64.set_last_input(&[0.0]));
        let (u, st) = c64.step(&[r], &[q]);
        let s32 = [q as f32, v as f32, dh as f32, r as f32];
        assert!(c32.reset(&[s32[0], s32[1]], &[s32[2]]) && c32.set_last_input(&[0.0]));
        let (u32_, _) = c32.step(&[s32[3]], &[s32[0]]);
        region_worst = region_worst.max((f64::from(u32_[0]) - u[0]).abs());
        saturated += usize::from(st.solve.outcome != QpOutcome::Unconstrained);
    }
    eprintln!(
        "20,000 closed-loop periods: largest |u_f32 - u_f64| = {worst:e} A; 5,000 from the region ({saturated} constrained): {region_worst:e} A"
    );
    assert!(saturated > 200, "{saturated}");
    assert!(
        worst <= 1e-4 && region_worst <= 1e-4,
        "{worst} {region_worst}"
    );
}
