//! What `amb-rig replay` writes: `replay.csv` (the trace's time,
//! measurement and current with the estimates), `replay.png` (and `.svg`)
//! and `result.json` (the summary).

use std::path::Path;

use super::figure::{self, Figure, Line, Panel, BLUE, GREY, ORANGE};
use crate::error::RigError;
use crate::io::{csv_err, io_err};
use amb_ident::{Replayed, Trace};

/// Column names of `replay.csv`.
pub const HEADER: [&str; 7] = [
    "t_s",
    "y_m",
    "u_a",
    "q_hat_m",
    "v_hat_m_per_s",
    "d_hat_n",
    "measurement_used",
];

/// Writes the three files into `dir`.
pub fn write(dir: &Path, trace: &Trace, r: &Replayed) -> Result<(), RigError> {
    // a replayed trace has its current (amb_ident::replay refuses one without)
    let none = vec![f64::NAN; trace.len()];
    let u = trace.u.as_ref().unwrap_or(&none);
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    let path = dir.join("replay.csv");
    crate::io::atomic(&path, |tmp| {
        let mut w = csv::Writer::from_path(tmp).map_err(|e| csv_err(tmp, e))?;
        w.write_record(HEADER).map_err(|e| csv_err(tmp, e))?;
        for (k, &uk) in u.iter().enumerate() {
            let mut row: Vec<String> = [
                trace.t[k], trace.y[k], uk, r.q_hat[k], r.v_hat[k], r.d_hat[k],
            ]
            .iter()
            .map(|&v| crate::io::csv_number(v))
            .collect();
            row.push(u8::from(r.used[k]).to_string());
            w.write_record(&row).map_err(|e| csv_err(tmp, e))?;
        }
        w.flush().map_err(|e| io_err(tmp, e))
    })?;
    crate::io::write_text(
        &dir.join("result.json"),
        &serde_json::to_string_pretty(&r.summary)?,
    )?;
    let pts = |v: &[f64], scale: f64| -> Vec<(f64, f64)> {
        trace
            .t
            .iter()
            .zip(v)
            .map(|(t, x)| (*t, scale * x))
            .collect()
    };
    let s = &r.summary;
    let panels = vec![
        Panel::time(
            format!(
                "(a) load estimate d_hat: {:.3} N over the last 0.2 s",
                s.load_estimate_n
            ),
            "force [N]",
            vec![Line::new("d_hat", BLUE, pts(&r.d_hat, 1.0)).width(1)],
        ),
        Panel::time(
            "(b) displacement: recorded measurement and the estimate",
            "displacement [µm]",
            vec![
                Line::new("estimated q_hat", BLUE, pts(&r.q_hat, 1e6)).width(2),
                Line::new("measured y", GREY, pts(&trace.y, 1e6))
                    .width(1)
                    .opacity(0.5),
            ],
        ),
        Panel::time(
            "(c) recorded control current",
            "current [A]",
            vec![Line::new("u", ORANGE, pts(u, 1.0)).width(1)],
        ),
    ];
    let title = format!(
        "replay: {} rows at {} s ({} measurements rejected)",
        s.rows,
        s.ts_s,
        s.measurements_non_finite + s.measurements_out_of_range
    );
    figure::write(&dir.join("replay.png"), &Figure::stacked(title, panels))
}
