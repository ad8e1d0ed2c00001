//! Recorded traces as named columns: the CSV reader of `replay` and
//! `identify` (a header row, one row per controller period, units in the
//! column names as in the rig's own trace CSV).

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::RigError;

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
    let mut r = csv::Reader::from_path(path).map_err(|e| crate::output::csv_err(path, e))?;
    let header = r
        .headers()
        .map_err(|e| crate::output::csv_err(path, e))?
        .clone();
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
            header.iter().collect::<Vec<_>>().join(", ")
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
        let record = record.map_err(|e| crate::output::csv_err(path, e))?;
        let row = k + 2; // the header is row 1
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
    if cols.values().next().is_none_or(Vec::is_empty) {
        return Err(data("no data rows".into()));
    }
    Ok(cols)
}

/// Checks that the time is finite and advances by `ts` \[s\] per row
/// (within 1e-6 of a period: a recorded clock prints with limited digits).
pub fn check_time(path: &Path, t: &[f64], ts: f64) -> Result<(), RigError> {
    let data = |message: String| RigError::Data {
        path: path.to_path_buf(),
        message,
    };
    if let Some(k) = t.iter().position(|v| !v.is_finite()) {
        return Err(data(format!("row {}: the time t_s is not a number", k + 2)));
    }
    for (k, w) in t.windows(2).enumerate() {
        let (row, dt) = (k + 3, w[1] - w[0]);
        if dt <= 0.0 {
            return Err(data(format!(
                "row {row}: t_s = {} does not come after {} (time must increase)",
                w[1], w[0]
            )));
        }
        if (dt - ts).abs() > 1e-6 * ts {
            return Err(data(format!(
                "row {row}: t_s advances by {dt} s, the design's sample time controller.ts is {ts} s (resample the trace or set controller.ts)"
            )));
        }
    }
    Ok(())
}
