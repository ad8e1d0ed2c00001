//! A counting global allocator, to prove that run-time code does not
//! allocate (use it in your own plug-ins' tests too).
//!
//! Counts are per thread, so tests running in parallel do not disturb each
//! other.
//!
//! ```
//! use amb_core::alloc_count::{allocations, CountingAllocator};
//!
//! #[global_allocator]
//! static GLOBAL: CountingAllocator = CountingAllocator;
//!
//! # fn main() {
//! let before = allocations();
//! let x = [1.0f64; 4].iter().sum::<f64>();
//! assert_eq!(allocations() - before, 0);
//! let v = vec![x; 8];
//! assert!(allocations() - before >= 1);
//! # drop(v);
//! # }
//! ```

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

/// Forwards to the system allocator and counts allocations and
/// reallocations of the calling thread.
#[derive(Debug, Clone, Copy, Default)]
pub struct CountingAllocator;

fn bump() {
    let _ = COUNT.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: every call is forwarded unchanged to `System`.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Allocations made so far by the calling thread (only counted when
/// [`CountingAllocator`] is the global allocator).
pub fn allocations() -> usize {
    COUNT.try_with(|c| c.get()).unwrap_or(0)
}
