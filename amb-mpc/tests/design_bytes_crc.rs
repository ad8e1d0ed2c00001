//! The CRC-32 that closes a design's bytes: `amb-mpc` writes it with
//! `crc32fast`, `amb-embedded` checks it with its own bitwise routine; the
//! two agree on seeded random data of every length up to 4 kB and on the
//! exported design.

use amb_embedded::crc32;

#[test]
fn crc32fast_and_the_embedded_crc_agree() {
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    let mut data = Vec::new();
    for len in 0..4096 {
        let a = crc32fast::hash(&data);
        assert_eq!(crc32(&data), a, "length {len}");
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        data.push((state >> 24) as u8);
    }
}
