//! The pre-fault buffer: the last `CAP` periods in fixed memory, frozen at
//! a fault so that it holds the periods before it.

/// One period as the supervisor saw it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Record<const NY: usize, const NU: usize> {
    /// Time of the period's start \[s\].
    pub t: f64,
    /// The measurement \[m\] (NaN where no fresh sample arrived).
    pub y: [f64; NY],
    /// The reference handed to the controller \[m\].
    pub r: [f64; NY],
    /// The current written \[A\].
    pub u: [f64; NU],
}

impl<const NY: usize, const NU: usize> Record<NY, NU> {
    const EMPTY: Self = Self {
        t: 0.0,
        y: [0.0; NY],
        r: [0.0; NY],
        u: [0.0; NU],
    };
}

/// A ring of the last `CAP` [`Record`]s. [`freeze`](Self::freeze) stops
/// it (at a fault), [`rearm`](Self::rearm) empties and restarts it.
#[derive(Debug, Clone)]
pub struct PreFaultBuffer<const NY: usize, const NU: usize, const CAP: usize> {
    ring: [Record<NY, NU>; CAP],
    /// Index the next record goes to.
    next: usize,
    len: usize,
    frozen_at: Option<f64>,
}

impl<const NY: usize, const NU: usize, const CAP: usize> Default for PreFaultBuffer<NY, NU, CAP> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const NY: usize, const NU: usize, const CAP: usize> PreFaultBuffer<NY, NU, CAP> {
    /// An empty, recording buffer.
    pub const fn new() -> Self {
        Self {
            ring: [Record::EMPTY; CAP],
            next: 0,
            len: 0,
            frozen_at: None,
        }
    }

    /// Appends a record, overwriting the oldest when full; nothing when
    /// frozen.
    pub fn push(&mut self, record: Record<NY, NU>) {
        if self.frozen_at.is_some() || CAP == 0 {
            return;
        }
        if let Some(slot) = self.ring.get_mut(self.next) {
            *slot = record;
        }
        self.next = (self.next + 1) % CAP;
        self.len = (self.len + 1).min(CAP);
    }

    /// Stops recording; `t` \[s\] is the time of the fault. A frozen
    /// buffer stays as it is (the first fault's periods are kept).
    pub fn freeze(&mut self, t: f64) {
        if self.frozen_at.is_none() {
            self.frozen_at = Some(t);
        }
    }

    /// The time \[s\] it was frozen at, if it is.
    pub fn frozen_at(&self) -> Option<f64> {
        self.frozen_at
    }

    /// Empties the buffer and records again.
    pub fn rearm(&mut self) {
        self.next = 0;
        self.len = 0;
        self.frozen_at = None;
    }

    /// Number of records held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// No record held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The records, oldest first.
    pub fn iter(&self) -> impl Iterator<Item = &Record<NY, NU>> + '_ {
        let start = (self.next + CAP - self.len) % CAP.max(1);
        (0..self.len).filter_map(move |i| self.ring.get((start + i) % CAP))
    }
}
