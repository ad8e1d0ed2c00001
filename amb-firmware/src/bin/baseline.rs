//! The same start-up and loop as `footprint` without the controller: what
//! cortex-m-rt and the vector table take, subtracted by `footprint.sh`.

#![no_std]
#![no_main]

use core::ptr::{addr_of, addr_of_mut, read_volatile, write_volatile};

use cortex_m_rt::entry;

static mut Y: f64 = 0.0;
static mut U: f64 = 0.0;

#[entry]
fn main() -> ! {
    loop {
        let y = unsafe { read_volatile(addr_of!(Y)) };
        unsafe { write_volatile(addr_of_mut!(U), y) };
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}
