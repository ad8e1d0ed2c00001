//! The SIL link's packet: little-endian, fixed header, `f64` payload,
//! CRC-32 (IEEE) at the end. Its byte table is `docs/sil-packet.md`.
//!
//! | offset | bytes | field |
//! |---|---|---|
//! | 0 | 4 | magic `AMBS` |
//! | 4 | 2 | version ([`VERSION`]) |
//! | 6 | 1 | kind ([`Kind`]) |
//! | 7 | 1 | `n`: payload words (at most [`MAX_WORDS`]) |
//! | 8 | 4 | sequence number |
//! | 12 | 4 | acknowledged sequence number |
//! | 16 | 8 | sample time \[ns\] (i64) |
//! | 24 | 8 | send time \[ns\] (i64) |
//! | 32 | 2 | flags ([`FLAG_TOUCHDOWN`], [`FLAG_ENDED`], [`FLAG_FAULT`]) |
//! | 34 | 1 | `split`: outputs `ny` (measurement) or inputs `nu` (command) |
//! | 35 | 1 | reserved, 0 |
//! | 36 | 8 n | payload, `n` f64 |
//! | 36 + 8 n | 4 | CRC-32 of bytes 0 .. 36 + 8 n |

/// The first four bytes.
pub const MAGIC: [u8; 4] = *b"AMBS";
/// The layout version.
pub const VERSION: u16 = 1;
/// Bytes before the payload.
pub const HEADER_LEN: usize = 36;
/// Largest payload in `f64` words.
pub const MAX_WORDS: usize = 32;
/// Largest packet in bytes.
pub const MAX_LEN: usize = HEADER_LEN + 8 * MAX_WORDS + 4;

/// Measurement flag: the plant touched a backup bearing in the last step.
pub const FLAG_TOUCHDOWN: u16 = 1;
/// The sender ends the run (plant: the plant time is over; controller:
/// the loop stopped).
pub const FLAG_ENDED: u16 = 2;
/// Command flag: the controller's safety layer is in `Fault`.
pub const FLAG_FAULT: u16 = 4;

/// What a packet carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Plant to controller: payload `[speed (rad/s, NaN: none), y (ny, m),
    /// r (ny, m)]`, `split = ny`; `seq` the sample's period, `ack` the
    /// last command applied.
    Measurement = 1,
    /// Controller to plant: payload `[u (nu, A), diagnostics]` (the
    /// estimate, for the bench's record), `split = nu`; `ack` and the
    /// sample time are those of the measurement it answers.
    Command = 2,
    /// Controller to plant, before the first measurement: "here I am",
    /// payload `[ny, nu]` (the shape it expects), `split = 0`.
    Hello = 3,
}

/// Why bytes are not a packet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum PacketError {
    /// Fewer bytes than the header and checksum, or than `n` says.
    #[error("packet of {0} bytes is shorter than its header and payload say")]
    Short(usize),
    /// The magic is not `AMBS`.
    #[error("packet does not start with AMBS")]
    Magic,
    /// Another layout version.
    #[error("packet layout version {0}, this build reads {VERSION}")]
    Version(u16),
    /// An unknown kind byte.
    #[error("packet kind {0} is not 1 (measurement), 2 (command) or 3 (hello)")]
    Kind(u8),
    /// `n` above [`MAX_WORDS`], `split` above `n`, or bytes after the CRC.
    #[error("packet length fields are inconsistent (n {n}, split {split}, {len} bytes)")]
    Length {
        /// Payload words claimed.
        n: u8,
        /// Split claimed.
        split: u8,
        /// Bytes received.
        len: usize,
    },
    /// The CRC-32 does not match.
    #[error("packet CRC-32 does not match (corrupted)")]
    Checksum,
}

/// One packet, decoded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Packet {
    /// What it carries.
    pub kind: Kind,
    /// Sequence number (the period of a measurement).
    pub seq: u32,
    /// Acknowledged sequence number.
    pub ack: u32,
    /// Sample time \[ns\] on the plant's monotonic clock.
    pub t_sample_ns: i64,
    /// Send time \[ns\] on the sender's monotonic clock.
    pub t_send_ns: i64,
    /// Flags.
    pub flags: u16,
    /// `ny` of a measurement, `nu` of a command.
    pub split: u8,
    /// Payload words used.
    pub n: u8,
    /// The payload (`n` used).
    pub words: [f64; MAX_WORDS],
}

impl Packet {
    /// An empty packet of `kind`.
    pub const fn new(kind: Kind) -> Self {
        Self {
            kind,
            seq: 0,
            ack: 0,
            t_sample_ns: 0,
            t_send_ns: 0,
            flags: 0,
            split: 0,
            n: 0,
            words: [0.0; MAX_WORDS],
        }
    }

    /// The payload words used.
    pub fn payload(&self) -> &[f64] {
        self.words.get(..usize::from(self.n)).unwrap_or(&[])
    }

    /// Sets the payload to `groups` one after the other; `false` (and
    /// nothing set) when they exceed [`MAX_WORDS`] or the split 255.
    pub fn set_payload(&mut self, split: usize, groups: &[&[f64]]) -> bool {
        let n: usize = groups.iter().map(|g| g.len()).sum();
        if n > MAX_WORDS || split > n {
            return false;
        }
        let mut words = self.words.iter_mut();
        for &v in groups.iter().flat_map(|g| g.iter()) {
            if let Some(w) = words.next() {
                *w = v;
            }
        }
        self.n = n as u8;
        self.split = split as u8;
        true
    }

    /// A measurement's speed \[rad/s\], positions \[m\] and references
    /// \[m\] (`None`: not a well-formed measurement).
    pub fn measurement(&self) -> Option<(f64, &[f64], &[f64])> {
        let ny = usize::from(self.split);
        let p = self.payload();
        if self.kind != Kind::Measurement || p.len() != 1 + 2 * ny {
            return None;
        }
        Some((*p.first()?, p.get(1..1 + ny)?, p.get(1 + ny..)?))
    }

    /// A command's currents \[A\] and diagnostics (`None`: not a command).
    pub fn command(&self) -> Option<(&[f64], &[f64])> {
        if self.kind != Kind::Command {
            return None;
        }
        let p = self.payload();
        let nu = usize::from(self.split);
        Some((p.get(..nu)?, p.get(nu..)?))
    }

    /// Encodes into `out`; returns the length.
    pub fn encode(&self, out: &mut [u8; MAX_LEN]) -> usize {
        let n = usize::from(self.n).min(MAX_WORDS);
        let mut w = Writer { out, at: 0 };
        w.put(&MAGIC);
        w.put(&VERSION.to_le_bytes());
        w.put(&[self.kind as u8, n as u8]);
        w.put(&self.seq.to_le_bytes());
        w.put(&self.ack.to_le_bytes());
        w.put(&self.t_sample_ns.to_le_bytes());
        w.put(&self.t_send_ns.to_le_bytes());
        w.put(&self.flags.to_le_bytes());
        w.put(&[self.split.min(n as u8), 0]);
        for v in self.words.iter().take(n) {
            w.put(&v.to_le_bytes());
        }
        let end = w.at;
        let crc = amb_embedded::crc32(w.out.get(..end).unwrap_or(&[]));
        w.put(&crc.to_le_bytes());
        w.at
    }

    /// Decodes `bytes` (one datagram), checking every field and the CRC.
    pub fn decode(bytes: &[u8]) -> Result<Self, PacketError> {
        let len = bytes.len();
        if len < HEADER_LEN + 4 {
            return Err(PacketError::Short(len));
        }
        let mut r = Reader { bytes, at: 0 };
        if r.take::<4>() != MAGIC {
            return Err(PacketError::Magic);
        }
        let version = u16::from_le_bytes(r.take());
        let [kind, n] = r.take::<2>();
        let end = HEADER_LEN + 8 * usize::from(n);
        if usize::from(n) <= MAX_WORDS && len < end + 4 {
            return Err(PacketError::Short(len));
        }
        // the checksum first: a corrupted version or kind is corruption
        if usize::from(n) <= MAX_WORDS && len == end + 4 {
            let body = bytes.get(..end).unwrap_or(&[]);
            let tail = bytes.get(end..).unwrap_or(&[]);
            let crc = u32::from_le_bytes(tail.try_into().unwrap_or([0; 4]));
            if amb_embedded::crc32(body) != crc {
                return Err(PacketError::Checksum);
            }
        }
        if version != VERSION {
            return Err(PacketError::Version(version));
        }
        let kind = match kind {
            1 => Kind::Measurement,
            2 => Kind::Command,
            3 => Kind::Hello,
            k => return Err(PacketError::Kind(k)),
        };
        let mut p = Packet::new(kind);
        p.seq = u32::from_le_bytes(r.take());
        p.ack = u32::from_le_bytes(r.take());
        p.t_sample_ns = i64::from_le_bytes(r.take());
        p.t_send_ns = i64::from_le_bytes(r.take());
        p.flags = u16::from_le_bytes(r.take());
        let [split, _reserved] = r.take::<2>();
        if usize::from(n) > MAX_WORDS || split > n || len != end + 4 {
            return Err(PacketError::Length { n, split, len });
        }
        p.n = n;
        p.split = split;
        for w in p.words.iter_mut().take(usize::from(n)) {
            *w = f64::from_le_bytes(r.take());
        }
        Ok(p)
    }
}

struct Writer<'a> {
    out: &'a mut [u8; MAX_LEN],
    at: usize,
}

impl Writer<'_> {
    fn put(&mut self, bytes: &[u8]) {
        let end = self.at + bytes.len();
        if let Some(dst) = self.out.get_mut(self.at..end) {
            dst.copy_from_slice(bytes);
            self.at = end;
        }
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take<const K: usize>(&mut self) -> [u8; K] {
        let mut out = [0u8; K];
        if let Some(src) = self.bytes.get(self.at..self.at + K) {
            out.copy_from_slice(src);
        }
        self.at += K;
        out
    }
}
