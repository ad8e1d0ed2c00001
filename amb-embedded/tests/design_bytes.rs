//! The design's bytes carry a CRC-32 (format version 3): every
//! single-byte corruption of the paper's design is refused (issue 36:
//! 3,162 of 3,336 loaded before), and `Design::check` refuses what the std
//! design refuses (an input bound of zero width, a measurement limit that
//! rejects every sample).

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use amb_embedded::{crc32, Controller, DesignError, LoadError, PaperDesign, FORMAT_VERSION};

const BYTES: &[u8] = include_bytes!("data/paper_design.bin");

#[test]
fn the_paper_design_is_version_3_and_its_crc_matches() {
    assert_eq!(u32::from_le_bytes(BYTES[4..8].try_into().unwrap()), 3);
    assert_eq!(FORMAT_VERSION, 3);
    let (body, tail) = BYTES.split_at(BYTES.len() - 4);
    assert_eq!(crc32(body), u32::from_le_bytes(tail.try_into().unwrap()));
    assert!(PaperDesign::from_bytes(BYTES).is_ok());
}

#[test]
fn every_single_byte_corruption_is_refused() {
    let mut bytes = BYTES.to_vec();
    let mut counts = [0usize; 5];
    for i in 0..bytes.len() {
        let original = bytes[i];
        for v in 0..=255u8 {
            if v == original {
                continue;
            }
            bytes[i] = v;
            match PaperDesign::from_bytes(&bytes) {
                Ok(_) => panic!("byte {i} = {v:#04x} loads"),
                Err(LoadError::Checksum) => counts[0] += 1,
                Err(LoadError::Magic) => counts[1] += 1,
                Err(LoadError::Version(_)) => counts[2] += 1,
                Err(LoadError::Length) => counts[3] += 1,
                Err(LoadError::Sizes) => counts[4] += 1,
            }
        }
        bytes[i] = original;
    }
    eprintln!(
        "{} corruptions: checksum {}, magic {}, version {}, length {}, sizes {}",
        counts.iter().sum::<usize>(),
        counts[0],
        counts[1],
        counts[2],
        counts[3],
        counts[4]
    );
    assert_eq!(counts.iter().sum::<usize>(), BYTES.len() * 255);
}

#[test]
fn a_point_bound_or_a_limit_that_rejects_every_sample_is_refused() {
    let good = PaperDesign::from_bytes(BYTES).unwrap();
    assert!(Controller::new(&good).is_ok());
    for (lo, hi) in [(0.0, 0.0), (1.0, 1.0), (2.0, 1.0)] {
        let mut d = good;
        (d.u_min[0], d.u_max[0]) = (lo, hi);
        assert_eq!(
            Controller::new(&d).map(|_| ()).unwrap_err(),
            DesignError::Values,
            "{lo} {hi}"
        );
    }
    for limit in [0.0, -1e-3, f64::NAN, f64::NEG_INFINITY] {
        let mut d = good;
        d.max_abs_measurement = limit;
        assert_eq!(
            Controller::new(&d).map(|_| ()).unwrap_err(),
            DesignError::Values,
            "{limit}"
        );
    }
    let mut d = good;
    d.max_abs_measurement = f64::INFINITY; // no check: allowed
    assert!(Controller::new(&d).is_ok());
}
