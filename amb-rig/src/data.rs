//! Recorded traces as named columns: the CSV reader of `replay` and
//! `identify` (a header row, one row per controller period, units in the
//! column names as in the rig's own trace CSV), into the library's
//! [`Trace`].

use std::collections::BTreeMap;
use std::path::Path;

use amb_ident::Trace;

use crate::error::RigError;

/// A CSV error while reading `path`: an I/O failure as
/// [`RigError::Input`] ("reading FILE"), a malformed file (unequal rows,
/// invalid UTF-8) as [`RigError::Data`] naming the record.
fn read_err(path: &Path, e: csv::Error) -> RigError {
    if !e.is_io_error() {
        return RigError::Data {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
    }
    match e.into_kind() {
        csv::ErrorKind::Io(source) => RigError::Input {
            path: path.to_path_buf(),
            source,
        },
        other => RigError::Data {
            path: path.to_path_buf(),
            message: format!("{other:?}"),
        },
    }
}

/// The columns `required` (an error names the missing ones and lists the
/// file's) and those of `optional` the file has, from the CSV at `path`.
/// An empty cell or `NaN` reads as NaN; anything else that is not a number
/// is an error naming its row and column.
pub fn read_columns(
    path: &Path,
    required: &[&str],
    optional: &[&str],
) -> Result<BTreeMap<String, Vec<f64>>, RigError> {
    let data = |message: String| RigError::Data {
        path: path.to_path_buf(),
        message,
    };
    let file = std::fs::File::open(path).map_err(|e| read_err(path, csv::Error::from(e)))?;
    // bounded by what is read, not by the size the file system reports
    // (a /proc file reports 0 bytes and never ends)
    let mut r = csv::Reader::from_reader(std::io::Read::take(file, MAX_DATA_BYTES + 1));
    let header = r.headers().map_err(|e| read_err(path, e))?.clone();
    let index = |name: &str| header.iter().position(|h| h.trim() == name);
    let missing: Vec<&str> = required
        .iter()
        .copied()
        .filter(|c| index(c).is_none())
        .collect();
    if !missing.is_empty() {
        return Err(data(format!(
            "missing column(s) {} (the file has: {})",
            missing.join(", "),
            shown_header(&header)
        )));
    }
    let wanted: Vec<(&str, usize)> = required
        .iter()
        .chain(optional)
        .filter_map(|&c| index(c).map(|i| (c, i)))
        .collect();
    let mut cols: BTreeMap<String, Vec<f64>> = wanted
        .iter()
        .map(|(c, _)| (c.to_string(), Vec::new()))
        .collect();
    for (k, record) in r.records().enumerate() {
        let record = record.map_err(|e| read_err(path, e))?;
        let row = k + 2; // the header is row 1
        if k >= MAX_DATA_ROWS || record.position().is_some_and(|p| p.byte() > MAX_DATA_BYTES) {
            return Err(data(format!(
                "more than {MAX_DATA_ROWS} rows or {} MiB: a trace is at most {MAX_DATA_ROWS} rows ({} s at 5 kHz) of at most {} MiB; split it",
                MAX_DATA_BYTES >> 20,
                MAX_DATA_ROWS / 5000,
                MAX_DATA_BYTES >> 20
            )));
        }
        for &(name, i) in &wanted {
            let cell = record.get(i).unwrap_or("").trim();
            let v = if cell.is_empty() || cell.eq_ignore_ascii_case("nan") {
                f64::NAN
            } else {
                cell.parse().map_err(|_| {
                    data(format!(
                        "row {row}, column {name}: {cell:?} is not a number"
                    ))
                })?
            };
            if let Some(c) = cols.get_mut(name) {
                c.push(v);
            }
        }
    }
    // a file cut at the byte bound would end in a partial row: refused
    if r.position().byte() > MAX_DATA_BYTES {
        return Err(data(format!(
            "more than {} MiB: a trace is at most {} MiB; split it",
            MAX_DATA_BYTES >> 20,
            MAX_DATA_BYTES >> 20
        )));
    }
    if cols.values().next().is_none_or(Vec::is_empty) {
        return Err(data("no data rows".into()));
    }
    Ok(cols)
}

/// The header's column names for a message: at most 16 of them, each cut
/// at 40 characters (a binary file's "header" can be its whole content).
fn shown_header(header: &csv::StringRecord) -> String {
    let mut names: Vec<String> = header
        .iter()
        .take(16)
        .map(|h| {
            let clean: String = h
                .chars()
                .map(|c| if c.is_control() { '?' } else { c })
                .collect();
            if clean.chars().count() > 40 {
                format!("{}...", clean.chars().take(40).collect::<String>())
            } else {
                clean
            }
        })
        .collect();
    if header.len() > 16 {
        names.push(format!("... ({} columns)", header.len()));
    }
    names.join(", ")
}

/// The most rows a data file may have (400 s at 5 kHz; a replay of them
/// takes about 15 s and 400 MB here).
pub const MAX_DATA_ROWS: usize = 2_000_000;

/// The most bytes read from a data file (256 MiB).
pub const MAX_DATA_BYTES: u64 = 256 << 20;

/// The optional columns of a [`Trace`] a file may have.
pub const TRACE_COLUMNS: [&str; 5] = ["u_a", "i_d_a", "i1_a", "i2_a", "f_ext_n"];

/// The trace in the CSV at `path` as the library's [`Trace`]: `t_s`, `y_m`
/// and the columns of `required` must be there (an error names the
/// missing ones), the others of [`TRACE_COLUMNS`] are read where present.
pub fn read_trace(path: &Path, required: &[&str]) -> Result<Trace, RigError> {
    let mut names = vec!["t_s", "y_m"];
    names.extend(required);
    let optional: Vec<&str> = TRACE_COLUMNS
        .iter()
        .copied()
        .filter(|c| !required.contains(c))
        .collect();
    let mut c = read_columns(path, &names, &optional)?;
    let mut take = |name: &str| c.remove(name);
    let (t, y) = (
        take("t_s").unwrap_or_default(),
        take("y_m").unwrap_or_default(),
    );
    let u = take("u_a");
    let excitation = take("i_d_a");
    let coil_currents = match (take("i1_a"), take("i2_a")) {
        (Some(i1), Some(i2)) => Some((i1, i2)),
        _ => None,
    };
    Ok(Trace {
        t,
        y,
        u,
        excitation,
        coil_currents,
        force: take("f_ext_n"),
    })
}

/// A library error about the trace at `path` as the rig's, naming the file.
pub fn trace_err(path: &Path, e: amb_ident::IdentError) -> RigError {
    let message = match e {
        amb_ident::IdentError::Data(message) => message,
        other => other.to_string(),
    };
    RigError::Data {
        path: path.to_path_buf(),
        message,
    }
}
