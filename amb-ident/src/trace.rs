//! A recorded trace of the 1-DOF rig as typed columns, one sample per
//! controller period.

use crate::error::IdentError;

/// One recorded trace, one entry per controller period. The names in
/// brackets are the columns of the rig's trace CSV.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    /// Time \[s\] (`t_s`).
    pub t: Vec<f64>,
    /// Measured displacement \[m\] (`y_m`).
    pub y: Vec<f64>,
    /// Control-current reference applied in each period \[A\] (`u_a`).
    pub u: Option<Vec<f64>>,
    /// An excitation current added to the reference \[A\] (`i_d_a`).
    pub excitation: Option<Vec<f64>>,
    /// The two coil currents \[A\] (`i1_a`, `i2_a`).
    pub coil_currents: Option<(Vec<f64>, Vec<f64>)>,
    /// A known external force on the moving mass \[N\] (`f_ext_n`).
    pub force: Option<Vec<f64>>,
}

impl Trace {
    /// A trace of time, measurement and applied current (what replay needs).
    pub fn new(t: Vec<f64>, y: Vec<f64>, u: Vec<f64>) -> Self {
        Self {
            t,
            y,
            u: Some(u),
            ..Self::default()
        }
    }

    /// Samples in the trace.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether the trace has no sample.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Checks that every column has one entry per sample, and that the
    /// time is finite and advances by `ts` \[s\] per sample (within 1e-6 of
    /// a period: a recorded clock prints with limited digits).
    pub fn check(&self, ts: f64) -> Result<(), IdentError> {
        let n = self.t.len();
        if n == 0 {
            return Err(IdentError::Data("no data rows".into()));
        }
        let mut columns: Vec<(&str, usize)> = vec![("y_m", self.y.len())];
        for (name, c) in [
            ("u_a", &self.u),
            ("i_d_a", &self.excitation),
            ("f_ext_n", &self.force),
        ] {
            if let Some(c) = c {
                columns.push((name, c.len()));
            }
        }
        if let Some((i1, i2)) = &self.coil_currents {
            columns.push(("i1_a", i1.len()));
            columns.push(("i2_a", i2.len()));
        }
        if let Some((name, len)) = columns.iter().find(|(_, len)| *len != n) {
            return Err(IdentError::Data(format!(
                "column {name} has {len} entries, t_s has {n}"
            )));
        }
        check_time(&self.t, ts)
    }
}

/// Checks that the time `t` \[s\] is finite and advances by `ts` \[s\] per
/// sample (within 1e-6 of a period).
pub fn check_time(t: &[f64], ts: f64) -> Result<(), IdentError> {
    let data = IdentError::Data;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_must_advance_by_the_sample_time() {
        assert!(check_time(&[0.0, 2e-4, 4e-4], 2e-4).is_ok());
        let e = check_time(&[0.0, 2e-4, 5e-4], 2e-4).unwrap_err();
        assert!(e.to_string().contains("row 4"), "{e}");
        let e = check_time(&[0.0, f64::NAN], 2e-4).unwrap_err();
        assert!(e.to_string().contains("row 3"), "{e}");
        let e = check_time(&[0.0, 0.0], 2e-4).unwrap_err();
        assert!(e.to_string().contains("time must increase"), "{e}");
    }

    #[test]
    fn columns_must_be_as_long_as_the_time() {
        let mut t = Trace::new(vec![0.0, 2e-4], vec![0.0, 0.0], vec![0.0]);
        let e = t.check(2e-4).unwrap_err();
        assert!(e.to_string().contains("u_a has 1"), "{e}");
        t.u = Some(vec![0.0, 0.0]);
        assert!(t.check(2e-4).is_ok());
    }
}
