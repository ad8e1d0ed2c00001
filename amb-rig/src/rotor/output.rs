//! Files a rotor scenario writes: a trace CSV and plots per architecture
//! (time traces, orbits at both bearings), the run-up's peak displacement
//! against speed (the JSON result is written by the registry).

use std::path::Path;

use plotters::prelude::*;

use super::run::RotorSample;
use super::scenario::{FinishedRotorRun, RotorReport};
use crate::error::RigError;
use crate::output::plot::{draw_x, err, Line, Panel, BLUE_, GREEN_, GREY_, ORANGE_};
use crate::output::{csv_err, io_err};

/// Column names of the rotor trace CSV (units in the names).
pub const HEADER: [&str; 26] = [
    "t_s",
    "xa_m",
    "xb_m",
    "ya_m",
    "yb_m",
    "xa_hat_m",
    "xb_hat_m",
    "ya_hat_m",
    "yb_hat_m",
    "d_xa_hat_n",
    "d_xb_hat_n",
    "d_ya_hat_n",
    "d_yb_hat_n",
    "u_xa_a",
    "u_xb_a",
    "u_ya_a",
    "u_yb_a",
    "f_xa_n",
    "f_xb_n",
    "f_ya_n",
    "f_yb_n",
    "spin_rad_per_s",
    "contact_a",
    "contact_b",
    "grid_index",
    "spin_rpm",
];

/// Writes the trace as CSV.
pub fn write_csv(path: &Path, samples: &[RotorSample]) -> Result<(), RigError> {
    crate::output::atomic(path, |tmp| write_csv_to(tmp, samples))
}

fn write_csv_to(path: &Path, samples: &[RotorSample]) -> Result<(), RigError> {
    let mut w = csv::Writer::from_path(path).map_err(|e| csv_err(path, e))?;
    w.write_record(HEADER).map_err(|e| csv_err(path, e))?;
    for s in samples {
        let mut row: Vec<String> = Vec::with_capacity(HEADER.len());
        row.push(format!("{:e}", s.t));
        for group in [&s.s, &s.s_hat, &s.d_hat, &s.u, &s.f_ext] {
            row.extend(group.iter().map(|v| format!("{v:e}")));
        }
        row.push(format!("{:e}", s.spin));
        row.push(u8::from(s.contact[0]).to_string());
        row.push(u8::from(s.contact[1]).to_string());
        row.push(s.grid_index.to_string());
        row.push(format!("{:.1}", s.spin * 30.0 / core::f64::consts::PI));
        w.write_record(&row).map_err(|e| csv_err(path, e))?;
    }
    w.flush().map_err(|e| io_err(path, e))
}

const AXIS_COLOURS: [RGBColor; 4] = [BLUE_, ORANGE_, GREEN_, GREY_];
const AXIS_NAMES: [&str; 4] = ["x_A", "x_B", "y_A", "y_B"];

fn per_axis(s: &[RotorSample], scale: f64, f: impl Fn(&RotorSample) -> [f64; 4]) -> Vec<Line> {
    (0..4)
        .map(|k| Line {
            label: AXIS_NAMES[k].into(),
            color: AXIS_COLOURS[k],
            points: s.iter().map(|x| (x.t, scale * f(x)[k])).collect(),
        })
        .collect()
}

/// Time traces: displacements, disturbance estimates, currents (and the
/// speed when it changes).
fn plot_traces(path: &Path, title: &str, s: &[RotorSample]) -> Result<(), RigError> {
    let mut panels = vec![
        Panel {
            title: "(a) bearing displacements (true)".into(),
            y_label: "displacement [um]".into(),
            lines: per_axis(s, 1e6, |x| x.s),
        },
        Panel {
            title: "(b) disturbance estimates d_hat (loads + gravity shares)".into(),
            y_label: "force [N]".into(),
            lines: per_axis(s, 1.0, |x| x.d_hat),
        },
        Panel {
            title: "(c) control currents".into(),
            y_label: "current [A]".into(),
            lines: per_axis(s, 1.0, |x| x.u),
        },
    ];
    if s.iter().any(|x| x.spin.abs() > 1.0) {
        panels.push(Panel {
            title: "(d) spin speed".into(),
            y_label: "speed [rpm]".into(),
            lines: vec![Line {
                label: "spin".into(),
                color: BLUE_,
                points: s
                    .iter()
                    .map(|x| (x.t, x.spin * 30.0 / core::f64::consts::PI))
                    .collect(),
            }],
        });
    }
    draw_x(path, title, &panels, "time [s]")
}

/// Orbits (y against x, equal scales) at bearings A and B after `from` \[s\].
fn plot_orbits(path: &Path, title: &str, s: &[RotorSample], from: f64) -> Result<(), RigError> {
    crate::output::atomic(path, |tmp| plot_orbits_to(tmp, title, s, from))
}

fn plot_orbits_to(path: &Path, title: &str, s: &[RotorSample], from: f64) -> Result<(), RigError> {
    crate::output::plot::ensure_font(path)?;
    let root = BitMapBackend::new(path, (1000, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let root = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| err(path, e))?;
    let areas = root.split_evenly((1, 2));
    for (j, area) in areas.iter().enumerate() {
        let pts: Vec<(f64, f64)> = s
            .iter()
            .filter(|x| x.t >= from)
            .map(|x| (1e6 * x.s[j], 1e6 * x.s[2 + j]))
            .collect();
        let lim = pts
            .iter()
            .fold(1e-3f64, |m, &(x, y)| m.max(x.abs()).max(y.abs()))
            * 1.1;
        let mut chart = ChartBuilder::on(area)
            .caption(format!("bearing {}", ["A", "B"][j]), ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(32)
            .y_label_area_size(50)
            .build_cartesian_2d(-lim..lim, -lim..lim)
            .map_err(|e| err(path, e))?;
        chart
            .configure_mesh()
            .x_desc("x [um]")
            .y_desc("y [um]")
            .draw()
            .map_err(|e| err(path, e))?;
        chart
            .draw_series(LineSeries::new(pts, BLUE_.stroke_width(1)))
            .map_err(|e| err(path, e))?;
    }
    root.present().map_err(|e| err(path, e))
}

/// The run-up: peak radial displacement per speed bin, both architectures.
fn plot_runup(path: &Path, report: &RotorReport) -> Result<(), RigError> {
    let colours = [BLUE_, ORANGE_];
    let mut panels = Vec::new();
    for (j, bearing) in ["A", "B"].iter().enumerate() {
        let lines = report
            .runs
            .iter()
            .zip(colours)
            .map(|(run, color)| Line {
                label: run.architecture.into(),
                color,
                points: run
                    .speed_bins
                    .iter()
                    .filter(|b| b.samples > 0)
                    .map(|b| (b.rpm, 1e6 * [b.peak_a_m, b.peak_b_m][j]))
                    .collect(),
            })
            .collect();
        panels.push(Panel {
            title: format!("peak radial displacement at bearing {bearing}"),
            y_label: "peak [um]".into(),
            lines,
        });
    }
    if !report.stability.is_empty() {
        let st = &report.stability;
        panels.push(Panel {
            title: "linear closed loop: spectral radius (above 1: unstable)".into(),
            y_label: "spectral radius [-]".into(),
            lines: vec![
                Line {
                    label: "decentralised".into(),
                    color: BLUE_,
                    points: st.iter().map(|p| (p.rpm, p.decentralised)).collect(),
                },
                Line {
                    label: "centralised".into(),
                    color: ORANGE_,
                    points: st.iter().map(|p| (p.rpm, p.centralised)).collect(),
                },
                Line {
                    label: "stability limit".into(),
                    color: GREY_,
                    points: vec![(st[0].rpm, 1.0), (st[st.len() - 1].rpm, 1.0)],
                },
            ],
        });
    }
    draw_x(
        path,
        "run-up: peak displacement against speed",
        &panels,
        "speed [rpm]",
    )
}

/// Writes `dir/<scenario>_<architecture>.csv`, `.png`, `_orbit.png`,
/// and `dir/rotor-runup_peak.png` (run-up).
pub fn write_rotor_scenario(
    dir: &Path,
    report: &RotorReport,
    runs: &[FinishedRotorRun],
) -> Result<(), RigError> {
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    for run in runs {
        let stem = format!("{}_{}", report.scenario, run.architecture.name());
        let s = &run.result.samples;
        write_csv(&dir.join(format!("{stem}.csv")), s)?;
        let title = format!("{} ({})", report.scenario, run.architecture.name());
        plot_traces(&dir.join(format!("{stem}.png")), &title, s)?;
        plot_orbits(
            &dir.join(format!("{stem}_orbit.png")),
            &format!("{title}: orbits from 0.3 s (levitated)"),
            s,
            0.3,
        )?;
    }
    if report.runs.iter().any(|r| !r.speed_bins.is_empty()) {
        plot_runup(&dir.join("rotor-runup_peak.png"), report)?;
    }
    Ok(())
}
