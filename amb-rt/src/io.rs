//! The I/O boundary of one control period: read the sample (positions,
//! speed, the commanded position, their timestamp), write the currents.

/// Most positions or currents a link carries (the 4-DOF rotor has 4).
pub const MAX_IO: usize = 8;

/// One period's sample as the controller receives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// A new sample arrived for this period.
    pub fresh: bool,
    /// Its sequence number (the plant's period).
    pub seq: u32,
    /// When it was taken \[ns\], on the plant side's clock.
    pub t_sample_ns: i64,
    /// When it was read \[ns\], on the controller's clock.
    pub t_read_ns: i64,
    /// The rotor's speed \[rad/s\] (NaN: no speed signal).
    pub speed: f64,
    /// Number of positions used.
    pub ny: usize,
    /// Measured positions \[m\] (`ny` used).
    pub y: [f64; MAX_IO],
    /// Commanded positions \[m\] (`ny` used): the bench's set point.
    pub r: [f64; MAX_IO],
    /// The plant's flags ([`crate::packet::FLAG_TOUCHDOWN`], ...).
    pub flags: u16,
    /// The link found its peer gone (the plant's socket refused a
    /// packet): the safety layer's `LinkLost`.
    pub link_lost: bool,
}

impl Sample {
    /// No sample yet, for `ny` positions.
    pub const fn empty(ny: usize) -> Self {
        Self {
            fresh: false,
            seq: 0,
            t_sample_ns: 0,
            t_read_ns: 0,
            speed: f64::NAN,
            ny,
            y: [f64::NAN; MAX_IO],
            r: [0.0; MAX_IO],
            flags: 0,
            link_lost: false,
        }
    }
}

/// What a link counted (every packet accounted for).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct LinkCounters {
    /// Valid packets received.
    pub received: u64,
    /// Packets refused for their CRC-32.
    pub corrupted: u64,
    /// Packets refused for another reason (magic, version, lengths, kind,
    /// shape).
    pub malformed: u64,
    /// Sequence numbers skipped (packets that never arrived, or not yet).
    pub lost: u64,
    /// Packets that arrived after a newer one, or after their period:
    /// not used.
    pub late: u64,
    /// Packets sent.
    pub sent: u64,
    /// Sends the socket refused.
    pub send_errors: u64,
    /// Times the peer's socket was found closed (a refused datagram).
    pub refused: u64,
}

/// One period's exchange with the plant.
pub trait PeriodIo {
    /// Makes contact before the first period (a handshake), waiting at
    /// most `timeout_s` \[s\]; the loop calls it once it is ready to
    /// answer. Nothing to do by default.
    fn start(&mut self, timeout_s: f64) -> Result<(), crate::LinkError> {
        let _ = timeout_s;
        Ok(())
    }
    /// Reads the newest sample for period `k` into `out`, waiting (without
    /// blocking the thread in the kernel for longer than the call) at most
    /// until `wait_until_ns` on the loop's clock; `out.fresh` says whether
    /// one arrived. Never allocates.
    fn read(&mut self, k: u64, wait_until_ns: i64, out: &mut Sample);
    /// Writes the currents `u` \[A\] answering `sample`, with
    /// `diagnostics` (the estimate, for the record) and `flags`. Never
    /// allocates, never blocks.
    fn write(&mut self, sample: &Sample, u: &[f64], diagnostics: &[f64], flags: u16);
    /// What the link counted so far.
    fn counters(&self) -> LinkCounters;
}
