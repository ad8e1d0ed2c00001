//! The paper's exported design on a Cortex-M under QEMU: replays the
//! closed-loop trace of `data/trace.bin` (10,000 periods, then one period
//! from each corner of the operating region), compares every input and
//! iteration count with the x86 run time's in the same precision (`f64`,
//! or `f32` with the `f32` feature), counts the instructions of each
//! period with SysTick and measures the stack of a period by painting it.
//! Prints one JSON line over semihosting and exits with QEMU's status 0 if
//! every input is within the bounds of `precision.rs` and every iteration
//! count equal, 1 otherwise.
//!
//! Instructions: under `qemu-system-arm -icount shift=0` every instruction
//! advances the virtual clock by 1 ns, and SysTick on the core clock
//! counts that clock's ticks. The count is calibrated at start-up on a
//! run of 4,000 `nop`s (`ticks_per_instruction` in the output: the MPS2
//! boards clock SysTick at 25 MHz, so `-icount shift=6`, 64 ns an
//! instruction, gives 1.6 ticks each) and the overhead of reading SysTick
//! twice is subtracted. QEMU counts
//! instructions, not cycles: a period's time on silicon is its count times
//! the core's cycles per instruction over the clock frequency.

#![no_std]
#![no_main]

use core::fmt::Write as _;

use amb_embedded::{BoxQp, Controller, Design, Real};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio};

mod precision;
mod stack;
mod trace;

use precision::S;

/// The paper's design in the build's precision.
type PaperDesign = Design<2, 1, 3, 1, 1, 12, S>;
/// Its controller.
type PaperController = Controller<&'static PaperDesign, 2, 1, 3, 1, 1, 12, S>;

/// Periods of the trace (its header says how many; at most this).
const MAX_PERIODS: usize = 10_000;

/// The `nop`s of the calibration.
const CALIBRATION_NOPS: u32 = 4000;

/// Instruction counts of the trace's periods, in SysTick ticks (40 kB of
/// RAM, outside the stack).
static mut TICKS: [u32; MAX_PERIODS] = [0; MAX_PERIODS];

#[entry]
fn main() -> ! {
    let ok = run().unwrap_or(false);
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    #[allow(clippy::empty_loop)]
    loop {}
}

/// SysTick's down-counter, 24 bits.
fn now() -> u32 {
    SYST::get_current()
}

/// Ticks from `start` to `end` of the down-counter (one wrap at most).
fn elapsed(start: u32, end: u32) -> u32 {
    start.wrapping_sub(end) & 0x00FF_FFFF
}

/// What the replay found.
#[derive(Default)]
struct Findings {
    /// Largest |u - u_x86| in the build's precision \[A\].
    deviation: f64,
    /// Largest |u - u_x86,f64| \[A\].
    deviation_from_f64: f64,
    /// Periods whose iteration count differs from the x86 run time's.
    iteration_mismatches: u32,
}

impl Findings {
    fn check(&mut self, u: S, iterations: u32, x86: &trace::X86) {
        let (u_same, it_same) = precision::expected(x86);
        let u = u.to_f64();
        self.deviation = self.deviation.max(abs(u - u_same));
        self.deviation_from_f64 = self.deviation_from_f64.max(abs(u - x86.u64));
        self.iteration_mismatches += u32::from(f64::from(iterations) != it_same);
    }
}

fn run() -> Option<bool> {
    let mut out = hio::hstdout().ok()?;
    let mut cp = cortex_m::Peripherals::take()?;
    cp.SYST.set_clock_source(SystClkSource::Core);
    cp.SYST.set_reload(0x00FF_FFFF);
    cp.SYST.clear_current();
    cp.SYST.enable_counter();

    // calibration: the overhead of two reads, and a run of nops
    let t0 = now();
    let t1 = now();
    let overhead = elapsed(t0, t1);
    let t0 = now();
    nops();
    let t1 = now();
    let ticks_per_instruction =
        f64::from(elapsed(t0, t1).saturating_sub(overhead)) / f64::from(CALIBRATION_NOPS);
    if ticks_per_instruction <= 0.0 {
        return None;
    }
    let instructions = |ticks: u32| (f64::from(ticks) / ticks_per_instruction + 0.5) as u32;

    let trace = trace::Trace::parse(trace::BYTES)?;
    let mut ctl: PaperController = Controller::new(&precision::DESIGN).ok()?;
    let painted = stack::paint();

    // the closed loop
    let ticks = unsafe { &mut *core::ptr::addr_of_mut!(TICKS) };
    let mut found = Findings::default();
    let mut n = 0usize;
    for (p, slot) in trace.periods().zip(ticks.iter_mut()) {
        let (r, y) = ([p.r as S], [p.y as S]);
        let t0 = now();
        let (u, st) = ctl.step(&r, &y);
        let t1 = now();
        *slot = elapsed(t0, t1).saturating_sub(overhead);
        found.check(u[0], st.solve.iterations, &p.x86);
        n += 1;
    }
    // the corners, each from a reset estimate and a last input of zero
    let (mut corner_max, mut corner_max_iterations, mut worst_corner) = (0u32, 0u32, 0usize);
    for (i, c) in trace.corners().enumerate() {
        if !(ctl.reset(&[c.q as S, c.v as S], &[c.d as S]) && ctl.set_last_input(&[0.0])) {
            return Some(false);
        }
        let (r, y) = ([c.r as S], [c.y as S]);
        let t0 = now();
        let (u, st) = ctl.step(&r, &y);
        let t1 = now();
        let count = elapsed(t0, t1).saturating_sub(overhead);
        found.check(u[0], st.solve.iterations, &c.x86);
        corner_max_iterations = corner_max_iterations.max(st.solve.iterations);
        if count > corner_max {
            (corner_max, worst_corner) = (count, i);
        }
    }
    let stack_bytes = stack::used(painted);
    // the certificate's pieces: the bare box QP at each point's
    // data, its count within the certificate's bound and equal to x86's
    let mut qp = BoxQp::<{ trace::NZ }, S>::new();
    let d = &precision::DESIGN;
    // the factors the controller makes at start-up (Controller::new)
    if !qp.prepare(&d.h, &d.h_inv) {
        return Some(false);
    }
    let (mut certified_max, mut certified_max_iterations, mut certified_bound) = (0u32, 0u32, 0u32);
    let mut over_bound = 0u32;
    for c in trace.certified() {
        let cast = |a: [f64; trace::NZ]| a.map(|x| x as S);
        let (zu, lb, ub) = (cast(c.z_u), cast(c.lb), cast(c.ub));
        let mut z = [0.0 as S; trace::NZ];
        let t0 = now();
        let st = qp.solve(&d.h, &d.h_inv, &zu, &lb, &ub, d.max_iterations, &mut z);
        let t1 = now();
        let count = elapsed(t0, t1).saturating_sub(overhead);
        certified_max = certified_max.max(count);
        certified_max_iterations = certified_max_iterations.max(st.iterations);
        certified_bound = certified_bound.max(c.bound as u32);
        over_bound += u32::from(f64::from(st.iterations) > c.bound);
        let same = precision::x86_iterations(&c);
        found.iteration_mismatches += u32::from(f64::from(st.iterations) != same);
    }

    let ticks = ticks.get_mut(..n)?;
    ticks.sort_unstable();
    let median = instructions(ticks.get(n / 2).copied().unwrap_or(0));
    let max = instructions(ticks.last().copied().unwrap_or(0));
    let ok = n == trace.period_count()
        && found.deviation <= precision::MAX_DEVIATION_A
        && found.deviation_from_f64 <= precision::MAX_DEVIATION_FROM_F64_A
        && found.iteration_mismatches == 0
        && over_bound == 0
        && trace.certified_count() > 0;
    write!(
        out,
        "{{\"scalar\":\"{}\",\"periods\":{n},\"corners\":{},\"max_deviation_a\":{:e},\
         \"max_deviation_from_f64_a\":{:e},\"iteration_mismatches\":{},\
         \"ticks_per_instruction\":{ticks_per_instruction:.4},\
         \"instructions_median\":{median},\"instructions_max\":{max},\
         \"corner_instructions_max\":{},\"corner_max_iterations\":{corner_max_iterations},\
         \"worst_corner\":{worst_corner},\"certified_points\":{},\"certified_bound\":{certified_bound},\
         \"certified_max_iterations\":{certified_max_iterations},\"certified_over_bound\":{over_bound},\
         \"certified_instructions_max\":{},\"step_stack_bytes\":{stack_bytes},\"ok\":{ok},\
         \"instruction_histogram\":[",
        precision::NAME,
        trace.corner_count(),
        found.deviation,
        found.deviation_from_f64,
        found.iteration_mismatches,
        instructions(corner_max),
        trace.certified_count(),
        instructions(certified_max),
    )
    .ok()?;
    histogram(&mut out, ticks, instructions).ok()?;
    writeln!(out, "]}}").ok()?;
    Some(ok)
}

/// Most bins of the histogram printed.
const MAX_BINS: u32 = 64;

/// Every period's instruction count, as `[first count of the bin, periods]`
/// pairs over the sorted `ticks`: one bin per distinct count when there
/// are at most [`MAX_BINS`], else [`MAX_BINS`] bins of equal width.
fn histogram(
    out: &mut impl core::fmt::Write,
    ticks: &[u32],
    instructions: impl Fn(u32) -> u32,
) -> core::fmt::Result {
    let (Some(&lo), Some(&hi)) = (ticks.first(), ticks.last()) else {
        return Ok(());
    };
    let (lo, hi) = (instructions(lo), instructions(hi));
    let mut distinct = 0u32;
    let mut last = None;
    for &t in ticks {
        let i = instructions(t);
        distinct += u32::from(last != Some(i));
        last = Some(i);
    }
    let width = if distinct <= MAX_BINS {
        1
    } else {
        (hi - lo) / MAX_BINS + 1
    };
    let (mut bin, mut count, mut first) = (None::<u32>, 0u32, true);
    for &t in ticks {
        let b = (instructions(t) - lo) / width;
        if bin != Some(b) {
            if let Some(prev) = bin {
                write!(
                    out,
                    "{}[{},{count}]",
                    if first { "" } else { "," },
                    lo + prev * width
                )?;
                first = false;
            }
            (bin, count) = (Some(b), 0);
        }
        count += 1;
    }
    if let Some(prev) = bin {
        write!(
            out,
            "{}[{},{count}]",
            if first { "" } else { "," },
            lo + prev * width
        )?;
    }
    Ok(())
}

fn abs(x: f64) -> f64 {
    if x.is_nan() {
        f64::INFINITY
    } else if x < 0.0 {
        -x
    } else {
        x
    }
}

/// [`CALIBRATION_NOPS`] `nop`s in a row (the calibration of the
/// instruction count).
#[inline(never)]
fn nops() {
    unsafe {
        core::arch::asm!(".rept 4000", "nop", ".endr", options(nomem, nostack));
    }
}

/// A panic (none is reachable in the run time, whose lints deny them)
/// ends the emulation with a failure.
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}
