//! The time budget of a command: its [`Budget`] (time and memory), the
//! [`Deadline`] the runs of a thread check, and the cheap check inside a
//! run (`Watch`). The estimate a command is refused on is
//! [`crate::budget`].

use std::cell::Cell;
use std::time::{Duration, Instant};

use crate::error::RigError;

/// The most a command may take.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// Wall-clock time \[s\] (`--time-budget`).
    pub seconds: f64,
    /// Memory for traces and condensed problems \[bytes\].
    pub bytes: f64,
}

impl Budget {
    /// The default time budget of one command \[s\]: ten minutes (the
    /// whole reproduction takes about three seconds).
    pub const DEFAULT_SECONDS: f64 = 600.0;
    /// The memory budget \[bytes\]: 4 GiB.
    pub const DEFAULT_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;
}

impl Default for Budget {
    fn default() -> Self {
        Self {
            seconds: Self::DEFAULT_SECONDS,
            bytes: Self::DEFAULT_BYTES,
        }
    }
}

thread_local! {
    static DEADLINE: Cell<Option<Instant>> = const { Cell::new(None) };
}

/// The end of a command's time budget, for the runs of this thread to
/// check. Dropping it lifts the deadline.
#[derive(Debug)]
pub struct Deadline {
    previous: Option<Instant>,
}

impl Deadline {
    /// Sets the deadline `seconds` from now for the runs of this thread.
    pub fn start(seconds: f64) -> Self {
        let end = Duration::try_from_secs_f64(seconds)
            .ok()
            .and_then(|d| Instant::now().checked_add(d));
        Self {
            previous: DEADLINE.with(|d| d.replace(end)),
        }
    }

    /// Whether this thread's deadline has passed (never, without one).
    pub fn passed() -> bool {
        DEADLINE.with(|d| d.get().is_some_and(|end| Instant::now() >= end))
    }
}

impl Drop for Deadline {
    fn drop(&mut self) {
        DEADLINE.with(|d| d.set(self.previous));
    }
}

/// A cheap check of the [`Deadline`] inside a run: it reads the clock once
/// every 1024 periods, or as soon as the controller has spent 2 ms since
/// the last reading (a long horizon whose bound binds can take a second
/// per period), so a run stops at most one period after its deadline.
#[derive(Debug, Default)]
pub(crate) struct Watch {
    calls: u32,
    controller_ns: f64,
    /// Simulated time at which the deadline was found passed \[s\].
    pub(crate) expired_at: Option<f64>,
}

impl Watch {
    /// Counts a controller period that took `ns` \[ns\].
    pub(crate) fn note(&mut self, ns: f64) {
        self.controller_ns += ns;
    }

    /// Whether the deadline has passed; `t` is the simulated time \[s\].
    pub(crate) fn expired(&mut self, t: f64) -> bool {
        self.calls = self.calls.wrapping_add(1);
        if self.calls.is_multiple_of(1024) || self.controller_ns > 2e6 {
            self.controller_ns = 0.0;
            if Deadline::passed() {
                self.expired_at = Some(t);
            }
        }
        self.expired_at.is_some()
    }

    /// The error of a run stopped at the deadline, if it was.
    pub(crate) fn result(&self, duration: f64) -> Result<(), RigError> {
        match self.expired_at {
            Some(t) => Err(RigError::Budget(format!(
                "stopped at the time budget after {t:.3} s of {duration:.3} s simulated \
                 (the active-set iterations grow with controller.horizon and with how often \
                 the input bound binds; --time-budget raises the budget)"
            ))),
            None => Ok(()),
        }
    }
}
