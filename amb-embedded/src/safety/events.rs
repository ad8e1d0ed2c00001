//! The event log: the last `CAP` events with their times, in fixed memory.

use super::supervisor::{Command, Fault, SafetyState};

/// What happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventKind {
    /// The supervisor changed state.
    State {
        /// The state left.
        from: SafetyState,
        /// The state entered.
        to: SafetyState,
    },
    /// A fault was detected.
    Fault(Fault),
    /// A command was accepted.
    Command(Command),
    /// A command was refused in the state the supervisor was in.
    Refused(Command),
}

/// One event.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Event {
    /// Time of the period it happened in, in nanoseconds of the loop's
    /// clock.
    pub t_ns: i64,
    /// What happened.
    pub kind: EventKind,
}

/// A ring of the last `CAP` events and the count of all of them.
#[derive(Debug, Clone)]
pub struct EventLog<const CAP: usize> {
    ring: [Option<Event>; CAP],
    next: usize,
    total: u64,
}

impl<const CAP: usize> Default for EventLog<CAP> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const CAP: usize> EventLog<CAP> {
    /// An empty log.
    pub const fn new() -> Self {
        Self {
            ring: [None; CAP],
            next: 0,
            total: 0,
        }
    }

    /// Logs `kind` at `t` \[s\].
    pub fn log(&mut self, t: f64, kind: EventKind) {
        self.total += 1;
        if CAP == 0 {
            return;
        }
        let t_ns = if t.is_finite() { (t * 1e9) as i64 } else { 0 };
        if let Some(slot) = self.ring.get_mut(self.next) {
            *slot = Some(Event { t_ns, kind });
        }
        self.next = (self.next + 1) % CAP;
    }

    /// Events logged since the start (also those overwritten).
    pub fn total(&self) -> u64 {
        self.total
    }

    /// The events held, oldest first.
    pub fn iter(&self) -> impl Iterator<Item = &Event> + '_ {
        (0..CAP).filter_map(move |i| self.ring.get((self.next + i) % CAP)?.as_ref())
    }
}
