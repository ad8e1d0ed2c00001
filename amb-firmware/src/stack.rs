//! Stack use by painting: every word between the end of the static data
//! and the current stack pointer is written with a pattern before the
//! replay; after it, the lowest word that no longer holds the pattern is
//! the deepest the stack went below the caller of [`paint`].

const PATTERN: u32 = 0xA5A5_5A5A;

extern "C" {
    /// End of `.bss`/`.uninit` (cortex-m-rt's linker script).
    static mut __sheap: u32;
}

/// The painted span `[start, end)` and the stack pointer in [`paint`], as
/// addresses.
#[derive(Clone, Copy)]
pub struct Painted {
    start: usize,
    end: usize,
    sp: usize,
}

/// Paints the free RAM below the current stack pointer (leaving 256 bytes
/// for this function's own frame).
#[inline(never)]
pub fn paint() -> Painted {
    let start = core::ptr::addr_of_mut!(__sheap) as usize;
    let sp = cortex_m::register::msp::read() as usize;
    let end = (sp - 256) & !3;
    let mut a = start;
    while a < end {
        // SAFETY: [start, end) is RAM above the static data and below the
        // live stack, owned by nobody else (no heap, one thread)
        unsafe { core::ptr::write_volatile(a as *mut u32, PATTERN) };
        a += 4;
    }
    Painted { start, end, sp }
}

/// Bytes of stack used since [`paint`] below its caller's frame: from the
/// stack pointer in `paint` to the lowest word that lost the pattern (a
/// period's calls, as deep as they went).
#[inline(never)]
pub fn used(p: Painted) -> usize {
    let mut a = p.start;
    // SAFETY: as in `paint`
    while a < p.end && unsafe { core::ptr::read_volatile(a as *const u32) } == PATTERN {
        a += 4;
    }
    p.sp.saturating_sub(a)
}
