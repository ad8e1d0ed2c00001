//! What `amb-rig certify --out DIR` writes: `certificate.json` (the
//! report), `pieces.csv` (each piece's count, outcome, exactness, number
//! of halfspaces, final working set and a parameter inside it) and
//! `certify.png` (and `.svg`): the certified iteration count over two
//! parameters with the others at the region's centre.

use std::path::Path;

use amb_analysis::certify::{Certificate, PieceOutcome};
use nalgebra::DVector;

use super::figure::{self, Figure, Line, Panel, BLUE, GREEN, GREY, ORANGE, PURPLE, RED};
use crate::certify::CertifyReport;
use crate::error::RigError;
use crate::io::{csv_err, io_err};

/// Grid points per axis of the map.
pub const GRID: usize = 101;

/// Writes the three files into `dir`; the map is over parameters `x` and
/// `y` (indices of `theta`).
pub fn write(
    dir: &Path,
    cert: &Certificate,
    report: &CertifyReport,
    x: usize,
    y: usize,
) -> Result<(), RigError> {
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    crate::io::write_text(
        &dir.join("certificate.json"),
        &serde_json::to_string_pretty(report)?,
    )?;
    let path = dir.join("pieces.csv");
    crate::io::atomic(&path, |tmp| {
        let mut w = csv::Writer::from_path(tmp).map_err(|e| csv_err(tmp, e))?;
        let mut header: Vec<String> = vec![
            "iterations".into(),
            "outcome".into(),
            "exact".into(),
            "halfspaces".into(),
            "final_working_set".into(),
        ];
        header.extend(cert.region.names.iter().map(|n| format!("witness {n}")));
        w.write_record(&header).map_err(|e| csv_err(tmp, e))?;
        for p in &cert.pieces {
            let mut row = vec![
                p.iterations.to_string(),
                match p.outcome {
                    PieceOutcome::Unconstrained => "unconstrained",
                    PieceOutcome::Optimal => "optimal",
                    PieceOutcome::IterationLimit => "iteration-limit",
                }
                .to_string(),
                u8::from(p.exact).to_string(),
                p.rows.len().to_string(),
                // per decision variable: L at its lower bound, U at its
                // upper, - free
                p.working_set
                    .iter()
                    .map(|&s| match s {
                        1 => 'L',
                        -1 => 'U',
                        _ => '-',
                    })
                    .collect(),
            ];
            row.extend(
                cert.region
                    .unscale(&p.witness)
                    .iter()
                    .map(|&v| crate::io::csv_number(v)),
            );
            w.write_record(&row).map_err(|e| csv_err(tmp, e))?;
        }
        w.flush().map_err(|e| io_err(tmp, e))
    })?;
    // the map: the largest count of the pieces at each grid point
    let (lo, hi) = (&cert.region.lower, &cert.region.upper);
    let centre: Vec<f64> = lo.iter().zip(hi).map(|(l, h)| 0.5 * (l + h)).collect();
    let colours = [GREY, BLUE, GREEN, ORANGE, RED, PURPLE];
    let mut by_count: Vec<Vec<(f64, f64)>> = vec![Vec::new(); cert.max_iterations as usize + 1];
    let mut outside = Vec::new();
    let scale = |k: usize| {
        if cert.region.names[k].ends_with("[m]") {
            1e6
        } else {
            1.0
        }
    };
    let unit = |k: usize| {
        let n = &cert.region.names[k];
        if n.ends_with("[m]") {
            n.replace("[m]", "[µm]")
        } else {
            n.clone()
        }
    };
    for i in 0..GRID {
        for j in 0..GRID {
            let mut theta = DVector::from_vec(centre.clone());
            theta[x] = lo[x] + (hi[x] - lo[x]) * i as f64 / (GRID - 1) as f64;
            theta[y] = lo[y] + (hi[y] - lo[y]) * j as f64 / (GRID - 1) as f64;
            let pt = (theta[x] * scale(x), theta[y] * scale(y));
            match cert
                .in_region(&theta)
                .then(|| cert.iterations_at(&theta))
                .flatten()
            {
                Some(c) => by_count[c as usize].push(pt),
                None => outside.push(pt),
            }
        }
    }
    let mut lines: Vec<Line> = by_count
        .into_iter()
        .enumerate()
        .filter(|(_, pts)| !pts.is_empty())
        .map(|(c, pts)| {
            Line::new(
                format!("{c} iteration{}", if c == 1 { "" } else { "s" }),
                colours[c.min(colours.len() - 1)],
                pts,
            )
            .stroke(figure::Stroke::Dots)
            .width(2)
        })
        .collect();
    if !outside.is_empty() {
        lines.push(
            Line::new("target saturated (outside)", GREY, outside)
                .stroke(figure::Stroke::Dots)
                .width(1)
                .opacity(0.3),
        );
    }
    let others: Vec<String> = (0..centre.len())
        .filter(|&k| k != x && k != y)
        .map(|k| format!("{} = {}", cert.region.names[k], centre[k]))
        .collect();
    let panel = Panel::new(
        format!(
            "certified iterations ({}; {} pieces, bound {}{})",
            others.join(", "),
            cert.pieces.len(),
            cert.max_iterations,
            if cert.exact { ", exact" } else { "" }
        ),
        unit(x),
        unit(y),
        lines,
    );
    figure::write(
        &dir.join("certify.png"),
        &Figure::stacked(
            "iteration count of the embedded box QP over the region",
            vec![panel],
        ),
    )
}
