//! The C ABI of the `amb-embedded` run time for the paper's shape
//! (`nx = 2`, `nd = nu = ny = 1`, N = 12), and for that rig with one
//! harmonic pair besides its constant disturbance state (`nd = 3`, the
//! `amb_harmonic_*` functions, with the measured frequency as an input):
//! a `no_std` static library with no heap, declared in `include/amb.h`.
//!
//! The C program owns the storage (`amb_paper_t`, [`AMB_PAPER_BYTES`]
//! bytes, 8-byte aligned); [`amb_paper_init`] reads a design from the bytes
//! of `amb-rig export --format bin` into it, [`amb_paper_step`] runs one
//! period. The design is held inside the storage, so the storage may be
//! copied or moved after `init`.
//!
//! Building this crate proves the run time needs neither `std` nor
//! `alloc`: it is `#![no_std]` with its own panic handler, which would
//! clash with `std`'s if any dependency linked it.

#![no_std]
#![warn(missing_docs)]

use core::mem::{align_of, size_of};

use amb_embedded::{Controller, Design, EstimatorStatus, Inline, QpOutcome, TargetStatus};

/// The paper's rig on the run time with `ND` disturbance states.
type OneDof<const ND: usize, const NA: usize> =
    Controller<Inline<Design<2, ND, NA, 1, 1, 12>>, 2, ND, NA, 1, 1, 12>;

/// What the storage holds: a tag (initialised or not, and which shape) and
/// the controller.
#[repr(C)]
struct Storage<const ND: usize, const NA: usize> {
    tag: u64,
    ctl: OneDof<ND, NA>,
}

const PAPER_TAG: u64 = 0x616d_622d_7061_7072; // "amb-papr"
const HARMONIC_TAG: u64 = 0x616d_622d_6861_726d; // "amb-harm"

/// Bytes of `amb_paper_t` (`AMB_PAPER_BYTES` in the header).
pub const AMB_PAPER_BYTES: usize = 10240;

/// Bytes of `amb_harmonic_t` (`AMB_HARMONIC_BYTES` in the header): the
/// paper's rig with a constant disturbance state and one harmonic pair
/// (`nd` = 3).
pub const AMB_HARMONIC_BYTES: usize = 16384;

const _: () = assert!(size_of::<Storage<1, 3>>() <= AMB_PAPER_BYTES);
const _: () = assert!(align_of::<Storage<1, 3>>() <= 8);
const _: () = assert!(size_of::<Storage<3, 5>>() <= AMB_HARMONIC_BYTES);
const _: () = assert!(align_of::<Storage<3, 5>>() <= 8);

/// The status of one period, as C integers (see `amb.h`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct AmbStatus {
    /// 0 corrected, 1 input rejected, 2 non-finite measurement, 3 out of range.
    pub estimator: i32,
    /// 0 exact, 1 least squares, 2 saturated, 3 rejected.
    pub target: i32,
    /// 0 unconstrained, 1 optimal, 2 iteration limit, 3 failed.
    pub solve: i32,
    /// Active-set iterations.
    pub iterations: u32,
    /// 1 when the clipped LQ law gave the input.
    pub fallback_used: i32,
    /// 1 when the previous input was held.
    pub held_previous_input: i32,
}

/// Reads the design into the storage and starts it at rest (see
/// [`amb_paper_init`] for the codes).
///
/// # Safety
/// As [`amb_paper_init`], with the storage's size for `ND`.
unsafe fn init<const ND: usize, const NA: usize>(
    storage: *mut u8,
    design: *const u8,
    len: usize,
    tag: u64,
) -> i32 {
    if storage.is_null() || design.is_null() {
        return -1;
    }
    // SAFETY: the caller gives `len` readable bytes at `design`.
    let bytes = unsafe { core::slice::from_raw_parts(design, len) };
    let Ok(d) = Design::<2, ND, NA, 1, 1, 12>::from_bytes(bytes) else {
        return -2;
    };
    let Ok(ctl) = Controller::new(Inline(d)) else {
        return -3;
    };
    // SAFETY: the caller gives enough writable, 8-aligned bytes, and
    // Storage fits (checked at compile time above).
    unsafe { core::ptr::write(storage.cast::<Storage<ND, NA>>(), Storage { tag, ctl }) };
    0
}

fn storage<'a, const ND: usize, const NA: usize>(
    p: *mut u8,
    tag: u64,
) -> Option<&'a mut Storage<ND, NA>> {
    if p.is_null() {
        return None;
    }
    // SAFETY: the pointer came from the C caller as the storage of this
    // shape; the tag tells an initialised one from a zeroed one (or one of
    // the other shape, whose tag differs).
    let s = unsafe { &mut *p.cast::<Storage<ND, NA>>() };
    (s.tag == tag).then_some(s)
}

/// One period (see [`amb_paper_step`]).
///
/// # Safety
/// As [`amb_paper_step`].
unsafe fn step<const ND: usize, const NA: usize>(
    s: &mut Storage<ND, NA>,
    r: f64,
    y: f64,
    u: *mut f64,
    status: *mut AmbStatus,
) -> i32 {
    if u.is_null() {
        return -1;
    }
    let (out, st) = s.ctl.step(&[r], &[y]);
    // SAFETY: checked non-null; the caller gives a writable double.
    unsafe { *u = out[0] };
    if !status.is_null() {
        let c = AmbStatus {
            estimator: match st.estimator {
                EstimatorStatus::Corrected => 0,
                EstimatorStatus::InputRejected => 1,
                EstimatorStatus::NonFinite => 2,
                EstimatorStatus::OutOfRange => 3,
            },
            target: match st.target {
                TargetStatus::Exact => 0,
                TargetStatus::LeastSquares => 1,
                TargetStatus::Saturated => 2,
                TargetStatus::Rejected => 3,
            },
            solve: match st.solve.outcome {
                QpOutcome::Unconstrained => 0,
                QpOutcome::Optimal => 1,
                QpOutcome::IterationLimit => 2,
                QpOutcome::Failed => 3,
            },
            iterations: st.solve.iterations,
            fallback_used: i32::from(st.fallback_used),
            held_previous_input: i32::from(st.held_previous_input),
        };
        // SAFETY: checked non-null; the caller gives a writable amb_status_t.
        unsafe { *status = c };
    }
    0
}

/// The estimate `[q, v, d_0, .., d_{ND-1}]` into `out` (see
/// [`amb_paper_estimate`]).
///
/// # Safety
/// `out` points to `2 + ND` writable doubles.
unsafe fn estimate<const ND: usize, const NA: usize>(s: &Storage<ND, NA>, out: *mut f64) -> i32 {
    if out.is_null() {
        return -1;
    }
    let (x, d) = (s.ctl.x_hat(), s.ctl.d_hat());
    for (k, v) in x.iter().chain(d.iter()).enumerate() {
        // SAFETY: the caller gives 2 + ND writable doubles at `out`.
        unsafe { *out.add(k) = *v };
    }
    0
}

/// Size of the storage the library needs, for a run-time check against
/// `AMB_PAPER_BYTES`.
#[no_mangle]
pub extern "C" fn amb_paper_size() -> usize {
    size_of::<Storage<1, 3>>()
}

/// Reads the design (`len` bytes at `design`) into `storage` and starts the
/// controller at rest. Returns 0, or -1 for a null pointer, -2 for bytes
/// that are not a design of this shape, -3 for a design with non-finite
/// numbers.
///
/// # Safety
/// `storage` points to `AMB_PAPER_BYTES` writable bytes aligned to 8;
/// `design` to `len` readable bytes.
#[no_mangle]
pub unsafe extern "C" fn amb_paper_init(storage: *mut u8, design: *const u8, len: usize) -> i32 {
    // SAFETY: the caller's guarantees, passed on.
    unsafe { init::<1, 3>(storage, design, len, PAPER_TAG) }
}

/// One period: reference `r` and measurement `y` \[m\] in, the control
/// current \[A\] written to `*u`, the status to `*status` (may be null).
/// Returns 0, or -1 if the storage is not initialised or `u` is null.
///
/// # Safety
/// `storage` is an `amb_paper_t` given to [`amb_paper_init`] (or zeroed);
/// `u` points to a writable double; `status` is null or points to a
/// writable `amb_status_t`.
#[no_mangle]
pub unsafe extern "C" fn amb_paper_step(
    storage_ptr: *mut u8,
    r: f64,
    y: f64,
    u: *mut f64,
    status: *mut AmbStatus,
) -> i32 {
    let Some(s) = storage::<1, 3>(storage_ptr, PAPER_TAG) else {
        return -1;
    };
    // SAFETY: the caller's guarantees, passed on.
    unsafe { step(s, r, y, u, status) }
}

/// Restarts the estimator at position `q` \[m\], velocity `v` \[m/s\] and
/// disturbance force `d` \[N\]. Returns 0, -1 if not initialised, -2 for a
/// non-finite value.
///
/// # Safety
/// As [`amb_paper_step`].
#[no_mangle]
pub unsafe extern "C" fn amb_paper_reset(storage_ptr: *mut u8, q: f64, v: f64, d: f64) -> i32 {
    let Some(s) = storage::<1, 3>(storage_ptr, PAPER_TAG) else {
        return -1;
    };
    if s.ctl.reset(&[q, v], &[d]) {
        0
    } else {
        -2
    }
}

/// The estimate after the last period: position \[m\], velocity \[m/s\],
/// disturbance force \[N\] into `out[0..3]`. Returns 0 or -1.
///
/// # Safety
/// As [`amb_paper_step`]; `out` points to 3 writable doubles.
#[no_mangle]
pub unsafe extern "C" fn amb_paper_estimate(storage_ptr: *mut u8, out: *mut f64) -> i32 {
    let Some(s) = storage::<1, 3>(storage_ptr, PAPER_TAG) else {
        return -1;
    };
    // SAFETY: the caller gives 3 writable doubles.
    unsafe { estimate(s, out) }
}

/// Size of the storage of the harmonic shape, for a run-time check
/// against `AMB_HARMONIC_BYTES`.
#[no_mangle]
pub extern "C" fn amb_harmonic_size() -> usize {
    size_of::<Storage<3, 5>>()
}

/// [`amb_paper_init`] for a design of the paper's rig with a constant
/// disturbance state and one harmonic pair (`nd` = 3: `amb-rig export` of
/// a configuration with one `[controller.harmonic]` harmonic).
///
/// # Safety
/// `storage` points to `AMB_HARMONIC_BYTES` writable bytes aligned to 8;
/// `design` to `len` readable bytes.
#[no_mangle]
pub unsafe extern "C" fn amb_harmonic_init(storage: *mut u8, design: *const u8, len: usize) -> i32 {
    // SAFETY: the caller's guarantees, passed on.
    unsafe { init::<3, 5>(storage, design, len, HARMONIC_TAG) }
}

/// [`amb_paper_step`] for the harmonic shape.
///
/// # Safety
/// As [`amb_paper_step`], with an `amb_harmonic_t`.
#[no_mangle]
pub unsafe extern "C" fn amb_harmonic_step(
    storage_ptr: *mut u8,
    r: f64,
    y: f64,
    u: *mut f64,
    status: *mut AmbStatus,
) -> i32 {
    let Some(s) = storage::<3, 5>(storage_ptr, HARMONIC_TAG) else {
        return -1;
    };
    // SAFETY: the caller's guarantees, passed on.
    unsafe { step(s, r, y, u, status) }
}

/// Turns the harmonic states at the measured frequency `f_hz` \[Hz\] (the
/// spin frequency) from the next period on (`Controller::follow`).
/// Returns 0, -1 if not initialised, -2 for an `f_hz` that is not finite
/// and > 0 or puts the harmonic at or beyond Nyquist (the last frequency
/// is kept).
///
/// # Safety
/// As [`amb_harmonic_step`].
#[no_mangle]
pub unsafe extern "C" fn amb_harmonic_follow(storage_ptr: *mut u8, f_hz: f64) -> i32 {
    let Some(s) = storage::<3, 5>(storage_ptr, HARMONIC_TAG) else {
        return -1;
    };
    if s.ctl.follow(f_hz) {
        0
    } else {
        -2
    }
}

/// Restarts the estimator at position `q` \[m\], velocity `v` \[m/s\] and
/// disturbance states `d[0..3]` (the constant force \[N\], the harmonic
/// pair's cosine and sine \[N\]). Returns 0, -1 if not initialised or `d`
/// is null, -2 for a non-finite value.
///
/// # Safety
/// As [`amb_harmonic_step`]; `d` points to 3 readable doubles.
#[no_mangle]
pub unsafe extern "C" fn amb_harmonic_reset(
    storage_ptr: *mut u8,
    q: f64,
    v: f64,
    d: *const f64,
) -> i32 {
    let Some(s) = storage::<3, 5>(storage_ptr, HARMONIC_TAG) else {
        return -1;
    };
    if d.is_null() {
        return -1;
    }
    // SAFETY: the caller gives 3 readable doubles at `d`.
    let d = unsafe { [*d, *d.add(1), *d.add(2)] };
    if s.ctl.reset(&[q, v], &d) {
        0
    } else {
        -2
    }
}

/// The estimate after the last period: position \[m\], velocity \[m/s\]
/// and the three disturbance states into `out[0..5]`. Returns 0 or -1.
///
/// # Safety
/// As [`amb_harmonic_step`]; `out` points to 5 writable doubles.
#[no_mangle]
pub unsafe extern "C" fn amb_harmonic_estimate(storage_ptr: *mut u8, out: *mut f64) -> i32 {
    let Some(s) = storage::<3, 5>(storage_ptr, HARMONIC_TAG) else {
        return -1;
    };
    // SAFETY: the caller gives 5 writable doubles.
    unsafe { estimate(s, out) }
}

/// The host's precompiled `core` is built for unwinding and refers to the
/// personality routine from its unwind tables; with `panic = "abort"`
/// nothing unwinds, so nothing calls it. (A bare-metal target's `core`
/// needs no such symbol.)
#[cfg(not(target_os = "none"))]
#[no_mangle]
pub extern "C" fn rust_eh_personality() {}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // amb-embedded has no panic path (clippy denies them); this is never
    // reached, and a controller board would reset here
    loop {}
}
