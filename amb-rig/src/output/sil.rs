//! What `amb-rig sil`, `rt` and `plant-server` write: `timing.json` (the
//! statistics), `periods.csv` (the loop's periods with their timing),
//! `plant.csv` (the plant server's samples), `pre_fault.csv` (the safety
//! layer's buffer), `timing.png` (jitter histogram, compute time and
//! latency over time) and, for `sil`, `sil.png` (SIL against the
//! simulation).

use std::path::Path;

use amb_rt::stats::{TimingStats, JITTER_EDGES_US};
use amb_rt::{LoopReport, PeriodRecord};

use super::figure::{self, Figure, Line, Panel, BLUE, GREY, ORANGE, RED};
use crate::error::RigError;
use crate::io::{csv_err, io_err};
use crate::runner::Sample;

fn write_csv<R>(path: &Path, header: &[&str], rows: impl Iterator<Item = R>) -> Result<(), RigError>
where
    R: IntoIterator<Item = String>,
{
    crate::io::atomic(path, |tmp| {
        let mut w = csv::Writer::from_path(tmp).map_err(|e| csv_err(tmp, e))?;
        w.write_record(header).map_err(|e| csv_err(tmp, e))?;
        for row in rows {
            w.write_record(row).map_err(|e| csv_err(tmp, e))?;
        }
        w.flush().map_err(|e| io_err(tmp, e))
    })
}

fn num(v: f64) -> String {
    crate::io::csv_number(v)
}

/// Writes `periods.csv`, `pre_fault.csv` and `timing.png` of a loop.
/// `stats` are the report's ([`amb_rt::stats::TimingStats::of`]).
pub fn write_loop(dir: &Path, report: &LoopReport, stats: &TimingStats) -> Result<(), RigError> {
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    let t0 = report.records.first().map_or(0, |r| r.deadline_ns);
    let t = |r: &PeriodRecord| (r.deadline_ns - t0) as f64 * 1e-9;
    write_csv(
        &dir.join("periods.csv"),
        &[
            "k",
            "t_s",
            "fresh",
            "y_m",
            "r_m",
            "u_a",
            "d_hat_n",
            "state",
            "jitter_us",
            "compute_us",
            "latency_us",
        ],
        report.records.iter().map(|r| {
            vec![
                r.k.to_string(),
                num(t(r)),
                u8::from(r.fresh).to_string(),
                num(r.y[0]),
                num(r.r[0]),
                num(r.u[0]),
                num(r.d_hat0),
                r.state.name().to_string(),
                num((r.woke_ns - r.deadline_ns) as f64 * 1e-3),
                num((r.done_ns - r.read_ns) as f64 * 1e-3),
                num((r.done_ns - r.sample_ns) as f64 * 1e-3),
            ]
        }),
    )?;
    write_csv(
        &dir.join("pre_fault.csv"),
        &["t_s", "y_m", "r_m", "u_a"],
        report
            .pre_fault
            .iter()
            .map(|r| vec![num(r.t), num(r.y[0]), num(r.r[0]), num(r.u[0])]),
    )?;
    let us = |ns: i64| ns as f64 * 1e-3;
    let series = |f: &dyn Fn(&PeriodRecord) -> f64| -> Vec<(f64, f64)> {
        report.records.iter().map(|r| (t(r), f(r))).collect()
    };
    let hist: Vec<(f64, f64)> = JITTER_EDGES_US
        .iter()
        .zip(&stats.jitter_histogram)
        .map(|(&e, &n)| (e, n as f64))
        .collect();
    let mut h = Panel::new(
        format!(
            "(a) start-time jitter: p50 {:.1} us, p99 {:.1} us, p99.9 {:.1} us, max {:.1} us",
            stats.start_jitter_us.p50,
            stats.start_jitter_us.p99,
            stats.start_jitter_us.p999,
            stats.start_jitter_us.max
        ),
        "jitter, upper bin edge [us]",
        "periods",
        vec![Line::new("periods per bin", BLUE, hist).width(2)],
    );
    h.log_x = true;
    let panels = vec![
        h,
        Panel::time(
            format!(
                "(b) compute (read to write): p50 {:.1} us, max {:.1} us; {} deadline misses",
                stats.compute_us.p50, stats.compute_us.max, stats.deadline_misses
            ),
            "time [us]",
            vec![Line::new("compute", ORANGE, series(&|r| us(r.done_ns - r.read_ns))).width(1)],
        ),
        Panel::time(
            format!(
                "(c) sensor-to-actuator latency: p50 {:.1} us, p99 {:.1} us; {} stale periods",
                stats.latency_us.p50, stats.latency_us.p99, stats.stale
            ),
            "time [us]",
            vec![Line::new(
                "latency",
                GREY,
                report
                    .records
                    .iter()
                    .filter(|r| r.fresh)
                    .map(|r| (t(r), us(r.done_ns - r.sample_ns)))
                    .collect(),
            )
            .width(1)],
        ),
    ];
    figure::write(
        &dir.join("timing.png"),
        &Figure::stacked(
            format!(
                "real-time loop: {} periods at {} s",
                stats.periods, stats.ts_s
            ),
            panels,
        ),
    )
}

/// Writes `plant.csv` of the plant server's samples.
pub fn write_plant(dir: &Path, samples: &[Sample]) -> Result<(), RigError> {
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    write_csv(
        &dir.join("plant.csv"),
        &[
            "t_s", "q_m", "y_m", "u_a", "q_hat_m", "d_hat_n", "f_ext_n", "i1_a", "i2_a",
        ],
        samples.iter().map(|s| {
            [s.t, s.q, s.y, s.u, s.q_hat, s.d_hat, s.f_ext, s.i1, s.i2]
                .into_iter()
                .map(num)
                .collect::<Vec<_>>()
        }),
    )
}

/// Writes `sil.png`: SIL against the simulation (load estimate and
/// displacement).
pub fn write_comparison(
    dir: &Path,
    sil: &[Sample],
    sim: &[Sample],
    title: &str,
) -> Result<(), RigError> {
    let pts = |s: &[Sample], f: &dyn Fn(&Sample) -> f64| -> Vec<(f64, f64)> {
        s.iter().map(|x| (x.t, f(x))).collect()
    };
    let panels = vec![
        Panel::time(
            "(a) load estimate d_hat and the applied force",
            "force [N]",
            vec![
                Line::new("applied", GREY, pts(sil, &|s| s.f_ext)).width(1),
                Line::new("simulation", BLUE, pts(sim, &|s| s.d_hat)).width(3),
                Line::new("SIL", RED, pts(sil, &|s| s.d_hat)).width(1),
            ],
        ),
        Panel::time(
            "(b) true displacement",
            "displacement [µm]",
            vec![
                Line::new("simulation", BLUE, pts(sim, &|s| s.q * 1e6)).width(3),
                Line::new("SIL", RED, pts(sil, &|s| s.q * 1e6)).width(1),
            ],
        ),
        Panel::time(
            "(c) control current",
            "current [A]",
            vec![
                Line::new("simulation", BLUE, pts(sim, &|s| s.u)).width(3),
                Line::new("SIL", RED, pts(sil, &|s| s.u)).width(1),
            ],
        ),
    ];
    figure::write(&dir.join("sil.png"), &Figure::stacked(title, panels))
}
