//! The UDP link of the controller side: non-blocking socket, the packet
//! of [`crate::packet`], every datagram counted.

use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};

use crate::clock::now_ns;
use crate::io::{LinkCounters, PeriodIo, Sample, MAX_IO};
use crate::packet::{Kind, Packet, PacketError, MAX_LEN};

/// Why the link could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// A socket call failed.
    #[error("UDP socket: {0}")]
    Io(#[from] std::io::Error),
    /// No measurement arrived within the start timeout.
    #[error("no measurement from {peer} within {timeout_s} s: is the plant server running?")]
    NoPlant {
        /// Where the plant was expected.
        peer: SocketAddr,
        /// How long it waited \[s\].
        timeout_s: f64,
    },
    /// No controller said hello within the start timeout.
    #[error("no controller said hello on {listen} within {timeout_s} s")]
    NoController {
        /// Where the server listened.
        listen: SocketAddr,
        /// How long it waited \[s\].
        timeout_s: f64,
    },
    /// The plant's outputs or the controller's inputs do not fit a packet.
    #[error("the plant sends {got} positions where the controller takes {want}")]
    Shape {
        /// The controller's.
        want: usize,
        /// The plant's.
        got: usize,
    },
}

/// The controller's end of the UDP link to a plant server.
#[derive(Debug)]
pub struct UdpLink {
    socket: UdpSocket,
    peer: SocketAddr,
    ny: usize,
    nu: usize,
    last_seq: Option<u32>,
    counters: LinkCounters,
    rx: [u8; MAX_LEN + 1],
    tx: [u8; MAX_LEN],
    command_seq: u32,
    /// Sequence number of the first sample (period 0).
    first_seq: u32,
    /// The newest sample not yet handed to a period.
    pending: Option<Sample>,
    /// A send was refused: the next read reports the link lost.
    peer_gone: bool,
}

impl UdpLink {
    /// Binds an ephemeral local port and connects to the plant server at
    /// `peer`; `ny` positions are expected and `nu` currents sent. The
    /// handshake is [`PeriodIo::start`] (the loop calls it when ready).
    pub fn connect(peer: SocketAddr, ny: usize, nu: usize) -> Result<Self, LinkError> {
        let local: SocketAddr = if peer.is_ipv4() {
            (std::net::Ipv4Addr::UNSPECIFIED, 0).into()
        } else {
            (std::net::Ipv6Addr::UNSPECIFIED, 0).into()
        };
        let socket = UdpSocket::bind(local)?;
        socket.connect(peer)?;
        socket.set_nonblocking(true)?;
        Ok(Self {
            socket,
            peer,
            ny: ny.min(MAX_IO),
            nu: nu.min(MAX_IO),
            last_seq: None,
            counters: LinkCounters::default(),
            rx: [0; MAX_LEN + 1],
            tx: [0; MAX_LEN],
            command_seq: 0,
            first_seq: 0,
            pending: None,
            peer_gone: false,
        })
    }

    /// Receives every waiting datagram; keeps the newest measurement in
    /// `out` (`true` when one newer than the last arrived).
    fn drain(&mut self, out: &mut Sample) -> Result<bool, LinkError> {
        let mut got = false;
        loop {
            let n = match self.socket.recv(&mut self.rx) {
                Ok(n) => n,
                Err(e) if e.kind() == ErrorKind::WouldBlock => return Ok(got),
                // an ICMP "port unreachable" of an earlier send: the
                // plant's socket is closed
                Err(e) if e.kind() == ErrorKind::ConnectionRefused => {
                    self.counters.refused += 1;
                    if self.pending.is_some() || self.last_seq.is_some() {
                        out.link_lost = true;
                    }
                    continue;
                }
                Err(e) if e.kind() == ErrorKind::Interrupted => continue,
                Err(e) => return Err(e.into()),
            };
            let p = match Packet::decode(self.rx.get(..n).unwrap_or(&[])) {
                Ok(p) => p,
                Err(PacketError::Checksum) => {
                    self.counters.corrupted += 1;
                    continue;
                }
                Err(_) => {
                    self.counters.malformed += 1;
                    continue;
                }
            };
            let Some((speed, y, r)) = p.measurement() else {
                self.counters.malformed += 1;
                continue;
            };
            if y.len() != self.ny {
                return Err(LinkError::Shape {
                    want: self.ny,
                    got: y.len(),
                });
            }
            if let Some(last) = self.last_seq {
                if p.seq <= last {
                    self.counters.late += 1;
                    continue;
                }
                self.counters.lost += u64::from(p.seq - last - 1);
            }
            if got {
                // a newer one replaces the sample kept: that one is late
                self.counters.late += 1;
            }
            self.counters.received += 1;
            self.last_seq = Some(p.seq);
            out.fresh = true;
            out.seq = p.seq;
            out.t_sample_ns = p.t_sample_ns;
            out.speed = speed;
            out.flags = p.flags;
            out.ny = self.ny;
            for (o, &v) in out.y.iter_mut().zip(y) {
                *o = v;
            }
            for (o, &v) in out.r.iter_mut().zip(r) {
                *o = v;
            }
            got = true;
        }
    }
}

impl PeriodIo for UdpLink {
    /// Says hello until the plant server's first measurement arrives (at
    /// most `timeout_s` \[s\]).
    fn start(&mut self, timeout_s: f64) -> Result<(), LinkError> {
        let start = now_ns();
        let limit = start + (timeout_s.max(0.0) * 1e9) as i64;
        let mut next_hello = start;
        loop {
            let now = now_ns();
            if now >= next_hello {
                let mut hello = Packet::new(Kind::Hello);
                hello.t_send_ns = now;
                let _ = hello.set_payload(0, &[&[self.ny as f64, self.nu as f64]]);
                let n = hello.encode(&mut self.tx);
                // refused while nobody listens: retried
                let _ = self.socket.send(self.tx.get(..n).unwrap_or(&[]));
                next_hello = now + 20_000_000;
            }
            let mut s = Sample::empty(self.ny);
            if self.drain(&mut s)? {
                self.pending = Some(s);
                return Ok(());
            }
            if now > limit {
                return Err(LinkError::NoPlant {
                    peer: self.peer,
                    timeout_s,
                });
            }
            // short naps: the first sample must be answered in its period
            std::thread::sleep(std::time::Duration::from_micros(10));
        }
    }

    fn read(&mut self, k: u64, wait_until_ns: i64, out: &mut Sample) {
        out.fresh = false;
        out.link_lost = false;
        let r_keep = out.r;
        if let Some(p) = self.pending.take() {
            *out = p;
        }
        loop {
            // a socket error ends nothing here: the period is stale
            let got = self.drain(out).unwrap_or(false);
            if out.fresh || got || now_ns() >= wait_until_ns {
                break;
            }
            std::hint::spin_loop();
        }
        if self.peer_gone {
            out.link_lost = true;
            self.peer_gone = false;
        }
        if k == 0 && out.fresh {
            // period 0's sample numbers the periods
            self.first_seq = out.seq;
        }
        if !out.fresh {
            // a stale period keeps the last set point and answers the
            // period's own sequence number
            out.r = r_keep;
            out.seq = self.first_seq.wrapping_add(k as u32);
        }
        out.t_read_ns = now_ns();
    }

    fn write(&mut self, sample: &Sample, u: &[f64], diagnostics: &[f64], flags: u16) {
        let mut p = Packet::new(Kind::Command);
        self.command_seq = self.command_seq.wrapping_add(1);
        p.seq = self.command_seq;
        p.ack = sample.seq;
        p.t_sample_ns = sample.t_sample_ns;
        p.flags = flags;
        if !p.set_payload(u.len(), &[u, diagnostics]) {
            // diagnostics dropped rather than the command
            let _ = p.set_payload(u.len(), &[u]);
        }
        p.t_send_ns = now_ns();
        let n = p.encode(&mut self.tx);
        match self.socket.send(self.tx.get(..n).unwrap_or(&[])) {
            Ok(_) => self.counters.sent += 1,
            Err(e) if e.kind() == ErrorKind::ConnectionRefused => {
                // the next read reports it (the loop's period is over)
                self.counters.refused += 1;
                self.counters.send_errors += 1;
                self.peer_gone = true;
            }
            Err(_) => self.counters.send_errors += 1,
        }
    }

    fn counters(&self) -> LinkCounters {
        self.counters
    }
}
