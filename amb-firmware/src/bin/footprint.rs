//! The controller alone, for its flash and RAM (`footprint.sh` compares
//! this ELF with `baseline`'s): the design as const data, the controller
//! state in a `static`, one period per loop on a measurement read from
//! memory. Nothing to run; QEMU would loop forever.

#![no_std]
#![no_main]

use core::mem::MaybeUninit;
use core::ptr::{addr_of, addr_of_mut, read_volatile, write_volatile};

use amb_embedded::{Controller, Design};
use cortex_m_rt::entry;

#[cfg(not(feature = "f32"))]
type S = f64;
#[cfg(feature = "f32")]
type S = f32;

#[cfg(not(feature = "f32"))]
mod design {
    #![allow(clippy::all, clippy::excessive_precision)]
    include!("../../../amb-embedded/tests/data/paper_design.rs");
}
#[cfg(feature = "f32")]
mod design {
    #![allow(clippy::all, clippy::excessive_precision)]
    include!("../../../amb-embedded/tests/data/paper_design_f32.rs");
}

type Ctl = Controller<&'static Design<2, 1, 3, 1, 1, 12, S>, 2, 1, 3, 1, 1, 12, S>;

static mut CTL: MaybeUninit<Ctl> = MaybeUninit::uninit();
/// The sensor and the current reference, as memory-mapped I/O would be.
static mut Y: S = 0.0;
static mut U: S = 0.0;

#[entry]
fn main() -> ! {
    let Ok(c) = Controller::new(&design::DESIGN) else {
        loop {
            cortex_m::asm::wfi();
        }
    };
    // SAFETY: one thread; CTL is written once here and then only used
    // through this reference
    let ctl = unsafe { (*addr_of_mut!(CTL)).write(c) };
    loop {
        let y = unsafe { read_volatile(addr_of!(Y)) };
        let (u, _) = ctl.step(&[0.0], &[y]);
        unsafe { write_volatile(addr_of_mut!(U), u[0]) };
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}
