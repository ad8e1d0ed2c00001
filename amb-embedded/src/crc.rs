//! CRC-32 (IEEE 802.3: reflected polynomial `0xEDB88320`, initial and
//! final value `0xFFFFFFFF`), the checksum closing a design's bytes from
//! format version 3 on: one lookup per byte in a 1 kB table made at
//! compile time.

/// The remainders of the 256 bytes.
// evaluated at compile time: an index out of range is a compile error
#[allow(clippy::indexing_slicing)]
const TABLE: [u32; 256] = {
    let mut t = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 {
                (c >> 1) ^ 0xEDB8_8320
            } else {
                c >> 1
            };
            k += 1;
        }
        t[i] = c;
        i += 1;
    }
    t
};

/// The CRC-32 of `bytes` (`crc32(b"123456789") == 0xCBF43926`).
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFFu32;
    for &b in bytes {
        let i = ((crc ^ u32::from(b)) & 0xFF) as u8;
        crc = (crc >> 8) ^ TABLE.get(usize::from(i)).copied().unwrap_or(0);
    }
    !crc
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_check_value_of_the_standard() {
        // the catalogue's check value of CRC-32/ISO-HDLC
        assert_eq!(super::crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(super::crc32(b""), 0);
    }
}
