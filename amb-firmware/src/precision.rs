//! The build's scalar and the design in it: `f64` by default (a
//! double-precision FPU: Cortex-M7), `f32` with the `f32` feature (a
//! single-precision FPU: Cortex-M4F), each the default configuration's
//! export (`amb-rig export --format rust` / `rust-f32`).

use crate::trace::X86;

#[cfg(not(feature = "f32"))]
mod design {
    #![allow(clippy::all, clippy::excessive_precision)]
    include!("../../amb-embedded/tests/data/paper_design.rs");
}

#[cfg(feature = "f32")]
mod design {
    #![allow(clippy::all, clippy::excessive_precision)]
    include!("../../amb-embedded/tests/data/paper_design_f32.rs");
}

pub use design::DESIGN;

/// The scalar.
#[cfg(not(feature = "f32"))]
pub type S = f64;
/// The scalar.
#[cfg(feature = "f32")]
pub type S = f32;

/// Its name.
#[cfg(not(feature = "f32"))]
pub const NAME: &str = "f64";
/// Its name.
#[cfg(feature = "f32")]
pub const NAME: &str = "f32";

/// The largest |u - u_x86| accepted in the same precision \[A\]: the
/// issue's 1e-12 A in `f64`; in `f32` a tenth of the spacing of `f32`
/// numbers at the 5 A bound (2^-21 A), 4.8e-8 A (IEEE arithmetic without fused
/// multiply-adds gives the same bits on both).
#[cfg(not(feature = "f32"))]
pub const MAX_DEVIATION_A: f64 = 1e-12;
/// See the `f64` build's.
#[cfg(feature = "f32")]
pub const MAX_DEVIATION_A: f64 = 4.8e-8;

/// The largest |u - u_x86,f64| accepted \[A\]: the 1e-4 A for
/// `f32` (in `f64` the same as [`MAX_DEVIATION_A`]).
#[cfg(not(feature = "f32"))]
pub const MAX_DEVIATION_FROM_F64_A: f64 = MAX_DEVIATION_A;
/// See the `f64` build's.
#[cfg(feature = "f32")]
pub const MAX_DEVIATION_FROM_F64_A: f64 = 1e-4;

/// The x86 run time's input and iteration count in this precision.
pub fn expected(x: &X86) -> (f64, f64) {
    if cfg!(feature = "f32") {
        (x.u32, x.iterations32)
    } else {
        (x.u64, x.iterations64)
    }
}

/// The x86 `BoxQp`'s iteration count of a certified point in this
/// precision.
pub fn x86_iterations(c: &crate::trace::Certified) -> f64 {
    if cfg!(feature = "f32") {
        c.iterations32
    } else {
        c.iterations64
    }
}
