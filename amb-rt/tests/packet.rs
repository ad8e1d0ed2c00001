//! The SIL packet (docs/sil-packet.md): its layout at the documented
//! offsets, a round trip of each kind, and every single-byte corruption
//! and every truncation of a packet refused.

use amb_rt::packet::{Kind, Packet, PacketError, HEADER_LEN, MAGIC, MAX_LEN, MAX_WORDS};

fn measurement() -> Packet {
    let mut p = Packet::new(Kind::Measurement);
    p.seq = 0x0102_0304;
    p.ack = 7;
    p.t_sample_ns = -5;
    p.t_send_ns = 1_234_567_890_123;
    p.flags = 3;
    assert!(p.set_payload(1, &[&[f64::NAN], &[1.5e-6], &[-2.5e-4]]));
    p
}

#[test]
fn the_layout_is_the_documented_one() {
    let p = measurement();
    let mut b = [0u8; MAX_LEN];
    let n = p.encode(&mut b);
    assert_eq!(n, 40 + 8 * 3, "64 bytes for the 1-DOF measurement");
    assert_eq!(&b[0..4], &MAGIC);
    assert_eq!(u16::from_le_bytes([b[4], b[5]]), 1);
    assert_eq!(b[6], 1);
    assert_eq!(b[7], 3);
    assert_eq!(
        u32::from_le_bytes(b[8..12].try_into().unwrap()),
        0x0102_0304
    );
    assert_eq!(u32::from_le_bytes(b[12..16].try_into().unwrap()), 7);
    assert_eq!(i64::from_le_bytes(b[16..24].try_into().unwrap()), -5);
    assert_eq!(
        i64::from_le_bytes(b[24..32].try_into().unwrap()),
        1_234_567_890_123
    );
    assert_eq!(u16::from_le_bytes([b[32], b[33]]), 3);
    assert_eq!((b[34], b[35]), (1, 0));
    assert_eq!(f64::from_le_bytes(b[44..52].try_into().unwrap()), 1.5e-6);
    // the CRC-32 (IEEE) of everything before it
    let crc = u32::from_le_bytes(b[n - 4..n].try_into().unwrap());
    assert_eq!(crc, amb_embedded::crc32(&b[..n - 4]));
    assert_eq!(HEADER_LEN, 36);
}

#[test]
fn each_kind_round_trips() {
    let m = measurement();
    let mut b = [0u8; MAX_LEN];
    let n = m.encode(&mut b);
    let d = Packet::decode(&b[..n]).unwrap();
    let (speed, y, r) = d.measurement().unwrap();
    assert!(speed.is_nan());
    assert_eq!((y, r), (&[1.5e-6][..], &[-2.5e-4][..]));
    assert_eq!(
        (d.seq, d.ack, d.t_sample_ns, d.t_send_ns, d.flags),
        (m.seq, 7, -5, m.t_send_ns, 3)
    );
    let mut c = Packet::new(Kind::Command);
    assert!(c.set_payload(1, &[&[4.5], &[1e-5, 0.1, 12.0]]));
    let n = c.encode(&mut b);
    let d = Packet::decode(&b[..n]).unwrap();
    assert_eq!(d.command().unwrap(), (&[4.5][..], &[1e-5, 0.1, 12.0][..]));
    assert!(d.measurement().is_none());
    // a payload too long for a packet is refused, not cut
    let long = [0.0; MAX_WORDS + 1];
    assert!(!c.set_payload(1, &[&long]));
}

#[test]
fn every_corrupted_byte_and_every_truncation_is_refused() {
    let mut b = [0u8; MAX_LEN];
    let n = measurement().encode(&mut b);
    for i in 0..n {
        for bit in 0..8 {
            let mut c = b;
            c[i] ^= 1 << bit;
            let e = Packet::decode(&c[..n]);
            assert!(e.is_err(), "byte {i} bit {bit} accepted");
        }
        // past the magic (not a packet of ours at all) and the length
        // byte (a wrong length), a corrupted byte is a checksum error: the
        // CRC is checked before the version and the kind
        if i >= 4 && i != 7 {
            let mut c = b;
            c[i] ^= 0xFF;
            assert_eq!(
                Packet::decode(&c[..n]),
                Err(PacketError::Checksum),
                "byte {i}"
            );
        }
    }
    for len in 0..n {
        assert!(Packet::decode(&b[..len]).is_err(), "{len} bytes accepted");
    }
    let mut longer = b.to_vec();
    longer.truncate(n);
    longer.push(0);
    assert!(Packet::decode(&longer).is_err());
}
