//! The trace CSV.

use std::path::Path;

use crate::error::RigError;
use crate::runner::Sample;

/// Column names with units.
pub const HEADER: [&str; 12] = [
    "t_s",
    "q_m",
    "y_m",
    "q_hat_m",
    "v_hat_m_per_s",
    "d_hat_n",
    "u_a",
    "i1_a",
    "i2_a",
    "f_ext_n",
    "i_d_a",
    "i0_a",
];

/// One sample as the columns of [`HEADER`] (SI units, as named there).
pub fn row(s: &Sample) -> [f64; 12] {
    [
        s.t, s.q, s.y, s.q_hat, s.v_hat, s.d_hat, s.u, s.i1, s.i2, s.f_ext, s.i_d, s.i0,
    ]
}

/// Writes `samples` as CSV with the column names of `HEADER` (units in the names).
pub fn write_csv(path: &Path, samples: &[Sample]) -> Result<(), RigError> {
    crate::io::atomic(path, |tmp| write_csv_to(tmp, samples))
}

fn write_csv_to(path: &Path, samples: &[Sample]) -> Result<(), RigError> {
    let err = |e: csv::Error| crate::io::csv_err(path, e);
    let mut w = csv::Writer::from_path(path).map_err(err)?;
    w.write_record(HEADER).map_err(err)?;
    for s in samples {
        w.write_record(row(s).map(crate::io::csv_number))
            .map_err(err)?;
    }
    w.flush().map_err(|e| crate::io::io_err(path, e))
}
