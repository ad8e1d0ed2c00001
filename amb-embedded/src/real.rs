//! The scalar of the run time: `f64` (the design's own precision) or
//! `f32` (for Cortex-M4F and other parts with a single-precision FPU only,
//! where `f64` is emulated in software). A design exported in `f64` loads
//! into either ([`Design::from_bytes`](crate::Design::from_bytes) rounds
//! each number once; [`Design::cast`](crate::Design::cast) converts one
//! held in memory).

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

/// A floating-point scalar of the run time: implemented for `f64` and
/// `f32` only (sealed).
pub trait Real:
    Copy
    + Default
    + Debug
    + PartialEq
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + sealed::Sealed
    + 'static
{
    /// `0`.
    const ZERO: Self;
    /// `1`.
    const ONE: Self;
    /// Not a number.
    const NAN: Self;
    /// `+inf`.
    const INFINITY: Self;
    /// `pi`.
    const PI: Self;
    /// `2 pi`.
    const TAU: Self;
    /// An active-set multiplier whose wrong-signed part is this small
    /// against `1 +` the largest multiplier is rounding noise: about 100
    /// units of the last place (`1e-14` in `f64`, `1e-5` in `f32`).
    const RELEASE_TOLERANCE: Self;
    /// The nearest value to `x` (`as`: rounds to nearest, saturates to
    /// infinity).
    fn from_f64(x: f64) -> Self;
    /// The value as `f64` (exact).
    fn to_f64(self) -> f64;
    /// The value of a small integer (exact up to 2^24).
    fn from_u32(x: u32) -> Self;
    /// Neither infinite nor NaN.
    fn is_finite(self) -> bool;
    /// NaN.
    fn is_nan(self) -> bool;
    /// `|x|`.
    fn abs(self) -> Self;
    /// The larger (the other if one is NaN).
    fn max(self, other: Self) -> Self;
    /// The smaller (the other if one is NaN).
    fn min(self, other: Self) -> Self;
    /// `x` limited to `[lo, hi]` (`lo <= hi`).
    fn clamp(self, lo: Self, hi: Self) -> Self;
    /// `(sin x, cos x)` (libm).
    fn sincos(self) -> (Self, Self);
}

macro_rules! real {
    ($t:ident, $tol:expr, $sincos:path) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const NAN: Self = $t::NAN;
            const INFINITY: Self = $t::INFINITY;
            const PI: Self = core::$t::consts::PI;
            const TAU: Self = core::$t::consts::TAU;
            const RELEASE_TOLERANCE: Self = $tol;
            #[inline(always)]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                f64::from(self)
            }
            #[inline(always)]
            fn from_u32(x: u32) -> Self {
                x as $t
            }
            #[inline(always)]
            fn is_finite(self) -> bool {
                $t::is_finite(self)
            }
            #[inline(always)]
            fn is_nan(self) -> bool {
                $t::is_nan(self)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                $t::abs(self)
            }
            #[inline(always)]
            fn max(self, other: Self) -> Self {
                $t::max(self, other)
            }
            #[inline(always)]
            fn min(self, other: Self) -> Self {
                $t::min(self, other)
            }
            #[inline(always)]
            fn clamp(self, lo: Self, hi: Self) -> Self {
                $t::clamp(self, lo, hi)
            }
            #[inline(always)]
            fn sincos(self) -> (Self, Self) {
                $sincos(self)
            }
        }
    };
}

real!(f64, 1e-14, libm::sincos);
real!(f32, 1e-5, libm::sincosf);
