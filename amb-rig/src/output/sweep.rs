//! What `amb-rig sweep` writes: `sweep.json` (the report), `runs.csv` (one
//! row per run: drawn values, outcome, figures), `histograms.png` (and
//! `.svg`) with the 5th, 50th and 95th percentiles marked, and the text
//! summary.

use std::fmt::Write as _;
use std::path::Path;

use super::figure::{self, Figure, Line, Mark, Panel, BLUE};
use crate::error::RigError;
use crate::io::{csv_err, io_err};
use crate::sweep::SweepReport;
use amb_study::Summary;

/// Display scale and unit of a figure of merit from its name's suffix.
fn unit(name: &str) -> (f64, &'static str) {
    if name.ends_with("_m") {
        (1e6, "µm")
    } else if name.ends_with("_s") {
        (1.0, "s")
    } else if name.ends_with("_a") {
        (1.0, "A")
    } else {
        (1.0, "-")
    }
}

/// The figures whose runs disagree beyond rounding (a constant figure has
/// no histogram), those after an event first, at most twelve.
fn varying(report: &SweepReport) -> Vec<&Summary> {
    let spread = |m: &&Summary| {
        let size = m.min.abs().max(m.max.abs());
        let floor = if m.name.ends_with("_m") { 1e-12 } else { 0.0 };
        m.n >= 2 && m.max - m.min > (1e-9 * size).max(floor)
    };
    let (events, before): (Vec<&Summary>, Vec<&Summary>) = report
        .metrics
        .iter()
        .filter(spread)
        .partition(|m| !m.name.starts_with("before"));
    events.into_iter().chain(before).take(12).collect()
}

fn histogram(report: &SweepReport, m: &Summary) -> Panel {
    let (scale, u) = unit(&m.name);
    let values: Vec<f64> = report
        .records
        .iter()
        .filter_map(|r| r.metrics.get(&m.name).copied().flatten())
        .filter(|v| v.is_finite())
        .map(|v| v * scale)
        .collect();
    let bins = ((values.len() as f64).sqrt().round() as usize).clamp(5, 30);
    let (lo, hi) = (m.min * scale, m.max * scale);
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0usize; bins];
    for v in &values {
        let k = (((v - lo) / width) as usize).min(bins - 1);
        counts[k] += 1;
    }
    // the outline of the bars
    let mut pts = vec![(lo, 0.0)];
    for (k, &c) in counts.iter().enumerate() {
        let (a, b) = (lo + k as f64 * width, lo + (k + 1) as f64 * width);
        pts.extend([(a, c as f64), (b, c as f64)]);
    }
    pts.push((hi, 0.0));
    let (figure_name, level) = m
        .name
        .rsplit_once(": ")
        .map_or((m.name.as_str(), ""), |(l, f)| (f, l));
    let mut p = Panel::new(
        format!("{level}: {figure_name}"),
        format!("{figure_name} [{u}]"),
        "runs",
        vec![Line::new(format!("{} runs", values.len()), BLUE, pts)],
    );
    p.v_marks = [("p5", m.p5), ("p50", m.p50), ("p95", m.p95)]
        .iter()
        .map(|&(n, v)| Mark {
            value: v * scale,
            label: n.into(),
        })
        .collect();
    p
}

/// Writes `sweep.json`, `runs.csv` and the histograms into `dir`.
pub fn write(dir: &Path, report: &SweepReport) -> Result<(), RigError> {
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    crate::io::write_text(
        &dir.join("sweep.json"),
        &serde_json::to_string_pretty(report)?,
    )?;
    let path = dir.join("runs.csv");
    crate::io::atomic(&path, |tmp| {
        let mut w = csv::Writer::from_path(tmp).map_err(|e| csv_err(tmp, e))?;
        let mut header = vec!["run".to_string()];
        header.extend(report.parameters.iter().map(|p| p.key.clone()));
        header.push("outcome".into());
        header.extend(report.metrics.iter().map(|m| m.name.clone()));
        w.write_record(&header).map_err(|e| csv_err(tmp, e))?;
        for r in &report.records {
            let mut row = vec![r.index.to_string()];
            row.extend(r.values.iter().map(|&v| crate::io::csv_number(v)));
            row.push(r.outcome.clone());
            row.extend(report.metrics.iter().map(|m| {
                r.metrics
                    .get(&m.name)
                    .copied()
                    .flatten()
                    .map_or(String::new(), crate::io::csv_number)
            }));
            w.write_record(&row).map_err(|e| csv_err(tmp, e))?;
        }
        w.flush().map_err(|e| io_err(tmp, e))
    })?;
    let panels: Vec<Panel> = varying(report)
        .into_iter()
        .map(|m| histogram(report, m))
        .collect();
    if panels.is_empty() {
        return Ok(());
    }
    let fig = Figure::grid(
        format!(
            "sweep of {}: {} runs, seed {} ({} touchdowns, {} invalid)",
            report.scenario, report.runs, report.seed, report.touchdowns, report.invalid
        ),
        panels,
        2,
        (600, 300),
    );
    figure::write(&dir.join("histograms.png"), &fig)
}

/// The text summary: parameters, outcomes, a percentile table.
pub fn summary(report: &SweepReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "sweep of {}: {} runs, seed {}",
        report.scenario, report.runs, report.seed
    );
    for p in &report.parameters {
        let spread = match (p.spread.percent, p.spread.absolute) {
            (Some(v), _) => format!("{v} %"),
            (_, Some(v)) => format!("{v} (absolute)"),
            _ => "-".into(),
        };
        let _ = writeln!(
            s,
            "  {} = {} {:?} {spread}",
            p.key, p.nominal, p.spread.distribution
        );
    }
    let _ = writeln!(
        s,
        "  outcomes: {} ok, {} touchdowns, {} diverged, {} invalid\n",
        report.records.iter().filter(|r| r.outcome == "ok").count(),
        report.touchdowns,
        report.divergences,
        report.invalid
    );
    let _ = writeln!(
        s,
        "| figure | unit | n | p5 | p50 | p95 | min | max |\n|---|---|---|---|---|---|---|---|"
    );
    for m in &report.metrics {
        let (scale, u) = unit(&m.name);
        let f = |v: f64| format!("{:.4}", v * scale);
        let _ = writeln!(
            s,
            "| {} | {u} | {} | {} | {} | {} | {} | {} |",
            m.name,
            m.n,
            f(m.p5),
            f(m.p50),
            f(m.p95),
            f(m.min),
            f(m.max)
        );
    }
    for r in report.records.iter().filter(|r| r.error.is_some()).take(5) {
        let _ = writeln!(
            s,
            "\nrun {} invalid: {}",
            r.index,
            r.error.as_deref().unwrap_or("")
        );
    }
    s
}
