//! The loop's clock: `CLOCK_MONOTONIC` in nanoseconds (one clock for every
//! process of the machine, so a plant process and a controller process on
//! one host share their timestamps), absolute deadlines, and the
//! real-time set-up of the calling thread.

/// Now on `CLOCK_MONOTONIC` \[ns\].
pub fn now_ns() -> i64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC exists on
    // every Linux (the call cannot fail with these arguments).
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec * 1_000_000_000 + ts.tv_nsec
}

/// How the loop waits for its next deadline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum WaitMode {
    /// `clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)` to the deadline.
    Sleep,
    /// Sleep to `spin_ns` before the deadline, then spin on the clock
    /// (less jitter, one core busy).
    Hybrid {
        /// Nanoseconds before the deadline to stop sleeping.
        spin_ns: i64,
    },
}

/// Waits until `deadline_ns` on `CLOCK_MONOTONIC`; returns the time woken.
pub fn wait_until(deadline_ns: i64, mode: WaitMode) -> i64 {
    let sleep_to = match mode {
        WaitMode::Sleep => deadline_ns,
        WaitMode::Hybrid { spin_ns } => deadline_ns - spin_ns.max(0),
    };
    let ts = libc::timespec {
        tv_sec: sleep_to.div_euclid(1_000_000_000),
        tv_nsec: sleep_to.rem_euclid(1_000_000_000),
    };
    loop {
        if now_ns() >= sleep_to {
            break;
        }
        // SAFETY: `ts` is a valid timespec; a null `rem` is allowed with
        // TIMER_ABSTIME. EINTR (a signal) is retried; other errors cannot
        // occur with a valid clock and timespec.
        let rc = unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &ts,
                std::ptr::null_mut(),
            )
        };
        if rc != libc::EINTR {
            break;
        }
    }
    let mut now = now_ns();
    while now < deadline_ns {
        std::hint::spin_loop();
        now = now_ns();
    }
    now
}

/// What the real-time set-up obtained.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct RealtimeSetup {
    /// `SCHED_FIFO` was set at this priority.
    pub sched_fifo: Option<i32>,
    /// `mlockall(MCL_CURRENT | MCL_FUTURE)` succeeded.
    pub memory_locked: bool,
    /// What could not be had, for the user (empty when all was).
    pub warnings: Vec<String>,
}

/// Asks for `SCHED_FIFO` at `priority` (1-99) for the calling thread and
/// locks the process's memory; each where permitted, with a warning
/// (and best effort: the normal scheduler) where not.
pub fn realtime_setup(priority: i32) -> RealtimeSetup {
    let mut out = RealtimeSetup::default();
    let param = libc::sched_param {
        sched_priority: priority.clamp(1, 99),
    };
    // SAFETY: a valid sched_param for the calling thread (pid 0).
    let rc = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
    if rc == 0 {
        out.sched_fifo = Some(param.sched_priority);
    } else {
        out.warnings.push(format!(
            "SCHED_FIFO at priority {} refused ({}): the loop runs on the normal scheduler",
            param.sched_priority,
            std::io::Error::last_os_error()
        ));
    }
    // SAFETY: mlockall takes flags only.
    let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
    if rc == 0 {
        out.memory_locked = true;
    } else {
        out.warnings.push(format!(
            "mlockall refused ({}): pages may fault in the loop",
            std::io::Error::last_os_error()
        ));
    }
    out
}

/// Undoes [`realtime_setup`] for the calling thread: back to the normal
/// scheduler, and the process's memory unlocked (a library call inside a
/// longer-lived process, e.g. Python, must not leave it real-time).
pub fn realtime_restore(setup: &RealtimeSetup) {
    if setup.sched_fifo.is_some() {
        let param = libc::sched_param { sched_priority: 0 };
        // SAFETY: a valid sched_param for the calling thread (pid 0).
        unsafe { libc::sched_setscheduler(0, libc::SCHED_OTHER, &param) };
    }
    if setup.memory_locked {
        // SAFETY: takes no arguments.
        unsafe { libc::munlockall() };
    }
}
