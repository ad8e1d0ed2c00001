//! The plant process's loop: a [`Plant`] paced by the wall clock behind a
//! UDP socket. Each period it applies the current reference that answers
//! the last measurement for one controller period of plant time (a late
//! or missing one holds the last, counted), then sends the next
//! measurement. A controller silent for
//! [`ServerOptions::controller_timeout_periods`] is taken as lost: the
//! amplifiers are switched off (zero current) and the rotor lands on its
//! backup bearing, which the report records.

use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};

use amb_core::traits::Plant;
use nalgebra::DVector;

use crate::clock::{now_ns, wait_until, WaitMode};
use crate::io::MAX_IO;
use crate::packet::{
    Kind, Packet, PacketError, FLAG_ENDED, FLAG_FAULT, FLAG_TOUCHDOWN, MAX_LEN, MAX_WORDS,
};
use crate::udp::LinkError;

/// How the plant server runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServerOptions {
    /// Controller period \[s\]: plant time per period, and wall time.
    pub ts: f64,
    /// Periods to run at most (the plant time over, the server ends).
    pub periods: u64,
    /// How to wait for each period's deadline.
    pub wait: WaitMode,
    /// How long to wait for the controller's hello \[s\].
    pub start_timeout_s: f64,
    /// Periods without any command after which the controller counts as
    /// lost (currents to zero).
    pub controller_timeout_periods: u32,
    /// Plant time to go on after the controller was lost \[s\] (the rotor
    /// falls and comes to rest), then the server ends.
    pub linger_s: f64,
    /// Faults injected into the measurements sent (none by default).
    pub faults: LinkFaults,
}

/// Faults the plant server injects into its measurements, to test a
/// controller's handling of a bad link.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinkFaults {
    /// Probability that a measurement is not sent (independent per
    /// period, seeded) \[-\].
    pub loss_probability: f64,
    /// A burst of lost measurements starts every this many periods (0:
    /// none).
    pub burst_every: u64,
    /// Measurements lost in a burst.
    pub burst_len: u64,
    /// One measurement in this many is sent with a corrupted byte (0:
    /// none).
    pub corrupt_every: u64,
    /// Seed of the random losses.
    pub seed: u64,
}

impl LinkFaults {
    /// Whether the measurement of period `j` is lost; `rng` is the
    /// SplitMix64 state.
    fn lost(&self, j: u64, rng: &mut u64) -> bool {
        let burst =
            self.burst_every > 0 && j >= self.burst_every && j % self.burst_every < self.burst_len;
        if self.loss_probability <= 0.0 {
            return burst;
        }
        *rng = rng.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *rng;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        let u = (z >> 11) as f64 / (1u64 << 53) as f64;
        burst || u < self.loss_probability
    }

    fn corrupt(&self, j: u64) -> bool {
        self.corrupt_every > 0 && j % self.corrupt_every == self.corrupt_every / 2
    }
}

/// One period as the plant server applied it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServerPeriod<'a> {
    /// Period index.
    pub k: u64,
    /// Plant time at its start \[s\].
    pub t: f64,
    /// The measurement sent at its start \[m\].
    pub y: &'a [f64],
    /// The set point sent at its start \[m\].
    pub r: &'a [f64],
    /// The currents held over it \[A\].
    pub u: &'a [f64],
    /// The diagnostics of the command applied (the controller's estimate),
    /// or the last ones when it was held.
    pub diagnostics: &'a [f64],
    /// The command answering this period's measurement arrived in time.
    pub on_time: bool,
}

/// What the plant server counted.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ServerReport {
    /// Periods stepped.
    pub periods: u64,
    /// Periods whose command arrived in time.
    pub on_time: u64,
    /// Periods that held the last command (it was late or missing).
    pub held: u64,
    /// Commands that arrived after their period.
    pub late: u64,
    /// Periods whose command never arrived (not even late).
    pub missing: u64,
    /// Packets refused for their CRC-32.
    pub corrupted: u64,
    /// Packets refused for another reason.
    pub malformed: u64,
    /// Measurements sent.
    pub sent: u64,
    /// Measurements not sent ([`LinkFaults`]).
    pub injected_losses: u64,
    /// Measurements sent corrupted ([`LinkFaults`]).
    pub injected_corruptions: u64,
    /// Commands flagged as sent in the controller's fault state.
    pub fault_commands: u64,
    /// Plant time the controller was taken as lost \[s\].
    pub controller_lost_at: Option<f64>,
    /// The controller said it ended.
    pub controller_ended: bool,
    /// Steps that ended in contact with a backup bearing.
    pub touchdown_steps: u64,
    /// Plant time of the first touchdown \[s\].
    pub first_touchdown_at: Option<f64>,
    /// Wall time of the run \[s\].
    pub wall_s: f64,
}

/// Binds `listen` (e.g. `127.0.0.1:PORT`; port 0 picks one).
pub fn bind(listen: SocketAddr) -> Result<UdpSocket, LinkError> {
    Ok(UdpSocket::bind(listen)?)
}

/// Runs `plant` behind `socket`: waits for a controller's hello, then
/// one period every `ts` of wall time. `reference(t, r)` writes the set
/// point \[m\] at plant time `t` \[s\]; `speed(t)` the speed \[rad/s\] (NaN:
/// none); `record` sees every period with the plant before it steps.
pub fn serve<P, R, S, F>(
    socket: &UdpSocket,
    plant: &mut P,
    mut reference: R,
    mut speed: S,
    options: &ServerOptions,
    mut record: F,
) -> Result<ServerReport, LinkError>
where
    P: Plant + ?Sized,
    R: FnMut(f64, &mut [f64]),
    S: FnMut(f64) -> f64,
    F: FnMut(&ServerPeriod<'_>, &P),
{
    let (ny, nu) = (plant.ny(), plant.nu());
    if ny > MAX_IO || nu > MAX_IO || 1 + 2 * ny > MAX_WORDS {
        return Err(LinkError::Shape {
            want: MAX_IO,
            got: ny.max(nu),
        });
    }
    let mut rx = [0u8; MAX_LEN + 1];
    let mut tx = [0u8; MAX_LEN];
    let peer = wait_for_hello(socket, &mut rx, ny, nu, options.start_timeout_s)?;
    socket.set_nonblocking(true)?;
    let ts_ns = (options.ts * 1e9).round() as i64;
    let mut report = ServerReport::default();
    let (mut y, mut u) = (DVector::zeros(ny), DVector::zeros(nu));
    let mut r = [0.0; MAX_IO];
    let mut y_sent = [0.0; MAX_IO];
    let mut r_sent = [0.0; MAX_IO];
    let mut diag = [0.0; MAX_WORDS];
    let mut n_diag = 0usize;
    let mut next_u = [0.0; MAX_IO];
    let mut next_diag = [0.0; MAX_WORDS];
    let mut next_n_diag = 0usize;
    let mut last_command_k = 0u64;
    let mut lost_at_k: Option<u64> = None;
    let linger = (options.linger_s.max(0.0) / options.ts).ceil() as u64;
    let wall = now_ns();
    let t0 = now_ns() + ts_ns;
    let mut touchdown = false;
    let mut rng = options.faults.seed;
    for j in 0..=options.periods {
        wait_until(t0 + j as i64 * ts_ns, options.wait);
        let mut on_time = false;
        let mut ended = false;
        loop {
            let n = match socket.recv_from(&mut rx) {
                Ok((n, from)) if from == peer => n,
                Ok(_) => continue,
                Err(e) if e.kind() == ErrorKind::WouldBlock => break,
                Err(e) if e.kind() == ErrorKind::Interrupted => continue,
                Err(e) if e.kind() == ErrorKind::ConnectionRefused => continue,
                Err(e) => return Err(e.into()),
            };
            let p = match Packet::decode(rx.get(..n).unwrap_or(&[])) {
                Ok(p) => p,
                Err(PacketError::Checksum) => {
                    report.corrupted += 1;
                    continue;
                }
                Err(_) => {
                    report.malformed += 1;
                    continue;
                }
            };
            if p.kind == Kind::Hello {
                continue;
            }
            let Some((cmd, d)) = p.command() else {
                report.malformed += 1;
                continue;
            };
            if cmd.len() != nu {
                report.malformed += 1;
                continue;
            }
            last_command_k = j;
            if p.flags & FLAG_FAULT != 0 {
                report.fault_commands += 1;
            }
            if p.flags & FLAG_ENDED != 0 {
                ended = true;
            }
            if j > 0 && u64::from(p.ack) == j - 1 {
                on_time = true;
                for (o, &v) in next_u.iter_mut().zip(cmd) {
                    *o = v;
                }
                next_n_diag = d.len().min(MAX_WORDS);
                for (o, &v) in next_diag.iter_mut().zip(d) {
                    *o = v;
                }
            } else {
                report.late += 1;
            }
        }
        if j > 0 {
            let k = j - 1;
            if lost_at_k.is_none()
                && !ended
                && j - last_command_k >= u64::from(options.controller_timeout_periods.max(1))
            {
                lost_at_k = Some(k);
                report.controller_lost_at = Some(plant.time());
            }
            if lost_at_k.is_some() {
                u.fill(0.0);
            } else if on_time {
                for (o, &v) in u.iter_mut().zip(&next_u) {
                    *o = v;
                }
                diag = next_diag;
                n_diag = next_n_diag;
                report.on_time += 1;
            } else {
                report.held += 1;
            }
            record(
                &ServerPeriod {
                    k,
                    t: plant.time(),
                    y: y_sent.get(..ny).unwrap_or(&[]),
                    r: r_sent.get(..ny).unwrap_or(&[]),
                    u: u.as_slice(),
                    diagnostics: diag.get(..n_diag).unwrap_or(&[]),
                    on_time,
                },
                plant,
            );
            let status = plant.step(&u, options.ts);
            touchdown = status.touchdown;
            if touchdown {
                report.touchdown_steps += 1;
                report.first_touchdown_at.get_or_insert(plant.time());
            }
            report.periods += 1;
            if status.diverged {
                break;
            }
        }
        if ended {
            report.controller_ended = true;
            break;
        }
        if j == options.periods || lost_at_k.is_some_and(|l| j > l + linger) {
            break;
        }
        plant.measure(&mut y);
        let t = plant.time();
        reference(t, r.get_mut(..ny).unwrap_or(&mut []));
        for (o, &v) in y_sent.iter_mut().zip(y.iter()) {
            *o = v;
        }
        r_sent = r;
        let mut p = Packet::new(Kind::Measurement);
        p.seq = j as u32;
        p.ack = j.saturating_sub(1) as u32;
        p.t_sample_ns = now_ns();
        p.flags = if touchdown { FLAG_TOUCHDOWN } else { 0 };
        let sp = [speed(t)];
        let _ = p.set_payload(
            ny,
            &[
                &sp,
                y_sent.get(..ny).unwrap_or(&[]),
                r.get(..ny).unwrap_or(&[]),
            ],
        );
        p.t_send_ns = now_ns();
        let n = p.encode(&mut tx);
        if options.faults.lost(j, &mut rng) {
            report.injected_losses += 1;
            continue;
        }
        if options.faults.corrupt(j) {
            // one payload byte: the CRC no longer matches
            if let Some(b) = tx.get_mut(crate::packet::HEADER_LEN + 3) {
                *b ^= 0x5A;
            }
            report.injected_corruptions += 1;
        }
        // an unreachable controller is the timeout's business
        if socket.send_to(tx.get(..n).unwrap_or(&[]), peer).is_ok() {
            report.sent += 1;
        }
    }
    report.missing = report.held.saturating_sub(report.late);
    report.wall_s = (now_ns() - wall) as f64 * 1e-9;
    Ok(report)
}

fn wait_for_hello(
    socket: &UdpSocket,
    rx: &mut [u8],
    ny: usize,
    nu: usize,
    timeout_s: f64,
) -> Result<SocketAddr, LinkError> {
    socket.set_nonblocking(false)?;
    let limit = now_ns() + (timeout_s.max(0.0) * 1e9) as i64;
    loop {
        let left = limit - now_ns();
        if left <= 0 {
            return Err(LinkError::NoController {
                listen: socket.local_addr()?,
                timeout_s,
            });
        }
        socket.set_read_timeout(Some(std::time::Duration::from_nanos(left as u64)))?;
        match socket.recv_from(rx) {
            Ok((n, from)) => {
                if let Ok(p) = Packet::decode(rx.get(..n).unwrap_or(&[])) {
                    if p.kind == Kind::Hello {
                        let shape = p.payload();
                        let (cy, cu) = (
                            shape.first().copied().unwrap_or(-1.0),
                            shape.get(1).copied().unwrap_or(-1.0),
                        );
                        if cy != ny as f64 || cu != nu as f64 {
                            return Err(LinkError::Shape {
                                want: ny,
                                got: cy.max(0.0) as usize,
                            });
                        }
                        return Ok(from);
                    }
                }
            }
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            Err(e) => return Err(e.into()),
        }
    }
}
